//! Subcommands of the `rollsim` binary, one module each.
pub mod calibrate;
pub mod choices;
pub mod compare_controllers;
pub mod design;
pub mod drive;
pub mod heatmap;
pub mod merge;
pub mod moments;
pub mod plot;
pub mod provenance;
pub mod render;
pub mod replay;
pub mod run;
pub mod scenario_args;
pub mod shard;
pub mod size;
pub mod sweep;
