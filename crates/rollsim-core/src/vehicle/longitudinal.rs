//! Longitudinal dynamics inputs: pedals or the cruise controller → axle force
//! demand (docs/model.md §1.4: drive/brake force, rolling and air resistance).

use super::chassis::{AxleForceDemand, Chassis};
use super::params::VehicleParams;

/// Axle force demand for pedal positions (throttle, brake in 0..1) at speed `v`.
/// Drive acts on the rear axle, limited by force and power; braking is split
/// by `brake_front_share` and fades to zero at standstill (no reversing).
pub fn pedal_demand(p: &VehicleParams, v: f64, throttle: f64, brake: f64) -> AxleForceDemand {
    let drive_max = p.max_drive_force.min(p.max_drive_power / v.abs().max(1.0));
    let drive = throttle.clamp(0.0, 1.0) * drive_max;
    let brake_force = brake.clamp(0.0, 1.0) * p.mass() * p.max_brake_decel * (v / 0.3).tanh();
    AxleForceDemand {
        front: -p.brake_front_share * brake_force,
        rear: drive - (1.0 - p.brake_front_share) * brake_force,
    }
}

/// Cruise controller: feed-forward of the running resistance plus a
/// proportional speed loop (gain `cruise_gain` \[1/s]), saturated by the drive
/// and brake limits. Returns the demand and the equivalent (throttle, brake).
pub fn cruise_demand(
    p: &VehicleParams,
    chassis: &Chassis,
    v: f64,
    v_set: f64,
) -> (AxleForceDemand, f64, f64) {
    let m = p.mass();
    let force = chassis.resistance(v) + m * p.cruise_gain * (v_set - v);
    let drive_max = p.max_drive_force.min(p.max_drive_power / v.abs().max(1.0));
    if force >= 0.0 {
        let throttle = (force / drive_max).min(1.0);
        (pedal_demand(p, v, throttle, 0.0), throttle, 0.0)
    } else {
        let brake_max = m * p.max_brake_decel;
        let brake = (-force / brake_max).min(1.0);
        (pedal_demand(p, v, 0.0, brake), 0.0, brake)
    }
}
