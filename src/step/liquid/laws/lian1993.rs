//! Lian, Thornton & Adams 1993: the exact axisymmetric Young–Laplace liquid bridge between two
//! spheres (no gravity), by shooting.
//!
//! **Source.** G. Lian, C. Thornton, M. J. Adams, "A theoretical study of the liquid bridge
//! forces between two rigid spherical bodies", J. Colloid Interface Sci. 161, 138 (1993): the
//! Young–Laplace equation ΔP = γ(1/R₁ + 1/R₂) for an axisymmetric meniscus between two rigid
//! spheres, integrated from one contact line; also coded in YADE
//! `examples/capillaryLaplaceYoung/solveLiqBridge.py`. Set-up (boundary conditions, volume, two
//! force methods, rupture at the fold) as in `shared/physics/liquid_model.md` §3.1. It replaces
//! the seed's Surface-Evolver tables of Semprebon et al., which are not public: for two spheres
//! without gravity the bridge is axisymmetric, so this solution is the exact equivalent. Runs
//! read it through the table of [`super::bridge_table`].
//!
//! **Units and frame.** Larger sphere R1 = 1, smaller R2 = r ≤ 1, γ = 1: pressures in γ/R1,
//! volumes in R1³, lengths in R1, forces in γR1. Sphere 1 is centred at z = 0, sphere 2 at
//! z = 1 + r + S. ΔP = P_liquid − P_gas and `u = −ΔP` (> 0 for suction).
//!
//! **Equation.** The meridian (z, ρ), with tangent angle ψ to the axis (ρ' = tan ψ) and arc
//! length σ, satisfies dψ/dσ = cos ψ/ρ + u (meridional curvature = azimuthal curvature + u;
//! u = 0 is a catenoid; for a profile ρ(z) this is ρ'' = (1 + ρ'²)/ρ + u(1 + ρ'²)^{3/2}).
//! With c = cos ψ, s = sin ψ, κ = c/ρ + u:
//!
//! ```text
//! dρ/dσ = s,  dz/dσ = c,  dc/dσ = −sκ,  ds/dσ = cκ,  dW/dσ = ρ² c      (W = ∫ρ² dz)
//! ```
//!
//! from the contact line on sphere 1 (filling half-angle δ1): ρ = sin δ1, z = cos δ1,
//! ψ1 = δ1 + θ − π/2, to the first point with ψ ≥ −θ where the profile meets sphere 2 at contact
//! angle θ: ρ = r cos(θ + ψ), δ2 = π/2 − θ − ψ. Then
//!
//! ```text
//! S = z_end + r cos δ2 − 1 − r
//! V = π W − cap(1, δ1) − cap(r, δ2),   cap(R, δ) = π R³ (1 − cos δ)² (2 + cos δ) / 3
//! F* = F / (2πγR1):  contact line 1:  sin δ1 sin(δ1 + θ) + (u/2) sin² δ1
//!                    contact line 2:  r sin δ2 sin(δ2 + θ) + (u/2) r² sin² δ2
//!                    gorge (neck ρn, ψ = 0):  ρn + (u/2) ρn²
//! ```
//!
//! The three forces are the first integral ρ cos ψ + (u/2)ρ² of the equation at three points; the
//! integrator does not use it, so their agreement measures the integration error.
//!
//! **Numerics (all deterministic, plain f64, `crate::math` trigonometry).** Classical RK4 with a
//! fixed step in the parameter τ, dτ = √(κ² + 1/sin²δ1) dσ, which spreads the steps over both
//! turning angle and arc length (a thin, strongly curved bridge at small V gets as many steps as
//! a long one); (c, s) are renormalised after each step. The neck and the end point are found
//! inside their step by a Brent root over the length of one partial RK4 step. At fixed V the
//! solutions form a curve in (δ1, u); neither δ1 nor u is monotone along it (δ1 first falls then
//! rises again towards rupture; u has a maximum near S = 0), so it is followed by pseudo-arclength
//! continuation from the contact (S = 0) solution, which is found by nested bracketed 1D solves
//! (u for S = 0 at fixed δ1; δ1 for V). The fold is refined by Brent maximisation of S on a local
//! chart; a requested S by a Brent root between the two branch points around it (both finders:
//! [`crate::math::roots`]). A final
//! convergence check re-shoots the solution with twice the steps. A step that would carry the
//! profile into cos ψ ≤ 0 is retaken in halves (down to 1/1024 of a step): at θ ≈ 0 and small V
//! the contact lies within a fraction of a step of ψ = 90° (ψ_end = 90° − θ − δ2), and a full
//! step overshot it (this failed θ = 0 at V = 1e-7).
//!
//! **Branch choice (the source does not say).** At fixed V, S rises from 0 along the branch to a
//! maximum S_fold and falls again. We return the **stable branch**, the one connected to the
//! contact (small-gap) solution, between S = 0 and the fold. S_fold(V) is the rupture gap of a
//! volume-controlled bridge: no solution exists for S > S_fold.
//!
//! **Validity.** Filling angles below 90° − θ, a profile that stays a graph ρ(z) (cos ψ > 0, no
//! re-entrant nodoid) and meets sphere 2 below its equator (δ2 < 90°). Outside, typed errors
//! ([`BridgeError::OutOfDomain`], [`BridgeError::NoConvergence`]), never panics. Branches traced
//! from contact to the fold (`tests/bridge_laws.rs` `solver_domain_contact_angles_and_ratios`)
//! for θ = 0 … 40°, r = 0.5 … 1 (0.999, 0.9999 and 1 included) and V = 1e-5 … 0.1 R1³, except
//! r = 0.5 at V = 0.1 for θ ≥ 25°; r = 0.2 up to V = 1e-3; at
//! θ = 5°, r = 1 from V = 1e-7 to 0.5 R1³, and at θ = 0 down to V = 1e-7. Not reached: δ2 ≥ 90°
//! (at θ = 5°: r = 0.5 at V ≳ 0.13, 0.6 at V ≳ 0.25, 0.7 at V ≳ 0.35).
//!
//! **Robustness (why some steps look defensive).** Three failure modes used to abort
//! valid bridges at larger θ and for near-equal spheres: a secant step of the continuation
//! corrector landing on a profile that cannot be shot (now halved back towards the last good
//! point); the fold maximiser probing the tangent line beyond where the normal meets the branch
//! (such points now count as "no bridge"); and the contact-suction bracket growing u into
//! profiles that turn back before sphere 2 (now bisected back towards the last shootable u).
use super::{check_gap, check_ratio, check_theta, check_volume, BridgeError};
use crate::math::roots::{brent_min, brent_root};
use crate::math::{atan2, cos, sin};
use std::f64::consts::{FRAC_PI_2, PI};

