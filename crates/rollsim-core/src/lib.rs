//! # rollsim-core
//!
//! The deterministic simulation core of rollsim (no GPU, window or device code).
pub mod driver;
pub mod sim;
pub mod world;
