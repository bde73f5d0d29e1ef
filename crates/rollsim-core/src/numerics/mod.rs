//! Numerical building blocks shared by the whole core: the one explicit
//! Runge–Kutta 4 step ([`rk4`]) and the scalar root finder and minimiser
//! ([`roots`]), sin and cos by angle addition near a known angle
//! ([`trig`]). Depends on nothing else in the crate (the bottom layer:
//! numerics ← vehicle ← control ← sim ← scenario / experiments).
pub mod rk4;
pub mod roots;
pub mod trig;

pub use rk4::{rk4_array, rk4_from_k1};
pub use roots::{brent, golden_min, BrentTolerance};
pub use trig::NearTrig;
