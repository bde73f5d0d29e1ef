//! Experiments built from whole simulations: parameter sweeps, the seeded
//! adversarial campaign and its reports, run folders and their provenance.
//! The top layer of the core (numerics ← vehicle ← control ← sim ←
//! scenario ← experiments): it may use everything below it, nothing below
//! uses it. The command line and Python call one function of it per
//! request and print what it returns.
pub mod adversarial;
pub mod merge;
pub mod output;
pub mod parallel;
pub mod progress;
pub mod run_folder;
pub mod shard;
pub mod sweep;
