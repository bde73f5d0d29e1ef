//! `estimator.csv`: one row per measurement the estimator processed.
//!
//! The columns are declared once, below (`log_csv::log_record!`): name, unit and
//! doc. [`EstimateRow`], [`ESTIMATOR_COLUMNS`], [`ESTIMATOR_HEADER`] and the
//! writer [`write_estimator_csv`] are generated from that list. `t` is
//! written with 6 decimals (µs, like `telemetry.csv`'s `t`), the rest in the
//! shortest round-trip form.

use std::io::Write;

/// The name of an `estimator.csv` column with its unit and meaning.
pub type EstimatorColumn = crate::log_csv::LogColumn;

// The one declaration of the estimator columns, in CSV order.
crate::log_csv::log_record! {
    /// One estimate (SI units, radians); fields as the columns of
    /// `estimator.csv` ([`ESTIMATOR_COLUMNS`]).
    row = EstimateRow, columns = ESTIMATOR_COLUMNS, header = ESTIMATOR_HEADER;
    t, "s", "Time the estimate refers to: the sample time t_sample of the measurement it used (the telemetry row of this t is the truth).";
    est_v, "m/s", "Estimated speed over ground v̂.";
    est_beta, "rad", "Estimated side-slip angle β̂.";
    est_r, "rad/s", "Estimated yaw rate r̂.";
    est_phi, "rad", "Estimated roll angle φ̂ (> 0 rolled right).";
    est_phi_dot, "rad/s", "Estimated roll rate φ̂̇.";
    est_roll_gyro_offset, "rad/s", "Estimated roll-gyro offset b̂_p.";
    est_yaw_gyro_offset, "rad/s", "Estimated yaw-gyro offset b̂_r.";
    est_accel_offset, "m/s²", "Estimated lateral-accelerometer offset b̂_ay.";
    est_m2, "kg", "Estimated rolling mass m̂2.";
    est_h, "m", "Estimated height of the m2 CG above the roll joint ĥ.";
    est_rollover_coefficient, "", "R̂: the rollover coefficient (eq. 3) of the estimated state with the estimated load, at the measured road-wheel angle.";
    sigma_v, "m/s", "Standard deviation of v̂ (√P).";
    sigma_beta, "rad", "Standard deviation of β̂.";
    sigma_r, "rad/s", "Standard deviation of r̂.";
    sigma_phi, "rad", "Standard deviation of φ̂.";
    sigma_phi_dot, "rad/s", "Standard deviation of φ̂̇.";
    sigma_roll_gyro_offset, "rad/s", "Standard deviation of b̂_p.";
    sigma_yaw_gyro_offset, "rad/s", "Standard deviation of b̂_r.";
    sigma_accel_offset, "m/s²", "Standard deviation of b̂_ay.";
    sigma_m2, "kg", "Standard deviation of m̂2.";
    sigma_h, "m", "Standard deviation of ĥ.";
    sigma_rollover_coefficient, "", "Standard deviation of R̂ (first order: ∇R P ∇Rᵀ).";
    nis, "", "Normalised innovation squared νᵀS⁻¹ν of this update (χ² with 5 degrees of freedom when the filter is consistent).";
    nis_average, "", "Exponential average of the NIS over NIS_WINDOW = 2 s (5 when consistent); above the gate the load's covariance fades back toward the prior.";
}

/// Writes `rows` as `estimator.csv` (header, then one line per row).
pub fn write_estimator_csv<'a>(
    out: &mut impl Write,
    rows: impl IntoIterator<Item = &'a EstimateRow>,
) -> std::io::Result<()> {
    crate::log_csv::write_log_csv(
        out,
        ESTIMATOR_HEADER,
        rows.into_iter().map(EstimateRow::values),
        1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_names_every_column_once() {
        assert!(ESTIMATOR_HEADER.starts_with("t,est_v,est_beta,est_r,est_phi,est_phi_dot,"));
        assert!(ESTIMATOR_HEADER.ends_with(",sigma_rollover_coefficient,nis,nis_average"));
        assert_eq!(
            ESTIMATOR_COLUMNS.len(),
            EstimateRow::default().values().len()
        );
        let mut names: Vec<_> = ESTIMATOR_COLUMNS.iter().map(|c| c.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ESTIMATOR_COLUMNS.len());
        let mut out = Vec::new();
        let row = EstimateRow {
            t: 0.01,
            est_phi: 0.5,
            ..EstimateRow::default()
        };
        write_estimator_csv(&mut out, [&row]).unwrap();
        let text = String::from_utf8(out).unwrap();
        let line = text.lines().nth(1).unwrap();
        assert!(line.starts_with("0.010000,0e0,0e0,0e0,5e-1,"), "{line}");
    }
}
