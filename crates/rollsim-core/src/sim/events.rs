use serde::Serialize;

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// Reached the end of the course (x ≥ end x).
    Completed,
    /// Reached the time limit.
    TimeLimit,
    /// The truck rolled over.
    Rollover,
    /// Stopped at the first wheel lift (`stop_on_wheel_lift`).
    WheelLift,
    /// Came to a standstill before the end.
    Stopped,
    /// The state left its possible bounds (NaN, ∞ or absurd values; see
    /// [`crate::sim::divergence::check_state`]): the numbers of this run are not real.
    Diverged,
}

/// Something that happened during a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum Event {
    /// Two wheels left the ground (|R| reached 1). side +1: left wheels.
    WheelLift {
        /// Time \[s].
        t: f64,
        /// +1 left wheels lifted, −1 right wheels.
        side: f64,
        /// Lateral acceleration at lift-off \[m/s²].
        a_y: f64,
    },
    /// The lifted wheels came down again.
    Landed {
        /// Time \[s].
        t: f64,
    },
    /// The CG passed over the outer wheels.
    Rollover {
        /// Time \[s].
        t: f64,
        /// +1 rolled to the right.
        side: f64,
    },
    /// The truck touched a pylon.
    PylonHit {
        /// Time \[s].
        t: f64,
        /// Index into the course's pylons.
        index: usize,
    },
    /// A wheel first left the paved road (its outer face beyond a road edge).
    LeftRoad {
        /// Time \[s].
        t: f64,
    },
    /// The RAC took over from the driver.
    OverrideStart {
        /// Time \[s].
        t: f64,
    },
    /// The RAC handed back to the driver.
    OverrideEnd {
        /// Time \[s].
        t: f64,
    },
    /// The run ended.
    Finished {
        /// Time \[s].
        t: f64,
        /// Why.
        reason: EndReason,
    },
}