/// Integration and solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// RK4 steps per unit of the integration parameter τ (a whole profile spans τ ≈ 2–5).
    pub steps: u32,
    /// Pseudo-arclength step along the fixed-volume branch, in the scaled variables
    /// (δ1/δ1_contact, u/max(|u_contact|, 1)).
    pub continuation_step: f64,
    /// Re-shoot each solution with 2·`steps` and fail if S, V or F change by more than
    /// `convergence_tol` (relative to the quantity's scale).
    pub check_convergence: bool,
    pub convergence_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            steps: 64,
            continuation_step: 0.05,
            check_convergence: true,
            convergence_tol: 1e-7,
        }
    }
}

/// One shot: the profile from sphere 1 for given (u, δ1) and what it implies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shot {
    /// u = −ΔP (γ/R1).
    pub u: f64,
    /// Filling half-angles (rad), measured at each sphere centre from the centre line.
    pub delta1: f64,
    pub delta2: f64,
    /// Surface gap S (R1).
    pub gap: f64,
    /// Liquid volume (R1³).
    pub volume: f64,
    /// F* = F/(2πγR1) by the contact-line method on sphere 1 and on sphere 2.
    pub force_contact1: f64,
    pub force_contact2: f64,
    /// Neck radius and gorge force F*, when the profile has a neck (ψ = 0) between the spheres.
    pub neck_radius: Option<f64>,
    pub force_gorge: Option<f64>,
}

impl Shot {
    /// Largest relative disagreement between the force methods (the accuracy check).
    pub fn force_discrepancy(&self) -> f64 {
        let f = self.force_contact1;
        let mut d = (self.force_contact2 - f).abs();
        if let Some(g) = self.force_gorge {
            d = d.max((g - f).abs());
        }
        d / f.abs()
    }
}

/// Profile state: ρ, z, cos ψ, sin ψ, W = ∫ρ² dz.
#[derive(Debug, Clone, Copy)]
struct Y {
    rho: f64,
    z: f64,
    c: f64,
    s: f64,
    w: f64,
}

