use std::io::Write;

use super::{Snapshot, SteeringMode};

/// One telemetry row (SI units, radians). Column names as in the CSV header.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TelemetryRow {
    /// Time \[s].
    pub t: f64,
    /// Position \[m].
    pub x: f64,
    /// Lateral position \[m].
    pub y: f64,
    /// Heading \[rad].
    pub psi: f64,
    /// Speed \[m/s].
    pub v: f64,
    /// Side slip \[rad].
    pub beta: f64,
    /// Yaw rate \[rad/s].
    pub r: f64,
    /// Roll angle \[rad].
    pub phi: f64,
    /// Roll rate \[rad/s].
    pub phi_dot: f64,
    /// Lateral acceleration \[m/s²].
    pub a_y: f64,
    /// Longitudinal acceleration \[m/s²].
    pub a_x: f64,
    /// Driver's road-wheel command δ^drv \[rad].
    pub delta_drv: f64,
    /// Command sent to the actuator δ \[rad].
    pub delta_cmd: f64,
    /// Actual road-wheel angle ξ1 \[rad].
    pub delta_wheel: f64,
    /// Driver's steering-wheel angle \[rad].
    pub steer_drv: f64,
    /// Rollover coefficient R (clamped to ±1 while tipping).
    pub rollover_coefficient: f64,
    /// Tip angle θ, signed \[rad].
    pub tip_angle: f64,
    /// Throttle 0..1.
    pub throttle: f64,
    /// Brake 0..1.
    pub brake: f64,
    /// 0 driver, 1 RAC override.
    pub mode: SteeringMode,
}

/// CSV header, in [`TelemetryRow`] field order.
pub const TELEMETRY_HEADER: &str = "t,x,y,psi,v,beta,r,phi,phi_dot,a_y,a_x,delta_drv,delta_cmd,delta_wheel,steer_drv,rollover_coefficient,tip_angle,throttle,brake,mode";

impl From<&Snapshot> for TelemetryRow {
    fn from(s: &Snapshot) -> Self {
        Self {
            t: s.t,
            x: s.x,
            y: s.y,
            psi: s.psi,
            v: s.v,
            beta: s.beta,
            r: s.r,
            phi: s.phi,
            phi_dot: s.phi_dot,
            a_y: s.a_y,
            a_x: s.a_x,
            delta_drv: s.delta_drv,
            delta_cmd: s.delta_cmd,
            delta_wheel: s.delta_wheel,
            steer_drv: s.steering_wheel_driver,
            rollover_coefficient: s.rollover_coefficient,
            tip_angle: s.tip_angle,
            throttle: s.throttle,
            brake: s.brake,
            mode: s.mode,
        }
    }
}

impl TelemetryRow {
    /// All numeric values in column order (mode as 0/1).
    pub fn values(&self) -> [f64; 20] {
        [
            self.t,
            self.x,
            self.y,
            self.psi,
            self.v,
            self.beta,
            self.r,
            self.phi,
            self.phi_dot,
            self.a_y,
            self.a_x,
            self.delta_drv,
            self.delta_cmd,
            self.delta_wheel,
            self.steer_drv,
            self.rollover_coefficient,
            self.tip_angle,
            self.throttle,
            self.brake,
            self.mode.as_index() as f64,
        ]
    }
}

/// Writes rows as CSV: a header, then one line per row; time with 6 decimals,
/// other values in shortest round-trip form (exact and deterministic).
pub fn write_csv<W: Write>(mut w: W, rows: &[TelemetryRow]) -> std::io::Result<()> {
    writeln!(w, "{TELEMETRY_HEADER}")?;
    let mut line = String::with_capacity(256);
    for row in rows {
        line.clear();
        let v = row.values();
        use std::fmt::Write as _;
        let _ = write!(line, "{:.6}", v[0]);
        for (i, x) in v.iter().enumerate().skip(1) {
            if i == 19 {
                let _ = write!(line, ",{}", *x as u8);
            } else {
                let _ = write!(line, ",{x:e}");
            }
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}
