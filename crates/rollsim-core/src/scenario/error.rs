use std::fmt;
use std::path::PathBuf;

/// A scenario that cannot be loaded or built: one message naming the file,
/// the line and column where known, the field and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", Located(self))]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// Dotted field path (`vehicle.m2`), where known.
    pub field: Option<String>,
    /// What kind of error it is (for callers and tests; the message says it in words).
    pub kind: ScenarioErrorKind,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// The kind of a [`ScenarioError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScenarioErrorKind {
    /// The file cannot be read.
    Io,
    /// The file is larger than [`super::MAX_SCENARIO_BYTES`].
    TooLarge,
    /// Not TOML, or a key, type or variant the format does not have.
    Parse,
    /// A required section or key is missing.
    Missing,
    /// A value outside what is allowed (range, finiteness, work bounds).
    Value,
    /// Keys or options that contradict each other (set twice, `lane` and `y`).
    Conflict,
    /// An option that would change nothing (a controller key without a controller).
    NotApplicable,
}

impl ScenarioErrorKind {
    /// The kind's name in messages and in Python (`not-applicable`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::Io => "io",
            Self::TooLarge => "too-large",
            Self::Parse => "parse",
            Self::Missing => "missing",
            Self::Value => "value",
            Self::Conflict => "conflict",
            Self::NotApplicable => "not-applicable",
        }
    }
}

struct Located<'a>(&'a ScenarioError);

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.0;
        write!(f, "{}", e.file.display())?;
        if let Some(l) = e.line {
            write!(f, ":{l}")?;
            if let Some(c) = e.column {
                write!(f, ":{c}")?;
            }
        }
        write!(f, ": ")?;
        if let Some(field) = &e.field {
            write!(f, "`{field}`: ")?;
        }
        write!(f, "{}", e.message)
    }
}

/// 1-based (line, column) of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col.max(1))
}

/// Finds `key = ...` inside `[section]` (or at the top level for an empty
/// section) and returns its 1-based (line, column of the value).
pub(crate) fn locate_key(text: &str, section: &str, key: &str) -> Option<(usize, usize)> {
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            current = trimmed
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
            continue;
        }
        if current != section {
            continue;
        }
        if let Some((k, _)) = trimmed.split_once('=') {
            if k.trim().trim_matches('"') == key {
                let eq = raw.find('=').unwrap_or(0);
                let value_col = raw[eq + 1..]
                    .find(|c: char| !c.is_whitespace())
                    .map(|o| eq + 1 + o)
                    .unwrap_or(eq);
                return Some((i + 1, value_col + 1));
            }
        }
    }
    None
}

/// The section whose `[header]` (or body) holds byte `offset`.
pub(crate) fn section_at(text: &str, offset: usize) -> Option<String> {
    let (line, _) = line_col(text, offset);
    let section = section_before(text, line);
    (!section.is_empty()).then_some(section)
}

/// The section a line belongs to (the last `[header]` above it).
fn section_before(text: &str, line_index: usize) -> String {
    let mut current = String::new();
    for raw in text.lines().take(line_index) {
        let trimmed = raw.split('#').next().unwrap_or("").trim();
        if trimmed.starts_with('[') {
            current = trimmed
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
        }
    }
    current
}

/// The dotted field (`driver.kind`) whose `key = value` line holds byte
/// `offset`, for serde's messages that name only the value.
pub(crate) fn key_at(text: &str, offset: usize) -> Option<String> {
    let (line, _) = line_col(text, offset);
    let raw = text.lines().nth(line - 1)?;
    let code = raw.split('#').next().unwrap_or("");
    let (k, _) = code.split_once('=')?;
    let key = k.trim().trim_matches('"');
    if key.is_empty() || key.contains(['[', ']', ' ']) {
        return None;
    }
    let section = section_before(text, line - 1);
    Some(if section.is_empty() {
        key.to_string()
    } else {
        format!("{section}.{key}")
    })
}

/// 1-based (line, column) of element `index` (0-based) of the array of
/// arrays `key = [[..], [..], ...]` in `[section]` (e.g. profile points).
pub(crate) fn locate_array_element(
    text: &str,
    section: &str,
    key: &str,
    index: usize,
) -> Option<(usize, usize)> {
    let (line, col) = locate_key(text, section, key)?;
    let start: usize = text
        .lines()
        .take(line - 1)
        .map(|l| l.len() + 1)
        .sum::<usize>()
        + col
        - 1;
    let mut depth = 0usize;
    let mut seen = 0usize;
    for (i, ch) in text.get(start..)?.char_indices() {
        match ch {
            '[' => {
                depth += 1;
                if depth == 2 {
                    if seen == index {
                        return Some(line_col(text, start + i));
                    }
                    seen += 1;
                }
            }
            ']' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return None;
                }
            }
            _ => {}
        }
    }
    None
}