impl Y {
    #[inline]
    fn axpy(&self, a: f64, k: &Y) -> Y {
        Y {
            rho: self.rho + a * k.rho,
            z: self.z + a * k.z,
            c: self.c + a * k.c,
            s: self.s + a * k.s,
            w: self.w + a * k.w,
        }
    }
}

struct Ode {
    u: f64,
    inv_l2: f64,
}

impl Ode {
    #[inline]
    fn f(&self, y: &Y) -> Result<Y, BridgeError> {
        // cos ψ > 0 keeps the meridian a graph ρ(z); ρ > 0 keeps it off the axis.
        if !(y.rho > 0.0 && y.c > 0.0) {
            return Err(BridgeError::OutOfDomain(
                "meridian turns back (re-entrant) or reaches the axis",
            ));
        }
        let k = y.c / y.rho + self.u;
        let m = 1.0 / (k * k + self.inv_l2).sqrt(); // dσ/dτ
        Ok(Y {
            rho: y.s * m,
            z: y.c * m,
            c: -y.s * k * m,
            s: y.c * k * m,
            w: y.rho * y.rho * y.c * m,
        })
    }

    fn step(&self, y: &Y, h: f64) -> Result<Y, BridgeError> {
        let k1 = self.f(y)?;
        let k2 = self.f(&y.axpy(0.5 * h, &k1))?;
        let k3 = self.f(&y.axpy(0.5 * h, &k2))?;
        let k4 = self.f(&y.axpy(h, &k3))?;
        let b = h / 6.0;
        let mut o = Y {
            rho: y.rho + b * (k1.rho + 2.0 * k2.rho + 2.0 * k3.rho + k4.rho),
            z: y.z + b * (k1.z + 2.0 * k2.z + 2.0 * k3.z + k4.z),
            c: y.c + b * (k1.c + 2.0 * k2.c + 2.0 * k3.c + k4.c),
            s: y.s + b * (k1.s + 2.0 * k2.s + 2.0 * k3.s + k4.s),
            w: y.w + b * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w),
        };
        // (c, s) is a unit vector; RK4 keeps it only to O(h⁴), so put it back on the circle.
        let n = (o.c * o.c + o.s * o.s).sqrt();
        o.c /= n;
        o.s /= n;
        Ok(o)
    }

    /// The root of `g` inside the step [0, h] from `y0` (g(y0) < 0 ≤ g(step(y0, h))).
    fn refine(
        &self,
        y0: &Y,
        h: f64,
        g: &dyn Fn(&Y) -> f64,
        y1: &Y,
    ) -> Result<(f64, Y), BridgeError> {
        let g0 = g(y0);
        let g1 = g(y1);
        let tau = brent_root(
            |t| self.step(y0, t).map(|y| g(&y)),
            0.0,
            h,
            g0,
            g1,
            1e-15 * h,
            100,
        )?;
        Ok((tau, self.step(y0, tau)?))
    }
}

/// Spherical cap of radius `rad` beyond its contact plane at half-angle δ; 1 − cos δ is written
/// as 2 sin²(δ/2) to keep digits at small δ.
fn cap(rad: f64, delta: f64) -> f64 {
    let t = sin(0.5 * delta);
    let h = 2.0 * t * t;
    PI * rad * rad * rad * h * h * (3.0 - h) / 3.0
}

