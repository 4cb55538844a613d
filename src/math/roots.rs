//! Bracketed scalar root and minimum finders (Brent 1973, *Algorithms for Minimization without
//! Derivatives*, ch. 4 `zeroin` and ch. 5 `fmin`).
//!
//! Plain f64 in a fixed order of operations (no FMA, no transcendental), so the same inputs give
//! the same bits on every machine. The function under search may fail: it returns a `Result`
//! whose error passes through unchanged; the finders' own failures ([`RootError`]) reach the
//! caller through its error type's `From<RootError>`.

/// Why a finder stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RootError {
    /// f(a) and f(b) have the same sign.
    #[error("root not bracketed")]
    NotBracketed,
    #[error("root iteration limit")]
    RootIterationLimit,
    #[error("minimiser iteration limit")]
    MinimiserIterationLimit,
}

impl RootError {
    /// The error's text, for error types that carry a `&'static str`.
    pub fn message(self) -> &'static str {
        match self {
            RootError::NotBracketed => "root not bracketed",
            RootError::RootIterationLimit => "root iteration limit",
            RootError::MinimiserIterationLimit => "minimiser iteration limit",
        }
    }
}

/// Brent's root finder (zeroin) on a bracket [a, b] with f(a)·f(b) ≤ 0, given `fa` = f(a) and
/// `fb` = f(b) (callers usually have them already). Stops when the bracket is below
/// `xtol`/2 + 2ε|x| or f(x) = 0; at most `maxit` evaluations of `f`.
pub fn brent_root<F, E>(
    mut f: F,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
    maxit: u32,
) -> Result<f64, E>
where
    F: FnMut(f64) -> Result<f64, E>,
    E: From<RootError>,
{
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if (fa > 0.0) == (fb > 0.0) {
        return Err(RootError::NotBracketed.into());
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..maxit {
        if (fb > 0.0) == (fc > 0.0) {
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
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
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
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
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
        b += if d.abs() > tol {
            d
        } else if m > 0.0 {
            tol
        } else {
            -tol
        };
        fb = f(b)?;
    }
    Err(RootError::RootIterationLimit.into())
}

/// Brent's minimiser (fmin) on [a, b], either order: golden section with parabolic steps.
/// Returns (x, f(x)) with x within about `xtol` + 1e-12|x| of a local minimum; at most
/// `maxit` + 1 evaluations of `f`.
pub fn brent_min<F, E>(mut f: F, a: f64, b: f64, xtol: f64, maxit: u32) -> Result<(f64, f64), E>
where
    F: FnMut(f64) -> Result<f64, E>,
    E: From<RootError>,
{
    const CG: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + CG * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    for _ in 0..maxit {
        let xm = 0.5 * (a + b);
        let tol1 = xtol + 1e-12 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            return Ok((x, fx));
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let uu = x + d;
                if uu - a < tol2 || b - uu < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CG * e;
        }
        let uu = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(uu)?;
        if fu <= fx {
            if uu >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = uu;
            fx = fu;
        } else {
            if uu < x {
                a = uu;
            } else {
                b = uu;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = uu;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = uu;
                fv = fu;
            }
        }
    }
    Err(RootError::MinimiserIterationLimit.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The function's own error, to check that it passes through and that `From` is used.
    #[derive(Debug, PartialEq)]
    enum Caller {
        Finder(RootError),
        Failed(f64),
    }
    impl From<RootError> for Caller {
        fn from(e: RootError) -> Self {
            Caller::Finder(e)
        }
    }

    fn root(f: impl Fn(f64) -> f64, a: f64, b: f64, xtol: f64) -> Result<(f64, u32), RootError> {
        let mut calls = 0;
        let x = brent_root(
            |x| {
                calls += 1;
                Ok::<_, RootError>(f(x))
            },
            a,
            b,
            f(a),
            f(b),
            xtol,
            100,
        )?;
        Ok((x, calls))
    }

    #[test]
    fn roots_of_smooth_functions() {
        // Dottie number: cos x = x.
        let (x, calls) = root(|x| crate::math::cos(x) - x, 0.0, 1.0, 1e-15).unwrap();
        assert!((x - 0.739_085_133_215_160_6).abs() <= 2e-16, "{x}");
        assert!(calls < 15, "superlinear convergence expected, took {calls}");
        let (x, _) = root(|x| x * x * x - 2.0, 0.0, 2.0, 1e-15).unwrap();
        assert!((x - crate::math::cbrt(2.0)).abs() <= 4e-16, "{x}");
        // Reversed bracket and a sign change the other way round.
        let (x, _) = root(|x| 1.0 - x * x, 3.0, 0.5, 1e-14).unwrap();
        assert!((x - 1.0).abs() <= 1e-14, "{x}");
    }

    #[test]
    fn root_tolerance_is_honoured() {
        // A kink at 1/3: only bisection-like steps help, the answer is as close as asked.
        let f = |x: f64| if x < 1.0 / 3.0 { -1.0 } else { 2.0 };
        for xtol in [1e-3, 1e-9] {
            let (x, _) = root(f, 0.0, 1.0, xtol).unwrap();
            assert!((x - 1.0 / 3.0).abs() <= xtol + 1e-15, "xtol {xtol}: {x}");
        }
    }

    #[test]
    fn root_at_an_end_and_failures() {
        assert_eq!(root(|x| x, 0.0, 1.0, 1e-15), Ok((0.0, 0)));
        assert_eq!(root(|x| x - 1.0, 0.0, 1.0, 1e-15), Ok((1.0, 0)));
        assert_eq!(
            root(|x| x * x + 1.0, -1.0, 1.0, 1e-15),
            Err(RootError::NotBracketed)
        );
        let f = |x: f64| Ok(crate::math::cos(x) - x);
        let r: Result<f64, RootError> =
            brent_root(f, 0.0, 1.0, 1.0, crate::math::cos(1.0) - 1.0, 1e-15, 2);
        assert_eq!(r, Err(RootError::RootIterationLimit));
        let r: Result<f64, Caller> =
            brent_root(|x| Err(Caller::Failed(x)), 0.0, 1.0, -0.3, 0.7, 1e-15, 100);
        assert!(matches!(r, Err(Caller::Failed(x)) if x > 0.0 && x < 1.0));
        let r: Result<f64, Caller> = brent_root(Ok, 1.0, 2.0, 1.0, 2.0, 1e-15, 100);
        assert_eq!(r, Err(Caller::Finder(RootError::NotBracketed)));
        assert_eq!(RootError::NotBracketed.to_string(), "root not bracketed");
    }

    #[test]
    fn minima_of_smooth_functions() {
        let (x, fx) = brent_min(
            |x| Ok::<_, RootError>((x - 2.0) * (x - 2.0) + 1.0),
            0.0,
            5.0,
            1e-10,
            200,
        )
        .unwrap();
        // Within √ε of the minimum f is flat to rounding, so that is all x can be told to.
        assert!((x - 2.0).abs() < 2e-8, "{x}");
        assert_eq!(fx, (x - 2.0) * (x - 2.0) + 1.0);
        // cos has its minimum at π; the ends may come in either order.
        let (x, fx) = brent_min(
            |x| Ok::<_, RootError>(crate::math::cos(x)),
            4.5,
            2.0,
            1e-10,
            200,
        )
        .unwrap();
        assert!((x - std::f64::consts::PI).abs() < 1e-7, "{x}");
        assert!((fx + 1.0).abs() < 1e-14);
        // A minimum at the edge of the interval is approached to within the tolerance.
        let (x, _) = brent_min(Ok::<_, RootError>, 1.0, 3.0, 1e-8, 200).unwrap();
        assert!((x - 1.0).abs() < 1e-7, "{x}");
    }

    #[test]
    fn minimiser_failures() {
        let r: Result<(f64, f64), RootError> = brent_min(|x| Ok(x * x), -1.0, 3.0, 1e-12, 1);
        assert_eq!(r, Err(RootError::MinimiserIterationLimit));
        let r: Result<(f64, f64), Caller> = brent_min(
            |x| {
                if x < 0.0 {
                    Err(Caller::Failed(x))
                } else {
                    Ok(x * x)
                }
            },
            -1.0,
            3.0,
            1e-12,
            200,
        );
        assert!(matches!(r, Err(Caller::Failed(x)) if x < 0.0));
    }
}
