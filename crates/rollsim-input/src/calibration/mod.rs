//! The calibration file: axis and button mapping, keyboard rates and force-feedback gains.
//!
//! TOML, every section optional (missing fields take their defaults), unknown fields
//! rejected. Located at `<config dir>/calibration.toml` as given by
//! `directories::ProjectDirs::from("org", "rollsim", "rollsim")` (on Linux
//! `~/.config/rollsim/calibration.toml`), or at `$ROLLSIM_CALIBRATION` when that is set.
//!
//! ```toml
//! lock_to_lock_deg = 900.0
//!
//! [steering]
//! axis = "LeftStickX"
//! invert = false
//! centre = 0.0
//! deadzone = 0.02
//!
//! [throttle]
//! axis = "RightZ"
//! invert = true
//! deadzone = 0.05
//!
//! [buttons]
//! restart = "Select"
//! toggle_rac = "South"
//!
//! [ffb]
//! f_max = 0.6
//! ```

mod propose;

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::controls::Axis;
use crate::ffb::FfbConfig;
use crate::keyboard::KeyboardConfig;
use crate::mapping::{ButtonMap, DeviceMapping, PedalAxis, SteeringAxis};

pub use propose::{CalibrationRecorder, Proposal};

/// Environment variable that overrides the calibration file's location.
pub const CALIBRATION_ENV: &str = "ROLLSIM_CALIBRATION";

/// Errors reading, checking or writing the calibration file.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// No home / config directory could be determined.
    #[error(
        "cannot locate the user's configuration folder (no home directory?); set {CALIBRATION_ENV}"
    )]
    NoConfigDir,
    /// The file exists but could not be read.
    #[error("cannot read calibration file {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML or does not match the format.
    #[error("{}:{line}:{column}: field `{field}`: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted field name (`steering.deadzone`), or `?` when unknown.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{}: field `{field}`: {message}", path.display())]
    Invalid {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// Dotted field name.
        field: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// The file could not be written.
    #[error("cannot write calibration file {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Serialising to TOML failed.
    #[error("cannot serialise the calibration: {0}")]
    Serialize(#[from] toml::ser::Error),
}

/// A value out of range: the dotted field and a message with the allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidField {
    /// Dotted field name.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// Checks `lo ≤ v ≤ hi` (NaN fails).
pub(crate) fn check_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), InvalidField> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(InvalidField {
            field: field.to_owned(),
            message: format!("{v} is out of range; allowed {lo} ..= {hi}"),
        })
    }
}

/// The whole calibration file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Calibration {
    /// Lock-to-lock range of the wheel \[deg], 90..=3600 (900 = ±450° = ±7.854 rad).
    pub lock_to_lock_deg: f64,
    /// Steering axis.
    pub steering: SteeringAxis,
    /// Throttle pedal (default: the right analog trigger of a gamepad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub throttle: Option<PedalAxis>,
    /// Brake pedal (default: the left analog trigger of a gamepad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub brake: Option<PedalAxis>,
    /// Clutch pedal: recorded so that calibration does not mistake it for another pedal; ignored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clutch: Option<PedalAxis>,
    /// Device buttons for the discrete actions.
    pub buttons: ButtonMap,
    /// Keyboard fallback rates.
    pub keyboard: KeyboardConfig,
    /// Force-feedback and rumble gains.
    pub ffb: FfbConfig,
}

impl Default for Calibration {
    fn default() -> Self {
        Self {
            lock_to_lock_deg: 900.0,
            steering: SteeringAxis::default(),
            throttle: Some(PedalAxis::new(Axis::RightTrigger2, false)),
            brake: Some(PedalAxis::new(Axis::LeftTrigger2, false)),
            clutch: None,
            buttons: ButtonMap::default(),
            keyboard: KeyboardConfig::default(),
            ffb: FfbConfig::default(),
        }
    }
}

/// Where the calibration file lives: `$ROLLSIM_CALIBRATION` if set and non-empty,
/// else `<config dir>/calibration.toml` from `ProjectDirs::from("org", "rollsim", "rollsim")`.
pub fn calibration_path() -> Result<PathBuf, CalibrationError> {
    if let Some(p) = std::env::var_os(CALIBRATION_ENV).filter(|p| !p.is_empty()) {
        return Ok(PathBuf::from(p));
    }
    directories::ProjectDirs::from("org", "rollsim", "rollsim")
        .map(|d| d.config_dir().join("calibration.toml"))
        .ok_or(CalibrationError::NoConfigDir)
}