/// Shoots the profile for suction `u` (γ/R1) and filling angle `delta1` (rad) on sphere 1, between
/// spheres of radius 1 and `r`, contact angle `theta` (rad), with `steps` RK4 steps per unit τ.
pub fn shoot(u: f64, delta1: f64, r: f64, theta: f64, steps: u32) -> Result<Shot, BridgeError> {
    check_ratio(r)?;
    check_theta(theta)?;
    if !u.is_finite() {
        return Err(BridgeError::OutOfDomain("non-finite suction"));
    }
    if !(delta1 > 0.0 && delta1 + theta < FRAC_PI_2) {
        return Err(BridgeError::OutOfDomain(
            "filling angle outside (0, 90° - θ)",
        ));
    }
    let steps = steps.max(4);
    let rho1 = sin(delta1);
    let ode = Ode {
        u,
        inv_l2: 1.0 / (rho1 * rho1),
    };
    let (sth, cth) = (sin(theta), cos(theta));
    let h = 1.0 / steps as f64;
    // Contact function for sphere 2: ρ − r cos(θ + ψ); valid where sin(θ + ψ) ≥ 0 (δ2 ≤ 90°).
    let contact = |y: &Y| y.rho - r * (cth * y.c - sth * y.s);
    let valid = |y: &Y| sth * y.c + cth * y.s >= 0.0;
    let neck_fn = |y: &Y| y.s;
    let mut y = Y {
        rho: rho1,
        z: cos(delta1),
        c: sin(delta1 + theta),
        s: -cos(delta1 + theta),
        w: 0.0,
    };
    let mut neck: Option<(f64, f64)> = None; // (position in steps, ρn)
    let mut armed = false;
    let max_steps = 40 * steps;
    let mut end: Option<(f64, Y)> = None;
    // Position along τ in steps of h, and the current step: h, or a fraction of it where a full
    // step overshoots into cos ψ ≤ 0 (a steep contact at θ ≈ 0: ψ_end = 90° − θ − δ2).
    let (mut pos, mut hs) = (0.0, h);
    while pos < max_steps as f64 {
        let y1 = match ode.step(&y, hs) {
            Ok(y1) => y1,
            Err(_) if hs > h / 1024.0 => {
                hs *= 0.5;
                continue;
            }
            Err(e) => return Err(e),
        };
        if neck.is_none() && y.s < 0.0 && y1.s >= 0.0 {
            let (t, yn) = ode.refine(&y, hs, &neck_fn, &y1)?;
            neck = Some((pos + t / h, yn.rho));
        }
        if valid(&y1) {
            let g1 = contact(&y1);
            if armed && g1 >= 0.0 {
                let (t, ye) = ode.refine(&y, hs, &contact, &y1)?;
                end = Some((pos + t / h, ye));
                break;
            }
            armed = g1 < 0.0;
        }
        if cth * y1.c - sth * y1.s <= 0.0 {
            return Err(BridgeError::OutOfDomain(
                "profile does not meet sphere 2 at the contact angle",
            ));
        }
        y = y1;
        pos += hs / h;
        hs = (2.0 * hs).min(h);
    }
    let (t_end, e) = end.ok_or(BridgeError::OutOfDomain(
        "profile does not meet sphere 2 within the integration range",
    ))?;
    // A neck beyond the contact point is not part of this bridge.
    let neck = neck.filter(|(t, _)| *t <= t_end).map(|(_, rn)| rn);
    let psi_e = atan2(e.s, e.c);
    let delta2 = FRAC_PI_2 - theta - psi_e;
    let cd2 = sth * e.c + cth * e.s; // cos δ2 = sin(θ + ψ)
    let sd2 = cth * e.c - sth * e.s; // sin δ2 = cos(θ + ψ)
    let gap = e.z + r * cd2 - 1.0 - r;
    let volume = PI * e.w - cap(1.0, delta1) - cap(r, delta2);
    let f1 = rho1 * sin(delta1 + theta) + 0.5 * u * rho1 * rho1;
    let rs2 = r * sd2;
    let f2 = rs2 * e.c + 0.5 * u * rs2 * rs2; // sin(δ2 + θ) = cos ψ_end
    let fg = neck.map(|rn| rn + 0.5 * u * rn * rn);
    Ok(Shot {
        u,
        delta1,
        delta2,
        gap,
        volume,
        force_contact1: f1,
        force_contact2: f2,
        neck_radius: neck,
        force_gorge: fg,
    })
}

