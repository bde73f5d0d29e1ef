//! Scalar root finding (Brent) and minimisation (golden section).

/// Stopping rule of [`brent`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrentTolerance {
    /// Stop once |f(x)| is at most this.
    pub f: f64,
    /// Stop once the bracket is at most this wide (in x).
    pub x: f64,
}

/// Brent's method (inverse quadratic interpolation, secant, bisection) on a
/// bracket `[a, b]` with `f(a) f(b) < 0`, `fa = f(a)`, `fb = f(b)`, at most
/// 200 iterations. Returns (x, f(x)).
pub fn brent(
    f: &mut impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    tol: BrentTolerance,
) -> (f64, f64) {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol_x = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol.x;
        let m = 0.5 * (c - b);
        if fb.abs() <= tol.f || m.abs() <= tol_x {
            return (b, fb);
        }
        if e.abs() >= tol_x && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation or secant.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol_x * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol_x {
            d
        } else {
            tol_x.copysign(m)
        };
        fb = f(b);
    }
    (b, fb)
}

/// Golden-section minimisation of a unimodal `g` on `[lo, hi]` until the
/// bracket is at most `tol` wide. Returns (x, g(x)).
pub fn golden_min(mut g: impl FnMut(f64) -> f64, lo: f64, hi: f64, tol: f64) -> (f64, f64) {
    let invphi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut c = b - invphi * (b - a);
    let mut d = a + invphi * (b - a);
    let (mut gc, mut gd) = (g(c), g(d));
    while (b - a).abs() > tol {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - invphi * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + invphi * (b - a);
            gd = g(d);
        }
    }
    if gc < gd {
        (c, gc)
    } else {
        (d, gd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_the_cube_root_of_two() {
        let mut f = |x: f64| x * x * x - 2.0;
        let tol = BrentTolerance { f: 1e-14, x: 1e-14 };
        let (x, fx) = brent(&mut f, 0.0, 2.0, -2.0, 6.0, tol);
        assert!(
            (x - 2f64.cbrt()).abs() < 1e-12 && fx.abs() < 1e-12,
            "{x} {fx}"
        );
    }

    #[test]
    fn golden_min_finds_the_vertex_of_a_parabola() {
        let (x, gx) = golden_min(|x| (x - 0.3).powi(2), -1.0, 2.0, 1e-9);
        assert!((x - 0.3).abs() < 1e-9 && gx < 1e-18, "{x} {gx}");
    }
}