impl Calibration {
    /// Loads `path`; a missing file gives the defaults. Malformed files and values out of
    /// range give an error naming the file, the line/column (for syntax and type errors)
    /// and the field.
    pub fn load(path: &Path) -> Result<Self, CalibrationError> {
        match std::fs::read_to_string(path) {
            Ok(text) => Self::from_toml_str(&text, path),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Self::default()),
            Err(source) => Err(CalibrationError::Read {
                path: path.to_owned(),
                source,
            }),
        }
    }

    /// Loads from [`calibration_path`]; returns the calibration and the path.
    pub fn load_default_location() -> Result<(Self, PathBuf), CalibrationError> {
        let path = calibration_path()?;
        Self::load(&path).map(|c| (c, path))
    }

    /// Parses TOML text; `path` is only used in error messages.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, CalibrationError> {
        let cal: Calibration = toml::from_str(text).map_err(|e| {
            let offset = e.span().map(|s| s.start).unwrap_or(0);
            let (line, column) = line_column(text, offset);
            CalibrationError::Parse {
                path: path.to_owned(),
                line,
                column,
                field: field_at(text, offset, e.message()),
                message: e.message().trim().to_owned(),
            }
        })?;
        cal.validate_in(path)?;
        Ok(cal)
    }

    /// The TOML text [`Calibration::save`] writes (without its header comment).
    pub fn to_toml_string(&self) -> Result<String, CalibrationError> {
        Ok(toml::to_string_pretty(self)?)
    }

    /// Writes the file (creating its folder), replacing any old one atomically.
    /// Refuses values out of range.
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        self.validate_in(path)?;
        let body = self.to_toml_string()?;
        let text = format!(
            "# rollsim calibration (written by `rollsim calibrate`; edit freely).\n\
             # Steering angle is positive to the left; force feedback pushes the wheel\n\
             # out of the turn with F = f_max * R * |R|.\n\n{body}"
        );
        let write_err = |source| CalibrationError::Write {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(write_err)?;
        }
        let tmp = path.with_extension("toml.tmp");
        let mut f = std::fs::File::create(&tmp).map_err(write_err)?;
        f.write_all(text.as_bytes()).map_err(write_err)?;
        f.sync_all().map_err(write_err)?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(write_err)
    }

    /// [`Calibration::validate`], naming the file `path` in the error.
    fn validate_in(&self, path: &Path) -> Result<(), CalibrationError> {
        self.validate().map_err(|f| CalibrationError::Invalid {
            path: path.to_owned(),
            field: f.field,
            message: f.message,
        })
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), InvalidField> {
        check_range("lock_to_lock_deg", self.lock_to_lock_deg, 90.0, 3600.0)?;
        check_range("steering.centre", self.steering.centre, -0.5, 0.5)?;
        check_range("steering.deadzone", self.steering.deadzone, 0.0, 0.5)?;
        for (name, p) in [
            ("throttle", &self.throttle),
            ("brake", &self.brake),
            ("clutch", &self.clutch),
        ] {
            if let Some(p) = p {
                check_range(&format!("{name}.deadzone"), p.deadzone, 0.0, 0.5)?;
                if p.axis == self.steering.axis {
                    return Err(InvalidField {
                        field: format!("{name}.axis"),
                        message: format!("{} is already the steering axis", p.axis),
                    });
                }
            }
        }
        if let (Some(t), Some(b)) = (&self.throttle, &self.brake) {
            if t.axis == b.axis {
                return Err(InvalidField {
                    field: "brake.axis".into(),
                    message: format!("{} is already the throttle axis", b.axis),
                });
            }
        }
        let k = &self.keyboard;
        check_range(
            "keyboard.steer_rate_deg_s",
            k.steer_rate_deg_s,
            1.0,
            10_000.0,
        )?;
        check_range(
            "keyboard.return_rate_deg_s",
            k.return_rate_deg_s,
            1.0,
            10_000.0,
        )?;
        check_range("keyboard.pedal_ramp_s", k.pedal_ramp_s, 0.0, 5.0)?;
        self.ffb.validate()
    }

    /// The device mapping part.
    pub fn device_mapping(&self) -> DeviceMapping {
        DeviceMapping {
            lock_to_lock_deg: self.lock_to_lock_deg,
            steering: self.steering.clone(),
            throttle: self.throttle.clone(),
            brake: self.brake.clone(),
            buttons: self.buttons.clone(),
        }
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

/// Best-effort dotted field name for an error at `offset`: the key on that line
/// (or the one named in the message, for unknown fields), prefixed by the enclosing
/// `[table]`.
fn field_at(text: &str, offset: usize, message: &str) -> String {
    let offset = offset.min(text.len());
    let line_start = text
        .get(..offset)
        .and_then(|s| s.rfind('\n'))
        .map_or(0, |i| i + 1);
    let line_end = text
        .get(offset..)
        .and_then(|s| s.find('\n'))
        .map_or(text.len(), |i| offset + i);
    let line = text.get(line_start..line_end).unwrap_or("").trim();
    let table = text
        .get(..line_start)
        .unwrap_or("")
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_owned());
    // A header line itself (error in a whole table).
    if line.starts_with('[') {
        return line
            .trim_matches(|c| c == '[' || c == ']')
            .trim()
            .to_owned();
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_owned())
        .filter(|k| !k.is_empty())
        .or_else(|| backticked(message));
    match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (Some(t), None) => t,
        (None, None) => "?".to_owned(),
    }
}

/// The first `quoted` word in an error message.
fn backticked(message: &str) -> Option<String> {
    let start = message.find('`')? + 1;
    let len = message.get(start..)?.find('`')?;
    message.get(start..start + len).map(str::to_owned)
}