/// At fixed δ1, the suction with S = 0 on the high-suction side (S decreases with u there):
/// grow u until S < 0, or walk down from a u with S < 0 until S ≥ 0, then Brent. A suction
/// whose profile cannot be shot (it turns back before sphere 2, e.g. at large θ and u) is
/// bisected back towards the last one that could.
fn contact_suction(
    delta1: f64,
    r: f64,
    theta: f64,
    u_guess: f64,
    opts: &Options,
) -> Result<Shot, BridgeError> {
    let n = opts.steps;
    let mut pos: Option<(f64, f64)> = None; // (u, S ≥ 0)
    let mut neg: Option<(f64, f64)> = None; // (u, S < 0)
    let mut u = u_guess.max(1.0);
    let mut last_err = BridgeError::NoConvergence("contact suction: bracket");
    for _ in 0..300 {
        if let (Some((lo, s_lo)), Some((hi, s_hi))) = (pos, neg) {
            let u = brent_root(
                |u| shoot(u, delta1, r, theta, n).map(|s| s.gap),
                lo,
                hi,
                s_lo,
                s_hi,
                1e-15 * hi.abs().max(1.0),
                200,
            )?;
            return shoot(u, delta1, r, theta, n);
        }
        match shoot(u, delta1, r, theta, n) {
            Ok(sh) if sh.gap < 0.0 => {
                neg = Some((u, sh.gap));
                u -= (0.2 * u.abs()).max(0.05);
            }
            Ok(sh) => {
                pos = Some((u, sh.gap));
                u = 1.5 * u + 1.0;
            }
            Err(e) => {
                last_err = e;
                u = match (pos, neg) {
                    (Some((lo, _)), None) => 0.5 * (lo + u),
                    (None, Some((hi, _))) => 0.5 * (u + hi),
                    _ => return Err(last_err),
                };
            }
        }
        // Bisection towards a good point that stalls: no bracket here.
        if let (Some((lo, _)), None) = (pos, neg) {
            if u - lo <= 1e-12 * lo.abs().max(1.0) {
                break;
            }
        }
        if let (None, Some((hi, _))) = (pos, neg) {
            if hi - u <= 1e-12 * hi.abs().max(1.0) {
                break;
            }
        }
    }
    Err(match last_err {
        BridgeError::OutOfDomain(m) => BridgeError::OutOfDomain(m),
        _ => BridgeError::NoConvergence("contact suction: bracket"),
    })
}

/// The contact (S = 0) bridge of volume `v`: V grows with δ1 along S = 0, so a bracketed Brent in
/// δ1 over `contact_suction` (private: the contact bridge's suction at fixed δ1).
pub fn contact_solution(v: f64, r: f64, theta: f64, opts: &Options) -> Result<Shot, BridgeError> {
    check_volume(v)?;
    check_ratio(r)?;
    check_theta(theta)?;
    let dmax = FRAC_PI_2 - theta;
    // Small-volume guess: V ≈ (π/2) R* δ⁴ (toroidal, harmonic radius R*), ×1.3 from §10.2 data;
    // u δ² ≈ 1.7/R*.
    let rs = 2.0 * r / (1.0 + r);
    let mut d = (1.3 * crate::math::pow(2.0 * v / (PI * rs), 0.25)).min(0.8 * dmax);
    let mut u_last = 1.7 / (rs * d * d);
    let at = |d: f64, u_last: &mut f64| -> Result<Shot, BridgeError> {
        let sh = contact_suction(d, r, theta, *u_last, opts)?;
        *u_last = sh.u;
        Ok(sh)
    };
    // A guess too wide for a small sphere 2 cannot be shot: shrink it.
    let mut k = 0;
    let mut sa = loop {
        match at(d, &mut u_last) {
            Ok(s) => break s,
            Err(e) => {
                k += 1;
                if k > 40 {
                    return Err(e);
                }
                d *= 0.8;
                u_last = 1.7 / (rs * d * d);
            }
        }
    };
    let mut da = d;
    let mut k = 0;
    let (db, sb) = loop {
        k += 1;
        if k > 80 {
            return Err(BridgeError::NoConvergence(
                "contact solution: volume bracket",
            ));
        }
        d = if sa.volume < v {
            da + 0.3 * (dmax - da)
        } else {
            0.7 * da
        };
        // Where the wider filling angle cannot be shot, move back towards the last good one.
        let mut j = 0;
        let sb = loop {
            let mut u_try = u_last;
            match at(d, &mut u_try) {
                Ok(s) => {
                    u_last = u_try;
                    break s;
                }
                Err(e) => {
                    j += 1;
                    if j > 40 {
                        return Err(e);
                    }
                    d = 0.5 * (da + d);
                }
            }
        };
        if (sb.volume < v) != (sa.volume < v) {
            break (d, sb);
        }
        da = d;
        sa = sb;
    };
    let dc = brent_root(
        |d| at(d, &mut u_last).map(|s| s.volume / v - 1.0),
        da,
        db,
        sa.volume / v - 1.0,
        sb.volume / v - 1.0,
        1e-15,
        200,
    )?;
    at(dc, &mut u_last)
}

