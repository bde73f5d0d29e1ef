//! Overrides of scenario keys (`--set vehicle.h=2.0`, `--controller`,
//! `--epsilon`), applied to the file's TOML tree and validated exactly like
//! the file: the result is loaded through [`Scenario::from_str`], so a bad
//! value gets the same message as in a file, with the key and the override
//! that set it named.

use super::{Scenario, ScenarioError};

/// One `KEY=VALUE` override of a scalar scenario key.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key, `section.key` (`vehicle.h`) or a top-level key (`name`).
    pub key: String,
    /// The value as written after `=`.
    pub raw: String,
    /// The value: a TOML scalar (`2.0`, `true`, `"text"`, `[[0.0, 1.0]]`),
    /// or the raw text as a string when it is not valid TOML (`rac-discrete`).
    pub value: toml::Value,
}

impl std::str::FromStr for Override {
    type Err = String;
    /// Parses `KEY=VALUE`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: an override is KEY=VALUE, e.g. vehicle.h=2.0"))?;
        let key = key.trim();
        let raw = raw.trim();
        let valid_key = !key.is_empty()
            && key.split('.').count() <= 2
            && key.split('.').all(|part| {
                !part.is_empty()
                    && part
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            });
        if !valid_key {
            return Err(format!(
                "`{key}`: a key is `section.key` (e.g. vehicle.h, initial.speed_kmh) or a top-level key"
            ));
        }
        if raw.is_empty() {
            return Err(format!("`{key}`: no value after `=`"));
        }
        let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_string()));
        if value.is_table() {
            return Err(format!("`{key}`: only scalar values and arrays can be set"));
        }
        Ok(Self {
            key: key.to_string(),
            raw: raw.to_string(),
            value,
        })
    }
}

impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}={}", self.key, self.raw)
    }
}

impl Scenario {
    /// This scenario with `overrides` applied in order, each validated like
    /// the file. An error names the key and the override that set it.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        let mut sc = self.clone();
        for o in overrides {
            let mut tree = sc.tree()?;
            match o.key.split_once('.') {
                Some((section, key)) => {
                    let table = tree
                        .entry(section.to_string())
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                    let Some(table) = table.as_table_mut() else {
                        return Err(override_error(
                            &sc,
                            o,
                            format!("`{section}` is not a section"),
                        ));
                    };
                    table.insert(key.to_string(), o.value.clone());
                }
                None => {
                    if tree.get(&o.key).is_some_and(|v| v.is_table()) {
                        let message = format!("`{}` is a section: set one of its keys", o.key);
                        return Err(override_error(&sc, o, message));
                    }
                    tree.insert(o.key.clone(), o.value.clone());
                }
            }
            sc = load_tree(&sc, o, tree)?;
        }
        Ok(sc)
    }

    /// This scenario with its `[controller]` replaced by `kind` (the
    /// scenario's own parameters stay when it already runs that kind) and,
    /// if given, ε set.
    pub fn with_controller(
        &self,
        kind: Option<&str>,
        epsilon: Option<f64>,
    ) -> Result<Scenario, ScenarioError> {
        let mut sc = self.clone();
        if let Some(kind) = kind {
            if sc.file.controller.name() != kind {
                let mut tree = sc.tree()?;
                let mut table = toml::Table::new();
                table.insert("kind".into(), toml::Value::String(kind.to_string()));
                tree.insert("controller".into(), toml::Value::Table(table));
                let o = Override {
                    key: "controller.kind".into(),
                    raw: kind.to_string(),
                    value: toml::Value::String(kind.to_string()),
                };
                sc = load_tree(&sc, &o, tree)?;
            }
        }
        if let Some(e) = epsilon {
            if sc.file.controller.name() == "none" {
                return Err(ScenarioError {
                    file: sc.path.clone(),
                    line: None,
                    column: None,
                    field: Some("controller.epsilon".into()),
                    message: format!(
                        "--epsilon {e}: the scenario runs no controller (give --controller too)"
                    ),
                });
            }
            let o = Override {
                key: "controller.epsilon".into(),
                raw: e.to_string(),
                value: toml::Value::Float(e),
            };
            sc = sc.with_overrides(&[o])?;
        }
        Ok(sc)
    }

    /// The scenario text as a TOML tree.
    fn tree(&self) -> Result<toml::Table, ScenarioError> {
        toml::from_str(&self.text).map_err(|e| self.error("", "", e.message().to_string()))
    }
}

/// Loads the overridden tree like a file; errors name the override.
fn load_tree(sc: &Scenario, o: &Override, tree: toml::Table) -> Result<Scenario, ScenarioError> {
    let text = toml::to_string(&tree).map_err(|e| override_error(sc, o, e.to_string()))?;
    Scenario::from_str(&text, &sc.path).map_err(|e| {
        let message = match &e.field {
            Some(f) if *f != o.key => format!("`{f}`: {}", e.message),
            _ => e.message,
        };
        override_error(sc, o, message)
    })
}

fn override_error(sc: &Scenario, o: &Override, message: String) -> ScenarioError {
    ScenarioError {
        file: sc.path.clone(),
        line: None,
        column: None,
        field: Some(o.key.clone()),
        message: format!("{message} (from --set {o})"),
    }
}
