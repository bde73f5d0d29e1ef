//! The `rollsim` binary's command line. Each subcommand is one module that
//! parses its options, calls one function of the core and prints
//! (`calibrate`, `campaign`, `compare_controllers`, `design`, `drive`,
//! `merge`, `plot`, `render`, `replay`, `run`, `sweep`); no subcommand
//! imports another. What several share is in modules of their own: option
//! groups (`choices`, `scenario_args`, `suite_args`, `size`, `moments`),
//! output (`charts`, `heatmap`, `png`, `report`, `progress`, `video`, `worker`).
pub mod calibrate;
pub mod campaign;
pub mod charts;
pub mod choices;
pub mod compare_controllers;
pub mod design;
pub mod drive;
pub mod heatmap;
pub mod merge;
pub mod moments;
pub mod plot;
pub mod png;
pub mod progress;
pub mod render;
pub mod replay;
pub mod report;
pub mod run;
pub mod scenario_args;
pub mod size;
pub mod suite_args;
pub mod sweep;
pub mod video;
pub mod worker;