/// The fixed-volume curve G(δ1, u) = V/v − 1 = 0 in scaled variables x = (δ1/sd, u/su).
struct Curve<'a> {
    v: f64,
    r: f64,
    theta: f64,
    sd: f64,
    su: f64,
    opts: &'a Options,
}

impl Curve<'_> {
    fn x_of(&self, sh: &Shot) -> (f64, f64) {
        (sh.delta1 / self.sd, sh.u / self.su)
    }
    fn eval(&self, x: (f64, f64)) -> Result<(f64, Shot), BridgeError> {
        let sh = shoot(
            x.1 * self.su,
            x.0 * self.sd,
            self.r,
            self.theta,
            self.opts.steps,
        )?;
        Ok((sh.volume / self.v - 1.0, sh))
    }
    /// ∇G by forward differences (G(x) = g0 given).
    fn grad(&self, x: (f64, f64), g0: f64) -> Result<(f64, f64), BridgeError> {
        const H: f64 = 1e-7;
        let (g1, _) = self.eval((x.0 + H, x.1))?;
        let (g2, _) = self.eval((x.0, x.1 + H))?;
        Ok(((g1 - g0) / H, (g2 - g0) / H))
    }
    /// Brings `xp` back onto G = 0 along the unit direction `n` (secant iteration; `dg` is the
    /// directional derivative of G along n, for the first step).
    fn correct(
        &self,
        xp: (f64, f64),
        n: (f64, f64),
        dg: f64,
    ) -> Result<((f64, f64), Shot), BridgeError> {
        let at = |q: f64| (xp.0 + q * n.0, xp.1 + q * n.1);
        let (mut q0, (mut g0, sh0)) = (0.0, self.eval(xp)?);
        if g0 == 0.0 {
            return Ok((xp, sh0));
        }
        let mut q1 = -g0 / dg;
        let mut fails = 0;
        for _ in 0..60 {
            // A secant step onto a profile that cannot be shot (it turns back, or misses
            // sphere 2) is halved back towards the last good point.
            let (g1, sh1) = match self.eval(at(q1)) {
                Ok(x) => x,
                Err(e) => {
                    fails += 1;
                    if fails > 20 {
                        return Err(e);
                    }
                    q1 = 0.5 * (q0 + q1);
                    continue;
                }
            };
            if g1.abs() <= 1e-14 || (q1 - q0).abs() <= 1e-15 {
                return Ok((at(q1), sh1));
            }
            if g1 == g0 {
                // Stalled at the rounding level of V (tiny bridges): accept a close point.
                if g1.abs() <= 1e-11 {
                    return Ok((at(q1), sh1));
                }
                break;
            }
            let q2 = q1 - g1 * (q1 - q0) / (g1 - g0);
            q0 = q1;
            g0 = g1;
            q1 = q2;
        }
        Err(BridgeError::NoConvergence("continuation corrector"))
    }
    /// The branch point on the chart line base + p·t (corrected along the normal of t).
    fn chart(&self, base: (f64, f64), t: (f64, f64), dg: f64, p: f64) -> Result<Shot, BridgeError> {
        let n = (-t.1, t.0);
        self.correct((base.0 + p * t.0, base.1 + p * t.1), n, dg)
            .map(|(_, sh)| sh)
    }
    /// Directional derivative of G along the normal of the unit vector t at x.
    fn normal_derivative(&self, x: (f64, f64), t: (f64, f64)) -> Result<f64, BridgeError> {
        let (g0, _) = self.eval(x)?;
        let gr = self.grad(x, g0)?;
        let d = -t.1 * gr.0 + t.0 * gr.1;
        if d == 0.0 || !d.is_finite() {
            return Err(BridgeError::NoConvergence("degenerate chart"));
        }
        Ok(d)
    }
}

/// The fold (rupture point) of the fixed-volume branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fold {
    /// Largest gap with a solution: the rupture gap of a volume-controlled bridge (R1).
    pub gap: f64,
    /// The bridge at the fold.
    pub shot: Shot,
}

/// The stable branch at fixed volume, from contact to fold.
#[derive(Debug, Clone, PartialEq)]
pub struct StableBranch {
    pub volume: f64,
    pub ratio: f64,
    pub theta: f64,
    /// The S = 0 solution.
    pub contact: Shot,
    pub fold: Fold,
    /// Continuation points with strictly increasing S: `contact` first, the fold last.
    pub points: Vec<Shot>,
    sd: f64,
    su: f64,
}

