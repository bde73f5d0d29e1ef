//! Drivers: the [`DriverCommand`] type and scripted drivers.
mod command;
pub use command::*;
