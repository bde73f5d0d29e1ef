//! The full plant: chassis + actuator + kinematics + tip phase, as one
//! state vector integrated by the simulation (docs/model.md §1, §1.3, §3).

use nalgebra::SVector;

use super::actuator::{Actuator, ActuatorOrder};
use super::chassis::{AxleForceDemand, Chassis, ChassisEval, ChassisSeed, ChassisState};
use super::longitudinal::Longitudinal;
use super::params::{ParamError, VehicleParams, G};
use super::ContactPhase;
use crate::numerics::NearTrig;

/// Number of continuous states.
pub const N_STATES: usize = 13;
/// The continuous state vector (indices in [`idx`]).
pub type StateVector = SVector<f64, N_STATES>;

/// Indices into [`StateVector`].
pub mod idx {
    /// Position along the road X \[m].
    pub const X: usize = 0;
    /// Lateral position Y \[m].
    pub const Y: usize = 1;
    /// Heading ψ \[rad].
    pub const PSI: usize = 2;
    /// Speed v \[m/s].
    pub const V: usize = 3;
    /// Side slip β \[rad].
    pub const BETA: usize = 4;
    /// Yaw rate r \[rad/s].
    pub const R: usize = 5;
    /// Roll angle φ \[rad].
    pub const PHI: usize = 6;
    /// Roll rate φ̇ \[rad/s].
    pub const PHI_DOT: usize = 7;
    /// Road-wheel angle ξ1 \[rad].
    pub const XI1: usize = 8;
    /// Road-wheel rate ξ2 \[rad/s].
    pub const XI2: usize = 9;
    /// Road-wheel acceleration ξ3 \[rad/s²].
    pub const XI3: usize = 10;
    /// Tip angle θ ≥ 0 about the outer contact line \[rad].
    pub const THETA: usize = 11;
    /// Tip rate θ̇ \[rad/s].
    pub const THETA_DOT: usize = 12;
}

/// Complete vehicle state: continuous states plus the contact phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState {
    /// Continuous states.
    pub x: StateVector,
    /// Contact phase (four wheels, tipping, rolled over).
    pub phase: ContactPhase,
    /// Side of the tip: +1 pivots about the right wheels (left wheels lifted,
    /// R = +1), −1 about the left wheels. 0 on four wheels.
    pub tip_side: f64,
}

impl VehicleState {
    /// A vehicle at rest-in-lane: position (x, y), heading 0, speed `v`, all else zero.
    pub fn new(x: f64, y: f64, v: f64) -> Self {
        let mut s = StateVector::zeros();
        s[idx::X] = x;
        s[idx::Y] = y;
        s[idx::V] = v;
        Self {
            x: s,
            phase: ContactPhase::FourWheel,
            tip_side: 0.0,
        }
    }
    /// The chassis part q_x.
    pub fn chassis(&self) -> ChassisState {
        ChassisState {
            v: self.x[idx::V],
            beta: self.x[idx::BETA],
            r: self.x[idx::R],
            phi: self.x[idx::PHI],
            phi_dot: self.x[idx::PHI_DOT],
        }
    }
    /// Actuator states [ξ1, ξ2, ξ3].
    pub fn actuator(&self) -> [f64; 3] {
        [self.x[idx::XI1], self.x[idx::XI2], self.x[idx::XI3]]
    }
    /// Tip angle signed like φ (positive = tipping about the right wheels).
    pub fn signed_tip_angle(&self) -> f64 {
        self.tip_side * self.x[idx::THETA]
    }
}

/// What the derivatives along one trajectory (the RK4 stages of its steps)
/// carry from one to the next ([`VehicleModel::derivative_seeded`]): the
/// chassis's [`ChassisSeed`] and sin, cos of an earlier course angle ψ + β
/// (the kinematics). Start each trajectory with [`StageSeed::default`]; a
/// fresh seed gives exactly [`VehicleModel::derivative`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeed {
    chassis: ChassisSeed,
    course: Option<NearTrig>,
}

impl StageSeed {
    /// The seed a chassis evaluation `e` leaves for the next stage: its R
    /// offset (the sines and cosines are taken afresh).
    pub fn after(e: &ChassisEval) -> Self {
        Self {
            chassis: ChassisSeed {
                trig: None,
                r_offset: e.r_offset,
            },
            course: None,
        }
    }
}

