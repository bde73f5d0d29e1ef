//! The run folder's per-sample CSV logs (`sensors.csv`, `estimator.csv`):
//! one column list declares a log's row struct, its columns with unit and
//! doc, and its header ([`log_record!`]); [`write_log_csv`] writes the rows.
//! (`telemetry.csv`, with its integer and text columns, has its own.)

use std::io::Write;

/// Name, unit and meaning of one column of a CSV log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogColumn {
    /// CSV header name.
    pub name: &'static str,
    /// SI unit ("" for a pure number).
    pub unit: &'static str,
    /// What it is.
    pub doc: &'static str,
}

/// Declares a log's row struct `$row` (one `f64` field per column, with
/// `values()` in column order), its columns `$columns` and its header
/// `$header` from one list of `name, "unit", "doc";`.
macro_rules! log_record {
    (
        $(#[$meta:meta])*
        row = $row:ident, columns = $columns:ident, header = $header:ident;
        $($col:ident, $unit:literal, $doc:literal;)*
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct $row {
            $(
                #[doc = concat!($doc, " \\[", $unit, "]")]
                pub $col: f64,
            )*
        }

        /// Name, unit and meaning of every column, in CSV order.
        pub const $columns: &[$crate::log_csv::LogColumn] = &[
            $($crate::log_csv::LogColumn { name: stringify!($col), unit: $unit, doc: $doc },)*
        ];

        /// The CSV header.
        pub const $header: &str = {
            const WITH_COMMA: &str = concat!($(",", stringify!($col)),*);
            match std::str::from_utf8(WITH_COMMA.as_bytes().split_at(1).1) {
                Ok(s) => s,
                Err(_) => panic!("a log header is ASCII"),
            }
        };

        impl $row {
            /// All values in column order.
            pub fn values(&self) -> Vec<f64> {
                vec![$(self.$col,)*]
            }
        }
    };
}
pub(crate) use log_record;

/// Writes a log: `header`, then one line per row of `rows` (its values in
/// column order), the first `times` columns with 6 decimals (µs, like
/// `telemetry.csv`'s `t`), the others in the shortest round-trip form.
pub fn write_log_csv(
    out: &mut impl Write,
    header: &str,
    rows: impl IntoIterator<Item = Vec<f64>>,
    times: usize,
) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let rows = rows.into_iter();
    let mut text = String::with_capacity(64 + rows.size_hint().0 * 200);
    text.push_str(header);
    text.push('\n');
    for row in rows {
        for (i, v) in row.into_iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            if i < times {
                let _ = write!(text, "{v:.6}");
            } else {
                let _ = write!(text, "{v:e}");
            }
        }
        text.push('\n');
    }
    out.write_all(text.as_bytes())
}
