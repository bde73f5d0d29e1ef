//! Moments to render, as `--at` lists them: simulation times or the names of
//! events (`override`, `wheel-lift`, `rollover`: the first such event).

use rollsim_core::sim::Summary;

/// An event `--at` may name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventName {
    /// The first RAC override.
    Override,
    /// The first wheel lift.
    WheelLift,
    /// The rollover.
    Rollover,
}

impl EventName {
    /// The name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            EventName::Override => "override",
            EventName::WheelLift => "wheel-lift",
            EventName::Rollover => "rollover",
        }
    }

    /// When the first such event happened in a run \[s].
    pub fn time_in(self, s: &Summary) -> Option<f64> {
        match self {
            EventName::Override => s.first_override(),
            EventName::WheelLift => s.first_wheel_lift(),
            EventName::Rollover => s.rollover_time(),
        }
    }
}

/// One entry of `--at`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Moment {
    /// A simulation time \[s].
    Time(f64),
    /// The first event of this kind.
    Event(EventName),
}

/// Names `--at` accepts besides times.
pub const EVENT_NAMES: &str = "override, wheel-lift, rollover";

/// Parses one `--at` entry: a time ≥ 0 in seconds or an event name.
pub fn parse_moment(s: &str) -> Result<Moment, String> {
    let s = s.trim();
    Ok(match s {
        "override" => Moment::Event(EventName::Override),
        "wheel-lift" | "lift" => Moment::Event(EventName::WheelLift),
        "rollover" => Moment::Event(EventName::Rollover),
        _ => {
            let t: f64 = s.parse().map_err(|_| {
                format!("`{s}`: expected a time in seconds or one of {EVENT_NAMES}")
            })?;
            if !(t.is_finite() && t >= 0.0) {
                return Err(format!("`{s}`: a time must be finite and ≥ 0"));
            }
            Moment::Time(t)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_event_names_parse() {
        assert_eq!(parse_moment("12.5"), Ok(Moment::Time(12.5)));
        assert_eq!(
            parse_moment(" wheel-lift"),
            Ok(Moment::Event(EventName::WheelLift))
        );
        assert_eq!(
            parse_moment("override"),
            Ok(Moment::Event(EventName::Override))
        );
        assert_eq!(
            parse_moment("rollover"),
            Ok(Moment::Event(EventName::Rollover))
        );
        assert!(parse_moment("-1").is_err());
        assert!(parse_moment("nan").is_err());
        let e = parse_moment("liftoff").unwrap_err();
        assert!(e.contains(EVENT_NAMES), "{e}");
    }
}