/// Point-mass geometry of the tip phase, relative to the outer contact line:
/// u inward (towards the lifted side), z up.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TipGeometry {
    u: [f64; 2],
    z: [f64; 2],
    m: [f64; 2],
    inertia: f64,
}

/// The vehicle model: parameters, chassis, actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleModel {
    params: VehicleParams,
    chassis: Chassis,
    actuator: Actuator,
}

impl VehicleModel {
    /// Builds a model after validating the parameters.
    pub fn new(params: VehicleParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            chassis: Chassis::new(&params),
            actuator: Actuator::new(&params),
            params,
        })
    }
    /// This model with the speed evolving as `mode` says (default
    /// [`Longitudinal::Cruise`]).
    pub fn with_longitudinal(mut self, mode: Longitudinal) -> Self {
        self.chassis = self.chassis.with_longitudinal(mode);
        self
    }
    /// How the speed evolves.
    pub fn longitudinal(&self) -> Longitudinal {
        self.chassis.longitudinal()
    }
    /// The same model with a steering actuator of `order` (the parameters
    /// are unchanged; [`ActuatorOrder::Third`] is what [`Self::new`] builds).
    pub fn with_actuator_order(mut self, order: ActuatorOrder) -> Self {
        self.actuator = Actuator::with_order(&self.params, order);
        self
    }
    /// The steering actuator's order.
    pub fn actuator_order(&self) -> ActuatorOrder {
        self.actuator.order
    }
    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// The chassis equations.
    pub fn chassis(&self) -> &Chassis {
        &self.chassis
    }
    /// The steering actuator.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The rollover coefficient `R(q_x, ξ1)` of the paper (eq. 3, docs/model.md §1.1)
    /// for chassis state `q` and front road-wheel angle `xi1` \[rad], with the
    /// longitudinal tyre forces of `demand`. Not clamped: |R| > 1 means the
    /// state would lift a wheel.
    pub fn rollover_coefficient_with(
        &self,
        q: &ChassisState,
        xi1: f64,
        demand: AxleForceDemand,
    ) -> f64 {
        self.chassis
            .evaluate(q, xi1, demand, None)
            .rollover_coefficient
    }

    /// The rollover coefficient `R(q_x, ξ1)` (eq. 3) with free-rolling tyres.
    pub fn rollover_coefficient(&self, q: &ChassisState, xi1: f64) -> f64 {
        self.rollover_coefficient_with(q, xi1, AxleForceDemand::default())
    }

    fn tip_geometry(&self, phi: f64, side: f64) -> TipGeometry {
        let p = &self.params;
        let half = 0.5 * p.track;
        // φ·side > 0: the load has rolled towards the pivot side.
        let lean = (phi * side).sin();
        let u = [half, half - p.h * lean];
        let z = [p.z1, p.h_roll + p.h * phi.cos()];
        let m = [p.m1, p.m2];
        let inertia =
            p.j_x + m[0] * (u[0] * u[0] + z[0] * z[0]) + m[1] * (u[1] * u[1] + z[1] * z[1]);
        TipGeometry { u, z, m, inertia }
    }

    /// Critical tip angle at which the composite CG passes over the outer
    /// contact line, for the load rolled by `phi` (reduces to atan(T/(2 h_cg))
    /// at φ = 0; docs/model.md §1.3).
    pub fn critical_tip_angle(&self, phi: f64, side: f64) -> f64 {
        let g = self.tip_geometry(phi, side);
        let m = g.m[0] + g.m[1];
        let u = (g.m[0] * g.u[0] + g.m[1] * g.u[1]) / m;
        let z = (g.m[0] * g.z[0] + g.m[1] * g.z[1]) / m;
        u.atan2(z)
    }

    /// Tip acceleration θ̈: inertial moment of the lateral acceleration minus
    /// gravity's restoring moment about the outer contact line, over the
    /// inertia about that line (docs/model.md §1.3).
    fn tip_acceleration(&self, theta: f64, phi: f64, side: f64, a_y: f64) -> f64 {
        let g = self.tip_geometry(phi, side);
        let (s, c) = theta.sin_cos();
        let mut moment = 0.0;
        for i in 0..2 {
            let u = g.u[i] * c - g.z[i] * s;
            let z = g.u[i] * s + g.z[i] * c;
            moment += g.m[i] * (side * a_y * z - G * u);
        }
        moment / g.inertia
    }

    /// Time derivative of the state for road-wheel command `delta` \[rad] and
    /// axle force demand, plus the chassis evaluation it used (accelerations,
    /// R, forces; for [`ContactPhase::RolledOver`] only R and a_x are set).
    pub fn derivative(
        &self,
        state: &VehicleState,
        delta: f64,
        demand: AxleForceDemand,
    ) -> (StateVector, ChassisEval) {
        self.derivative_seeded(state, delta, demand, &mut StageSeed::default())
    }

    /// [`Self::derivative`] for one stage of an RK4 step, with what the
    /// step's earlier stages left in `seed` (updated for the next stage):
    /// the chassis solve of [`Chassis::evaluate_seeded`] and sin, cos of
    /// ψ + β by angle addition ([`NearTrig`]). The same derivative to the
    /// chassis solve's tolerance and a few ulp, not the same bits.
    #[inline]
    pub fn derivative_seeded(
        &self,
        state: &VehicleState,
        delta: f64,
        demand: AxleForceDemand,
        seed: &mut StageSeed,
    ) -> (StateVector, ChassisEval) {
        match state.phase {
            ContactPhase::FourWheel | ContactPhase::Tipping => {
                let tip = (state.phase == ContactPhase::Tipping)
                    .then_some((state.tip_side, state.x[idx::THETA]));
                let e = self.chassis.evaluate_seeded(
                    &state.chassis(),
                    state.x[idx::XI1],
                    demand,
                    tip,
                    &mut seed.chassis,
                );
                let course = state.x[idx::PSI] + state.x[idx::BETA];
                let trig = match &mut seed.course {
                    Some(t) => t.at(course),
                    None => {
                        let t = NearTrig::new(course);
                        seed.course = Some(t);
                        (t.sin, t.cos)
                    }
                };
                (self.derivative_with_eval_trig(state, delta, &e, trig), e)
            }
            ContactPhase::RolledOver => {
                let x = &state.x;
                let q = state.chassis();
                let mut d = Self::kinematics(state);
                // Cosmetic fall: the body falls onto its side and slides to rest.
                let theta = x[idx::THETA];
                if theta < 0.5 * std::f64::consts::PI {
                    d[idx::THETA] = x[idx::THETA_DOT];
                    d[idx::THETA_DOT] = self.tip_acceleration(theta, q.phi, state.tip_side, 0.0);
                }
                if q.v > 0.0 {
                    d[idx::V] = -0.5 * G;
                }
                d[idx::R] = -2.0 * q.r;
                let e = ChassisEval {
                    rollover_coefficient: state.tip_side,
                    a_x: d[idx::V],
                    ..ChassisEval::default()
                };
                (d, e)
            }
        }
    }

    /// Time derivative of a state on four wheels or tipping, for road-wheel
    /// command `delta` \[rad], from an evaluation `e` of the chassis equations
    /// that the caller already has for this very state (its chassis part,
    /// ξ1, tip side and angle) and demand: the same result as
    /// [`Self::derivative`] without solving the chassis again. Not for
    /// [`ContactPhase::RolledOver`], whose derivative does not use the chassis.
    pub fn derivative_with_eval(
        &self,
        state: &VehicleState,
        delta: f64,
        e: &ChassisEval,
    ) -> StateVector {
        let trig = (state.x[idx::PSI] + state.x[idx::BETA]).sin_cos();
        self.derivative_with_eval_trig(state, delta, e, trig)
    }

    /// [`Self::derivative_with_eval`] with (sin, cos) of ψ + β given.
    #[inline]
    fn derivative_with_eval_trig(
        &self,
        state: &VehicleState,
        delta: f64,
        e: &ChassisEval,
        course_trig: (f64, f64),
    ) -> StateVector {
        debug_assert!(state.phase != ContactPhase::RolledOver);
        let x = &state.x;
        let q = state.chassis();
        let xi = state.actuator();
        let mut d = Self::kinematics_trig(state, course_trig);
        d[idx::V] = e.v_dot;
        d[idx::BETA] = e.beta_dot;
        d[idx::R] = e.r_dot;
        let dxi = self.actuator.derivative(xi, delta);
        d[idx::XI1] = dxi[0];
        d[idx::XI2] = dxi[1];
        d[idx::XI3] = dxi[2];
        // The load keeps rolling on its spring-damper in both phases.
        d[idx::PHI] = q.phi_dot;
        d[idx::PHI_DOT] = e.phi_ddot;
        if state.phase == ContactPhase::Tipping {
            d[idx::THETA] = x[idx::THETA_DOT];
            d[idx::THETA_DOT] = self.tip_acceleration(x[idx::THETA], q.phi, state.tip_side, e.a_y);
        }
        d
    }

    /// The derivative's position and heading rows (all else zero).
    #[inline]
    fn kinematics(state: &VehicleState) -> StateVector {
        let x = &state.x;
        Self::kinematics_trig(state, (x[idx::PSI] + x[idx::BETA]).sin_cos())
    }

    /// [`Self::kinematics`] with (sin, cos) of the course angle ψ + β given.
    #[inline]
    fn kinematics_trig(state: &VehicleState, (spb, cpb): (f64, f64)) -> StateVector {
        let q = state.chassis();
        let mut d = StateVector::zeros();
        d[idx::X] = q.v * cpb;
        d[idx::Y] = q.v * spb;
        d[idx::PSI] = q.r;
        d
    }

    /// Keeps bounded states on their bounds after a step (actuator limits,
    /// θ ≥ 0, v ≥ 0 while sliding to rest, fallen body at 90°).
    pub fn project(&self, state: &mut VehicleState) {
        let mut xi = state.actuator();
        self.actuator.project(&mut xi);
        state.x[idx::XI1] = xi[0];
        state.x[idx::XI2] = xi[1];
        state.x[idx::XI3] = xi[2];
        if state.phase == ContactPhase::RolledOver {
            if state.x[idx::V] < 0.0 {
                state.x[idx::V] = 0.0;
            }
            let half_pi = 0.5 * std::f64::consts::PI;
            if state.x[idx::THETA] >= half_pi {
                state.x[idx::THETA] = half_pi;
                state.x[idx::THETA_DOT] = 0.0;
            }
        }
    }

    /// Phase transitions after a step (docs/model.md §1.3). Returns the event, if any.
    pub fn update_phase(
        &self,
        state: &mut VehicleState,
        rollover_coefficient: f64,
    ) -> Option<PhaseEvent> {
        match state.phase {
            ContactPhase::FourWheel => {
                if rollover_coefficient.abs() >= 1.0 {
                    let side = rollover_coefficient.signum();
                    let g = self.tip_geometry(state.x[idx::PHI], side);
                    let p = &self.params;
                    // Roll momentum of the load carries over into the tip.
                    let roll_inertia = p.j_x + p.m2 * p.h * p.h;
                    let theta_dot =
                        (side * state.x[idx::PHI_DOT]).max(0.0) * roll_inertia / g.inertia;
                    state.phase = ContactPhase::Tipping;
                    state.tip_side = side;
                    state.x[idx::THETA] = 0.0;
                    state.x[idx::THETA_DOT] = theta_dot;
                    state.x[idx::PHI_DOT] = 0.0;
                    return Some(PhaseEvent::WheelLift { side });
                }
                None
            }
            ContactPhase::Tipping => {
                let theta = state.x[idx::THETA];
                if theta >= self.critical_tip_angle(state.x[idx::PHI], state.tip_side) {
                    state.phase = ContactPhase::RolledOver;
                    return Some(PhaseEvent::Rollover {
                        side: state.tip_side,
                    });
                }
                if theta <= 0.0 && state.x[idx::THETA_DOT] <= 0.0 {
                    state.phase = ContactPhase::FourWheel;
                    state.x[idx::THETA] = 0.0;
                    state.x[idx::THETA_DOT] = 0.0;
                    let side = state.tip_side;
                    state.tip_side = 0.0;
                    return Some(PhaseEvent::Landed { side });
                }
                None
            }
            ContactPhase::RolledOver => None,
        }
    }
}

/// A change of contact phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseEvent {
    /// |R| reached 1: the inner wheels left the ground (side as R's sign).
    WheelLift {
        /// +1: left wheels lifted.
        side: f64,
    },
    /// The wheels came back down.
    Landed {
        /// The side that had lifted.
        side: f64,
    },
    /// The CG passed over the outer wheels.
    Rollover {
        /// +1: rolled over to the right.
        side: f64,
    },
}
