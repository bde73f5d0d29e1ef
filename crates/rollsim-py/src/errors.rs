//! Python exceptions: a scenario error carries the CLI's message and its parts.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rollsim_core::scenario::ScenarioError as CoreError;

pyo3::create_exception!(
    rollsim,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be loaded or built. `str(err)` is the message the CLI \
     prints (`file:line:column: `field`: what is wrong and what is allowed`); the \
     attributes `file`, `line`, `column`, `field` and `message` hold its parts \
     (`None` where unknown), and `kind` what kind of error it is (`io`, \
     `too-large`, `parse`, `missing`, `value`, `conflict`, `not-applicable`)."
);

/// The core's error as a Python `ScenarioError` with `file`, `line`, `column`,
/// `field`, `message` and `kind` attributes.
pub fn scenario_error(py: Python<'_>, e: &CoreError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance does not fail.
    let _ = value.setattr("file", e.file.to_string_lossy().into_owned());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("column", e.column);
    let _ = value.setattr("field", e.field.clone());
    let _ = value.setattr("message", e.message.clone());
    let _ = value.setattr("kind", e.kind.name());
    err
}
