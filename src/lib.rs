//! rollsim: library facade re-exporting the core.
pub use rollsim_core as core;
