//! The closed choices of the command line as clap [`ValueEnum`]s: clap
//! lists the allowed values in `--help` and in the error of a wrong one.

use clap::ValueEnum;
use rollsim::render::CameraKind;

/// `--camera`: the view of the rendered frames or window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Camera {
    /// The driver's eye (rolls with the cab).
    Driver,
    /// Behind and above the truck.
    Chase,
}

impl From<Camera> for CameraKind {
    fn from(c: Camera) -> Self {
        match c {
            Camera::Driver => CameraKind::Driver,
            Camera::Chase => CameraKind::Chase,
        }
    }
}

/// `drive --scripted-input`: what drives instead of the input devices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Scripted {
    /// The two-point driver (aggressive preset) follows the scenario's course.
    Course,
    /// A 60° slalom at the steering wheel with a 4 s period.
    Slalom,
}
