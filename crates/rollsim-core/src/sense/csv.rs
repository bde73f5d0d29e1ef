//! `sensors.csv`: one row per delivered sensor sample.
//!
//! The columns are declared once, below (`log_csv::log_record!`): name, unit and doc.
//! [`Measurement`], [`SENSOR_COLUMNS`], [`SENSOR_HEADER`] and the writer
//! [`write_sensors_csv`] are generated from that list. `t` and `t_sample`
//! are written with 6 decimals (µs, like `telemetry.csv`'s `t`), the
//! channels in the shortest round-trip form.

use std::io::Write;

/// The name of a `sensors.csv` column with its unit and meaning.
pub type SensorColumn = crate::log_csv::LogColumn;

// The one declaration of the sensor columns, in CSV order.
crate::log_csv::log_record! {
    /// One delivered sensor sample (SI units, radians); fields as the
    /// columns of `sensors.csv` ([`SENSOR_COLUMNS`]).
    row = Measurement, columns = SENSOR_COLUMNS, header = SENSOR_HEADER;
    t, "s", "Time the measurement reaches the ECU: sample time + CAN delay.";
    t_sample, "s", "Time the sensors sampled the plant.";
    yaw_rate, "rad/s", "Yaw gyro: r + offset + noise (positive turning left).";
    roll_rate, "rad/s", "Roll gyro on the rolling body: φ̇ + offset + noise (positive rolling right).";
    a_y, "m/s²",
        "Lateral accelerometer on the rolling body at imu_height above the roll joint: \
         a_y cos φ + g sin φ − imu_height·φ̈ + offset + noise (positive to the left).";
    a_x, "m/s²", "Longitudinal accelerometer: a_x + offset + noise.";
    steering_wheel, "rad", "Steering-angle sensor: the driver's steering-wheel angle + noise (positive left).";
    delta_wheel, "rad", "Steer-by-wire actuator's encoder: road-wheel angle ξ1 = δ_w + noise.";
    wheel_speed_fl, "m/s", "ABS wheel speed, front left: rolling speed of the wheel + noise.";
    wheel_speed_fr, "m/s", "ABS wheel speed, front right.";
    wheel_speed_rl, "m/s", "ABS wheel speed, rear left.";
    wheel_speed_rr, "m/s", "ABS wheel speed, rear right.";
}

/// Writes `rows` as `sensors.csv` (header, then one line per row).
pub fn write_sensors_csv(out: &mut impl Write, rows: &[Measurement]) -> std::io::Result<()> {
    crate::log_csv::write_log_csv(out, SENSOR_HEADER, rows.iter().map(Measurement::values), 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_names_every_column_once() {
        assert_eq!(
            SENSOR_HEADER,
            "t,t_sample,yaw_rate,roll_rate,a_y,a_x,steering_wheel,delta_wheel,\
             wheel_speed_fl,wheel_speed_fr,wheel_speed_rl,wheel_speed_rr"
        );
        assert_eq!(SENSOR_COLUMNS.len(), Measurement::default().values().len());
        let mut out = Vec::new();
        let row = Measurement {
            t: 0.01,
            yaw_rate: 0.5,
            ..Measurement::default()
        };
        write_sensors_csv(&mut out, &[row]).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text.lines().nth(1).unwrap(),
            "0.010000,0.000000,5e-1,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0"
        );
    }
}