/// Follows the fixed-volume branch from contact to the fold (pseudo-arclength continuation).
pub fn stable_branch(
    v: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<StableBranch, BridgeError> {
    let contact = contact_solution(v, r, theta, opts)?;
    let sd = contact.delta1;
    let su = contact.u.abs().max(1.0);
    let cv = Curve {
        v,
        r,
        theta,
        sd,
        su,
        opts,
    };
    let mut points = vec![contact];
    let mut x = cv.x_of(&contact);
    let mut t_prev: Option<(f64, f64)> = None;
    let step0 = opts.continuation_step;
    for _ in 0..2000 {
        let (g0, _) = cv.eval(x)?;
        let gr = cv.grad(x, g0)?;
        let nn = (gr.0 * gr.0 + gr.1 * gr.1).sqrt();
        if !(nn > 0.0 && nn.is_finite()) {
            return Err(BridgeError::NoConvergence("degenerate volume gradient"));
        }
        let n = (gr.0 / nn, gr.1 / nn);
        let mut t = (-n.1, n.0);
        let flip = match t_prev {
            Some(tp) => t.0 * tp.0 + t.1 * tp.1 < 0.0,
            // Opening the gap from contact reduces the filling angle.
            None => t.0 > 0.0,
        };
        if flip {
            t = (-t.0, -t.1);
        }
        let mut dl = step0;
        let mut next = None;
        for _ in 0..12 {
            match cv.correct((x.0 + dl * t.0, x.1 + dl * t.1), n, nn) {
                Ok(ok) => {
                    next = Some(ok);
                    break;
                }
                Err(_) => dl *= 0.5,
            }
        }
        let (xn, shn) = next.ok_or(BridgeError::NoConvergence("continuation step"))?;
        let last = *points.last().expect("non-empty");
        if shn.gap <= last.gap && points.len() > 1 {
            // Passed the fold: maximise S on the chart through the last point along t.
            let prev = points[points.len() - 2];
            let xp = cv.x_of(&prev);
            let back = ((x.0 - xp.0) * t.0 + (x.1 - xp.1) * t.1).abs();
            let fwd = (xn.0 - x.0) * t.0 + (xn.1 - x.1) * t.1;
            let dg = cv.normal_derivative(x, t)?;
            // Far along the tangent the normal line can miss the branch (no solution there):
            // such points count as lower than any bridge (−S ≤ 1 for every gap < 1 R1).
            let (p, _) = brent_min(
                |p| Ok::<f64, BridgeError>(cv.chart(x, t, dg, p).map_or(1.0, |s| -s.gap)),
                -back,
                fwd,
                1e-10,
                200,
            )?;
            let shot = cv.chart(x, t, dg, p)?;
            // The fold cannot be below a point already on the branch; if the chart maximum is
            // (by rounding) lower than `last`, `last` is the fold.
            let fold_shot = if shot.gap >= last.gap { shot } else { last };
            if fold_shot.gap <= prev.gap {
                return Err(BridgeError::NoConvergence("fold refinement"));
            }
            if fold_shot != last {
                if shot.gap > last.gap && p < 0.0 {
                    // The maximum lies before `last`: drop `last`, keep S increasing.
                    points.pop();
                }
                points.push(fold_shot);
            }
            return Ok(StableBranch {
                volume: v,
                ratio: r,
                theta,
                contact,
                fold: Fold {
                    gap: fold_shot.gap,
                    shot: fold_shot,
                },
                points,
                sd,
                su,
            });
        }
        if shn.gap <= last.gap {
            return Err(BridgeError::NoConvergence(
                "gap does not open from the contact solution",
            ));
        }
        points.push(shn);
        x = xn;
        t_prev = Some(t);
    }
    Err(BridgeError::NoConvergence(
        "continuation did not reach the fold",
    ))
}

/// Rupture gap (the fold) of a bridge of volume `v` between spheres 1 and r, contact angle θ.
pub fn rupture_gap(v: f64, r: f64, theta: f64, opts: &Options) -> Result<Fold, BridgeError> {
    stable_branch(v, r, theta, opts).map(|b| b.fold)
}

/// A solved bridge on the stable branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bridge {
    /// ΔP = P_liquid − P_gas (γ/R1); negative for suction.
    pub pressure: f64,
    /// Filling half-angles δ1 (sphere 1, R1 = 1) and δ2 (sphere 2, radius r), rad.
    pub delta1: f64,
    pub delta2: f64,
    /// Attractive force magnitude F = 2πγR1·F* (γR1), contact-line method on sphere 1.
    pub force: f64,
    /// The same by the gorge method (None if the profile has no neck between the spheres).
    pub force_gorge: Option<f64>,
    /// Relative disagreement between the force methods (gorge, both contact lines).
    pub force_discrepancy: f64,
    /// Relative change of S, V, F when the solution is re-shot with twice the steps
    /// (0 if the check is off).
    pub integration_error: f64,
    /// The underlying shot (gap and volume as recovered from the profile).
    pub shot: Shot,
}

