//! Smoothness of a command sequence (issue 10, item 2): the command a
//! controller sends must not jump by more than the actuator can follow in one
//! sample (ξ̇1,max Δt) unless the jump is the switch between driver and RAC,
//! and must never jump away and come back within two samples (a spike).

/// What [`command_smoothness`] found, as indices into the sample sequence.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Smoothness {
    /// Samples k where the command jumped by more than the step at k and
    /// came back to within the step of its value at k − 1 at k + 1 or k + 2.
    pub spikes: Vec<usize>,
    /// Samples k where the RAC overrode at k − 1 and k and its command
    /// moved by more than the step.
    pub rate_violations: Vec<usize>,
}

impl Smoothness {
    /// No spike and no rate violation.
    pub fn is_smooth(&self) -> bool {
        self.spikes.is_empty() && self.rate_violations.is_empty()
    }
}

/// Checks a sequence of `(command [rad], overriding)` pairs, one per
/// controller sample, against `max_step` \[rad] (ξ̇1,max Δt; a relative
/// tolerance of 1e-6 is allowed for round-off).
pub fn command_smoothness(samples: &[(f64, bool)], max_step: f64) -> Smoothness {
    let tol = max_step * (1.0 + 1e-6);
    let mut out = Smoothness::default();
    for k in 1..samples.len() {
        let (before, was_rac) = samples[k - 1];
        let (now, is_rac) = samples[k];
        if (now - before).abs() <= tol {
            continue;
        }
        if was_rac && is_rac {
            out.rate_violations.push(k);
        }
        let returns = samples[k + 1..]
            .iter()
            .take(2)
            .any(|&(c, _)| (c - before).abs() <= tol);
        if returns {
            out.spikes.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_sample_drop_is_a_spike() {
        let s: Vec<(f64, bool)> = [0.0246, 0.0246, 0.0004, 0.0250, 0.0251]
            .iter()
            .map(|&c| (c, true))
            .collect();
        let r = command_smoothness(&s, 0.006);
        assert_eq!(r.spikes, vec![2]);
        assert_eq!(r.rate_violations, vec![2, 3]);
        assert!(!r.is_smooth());
    }

    #[test]
    fn ramps_and_switches_are_smooth() {
        // A ramp at the rate limit, then a hand-back jump that stays.
        let mut s: Vec<(f64, bool)> = (0..10).map(|k| (0.006 * k as f64, true)).collect();
        s.extend([(0.2, false), (0.2, false), (0.2, false)]);
        let r = command_smoothness(&s, 0.006);
        assert!(r.is_smooth(), "{r:?}");
        // A two-sample excursion that comes back is a spike too.
        let s = [(0.0, false), (0.1, true), (0.1, true), (0.0, false)];
        assert_eq!(command_smoothness(&s, 0.006).spikes, vec![1]);
    }
}
