//! # rollsim
//!
//! A truck driving simulator for research on rollover avoidance by
//! Invariance Control. This library facade re-exports the deterministic core
//! ([`core`]), the renderer ([`render`]) and the input layer ([`input`]), and
//! holds the interactive application ([`app`]: window and threads).
pub mod app;

pub use rollsim_core as core;
pub use rollsim_input as input;
pub use rollsim_render as render;
