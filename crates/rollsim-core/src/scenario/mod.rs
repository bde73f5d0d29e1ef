//! Scenario files: one TOML file fully describes a run (vehicle preset and
//! overrides, road, pylons, initial speed, driver, controller, end
//! conditions). Loading checks syntax, unknown keys, types, NaN/∞ and every
//! range, and reports file:line:column, the field and what is allowed.

mod build;
mod courses;
mod error;
mod format;
mod overrides;

pub use build::*;
pub use courses::*;
pub use error::ScenarioError;
pub use format::*;
pub use overrides::Override;

use std::path::{Path, PathBuf};

use error::{key_at, line_col, locate_key};

/// A loaded and validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Where it came from (for messages and relative paths).
    pub path: PathBuf,
    /// The source text.
    pub text: String,
    /// The parsed file.
    pub file: ScenarioFile,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            field: None,
            message: format!("cannot read the scenario file: {e}"),
        })?;
        Self::from_str(&text, path)
    }

    /// Parses and validates scenario text; `path` names it in messages and
    /// anchors relative file names.
    pub fn from_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let (line, column, field) = match e.span() {
                Some(s) => {
                    let (l, c) = line_col(text, s.start);
                    (Some(l), Some(c), key_at(text, s.start))
                }
                None => (None, None, None),
            };
            ScenarioError {
                file: path.to_path_buf(),
                line,
                column,
                field,
                message: e.message().trim().to_string(),
            }
        })?;
        let sc = Self {
            path: path.to_path_buf(),
            text: text.to_string(),
            file,
        };
        sc.check_vehicle_section()?;
        sc.check_finite()?;
        sc.validate()?;
        Ok(sc)
    }

    /// Overrides the physics step (`rollsim run --dt`) and checks the
    /// scenario again with it (range, work bounds, RK4 stability).
    pub fn set_dt(&mut self, dt: f64) -> Result<(), ScenarioError> {
        let old = self.file.sim.dt;
        self.file.sim.dt = dt;
        let checked = self.validate().map_err(|mut e| {
            if e.field.as_deref() == Some("sim.dt") {
                e.line = None;
                e.column = None;
                e.field = Some("sim.dt (--dt)".into());
            }
            e
        });
        if checked.is_err() {
            self.file.sim.dt = old;
        }
        checked
    }

    /// `[vehicle]` is required (an empty file is not a scenario).
    fn check_vehicle_section(&self) -> Result<(), ScenarioError> {
        let has = match toml::from_str::<toml::Table>(&self.text) {
            Ok(t) => t.contains_key("vehicle"),
            Err(_) => true,
        };
        if has {
            return Ok(());
        }
        Err(ScenarioError {
            file: self.path.clone(),
            line: None,
            column: None,
            field: Some("vehicle".into()),
            message: "a scenario needs a `[vehicle]` section (e.g. `[vehicle]` with `preset = \"truck\"`); every other section is optional".into(),
        })
    }

    /// The scenario's name (the `name` key, else the file stem).
    pub fn name(&self) -> String {
        self.file.name.clone().unwrap_or_else(|| {
            self.path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        })
    }

    /// An error about `section.key`, located in the source where possible.
    pub fn error(&self, section: &str, key: &str, message: impl Into<String>) -> ScenarioError {
        let loc = locate_key(&self.text, section, key);
        ScenarioError {
            file: self.path.clone(),
            line: loc.map(|l| l.0),
            column: loc.map(|l| l.1),
            field: Some(if section.is_empty() {
                key.to_string()
            } else {
                format!("{section}.{key}")
            }),
            message: message.into(),
        }
    }

    /// Rejects NaN and infinite numbers anywhere in the file (TOML allows `nan` and `inf`).
    fn check_finite(&self) -> Result<(), ScenarioError> {
        fn walk(v: &toml::Value, section: &str, key: &str) -> Option<(String, String)> {
            match v {
                toml::Value::Float(f) if !f.is_finite() => {
                    Some((section.to_string(), key.to_string()))
                }
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let sub = if key.is_empty() {
                            section.to_string()
                        } else if section.is_empty() {
                            key.to_string()
                        } else {
                            format!("{section}.{key}")
                        };
                        if let Some(hit) = walk(v, &sub, k) {
                            return Some(hit);
                        }
                    }
                    None
                }
                toml::Value::Array(a) => a.iter().find_map(|v| walk(v, section, key)),
                _ => None,
            }
        }
        let value: toml::Value = match toml::from_str(&self.text) {
            Ok(v) => v,
            Err(_) => return Ok(()),
        };
        if let Some((section, key)) = walk(&value, "", "") {
            return Err(self.error(
                &section,
                &key,
                "must be a finite number (NaN and infinity are not allowed)",
            ));
        }
        Ok(())
    }
}
