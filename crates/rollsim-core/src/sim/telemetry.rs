//! Telemetry: one row per recorded step, written to and read from
//! `telemetry.csv`.
//!
//! The columns are declared once, in [`telemetry_columns!`]: their CSV name,
//! type, the [`Snapshot`] field they come from, how they are written, their
//! unit and doc. The snapshot's fields, [`TelemetryRow`], [`TELEMETRY_HEADER`],
//! [`TELEMETRY_COLUMNS`] and the writer [`write_csv`] are all generated
//! from that list.

use std::io::Write;

use super::{Snapshot, SteeringMode};

/// The one declaration of the telemetry columns, in CSV order.
///
/// Each entry reads `csv_name: Type = snapshot_field, Format, "unit", "doc";`
/// where `Format` is one of the column formats of this module ([`TimeColumn`],
/// [`RealColumn`], [`ModeColumn`]). The macro passes the list, unchanged, to the macro
/// named in its argument, which generates code from it (the snapshot's
/// fields in `snapshot.rs`, the row type, header, writer and reader here).
macro_rules! telemetry_columns {
    ($then:ident) => {
        $then! {
            t: f64 = t, TimeColumn, "s", "Simulation time.";
            x: f64 = x, RealColumn, "m", "Position of the CG on the road, forward.";
            y: f64 = y, RealColumn, "m", "Position of the CG on the road, left (0 = road centre line).";
            psi: f64 = psi, RealColumn, "rad", "Heading ψ, 0 = along the road, positive turning left.";
            v: f64 = v, RealColumn, "m/s", "Speed over ground.";
            beta: f64 = beta, RealColumn, "rad", "Side-slip angle β.";
            r: f64 = r, RealColumn, "rad/s", "Yaw rate r.";
            phi: f64 = phi, RealColumn, "rad",
                "Roll angle φ of the load body relative to the chassis (φ > 0: rolled right).";
            phi_dot: f64 = phi_dot, RealColumn, "rad/s", "Roll rate φ̇.";
            a_y: f64 = a_y, RealColumn, "m/s²", "Lateral acceleration of the chassis (positive in a left turn).";
            a_x: f64 = a_x, RealColumn, "m/s²", "Longitudinal acceleration.";
            delta_drv: f64 = delta_drv, RealColumn, "rad",
                "Driver's road-wheel angle command δ_drv = steering-wheel angle / i_s.";
            delta_cmd: f64 = delta_cmd, RealColumn, "rad", "Road-wheel angle command δ_cmd sent to the actuator.";
            delta_wheel: f64 = delta_wheel, RealColumn, "rad", "Actual front road-wheel angle ξ1 = δ_w.";
            steer_drv: f64 = steering_wheel_driver, RealColumn, "rad",
                "Driver's steering-wheel angle (positive = left).";
            rollover_coefficient: f64 = rollover_coefficient, RealColumn, "1",
                "Rollover coefficient R = (F_zR − F_zL)/(F_zR + F_zL) (paper eq. 3), clamped to −1..1.";
            tip_angle: f64 = tip_angle, RealColumn, "rad",
                "Tilt θ of the whole vehicle about its outer wheels, signed like φ \
                 (positive = tipping to the right about the right wheels); 0 on four wheels.";
            throttle: f64 = throttle, RealColumn, "1", "Throttle 0..1 actually applied (driver or cruise control).";
            brake: f64 = brake, RealColumn, "1", "Brake 0..1 actually applied.";
            mode: SteeringMode = mode, ModeColumn, "-", "Who steers (CSV: 0 driver, 1 RAC override).";
        }
    };
}
pub(crate) use telemetry_columns;

/// How a column is written to and read from the CSV, and how it is
/// interpolated between two snapshots.
pub trait ColumnFormat<T> {
    /// Appends the CSV text of `v` to `out`.
    fn write(v: T, out: &mut String);
    /// Parses the CSV text `s`; the error says what was expected.
    fn parse(s: &str) -> Result<T, String>;
    /// The value at fraction `a` (0 = `p`, 1 = `q`) between two samples.
    fn lerp(p: T, q: T, a: f64) -> T;
}

/// The time column: fixed 6 decimals (µs), so that rows line up as text.
#[derive(Clone, Copy, Debug)]
pub struct TimeColumn;
/// A real-valued column: shortest round-trip scientific form (exact).
#[derive(Clone, Copy, Debug)]
pub struct RealColumn;
/// The steering-mode column: `0` driver, `1` RAC override.
#[derive(Clone, Copy, Debug)]
pub struct ModeColumn;