fn to_bridge(sh: Shot) -> Bridge {
    Bridge {
        pressure: -sh.u,
        delta1: sh.delta1,
        delta2: sh.delta2,
        force: 2.0 * PI * sh.force_contact1,
        force_gorge: sh.force_gorge.map(|g| 2.0 * PI * g),
        force_discrepancy: sh.force_discrepancy(),
        integration_error: 0.0,
        shot: sh,
    }
}

/// Solves the bridge of volume `v` at surface gap `s` between spheres of radius 1 and `r` ≤ 1
/// with contact angle `theta` (rad). `Ok(None)` when S is beyond the fold (no bridge exists).
pub fn solve(
    v: f64,
    s: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<Option<Bridge>, BridgeError> {
    check_gap(s)?;
    let branch = stable_branch(v, r, theta, opts)?;
    solve_on_branch(s, &branch, opts)
}

/// The stable-branch shot at gap `s` (None beyond the fold), on a traced branch.
pub fn shot_on_branch(
    s: f64,
    branch: &StableBranch,
    opts: &Options,
) -> Result<Option<Shot>, BridgeError> {
    check_gap(s)?;
    let pts = &branch.points;
    if s > branch.fold.gap {
        return Ok(None);
    }
    if s == 0.0 {
        return Ok(Some(branch.contact));
    }
    // First segment [k, k+1] with S_k ≤ s ≤ S_{k+1} (S strictly increases along `points`).
    let k = pts.partition_point(|p| p.gap < s);
    if k == 0 {
        // s lies within rounding of the contact solution's own (≈ 0) gap.
        return Ok(Some(branch.contact));
    }
    if k >= pts.len() || pts[k].gap == s {
        return Ok(Some(pts[k.min(pts.len() - 1)]));
    }
    let (a, b) = (pts[k - 1], pts[k]);
    let cv = Curve {
        v: branch.volume,
        r: branch.ratio,
        theta: branch.theta,
        sd: branch.sd,
        su: branch.su,
        opts,
    };
    let (xa, xb) = (cv.x_of(&a), cv.x_of(&b));
    let len = ((xb.0 - xa.0) * (xb.0 - xa.0) + (xb.1 - xa.1) * (xb.1 - xa.1)).sqrt();
    let t = ((xb.0 - xa.0) / len, (xb.1 - xa.1) / len);
    let dg = cv.normal_derivative(xa, t)?;
    let p = brent_root(
        |p| cv.chart(xa, t, dg, p).map(|sh| sh.gap - s),
        0.0,
        len,
        a.gap - s,
        b.gap - s,
        1e-14,
        200,
    )?;
    cv.chart(xa, t, dg, p).map(Some)
}

/// As [`solve`], on a traced branch (tables reuse it), with the step-doubling check.
pub fn solve_on_branch(
    s: f64,
    branch: &StableBranch,
    opts: &Options,
) -> Result<Option<Bridge>, BridgeError> {
    let Some(sh) = shot_on_branch(s, branch, opts)? else {
        return Ok(None);
    };
    let mut b = to_bridge(sh);
    if opts.check_convergence {
        let fine = shoot(sh.u, sh.delta1, branch.ratio, branch.theta, 2 * opts.steps)?;
        let e = ((fine.gap - sh.gap).abs() / crate::math::cbrt(sh.volume))
            .max((fine.volume - sh.volume).abs() / sh.volume)
            .max((fine.force_contact2 - sh.force_contact2).abs() / sh.force_contact1);
        if e > opts.convergence_tol {
            return Err(BridgeError::NoConvergence("RK4 step-doubling check failed"));
        }
        b.integration_error = e;
    }
    Ok(Some(b))
}
