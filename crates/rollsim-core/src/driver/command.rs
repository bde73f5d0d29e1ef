/// What a driver (human, scripted or replayed) asks of the vehicle at one instant.
///
/// This is the only thing input devices send to the physics.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DriverCommand {
    /// Steering-wheel angle \[rad], positive = left. The road-wheel command is
    /// this divided by the steering ratio i_s.
    pub steering_wheel_angle: f64,
    /// Throttle pedal 0..1.
    pub throttle: f64,
    /// Brake pedal 0..1.
    pub brake: f64,
    /// `true` when the driver works the pedals; `false` lets the cruise
    /// controller hold the set speed (the speed when the pedals were last released,
    /// initially the scenario's speed).
    pub pedals: bool,
}

impl DriverCommand {
    /// Steering only, cruise control on.
    pub fn steer(steering_wheel_angle: f64) -> Self {
        Self {
            steering_wheel_angle,
            ..Self::default()
        }
    }
}
