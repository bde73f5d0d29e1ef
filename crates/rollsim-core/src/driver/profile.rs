use super::{Driver, DriverCommand, Observation};
use crate::numfmt::{Short, Sig};

/// An open-loop steering-wheel angle profile: points (t \[s], angle \[rad]),
/// linear interpolation between them, held constant outside.
#[derive(Clone, Debug, PartialEq)]
pub struct SteeringProfile {
    points: Vec<(f64, f64)>,
}

/// Where a profile point came from: its line in a CSV file, else its
/// 1-based position in the list.
fn at(index: usize, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("line {l}"),
        None => format!("point {}", index + 1),
    }
}

/// A profile that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// No points.
    #[error("a steering profile needs at least one point")]
    Empty,
    /// Times not strictly increasing or not finite.
    #[error(
        "{}: time {} s must be finite and greater than the previous point's",
        at(*.index, *.line), Short(*.t)
    )]
    BadTime {
        /// 0-based point index.
        index: usize,
        /// 1-based line in the CSV file, where it came from one.
        line: Option<usize>,
        /// The time.
        t: f64,
    },
    /// Angle not finite.
    #[error("{}: steering angle must be finite", at(*.index, *.line))]
    BadAngle {
        /// 0-based point index.
        index: usize,
        /// 1-based line in the CSV file, where it came from one.
        line: Option<usize>,
    },
    /// Angle beyond the steering-wheel limit (`driver.max_angle_deg`).
    #[error(
        "{}: steering angle {}° is beyond the steering-wheel limit ±{}° (`driver.max_angle_deg`)",
        at(*.index, *.line), Sig(*.deg), Sig(*.max_deg)
    )]
    TooLarge {
        /// 0-based point index.
        index: usize,
        /// 1-based line in the CSV file, where it came from one.
        line: Option<usize>,
        /// The angle \[deg].
        deg: f64,
        /// The limit \[deg].
        max_deg: f64,
    },
    /// A CSV line that is not `t_s,steer_deg`.
    #[error("line {line}: expected `t_s,steer_deg` with two numbers, found `{text}`")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// The offending text.
        text: String,
    },
}

impl ProfileError {
    /// 0-based index of the offending point, where the error is about one.
    pub fn point_index(&self) -> Option<usize> {
        match self {
            Self::BadTime { index, .. }
            | Self::BadAngle { index, .. }
            | Self::TooLarge { index, .. } => Some(*index),
            _ => None,
        }
    }
}

impl SteeringProfile {
    /// Builds a profile from (t \[s], steering-wheel angle \[rad]) points.
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, ProfileError> {
        Self::build(points, None, f64::INFINITY)
    }

    /// [`Self::new`], refusing angles beyond ±`max_angle` \[rad] (the
    /// steering-wheel limit the drivers honour): a profile is not clipped
    /// silently.
    pub fn new_limited(points: Vec<(f64, f64)>, max_angle: f64) -> Result<Self, ProfileError> {
        Self::build(points, None, max_angle)
    }

    fn build(
        points: Vec<(f64, f64)>,
        lines: Option<Vec<usize>>,
        max_angle: f64,
    ) -> Result<Self, ProfileError> {
        if points.is_empty() {
            return Err(ProfileError::Empty);
        }
        let line = |i: usize| lines.as_ref().and_then(|l| l.get(i).copied());
        for (i, &(t, a)) in points.iter().enumerate() {
            if !t.is_finite() || (i > 0 && t <= points[i - 1].0) {
                return Err(ProfileError::BadTime {
                    index: i,
                    line: line(i),
                    t,
                });
            }
            if !a.is_finite() {
                return Err(ProfileError::BadAngle {
                    index: i,
                    line: line(i),
                });
            }
            if a.abs() > max_angle {
                return Err(ProfileError::TooLarge {
                    index: i,
                    line: line(i),
                    deg: a.to_degrees(),
                    max_deg: max_angle.to_degrees(),
                });
            }
        }
        Ok(Self { points })
    }

    /// Parses CSV text of `t_s,steer_deg` lines (an optional header line that
    /// does not parse as numbers is skipped; `#` starts a comment). Errors
    /// name the 1-based line of the file.
    pub fn from_csv(text: &str) -> Result<Self, ProfileError> {
        Self::from_csv_limited(text, f64::INFINITY)
    }

    /// [`Self::from_csv`], refusing angles beyond ±`max_angle` \[rad].
    pub fn from_csv_limited(text: &str, max_angle: f64) -> Result<Self, ProfileError> {
        let mut points = Vec::new();
        let mut lines = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let mut it = line.split(',').map(str::trim);
            let parsed = match (it.next(), it.next(), it.next()) {
                (Some(a), Some(b), None) => a.parse::<f64>().ok().zip(b.parse::<f64>().ok()),
                _ => None,
            };
            match parsed {
                Some((t, deg)) => {
                    points.push((t, deg.to_radians()));
                    lines.push(i + 1);
                }
                None if points.is_empty() && i == 0 => continue, // header
                None => {
                    return Err(ProfileError::Csv {
                        line: i + 1,
                        text: raw.to_string(),
                    })
                }
            }
        }
        Self::build(points, Some(lines), max_angle)
    }

    /// Steering-wheel angle at time `t` \[rad].
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        if t <= p[0].0 {
            return p[0].1;
        }
        // Binary search for the segment.
        let i = p.partition_point(|&(ti, _)| ti <= t);
        if i >= p.len() {
            return p[p.len() - 1].1;
        }
        let (t0, a0) = p[i - 1];
        let (t1, a1) = p[i];
        a0 + (a1 - a0) * (t - t0) / (t1 - t0)
    }

    /// The points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// The profile mirrored (all angles negated).
    pub fn mirrored(&self) -> Self {
        Self {
            points: self.points.iter().map(|&(t, a)| (t, -a)).collect(),
        }
    }
}

/// Drives an open-loop [`SteeringProfile`] with cruise control.
#[derive(Clone, Debug)]
pub struct ProfileDriver {
    /// The profile.
    pub profile: SteeringProfile,
}

impl Driver for ProfileDriver {
    fn command(&mut self, obs: &Observation, _dt: f64) -> DriverCommand {
        DriverCommand::steer(self.profile.at(obs.t))
    }
    fn steering_at(&self, t: f64) -> Option<f64> {
        Some(self.profile.at(t))
    }
}
