//! Scenario files: one TOML file fully describes a run (vehicle preset and
//! overrides, road, pylons, initial speed, driver, controller, end
//! conditions). Loading checks syntax, unknown keys, types, NaN/∞ and every
//! range, and reports file:line:column, the field and what is allowed.

mod build;
mod checks;
mod courses;
mod edits;
mod error;
mod format;

pub use build::*;
pub use checks::*;
pub use courses::*;
pub use edits::{exclusive_with, Edits, Setting, SettingError};
pub use error::{ScenarioError, ScenarioErrorKind};
pub use format::*;

use std::path::{Path, PathBuf};

use error::{key_at, line_col, locate_key};

/// Largest scenario file rollsim reads \[bytes] (16 MiB).
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// Why [`read_bounded`] gave no text.
#[derive(Debug)]
pub enum BoundedReadError {
    /// More than the limit.
    TooLarge,
    /// Not readable (or not UTF-8).
    Io(std::io::Error),
}

/// Reads at most `limit` bytes of UTF-8 text from `path` (a larger file, or
/// an endless one such as `/dev/zero`, is refused without reading it all).
pub fn read_bounded(path: &Path, limit: u64) -> Result<String, BoundedReadError> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(BoundedReadError::Io)?;
    let mut buf = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut buf)
        .map_err(BoundedReadError::Io)?;
    if buf.len() as u64 > limit {
        return Err(BoundedReadError::TooLarge);
    }
    String::from_utf8(buf)
        .map_err(|e| BoundedReadError::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}

/// A loaded and validated scenario: made only by loading a file
/// ([`Scenario::load`], [`Scenario::from_str`]) or by compiling an edited
/// [`ScenarioFile`] ([`Scenario::compile`], [`Scenario::edit`],
/// [`Scenario::edited`]), each of which runs every check; it is read-only,
/// so no edit can skip them.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Where it came from (for messages and relative paths).
    path: PathBuf,
    /// The source text.
    text: String,
    /// The parsed file.
    file: ScenarioFile,
}

impl Scenario {
    /// Where it came from (messages name it; relative file names resolve against its folder).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The source text (the file's, or the compiled edit's).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The validated file.
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// Compiles an edited file: the same checks as loading a file of that
    /// text from `path`.
    pub fn compile(file: &ScenarioFile, path: &Path) -> Result<Self, ScenarioError> {
        let text = toml::to_string(file).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            field: None,
            kind: ScenarioErrorKind::Value,
            message: format!("cannot write the edited scenario as TOML: {e}"),
        })?;
        Self::from_str(&text, path)
    }

    /// This scenario with the file edited by `edit`, compiled (every check
    /// runs again); the scenario itself is unchanged.
    pub fn edit(&self, edit: impl FnOnce(&mut ScenarioFile)) -> Result<Self, ScenarioError> {
        let mut file = self.file.clone();
        edit(&mut file);
        Self::compile(&file, &self.path)
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let err = |kind, message: String| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            field: None,
            kind,
            message,
        };
        let text = read_bounded(path, MAX_SCENARIO_BYTES).map_err(|e| match e {
            BoundedReadError::TooLarge => err(
                ScenarioErrorKind::TooLarge,
                format!(
                    "the scenario file is larger than {} MiB: a scenario is a short TOML file (long steering profiles go in a CSV `driver.file`)",
                    MAX_SCENARIO_BYTES >> 20
                ),
            ),
            BoundedReadError::Io(e) => err(
                ScenarioErrorKind::Io,
                format!("cannot read the scenario file: {e}"),
            ),
        })?;
        Self::from_str(&text, path)
    }

    /// Parses and validates scenario text; `path` names it in messages and
    /// anchors relative file names.
    pub fn from_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let (line, column, mut field) = match e.span() {
                Some(s) => {
                    let (l, c) = line_col(text, s.start);
                    (Some(l), Some(c), key_at(text, s.start))
                }
                None => (None, None, None),
            };
            // An error of a whole table (a tagged section such as `[controller]`):
            // name the section, and the key where the message tells it.
            if let (None, Some(s)) = (&field, e.span()) {
                let message = e.message();
                let key = if message.starts_with("missing field") {
                    message.split('`').nth(1)
                } else if message.contains("or \"theorem2\"") {
                    Some("epsilon")
                } else {
                    None
                };
                field = match (error::section_at(text, s.start), key) {
                    (Some(section), Some(k)) => Some(format!("{section}.{k}")),
                    (Some(section), None) => Some(section),
                    (None, k) => k.map(str::to_string),
                };
            }
            ScenarioError {
                file: path.to_path_buf(),
                line,
                column,
                field,
                kind: ScenarioErrorKind::Parse,
                message: e.message().trim().to_string(),
            }
        })?;
        let sc = Self {
            path: path.to_path_buf(),
            text: text.to_string(),
            file,
        };
        // The checks that need the file's keys as written read one tree
        // (the text parsed as TOML above, so this parse cannot fail).
        if let Ok(tree) = toml::from_str::<toml::Table>(text) {
            sc.check_vehicle_section(&tree)?;
            sc.check_finite(&tree)?;
            sc.check_no_controller_keys(&tree)?;
        }
        sc.validate()?;
        Ok(sc)
    }

    /// Sets the physics step (`rollsim run --dt`) through [`Scenario::edited`]
    /// (range, work bounds, RK4 stability checked like the file); a refused
    /// step leaves the scenario as it was.
    pub fn set_dt(&mut self, dt: f64) -> Result<(), ScenarioError> {
        *self = self.edited(&Edits {
            dt: Some(dt),
            ..Edits::default()
        })?;
        Ok(())
    }

    /// `[vehicle]` is required (an empty file is not a scenario).
    fn check_vehicle_section(&self, tree: &toml::Table) -> Result<(), ScenarioError> {
        if tree.contains_key("vehicle") {
            return Ok(());
        }
        Err(ScenarioError {
            file: self.path.clone(),
            line: None,
            column: None,
            field: Some("vehicle".into()),
            kind: ScenarioErrorKind::Missing,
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
        self.error_of(ScenarioErrorKind::Value, section, key, message)
    }

    /// An error of `kind` about `section.key`, located in the source where possible.
    pub fn error_of(
        &self,
        kind: ScenarioErrorKind,
        section: &str,
        key: &str,
        message: impl Into<String>,
    ) -> ScenarioError {
        let loc = locate_key(&self.text, section, key);
        ScenarioError {
            kind,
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

    /// `kind = "none"` takes no other keys (they would change nothing).
    fn check_no_controller_keys(&self, tree: &toml::Table) -> Result<(), ScenarioError> {
        if self.file.controller != crate::control::ControllerSpec::None {
            return Ok(());
        }
        let Some(table) = tree.get("controller").and_then(|c| c.as_table()) else {
            return Ok(());
        };
        match table.keys().find(|k| *k != "kind") {
            Some(k) => Err(self.error_of(
                ScenarioErrorKind::NotApplicable,
                "controller",
                k,
                "`kind = \"none\"` runs no controller and takes no other key (remove it, or choose a controller kind)",
            )),
            None => Ok(()),
        }
    }

    /// Rejects NaN and infinite numbers anywhere in the file (TOML allows `nan` and `inf`).
    fn check_finite(&self, tree: &toml::Table) -> Result<(), ScenarioError> {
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
        if let Some((section, key)) = tree.iter().find_map(|(k, v)| walk(v, "", k)) {
            return Err(self.error(
                &section,
                &key,
                "must be a finite number (NaN and infinity are not allowed)",
            ));
        }
        Ok(())
    }
}
