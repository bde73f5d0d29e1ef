//! A steering controller written in Python: the core calls it every sample
//! like the built-in RACs (`SteeringController`), holding the GIL only for
//! the call. It may also brake (a `(angle, brake)` tuple: its
//! [`SteeringController::brake_request`]).

use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rollsim_core::control::{
    BrakeRequest, ControllerStats, Decision, SampleInput, SteeringController,
};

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

/// What a controller callable may return, for the messages that refuse anything else.
const ALLOWED_RETURNS: &str = "expected a float (road-wheel angle, rad), None (the driver steers) \
     or a tuple (angle or None, brake) with brake a float share of a full brake application";

/// The brake request of a brake demand share \[1]: clipped to \[0, 1] (a
/// share ≤ 0, −0 included, asks nothing), and while it brakes (share > 0)
/// the drive fully derated (derate 1, as `rsc-brake`'s default), else none.
/// `brake` must be finite. The one rule of the Python controller's tuple and
/// the environments' `action_type="steer+brake"` (single and vector alike).
pub fn brake_share_request(brake: f64) -> BrakeRequest {
    if brake > 0.0 {
        BrakeRequest {
            brake: brake.min(1.0),
            derate: 1.0,
        }
    } else {
        BrakeRequest::NONE
    }
}

/// `callable(state, delta_drv) -> float | None | (float | None, float)` as a
/// [`SteeringController`]: a float overrides the driver with that road-wheel
/// angle [rad] until the next sample, `None` leaves the driver in charge; a
/// tuple `(angle_or_None, brake)` steers the same way and asks for `brake`
/// (share of a full application \[1], clipped to \[0, 1]; see
/// [`brake_share_request`]) until the next sample. A plain float or `None`
/// asks for no braking.
pub struct PyController {
    callable: Py<PyAny>,
    name: &'static str,
    sample_period: f64,
    epsilon: f64,
    stats: ControllerStats,
    errors: Arc<ErrorSlot>,
    /// The brake request of the last sample (none after a plain return or an error).
    brake: BrakeRequest,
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
                "controller must be callable as controller(state, delta_drv) -> \
                 float | None | (float | None, brake)",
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
            brake: BrakeRequest::NONE,
        })
    }
}

/// The text of `v` for an error message (its `repr`).
fn repr_of(v: &Bound<'_, PyAny>) -> String {
    v.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// The steering decision of a returned angle (a float or `None`); `ret` is
/// the whole return value, for the message.
fn decision_of(angle: &Bound<'_, PyAny>, ret: &Bound<'_, PyAny>, t: f64) -> PyResult<Decision> {
    if angle.is_none() {
        return Ok(Decision::Driver);
    }
    let angle: f64 = angle.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "the controller returned {}: {ALLOWED_RETURNS}",
            repr_of(ret)
        ))
    })?;
    if angle.is_finite() {
        Ok(Decision::Override(angle))
    } else {
        Err(PyValueError::new_err(format!(
            "the controller returned {angle} at t = {t} s: the command must be finite"
        )))
    }
}

/// The decision and brake request of what the callable returned at `t` \[s].
fn read_return(ret: &Bound<'_, PyAny>, t: f64) -> PyResult<(Decision, BrakeRequest)> {
    let Ok(tuple) = ret.cast::<PyTuple>() else {
        return Ok((decision_of(ret, ret, t)?, BrakeRequest::NONE));
    };
    if tuple.len() != 2 {
        return Err(PyTypeError::new_err(format!(
            "the controller returned a tuple of {} items, {}: {ALLOWED_RETURNS}",
            tuple.len(),
            repr_of(ret)
        )));
    }
    let decision = decision_of(&tuple.get_item(0)?, ret, t)?;
    let brake_item = tuple.get_item(1)?;
    let brake: f64 = brake_item.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "the controller returned {}: its brake {} is not a float; {ALLOWED_RETURNS}",
            repr_of(ret),
            repr_of(&brake_item)
        ))
    })?;
    if !brake.is_finite() {
        return Err(PyValueError::new_err(format!(
            "the controller returned {} at t = {t} s: its brake {} must be finite \
             (a share of a full brake application, clipped to [0, 1])",
            repr_of(ret),
            repr_of(&brake_item)
        )));
    }
    Ok((decision, brake_share_request(brake)))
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
            self.brake = BrakeRequest::NONE;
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
                .and_then(|ret| read_return(&ret, input.t));
            match result {
                Ok((decision, brake)) => {
                    self.brake = brake;
                    decision
                }
                Err(e) => {
                    self.brake = BrakeRequest::NONE;
                    self.errors.put(e);
                    Decision::Driver
                }
            }
        })
    }
    fn brake_request(&self) -> BrakeRequest {
        self.brake
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
}