fn parse_f64(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{s}` is not a number"))
}

impl ColumnFormat<f64> for TimeColumn {
    fn write(v: f64, out: &mut String) {
        use std::fmt::Write as _;
        let _ = write!(out, "{v:.6}");
    }
    fn parse(s: &str) -> Result<f64, String> {
        parse_f64(s)
    }
    fn lerp(p: f64, q: f64, a: f64) -> f64 {
        p + (q - p) * a
    }
}

impl ColumnFormat<f64> for RealColumn {
    fn write(v: f64, out: &mut String) {
        use std::fmt::Write as _;
        let _ = write!(out, "{v:e}");
    }
    fn parse(s: &str) -> Result<f64, String> {
        parse_f64(s)
    }
    fn lerp(p: f64, q: f64, a: f64) -> f64 {
        p + (q - p) * a
    }
}

impl ColumnFormat<SteeringMode> for ModeColumn {
    fn write(v: SteeringMode, out: &mut String) {
        use std::fmt::Write as _;
        let _ = write!(out, "{}", v.as_index());
    }
    fn parse(s: &str) -> Result<SteeringMode, String> {
        match s.trim() {
            "0" => Ok(SteeringMode::Driver),
            "1" => Ok(SteeringMode::Override),
            _ => Err(format!(
                "`{s}` is not a steering mode (0 driver, 1 override)"
            )),
        }
    }
    /// Discrete: the newer sample's mode.
    fn lerp(_p: SteeringMode, q: SteeringMode, _a: f64) -> SteeringMode {
        q
    }
}

/// Name, unit and meaning of one telemetry column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TelemetryColumn {
    /// CSV header name.
    pub name: &'static str,
    /// SI unit (`1` dimensionless, `-` a code).
    pub unit: &'static str,
    /// What it is.
    pub doc: &'static str,
}

/// Number of telemetry columns.
pub const TELEMETRY_COLUMN_COUNT: usize = TELEMETRY_COLUMNS.len();

/// `,name` for every column (the header with a leading comma).
const HEADER_WITH_LEADING_COMMA: &str = {
    macro_rules! header {
        ($($col:ident: $ty:ty = $field:ident, $fmt:ident, $unit:literal, $doc:literal;)*) => {
            concat!($(",", stringify!($col)),*)
        };
    }
    telemetry_columns!(header)
};

/// CSV header, in [`TelemetryRow`] field order.
pub const TELEMETRY_HEADER: &str =
    match std::str::from_utf8(HEADER_WITH_LEADING_COMMA.as_bytes().split_at(1).1) {
        Ok(s) => s,
        Err(_) => panic!("the telemetry header is ASCII"),
    };

macro_rules! telemetry_row {
    ($($col:ident: $ty:ty = $field:ident, $fmt:ident, $unit:literal, $doc:literal;)*) => {
        /// One telemetry row (SI units, radians). TelemetryColumn names as in the CSV
        /// header; see [`TELEMETRY_COLUMNS`] for units.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct TelemetryRow {
            $(
                #[doc = concat!($doc, " \\[", $unit, "]")]
                pub $col: $ty,
            )*
        }

        /// Name, unit and meaning of every column, in CSV order.
        pub const TELEMETRY_COLUMNS: &[TelemetryColumn] = &[
            $(TelemetryColumn { name: stringify!($col), unit: $unit, doc: $doc },)*
        ];

        impl From<&Snapshot> for TelemetryRow {
            fn from(s: &Snapshot) -> Self {
                Self { $($col: s.$field,)* }
            }
        }

        impl TelemetryRow {
            /// All values in column order (mode as 0/1).
            pub fn values(&self) -> [f64; TELEMETRY_COLUMN_COUNT] {
                [$(ColumnValue::to_f64(self.$col),)*]
            }

            /// Appends the row as one CSV line (with its newline) to `line`.
            fn write_line(&self, line: &mut String) {
                let mut first = true;
                $(
                    if !std::mem::take(&mut first) {
                        line.push(',');
                    }
                    <$fmt as ColumnFormat<$ty>>::write(self.$col, line);
                )*
                line.push('\n');
            }
        }
    };
}
telemetry_columns!(telemetry_row);

/// A column value as a number (the [`TelemetryRow::values`] form).
trait ColumnValue {
    fn to_f64(self) -> f64;
}
impl ColumnValue for f64 {
    fn to_f64(self) -> f64 {
        self
    }
}
impl ColumnValue for SteeringMode {
    fn to_f64(self) -> f64 {
        self.as_index() as f64
    }
}

/// Writes rows as CSV: a header, then one line per row; time with 6 decimals,
/// other values in shortest round-trip form (exact and deterministic).
pub fn write_csv<W: Write>(mut w: W, rows: &[TelemetryRow]) -> std::io::Result<()> {
    writeln!(w, "{TELEMETRY_HEADER}")?;
    let mut line = String::with_capacity(256);
    for row in rows {
        line.clear();
        row.write_line(&mut line);
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}
