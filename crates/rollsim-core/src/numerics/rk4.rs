//! The classical explicit Runge–Kutta 4 step, written once.
//!
//! `x_{n+1} = x_n + h/6 (k1 + 2 k2 + 2 k3 + k4)` with the stages at the step
//! fractions 0, ½, ½, 1. Its real-axis stability interval is
//! `h λ ∈ [−2.785, 0]` (for the roll mode's eigenvalues see
//! `sim::divergence`).

use std::ops::{Add, Mul};

/// One RK4 step of `ẋ = f(x, τ)` from `x0` over `h`, given the first stage
/// `k1 = f(x0, 0)` (callers that already evaluated the derivative at `x0`
/// pass it in and save one evaluation). `τ ∈ {½, 1}` is the fraction of the
/// step at which a stage is evaluated, for inputs that vary over the step.
///
/// The arithmetic is fixed (stage states `x0 + k·(h/2)`, update
/// `x0 + (k1 + 2k2 + 2k3 + k4)·(h/6)`), so every caller gets bit-identical
/// results for the same inputs.
#[inline]
pub fn rk4_from_k1<V>(x0: V, k1: V, h: f64, mut f: impl FnMut(&V, f64) -> V) -> V
where
    V: Copy + Add<Output = V> + Mul<f64, Output = V>,
{
    let k2 = f(&(x0 + k1 * (0.5 * h)), 0.5);
    let k3 = f(&(x0 + k2 * (0.5 * h)), 0.5);
    let k4 = f(&(x0 + k3 * h), 1.0);
    x0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// One RK4 step of `ẋ = f(x)` for a small array state (the actuator's ξ).
#[inline]
pub fn rk4_array<const N: usize>(
    x: [f64; N],
    dt: f64,
    f: impl Fn([f64; N]) -> [f64; N],
) -> [f64; N] {
    let k1 = f(x);
    let out = rk4_from_k1(Arr(x), Arr(k1), dt, |y, _| Arr(f(y.0)));
    out.0
}

/// An array with the vector-space operations RK4 needs.
#[derive(Clone, Copy)]
struct Arr<const N: usize>([f64; N]);

impl<const N: usize> Add for Arr<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
        self
    }
}

impl<const N: usize> Mul<f64> for Arr<N> {
    type Output = Self;
    #[inline]
    fn mul(mut self, s: f64) -> Self {
        for a in self.0.iter_mut() {
            *a *= s;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 on ẋ = λx is exact to fourth order: one step multiplies by
    /// 1 + z + z²/2 + z³/6 + z⁴/24 with z = hλ.
    #[test]
    fn linear_growth_factor_is_the_fourth_order_polynomial() {
        let (lambda, h) = (-3.0, 0.1);
        let z: f64 = lambda * h;
        let expect = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        let got = rk4_array([1.0], h, |x| [lambda * x[0]])[0];
        assert!((got - expect).abs() < 1e-15, "{got} vs {expect}");
    }

    /// A harmonic oscillator over one period: error O(h⁴).
    #[test]
    fn oscillator_period_error_is_fourth_order() {
        let err = |n: usize| {
            let h = 2.0 * std::f64::consts::PI / n as f64;
            let mut x = [1.0, 0.0];
            for _ in 0..n {
                x = rk4_array(x, h, |y| [y[1], -y[0]]);
            }
            ((x[0] - 1.0).powi(2) + x[1].powi(2)).sqrt()
        };
        let ratio = err(50) / err(100);
        assert!(
            (14.0..18.0).contains(&ratio),
            "error ratio {ratio} (16 for 4th order)"
        );
    }
}
