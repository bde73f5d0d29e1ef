//! One swept key and its values: `KEY=START:STOP:STEP` (STOP included),
//! `KEY=a,b,c` or a single `KEY=VALUE`.

use serde::{Deserialize, Serialize};

use super::SweepError;
use crate::scenario::Setting;

/// Most values of one swept key.
pub const MAX_AXIS_VALUES: usize = 10_000;

/// One swept key and its values (as written, each a TOML value).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted scenario key.
    pub key: String,
    /// Its values, in sweep order.
    pub values: Vec<String>,
}

/// Decimals written in a number's text (`0.15` → 2), `None` with an exponent.
fn decimals(text: &str) -> Option<usize> {
    if text.contains(['e', 'E']) {
        return None;
    }
    Some(text.split_once('.').map(|(_, d)| d.len()).unwrap_or(0))
}

/// The values of `START:STOP:STEP` (STOP included when the steps reach it),
/// written with as many decimals as the most precise of the three.
fn range_values(key: &str, raw: &str) -> Result<Vec<String>, SweepError> {
    let parts: Vec<&str> = raw.split(':').map(str::trim).collect();
    let bad = |why: &str| SweepError::Axis {
        key: key.to_string(),
        why: format!("`{raw}`: {why}"),
    };
    if parts.len() != 3 {
        return Err(bad("a range is START:STOP:STEP, e.g. 60:100:10"));
    }
    let mut nums = [0.0; 3];
    for (n, p) in nums.iter_mut().zip(&parts) {
        *n = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{p}` is not a finite number")))?;
    }
    let [start, stop, step] = nums;
    if step == 0.0 || (stop - start) * step < 0.0 {
        return Err(bad("STEP must be non-zero and go from START towards STOP"));
    }
    let steps = ((stop - start) / step * (1.0 + 1e-12) + 1e-9).floor();
    if steps + 1.0 > MAX_AXIS_VALUES as f64 {
        return Err(bad(&format!(
            "{} values; at most {MAX_AXIS_VALUES} per key",
            steps + 1.0
        )));
    }
    let dec = parts
        .iter()
        .map(|p| decimals(p))
        .collect::<Option<Vec<_>>>();
    Ok((0..=steps as usize)
        .map(|i| {
            let v = start + i as f64 * step;
            match &dec {
                Some(d) => {
                    let s = format!("{v:.*}", d.iter().copied().max().unwrap_or(0));
                    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
                        s[1..].to_string()
                    } else {
                        s
                    }
                }
                None => format!("{v:e}"),
            }
        })
        .collect())
}

impl std::str::FromStr for Axis {
    type Err = SweepError;
    /// Parses `KEY=START:STOP:STEP`, `KEY=a,b,c` or `KEY=VALUE`; each value
    /// must be a [`Setting`] of the key.
    fn from_str(s: &str) -> Result<Self, SweepError> {
        let (key, raw) = s.split_once('=').ok_or_else(|| SweepError::Axis {
            key: s.to_string(),
            why: "a swept key is KEY=START:STOP:STEP, KEY=a,b,c or KEY=VALUE, e.g. vehicle.h=1.2:1.8:0.2".into(),
        })?;
        let (key, raw) = (key.trim(), raw.trim());
        let axis = |why: String| SweepError::Axis {
            key: key.to_string(),
            why,
        };
        let values: Vec<String> = if raw.starts_with(['[', '"', '\'']) {
            vec![raw.to_string()]
        } else if raw.contains(':') {
            range_values(key, raw)?
        } else {
            raw.split(',').map(|v| v.trim().to_string()).collect()
        };
        if values.len() > MAX_AXIS_VALUES {
            return Err(axis(format!(
                "{} values; at most {MAX_AXIS_VALUES} per key",
                values.len()
            )));
        }
        for (i, v) in values.iter().enumerate() {
            if v.is_empty() {
                return Err(axis(format!("`{raw}` has an empty value")));
            }
            if values[..i].contains(v) {
                return Err(axis(format!(
                    "`{v}` is listed twice (each value is one cell)"
                )));
            }
            format!("{key}={v}")
                .parse::<Setting>()
                .map_err(|e| SweepError::Setting { why: e.to_string() })?;
        }
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_stop_and_keep_the_decimals_written() {
        let a: Axis = "vehicle.h=1.2:1.8:0.15".parse().unwrap();
        assert_eq!(a.values, ["1.20", "1.35", "1.50", "1.65", "1.80"]);
        let a: Axis = "initial.speed_kmh=60:100:10".parse().unwrap();
        assert_eq!(a.values, ["60", "70", "80", "90", "100"]);
        let a: Axis = "x=1:-1:-0.5".parse().unwrap();
        assert_eq!(a.values, ["1.0", "0.5", "0.0", "-0.5", "-1.0"]);
        let a: Axis = "controller.kind=none,rac-discrete".parse().unwrap();
        assert_eq!(a.values, ["none", "rac-discrete"]);
    }

    #[test]
    fn bad_axes_name_the_key() {
        for (s, want) in [
            (
                "vehicle.h=1:2:0",
                "`vehicle.h`: `1:2:0`: STEP must be non-zero",
            ),
            (
                "vehicle.h=2:1:0.1",
                "STEP must be non-zero and go from START towards STOP",
            ),
            (
                "vehicle.h=1:x:0.1",
                "`vehicle.h`: `1:x:0.1`: `x` is not a finite number",
            ),
            ("vehicle.h=1:2", "a range is START:STOP:STEP"),
            ("vehicle.h=1,,2", "`vehicle.h`: `1,,2` has an empty value"),
            ("vehicle.h=0:1e6:1", "at most 10000 per key"),
        ] {
            let e = s.parse::<Axis>().unwrap_err().to_string();
            assert!(e.contains(want), "{s}: {e}");
        }
    }
}
