//! Experiments built from whole simulations: the seeded adversarial suite
//! and its reports. The top layer of the core (numerics ← vehicle ← control
//! ← sim ← scenario / experiments): it may use everything below it, nothing
//! below uses it.
pub mod adversarial;
pub mod output;
pub mod run_folder;
