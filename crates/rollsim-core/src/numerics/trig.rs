//! sin and cos of an angle near one whose sin and cos are known, by angle
//! addition (the RK4 stages of one step evaluate the same angles moved by
//! at most a few rate × step):
//!
//! ```text
//! sin(a₀ + d) = sin a₀ + (cos a₀ · sin d + sin a₀ · (cos d − 1))
//! cos(a₀ + d) = cos a₀ + (cos a₀ · (cos d − 1) − sin a₀ · sin d)
//! ```
//!
//! with `sin d` and `cos d − 1` from their Taylor polynomials, which for
//! |d| ≤ [`NEAR_MAX`] are exact to below 2⁻⁶⁴ (the first omitted terms,
//! d¹¹/11! and d¹⁰/10!, are < 3·10⁻¹⁹): a few multiply-adds instead of a
//! libm call, accurate to a few ulp of max(|sin a|, |cos a|). Further away
//! the libm `sin_cos` is called and becomes the new a₀ ([`NearTrig::at`]),
//! so a slowly moving angle (one state along a prediction) calls libm once
//! per [`NEAR_MAX`] of travel, and every value is the libm one of some a₀
//! plus one addition: the errors do not accumulate.

/// Largest |a − a₀| \[rad] answered by angle addition (2⁻⁴).
pub const NEAR_MAX: f64 = 0.0625;

/// An angle a₀ with its sine and cosine, from which those of nearby angles
/// follow by angle addition ([`NearTrig::at`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NearTrig {
    /// The angle a₀ \[rad].
    pub angle: f64,
    /// sin a₀.
    pub sin: f64,
    /// cos a₀.
    pub cos: f64,
}

impl NearTrig {
    /// a₀ = `angle` with its sine and cosine (one libm `sin_cos`).
    #[inline]
    pub fn new(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { angle, sin, cos }
    }

    /// (sin a, cos a): by angle addition from a₀ where |a − a₀| ≤
    /// [`NEAR_MAX`] (a = a₀ gives sin a₀, cos a₀ exactly), else by libm,
    /// and a becomes the new a₀.
    #[inline]
    pub fn at(&mut self, angle: f64) -> (f64, f64) {
        let d = angle - self.angle;
        if d.abs() > NEAR_MAX || !d.is_finite() {
            *self = Self::new(angle);
            return (self.sin, self.cos);
        }
        let (sd, cm1) = small_sin_cos_m1(d);
        (
            self.sin + (self.cos * sd + self.sin * cm1),
            self.cos + (self.cos * cm1 - self.sin * sd),
        )
    }
}

/// (sin d, cos d − 1) for |d| ≤ [`NEAR_MAX`], by their Taylor polynomials
/// to d⁹ and d⁸ (Horner in d²).
#[inline]
fn small_sin_cos_m1(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sin = d + d
        * d2
        * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362_880.0))));
    let cos_m1 = d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40_320.0))));
    (sin, cos_m1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Angle addition agrees with libm to a few ulp of the larger of |sin|
    /// and |cos| over bases and offsets up to NEAR_MAX (both signs, zero,
    /// the edge); d = 0 returns the base's values bit for bit; further away
    /// libm is called (the same bits as `sin_cos`) and becomes the base.
    #[test]
    fn angle_addition_matches_libm() {
        let mut worst: f64 = 0.0;
        let mut cases = 0;
        for i in -40..=40 {
            let base = 0.0371 * i as f64 + 1e-3 * (i % 7) as f64;
            let mut t = NearTrig::new(base);
            assert_eq!(t.at(base), base.sin_cos());
            for j in -50..=50 {
                let d = NEAR_MAX * j as f64 / 50.0;
                let a = base + d;
                let (s, c) = t.at(a);
                let (s0, c0) = a.sin_cos();
                let err = (s - s0).abs().max((c - c0).abs());
                worst = worst.max(err);
                cases += 1;
            }
            for d in [1.01 * NEAR_MAX, -0.5, 3.0] {
                let mut far = NearTrig::new(base);
                assert_eq!(far.at(base + d), (base + d).sin_cos());
                assert_eq!(far, NearTrig::new(base + d));
            }
        }
        assert_eq!(cases, 81 * 101);
        assert!(worst <= 4.0 * f64::EPSILON, "worst deviation {worst:e}");
        assert!(worst > 0.0, "the polynomial path was not taken");
    }

    /// The polynomials themselves, against libm at small and edge offsets.
    #[test]
    fn small_offset_polynomials() {
        for d in [0.0, 1e-9, -3e-5, 0.01, -0.04, NEAR_MAX, -NEAR_MAX] {
            let (s, cm1) = small_sin_cos_m1(d);
            assert!((s - d.sin()).abs() <= f64::EPSILON * d.abs(), "sin {d}");
            // cos d − 1 = −2 sin²(d/2), which has no cancellation.
            let want = -2.0 * (0.5 * d).sin().powi(2);
            assert!(
                (cm1 - want).abs() <= 2.0 * f64::EPSILON * want.abs(),
                "cos−1 {d}"
            );
        }
    }
}
