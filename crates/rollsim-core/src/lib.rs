//! # rollsim-core
//!
//! The deterministic simulation core of rollsim: the truck of the paper
//! (extended one-track model with a roll mass, HSRI tyres, third-order
//! steer-by-wire actuator, two-wheel lift and tip-over), rollover avoidance
//! controllers, the course, scripted drivers, scenario files and the
//! fixed-step run loop with telemetry. No GPU, window or device code.
//!
//! Conventions (ISO 8855): x forward, y left, z up, SI units, f64, angles in
//! radians. φ > 0: load rolled to the right (left turn). R > 0: right wheels
//! loaded; R = +1 lifts the left wheels.
//!
//! Layers, one way (`a ← b`: b uses a): `numerics ← vehicle ← sense ←
//! control ← sim ← scenario ← experiments`, with `world ← driver ← sim`;
//! `sense` (what the ECU's sensors measure, `[sensors]`) uses only
//! `vehicle` and `numerics`. docs/architecture.md has the table.
pub mod control;
pub mod driver;
pub mod estimate;
pub mod experiments;
pub mod log_csv;
pub mod numerics;
pub mod numfmt;
pub mod scenario;
pub mod sense;
pub mod sim;
pub mod vehicle;
pub mod world;
