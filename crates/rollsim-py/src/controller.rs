//! A steering controller written in Python: the core calls it every sample
//! like the built-in RACs (`SteeringController`), holding the GIL only for
//! the call.

use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rollsim_core::control::{ControllerStats, Decision, SampleInput, SteeringController};

use crate::state::PyState;

/// The first exception a Python controller raised, kept until the stepping
/// loop (which stops at once) hands it to Python.
#[derive(Default)]
pub struct ErrorSlot {
    raised: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl ErrorSlot {
    /// Whether an exception is waiting.
    pub fn raised(&self) -> bool {
        self.raised.load(Ordering::Acquire)
    }
    fn put(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock() {
            if slot.is_none() {
                *slot = Some(e);
            }
        }
        self.raised.store(true, Ordering::Release);
    }
    /// Takes the waiting exception (and clears the flag).
    pub fn take(&self) -> Option<PyErr> {
        let e = self.error.lock().ok().and_then(|mut s| s.take());
        self.raised.store(false, Ordering::Release);
        e
    }
}

/// Controller names live for the whole process (the core wants `&'static str`);
/// each distinct name is leaked once.
fn intern(name: &str) -> &'static str {
    static NAMES: OnceLock<Mutex<HashSet<&'static str>>> = OnceLock::new();
    let names = NAMES.get_or_init(Default::default);
    let mut set = names.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(n) = set.get(name) {
        return n;
    }
    let leaked: &'static str = Box::leak(name.to_string().into_boxed_str());
    set.insert(leaked);
    leaked
}

/// `callable(state, delta_drv) -> float | None` as a [`SteeringController`]:
/// a float overrides the driver with that road-wheel angle [rad] until the
/// next sample, `None` leaves the driver in charge.
pub struct PyController {
    callable: Py<PyAny>,
    name: &'static str,
    sample_period: f64,
    epsilon: f64,
    stats: ControllerStats,
    errors: Arc<ErrorSlot>,
}

impl PyController {
    /// Wraps `callable`; `sample_period` [s] and `epsilon` come from the
    /// arguments, else the callable's attributes of those names, else 10 ms and
    /// NaN (reported as `null`). The name is the callable's `name` attribute or `"python"`.
    pub fn new(
        callable: &Bound<'_, PyAny>,
        sample_period: Option<f64>,
        errors: Arc<ErrorSlot>,
    ) -> PyResult<Self> {
        if !callable.is_callable() {
            return Err(PyTypeError::new_err(
                "controller must be callable as controller(state, delta_drv) -> float | None",
            ));
        }
        let attr_f64 = |name: &str| -> PyResult<Option<f64>> {
            match callable.getattr(name) {
                Ok(v) if !v.is_none() => Ok(Some(v.extract()?)),
                _ => Ok(None),
            }
        };
        let period = match sample_period {
            Some(p) => p,
            None => attr_f64("sample_period")?.unwrap_or(0.01),
        };
        if !(period > 0.0 && period <= 0.1) {
            return Err(PyValueError::new_err(format!(
                "controller sample_period {period}: must be in (0, 0.1] s"
            )));
        }
        let epsilon = attr_f64("epsilon")?.unwrap_or(f64::NAN);
        let name = match callable.getattr("name") {
            Ok(v) if !v.is_none() => v.extract::<String>()?,
            _ => "python".to_string(),
        };
        Ok(Self {
            callable: callable.clone().unbind(),
            name: intern(&name),
            sample_period: period,
            epsilon,
            stats: ControllerStats::default(),
            errors,
        })
    }
}

impl SteeringController for PyController {
    fn name(&self) -> &'static str {
        self.name
    }
    fn sample_period(&self) -> f64 {
        self.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.epsilon
    }
    fn sample(&mut self, input: &SampleInput<'_>) -> Decision {
        self.stats.samples += 1;
        if self.errors.raised() {
            return Decision::Driver;
        }
        let state = PyState {
            state: *input.state,
            demand: input.demand,
            t: input.t,
        };
        Python::attach(|py| {
            let result = self
                .callable
                .bind(py)
                .call1((state, input.delta_drv))
                .and_then(|ret| {
                    if ret.is_none() {
                        return Ok(Decision::Driver);
                    }
                    let angle: f64 = ret.extract().map_err(|_| {
                        PyTypeError::new_err(format!(
                            "the controller returned {}: expected a float (road-wheel angle, rad) or None",
                            ret.repr().map(|r| r.to_string()).unwrap_or_default()
                        ))
                    })?;
                    if angle.is_finite() {
                        Ok(Decision::Override(angle))
                    } else {
                        Err(PyValueError::new_err(format!(
                            "the controller returned {angle} at t = {} s: the command must be finite",
                            input.t
                        )))
                    }
                });
            match result {
                Ok(d) => d,
                Err(e) => {
                    self.errors.put(e);
                    Decision::Driver
                }
            }
        })
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
}
