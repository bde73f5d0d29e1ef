//! Subcommands of the `rollsim` binary, one module each.
pub mod calibrate;
pub mod design;
pub mod drive;
pub mod moments;
pub mod plot;
pub mod render;
pub mod replay;
pub mod run;
