//! Fixed-step explicit Runge–Kutta 4 for small fixed-size states.

/// One classical RK4 step of `ẋ = f(x)` for an array state.
#[inline]
pub fn rk4_array<const N: usize>(
    x: [f64; N],
    dt: f64,
    f: impl Fn([f64; N]) -> [f64; N],
) -> [f64; N] {
    let add = |a: [f64; N], b: [f64; N], s: f64| {
        let mut out = a;
        for i in 0..N {
            out[i] += s * b[i];
        }
        out
    };
    let k1 = f(x);
    let k2 = f(add(x, k1, 0.5 * dt));
    let k3 = f(add(x, k2, 0.5 * dt));
    let k4 = f(add(x, k3, dt));
    let mut out = x;
    for i in 0..N {
        out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}
