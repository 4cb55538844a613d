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
//! ψ1 = δ1 + θ − π/2, to a point where the profile meets sphere 2 at contact angle θ: a zero of
//! the contact function g = ρ − r cos(θ + ψ), with δ2 = π/2 − θ − ψ (which zero: "Charts"
//! below; past sphere 2's equator, δ2 > 90°, the meridian meets it still descending, ψ < −θ).
//! Then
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
//! fixed step in the parameter τ, dτ = √(κ² + 1/ρ₀²) dσ (ρ₀ = sin δ1, the radius of the contact
//! line shot from), which spreads the steps over both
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
//! **Charts (where the source is silent).** A shot maps two parameters to a bridge, and no one
//! such map covers every branch. The zeros of g along a profile come in pairs (g falls through
//! 0, then rises through it) that merge and vanish where g only touches 0; there the map folds,
//! and a branch that reaches the fold goes on along the other zero of the pair. So picking "the
//! first valid zero" does not settle which contact is the bridge: near a fold both zeros of a
//! pair are bridges (the same u and δ1, other S and V), and the physical one is the zero the
//! traced branch is connected to. This is what bounded the original solver, which shot from
//! sphere 1 and took the first rising zero where δ2 ≤ 90° (after g < 0 there): as V grows, its
//! contact on sphere 2 merges with the falling zero before it at δ2 ≈ 85–90°, and the contact
//! bridges of larger volume sit on that falling zero, past the equator. The solver therefore
//! keeps an atlas of four charts ([`Chart::ALL`]): shot from sphere 1, parameters (u, δ1), or from
//! sphere 2, parameters (u, δ2) with δ2 up to 180° − θ; ending at the first rising zero (where
//! the far filling angle is ≤ 90°, after g < 0 there) or at the first falling zero. A
//! continuation step that cannot be taken in its chart continues from the same bridge in the first
//! other chart that shoots it again (both filling angles within 1e-7 rad); each branch point
//! records its chart ([`StableBranch::charts`]). A contact bridge the original chart cannot reach
//! directly is found by following the contact bridges (S = 0) up in volume, through the charts,
//! from one 10–1000× smaller that it can. Where the original chart succeeds, nothing else runs.
//!
//! **Branch choice (the source does not say).** At fixed V, S rises from 0 along the branch to a
//! maximum S_fold and falls again. We return the **stable branch**, the one connected to the
//! contact (small-gap) solution, between S = 0 and the fold. S_fold(V) is the rupture gap of a
//! volume-controlled bridge: no solution exists for S > S_fold.
//!
//! **Validity.** A profile that stays a graph ρ(z) up to the far contact (cos ψ > 0, no
//! re-entrant nodoid), with a filling angle on the sphere it is shot from below 90° − θ on
//! sphere 1 or 180° − θ on sphere 2. Outside, typed errors ([`BridgeError::OutOfDomain`],
//! [`BridgeError::NoConvergence`]), never panics. Branches traced from contact to the fold
//! (`tests/bridge_laws.rs` `solver_domain_contact_angles_and_ratios`) for θ = 0 … 40°,
//! r = 0.2 … 1 (0.999, 0.9999 and 1 included) and V = 1e-5 … 0.1 R1³; at θ = 5° for
//! r = 0.5 … 0.7 up to V = 0.5 and for r = 1 from V = 1e-7 to 0.5; at θ = 0 for r = 1 down to
//! V = 1e-7. Contacts past sphere 2's equator among them: r = 0.2 at V = 0.1 (δ2 = 102–110°)
//! and r = 0.5 at V = 0.5, θ = 5° (δ2 = 92°). Not reached: θ = 0 with r = 0.2 from V ≈ 0.36
//! (δ1 near 90° there; the shots turn back, cos ψ ≤ 0, before meeting sphere 2). Equal spheres
//! at θ ≳ 30°: before the symmetric branch's own fold its contact on sphere 2 becomes a double
//! zero of g, where a family with δ1 ≠ δ2 crosses it; the branch goes on along the original
//! chart's zero onto that family, on which S falls, so the rupture gap returned is the crossing
//! (at θ = 40° the symmetric branch's fold lies up to 1.2 % further).
//!
//! **Robustness (why some steps look defensive).** Three failure modes used to abort
//! valid bridges at larger θ and for near-equal spheres: a secant step of the continuation
//! corrector landing on a profile that cannot be shot (now halved back towards the last good
//! point); the fold maximiser probing the tangent line beyond where the normal meets the branch
//! (such points now count as "no bridge"); and the contact-suction bracket growing u into
//! profiles that turn back before sphere 2 (now bisected back towards the last shootable u).
//! Outside the original chart, continuation steps adapt (from twice the last accepted length)
//! and a step that had to shrink below 1/64 of nominal first tries another chart: a chart is
//! left near its fold rather than at it.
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

/// Which sphere a profile is shot from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// Sphere 1 (R1 = 1): the chart's parameters are (u, δ1).
    Sphere1,
    /// Sphere 2 (radius r): the chart's parameters are (u, δ2); δ2 may pass 90°.
    Sphere2,
}

/// Which zero of the contact function g = ρ − R cos(θ + ψ) of the far sphere (radius R) ends
/// the profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    /// The first rising zero (g from − to +) where the far sphere's filling angle is ≤ 90°.
    Rising,
    /// The first falling zero (g from + to −), at any filling angle below 180°.
    Falling,
}

/// A chart of the bridge solutions: the parameters a profile is shot from and which contact
/// ends it. No one chart covers every branch (module docs, "Charts").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chart {
    pub start: Start,
    pub root: Root,
}

impl Chart {
    /// The original chart: from sphere 1, ending at the first rising zero.
    pub const SPHERE1: Chart = Chart {
        start: Start::Sphere1,
        root: Root::Rising,
    };
    /// Every chart, in the order they are tried.
    pub const ALL: [Chart; 4] = [
        Chart::SPHERE1,
        Chart {
            start: Start::Sphere2,
            root: Root::Rising,
        },
        Chart {
            start: Start::Sphere1,
            root: Root::Falling,
        },
        Chart {
            start: Start::Sphere2,
            root: Root::Falling,
        },
    ];
    /// The filling angle this chart shoots from.
    fn delta(self, sh: &Shot) -> f64 {
        match self.start {
            Start::Sphere1 => sh.delta1,
            Start::Sphere2 => sh.delta2,
        }
    }
    /// Charts worth trying between spheres 1 and r (from sphere 2 is the mirror image of from
    /// sphere 1 for equal spheres).
    fn usable(self, r: f64) -> bool {
        r < 1.0 || self.start == Start::Sphere1
    }
}

/// Shoots the profile for suction `u` (γ/R1) and filling angle `delta1` (rad) on sphere 1, between
/// spheres of radius 1 and `r`, contact angle `theta` (rad), with `steps` RK4 steps per unit τ.
pub fn shoot(u: f64, delta1: f64, r: f64, theta: f64, steps: u32) -> Result<Shot, BridgeError> {
    shoot_in(Chart::SPHERE1, u, delta1, r, theta, steps)
}

/// As [`shoot`], from the contact line of the sphere `chart` names, at filling angle `delta` on
/// it. From sphere 2 the filling angle may pass its equator: 0 < δ2 < 180° − θ.
pub fn shoot_in(
    chart: Chart,
    u: f64,
    delta: f64,
    r: f64,
    theta: f64,
    steps: u32,
) -> Result<Shot, BridgeError> {
    check_ratio(r)?;
    check_theta(theta)?;
    if !u.is_finite() {
        return Err(BridgeError::OutOfDomain("non-finite suction"));
    }
    // Start sphere (radius ra, centred at z = 0) and target sphere (radius rb).
    let (ra, rb) = match chart.start {
        Start::Sphere1 => {
            if !(delta > 0.0 && delta + theta < FRAC_PI_2) {
                return Err(BridgeError::OutOfDomain(
                    "filling angle outside (0, 90° - θ)",
                ));
            }
            (1.0, r)
        }
        Start::Sphere2 => {
            // ψ at the start must stay below 90° (a graph ρ(z)).
            if !(delta > 0.0 && delta + theta < PI) {
                return Err(BridgeError::OutOfDomain(
                    "filling angle on sphere 2 outside (0, 180° - θ)",
                ));
            }
            (r, 1.0)
        }
    };
    let steps = steps.max(4);
    let rho1 = ra * sin(delta);
    let ode = Ode {
        u,
        inv_l2: 1.0 / (rho1 * rho1),
    };
    let (sth, cth) = (sin(theta), cos(theta));
    let h = 1.0 / steps as f64;
    // Contact function for the target sphere: ρ − rb cos(θ + ψ); valid where sin(θ + ψ) ≥ 0
    // (filling angle there ≤ 90°).
    let contact = |y: &Y| y.rho - rb * (cth * y.c - sth * y.s);
    let valid = |y: &Y| sth * y.c + cth * y.s >= 0.0;
    let neck_fn = |y: &Y| y.s;
    let mut y = Y {
        rho: rho1,
        z: ra * cos(delta),
        c: sin(delta + theta),
        s: -cos(delta + theta),
        w: 0.0,
    };
    let mut neck: Option<(f64, f64)> = None; // (position in steps, ρn)
    let mut armed = false;
    let max_steps = 40 * steps;
    let mut end: Option<(f64, Y)> = None;
    // Position along τ in steps of h, and the current step: h, or a fraction of it where a full
    // step overshoots into cos ψ ≤ 0 (a steep contact at θ ≈ 0: ψ_end = 90° − θ − δ_far).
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
        match chart.root {
            Root::Rising => {
                if valid(&y1) {
                    let g1 = contact(&y1);
                    if armed && g1 >= 0.0 {
                        let (t, ye) = ode.refine(&y, hs, &contact, &y1)?;
                        end = Some((pos + t / h, ye));
                        break;
                    }
                    armed = g1 < 0.0;
                }
            }
            Root::Falling => {
                if contact(&y) > 0.0 && contact(&y1) <= 0.0 {
                    let (t, ye) = ode.refine(&y, hs, &|q: &Y| -contact(q), &y1)?;
                    end = Some((pos + t / h, ye));
                    break;
                }
            }
        }
        if cth * y1.c - sth * y1.s <= 0.0 {
            return Err(BridgeError::OutOfDomain(
                "profile does not meet the other sphere at the contact angle",
            ));
        }
        y = y1;
        pos += hs / h;
        hs = (2.0 * hs).min(h);
    }
    let (t_end, e) = end.ok_or(BridgeError::OutOfDomain(
        "profile does not meet the other sphere within the integration range",
    ))?;
    // A neck beyond the contact point is not part of this bridge.
    let neck = neck.filter(|(t, _)| *t <= t_end).map(|(_, rn)| rn);
    let psi_e = atan2(e.s, e.c);
    let delta_b = FRAC_PI_2 - theta - psi_e;
    let cdb = sth * e.c + cth * e.s; // cos δb = sin(θ + ψ)
    let sdb = cth * e.c - sth * e.s; // sin δb = cos(θ + ψ)
    let gap = e.z + rb * cdb - ra - rb;
    let volume = PI * e.w - cap(ra, delta) - cap(rb, delta_b);
    let fa = rho1 * sin(delta + theta) + 0.5 * u * rho1 * rho1;
    let rsb = rb * sdb;
    let fb = rsb * e.c + 0.5 * u * rsb * rsb; // sin(δb + θ) = cos ψ_end
    let fg = neck.map(|rn| rn + 0.5 * u * rn * rn);
    let (delta1, delta2, f1, f2) = match chart.start {
        Start::Sphere1 => (delta, delta_b, fa, fb),
        Start::Sphere2 => (delta_b, delta, fb, fa),
    };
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

/// The contact (S = 0) bridge of volume `v`, in the first chart that reaches it: found directly
/// in [`Chart::SPHERE1`] where it can be, else by following the contact bridges up in volume.
pub fn contact_solution(v: f64, r: f64, theta: f64, opts: &Options) -> Result<Shot, BridgeError> {
    contact_in_chart(v, r, theta, opts).map(|(sh, _)| sh)
}

/// [`contact_solution`] and the chart it was solved in.
fn contact_in_chart(
    v: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<(Shot, Chart), BridgeError> {
    check_volume(v)?;
    check_ratio(r)?;
    check_theta(theta)?;
    match direct_contact(v, r, theta, opts) {
        Ok(sh) => Ok((sh, Chart::SPHERE1)),
        Err(e @ (BridgeError::OutOfDomain(_) | BridgeError::NoConvergence(_))) => {
            contact_by_continuation(v, r, theta, opts).map_err(|e2| match e2 {
                BridgeError::OutOfDomain(_) => e2,
                _ => e,
            })
        }
        Err(e) => Err(e),
    }
}

/// The contact bridge of volume `v` in [`Chart::SPHERE1`]: V grows with δ1 along S = 0, so a
/// bracketed Brent in δ1 over `contact_suction` (the contact bridge's suction at fixed δ1).
fn direct_contact(v: f64, r: f64, theta: f64, opts: &Options) -> Result<Shot, BridgeError> {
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

/// What a [`Curve`] holds fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fixed {
    /// The volume: G = V/v − 1 (the branch from contact to the fold).
    Volume,
    /// Contact: G = S/v^⅓ (the contact bridges of growing volume).
    Contact,
}

/// The curve G(δ, u) = 0 of bridges at fixed volume (or at contact) in one chart, in scaled
/// variables x = (δ/sd, u/su), δ the chart's filling angle.
#[derive(Clone, Copy)]
struct Curve<'a> {
    chart: Chart,
    fixed: Fixed,
    v: f64,
    r: f64,
    theta: f64,
    sd: f64,
    su: f64,
    opts: &'a Options,
}

/// Chart changes allowed along one walk (see [`Walk::step`] for when it changes chart).
const MAX_CHART_SWITCHES: u32 = 8;

impl<'a> Curve<'a> {
    /// The same curve in `chart` (scaled by the contact bridge's filling angle there).
    fn in_chart(&self, chart: Chart, contact: &Shot) -> Curve<'a> {
        Curve {
            chart,
            sd: chart.delta(contact),
            ..*self
        }
    }
    /// `sh`'s point in this chart, if shooting from there finds the same bridge (filling
    /// angles within 1e-7 rad).
    fn reshoot(&self, sh: &Shot) -> Option<(f64, f64)> {
        let x = self.x_of(sh);
        let (_, o) = self.eval(x).ok()?;
        ((o.delta1 - sh.delta1).abs() <= 1e-7 && (o.delta2 - sh.delta2).abs() <= 1e-7).then_some(x)
    }
    fn x_of(&self, sh: &Shot) -> (f64, f64) {
        (self.chart.delta(sh) / self.sd, sh.u / self.su)
    }
    fn eval(&self, x: (f64, f64)) -> Result<(f64, Shot), BridgeError> {
        let sh = shoot_in(
            self.chart,
            x.1 * self.su,
            x.0 * self.sd,
            self.r,
            self.theta,
            self.opts.steps,
        )?;
        let g = match self.fixed {
            Fixed::Volume => sh.volume / self.v - 1.0,
            Fixed::Contact => sh.gap / crate::math::cbrt(self.v),
        };
        Ok((g, sh))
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
                // Stalled at the rounding level of G (tiny bridges): accept a close point.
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
    /// The point of the curve, corrected along the normal of the chord from `xa` to `xb`, where
    /// `q` of its bridge vanishes (`qab`: q at the two ends, of opposite signs): Brent's root
    /// along the chord to `xtol`.
    fn crossing(
        &self,
        xa: (f64, f64),
        xb: (f64, f64),
        q: impl Fn(&Shot) -> f64,
        qab: (f64, f64),
        xtol: f64,
    ) -> Result<Shot, BridgeError> {
        let len = ((xb.0 - xa.0) * (xb.0 - xa.0) + (xb.1 - xa.1) * (xb.1 - xa.1)).sqrt();
        let t = ((xb.0 - xa.0) / len, (xb.1 - xa.1) / len);
        let dg = self.normal_derivative(xa, t)?;
        let p = brent_root(
            |p| self.chart(xa, t, dg, p).map(|sh| q(&sh)),
            0.0,
            len,
            qab.0,
            qab.1,
            xtol,
            200,
        )?;
        self.chart(xa, t, dg, p)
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
    /// The chart each point was solved in (`charts[k]` for `points[k]`, and for the segment
    /// that ends there).
    charts: Vec<Chart>,
    su: f64,
}

impl StableBranch {
    /// The chart each of `points` was solved in.
    pub fn charts(&self) -> &[Chart] {
        &self.charts
    }
}

/// Follows the fixed-volume branch from contact to the fold (pseudo-arclength continuation).
pub fn stable_branch(
    v: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<StableBranch, BridgeError> {
    let (contact, chart) = contact_in_chart(v, r, theta, opts)?;
    branch_from(contact, chart, v, r, theta, opts)
}

/// One step of a [`Walk`]: the unit tangent it took, and the point it reached with its bridge.
struct Step {
    t: (f64, f64),
    x: (f64, f64),
    shot: Shot,
}

/// Pseudo-arclength steps along a [`Curve`], which change chart where a step cannot be taken
/// in the current one.
struct Walk<'a> {
    cv: Curve<'a>,
    /// The current point (the last one accepted) in `cv`'s chart.
    x: (f64, f64),
    /// The tangent of the last step, orienting the next one.
    t_prev: Option<(f64, f64)>,
    /// The first step increases the filling angle (else decreases it).
    grow: bool,
    /// Steps start from twice the last one that worked (else from the nominal length), and a
    /// step that had to shrink below 1/64 of nominal first tries another chart.
    adaptive: bool,
    dl: f64,
    switches: u32,
    /// The bridge that scales the filling angle of every chart (`Curve::sd`).
    reference: Shot,
}

impl<'a> Walk<'a> {
    fn new(cv: Curve<'a>, start: &Shot, grow: bool, adaptive: bool) -> Self {
        Walk {
            x: cv.x_of(start),
            cv,
            t_prev: None,
            grow,
            adaptive,
            dl: cv.opts.continuation_step,
            switches: 0,
            reference: *start,
        }
    }

    /// The next point from `last` (at `self.x`; `prev` the point before it): the tangent the
    /// step took, and the point (`accept` moves there). Where no step of any length down to
    /// 1/2048 of the nominal one can be corrected onto the curve (or, when adaptive, only one
    /// below 1/64 of it), the walk continues from `last` in the first other chart that shoots the
    /// same bridge (filling angles within 1e-7 rad): near a fold of one chart (its contact
    /// becomes a double zero of g) another chart is regular.
    fn step(&mut self, last: &Shot, prev: Option<&Shot>, r: f64) -> Result<Step, BridgeError> {
        let step0 = self.cv.opts.continuation_step;
        loop {
            match self.try_step()? {
                Some((dl, next)) if !self.adaptive || dl >= step0 / 64.0 => {
                    self.dl = dl;
                    return Ok(next);
                }
                Some((dl, next)) => {
                    if !self.switch(last, prev, r) {
                        self.dl = dl;
                        return Ok(next);
                    }
                }
                None => {
                    if !self.switch(last, prev, r) {
                        return Err(BridgeError::NoConvergence("continuation step"));
                    }
                }
            }
        }
    }

    /// Moves the walk to the first other chart that shoots `last` again; false if none does
    /// (or the walk has changed chart too often).
    fn switch(&mut self, last: &Shot, prev: Option<&Shot>, r: f64) -> bool {
        if self.switches >= MAX_CHART_SWITCHES {
            return false;
        }
        let cv = self.cv;
        let other = Chart::ALL
            .into_iter()
            .filter(|c| *c != cv.chart && c.usable(r))
            .map(|c| cv.in_chart(c, &self.reference))
            .find_map(|o| o.reshoot(last).map(|xo| (o, xo)));
        let Some((other, xo)) = other else {
            return false;
        };
        // Orient the first step in the new chart along the last secant.
        self.t_prev = prev.map(|p| {
            let a = other.x_of(p);
            let l = ((xo.0 - a.0) * (xo.0 - a.0) + (xo.1 - a.1) * (xo.1 - a.1)).sqrt();
            ((xo.0 - a.0) / l, (xo.1 - a.1) / l)
        });
        self.cv = other;
        self.x = xo;
        self.switches += 1;
        self.adaptive = true;
        self.dl = cv.opts.continuation_step;
        true
    }

    /// A step in the current chart from `self.x` and the length it took (None where none can
    /// be taken: no point, or no gradient, that can be shot there).
    fn try_step(&self) -> Result<Option<(f64, Step)>, BridgeError> {
        let (cv, x) = (self.cv, self.x);
        let Ok((g0, _)) = cv.eval(x) else {
            return Ok(None);
        };
        let Ok(gr) = cv.grad(x, g0) else {
            return Ok(None);
        };
        let nn = (gr.0 * gr.0 + gr.1 * gr.1).sqrt();
        if !(nn > 0.0 && nn.is_finite()) {
            return Err(BridgeError::NoConvergence("degenerate volume gradient"));
        }
        let n = (gr.0 / nn, gr.1 / nn);
        let mut t = (-n.1, n.0);
        let flip = match self.t_prev {
            Some(tp) => t.0 * tp.0 + t.1 * tp.1 < 0.0,
            None if self.grow => t.0 < 0.0,
            None => t.0 > 0.0,
        };
        if flip {
            t = (-t.0, -t.1);
        }
        let step0 = cv.opts.continuation_step;
        let mut dl = if self.adaptive {
            (2.0 * self.dl).min(step0)
        } else {
            step0
        };
        for _ in 0..12 {
            match cv.correct((x.0 + dl * t.0, x.1 + dl * t.1), n, nn) {
                Ok((x, shot)) => return Ok(Some((dl, Step { t, x, shot }))),
                Err(_) => dl *= 0.5,
            }
        }
        Ok(None)
    }

    fn accept(&mut self, t: (f64, f64), xn: (f64, f64)) {
        self.x = xn;
        self.t_prev = Some(t);
    }
}

/// The contact bridge of volume `v` where [`direct_contact`] fails (large bridges, whose
/// contact on sphere 2 passes into other charts): the contact bridge of a volume 10ᵏ times
/// smaller that it can solve, then the contact bridges of growing volume up to `v`.
fn contact_by_continuation(
    v: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<(Shot, Chart), BridgeError> {
    let mut v0 = v;
    let start = loop {
        v0 *= 0.1;
        if v0 < 1e-3 * v {
            return Err(BridgeError::NoConvergence("contact solution"));
        }
        if let Ok(sh) = direct_contact(v0, r, theta, opts) {
            break sh;
        }
    };
    let cv = Curve {
        chart: Chart::SPHERE1,
        fixed: Fixed::Contact,
        v,
        r,
        theta,
        sd: start.delta1,
        su: start.u.abs().max(1.0),
        opts,
    };
    let mut walk = Walk::new(cv, &start, true, true);
    let (mut prev, mut last) = (None, start);
    for _ in 0..2000 {
        let Step {
            t,
            x: xn,
            shot: shn,
        } = walk.step(&last, prev.as_ref(), r)?;
        if shn.volume >= v {
            // V = v between `last` and `shn`.
            let cv = walk.cv;
            let sh = cv.crossing(
                walk.x,
                xn,
                |sh| sh.volume / v - 1.0,
                (last.volume / v - 1.0, shn.volume / v - 1.0),
                1e-15,
            )?;
            return Ok((sh, cv.chart));
        }
        if shn.volume <= last.volume {
            return Err(BridgeError::OutOfDomain(
                "volume above the largest contact bridge (the contact bridges' volume peaks)",
            ));
        }
        walk.accept(t, xn);
        prev = Some(last);
        last = shn;
    }
    Err(BridgeError::NoConvergence("contact solution: continuation"))
}

/// The branch at fixed volume `v` from the contact bridge `contact` (solved in `chart`).
fn branch_from(
    contact: Shot,
    chart: Chart,
    v: f64,
    r: f64,
    theta: f64,
    opts: &Options,
) -> Result<StableBranch, BridgeError> {
    let su = contact.u.abs().max(1.0);
    let cv = Curve {
        chart,
        fixed: Fixed::Volume,
        v,
        r,
        theta,
        sd: chart.delta(&contact),
        su,
        opts,
    };
    let mut walk = Walk::new(cv, &contact, false, chart != Chart::SPHERE1);
    let mut points = vec![contact];
    let mut charts = vec![chart];
    for _ in 0..2000 {
        let last = *points.last().expect("non-empty");
        let prev = (points.len() > 1).then(|| points[points.len() - 2]);
        let Step {
            t,
            x: xn,
            shot: shn,
        } = walk.step(&last, prev.as_ref(), r)?;
        let (cv, x) = (walk.cv, walk.x);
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
                    charts.pop();
                }
                points.push(fold_shot);
                charts.push(cv.chart);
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
                charts,
                su,
            });
        }
        if shn.gap <= last.gap {
            return Err(BridgeError::NoConvergence(
                "gap does not open from the contact solution",
            ));
        }
        points.push(shn);
        charts.push(cv.chart);
        walk.accept(t, xn);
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
    Ok(locate(s, branch, opts)?.map(|(sh, _)| sh))
}

/// [`shot_on_branch`] with the chart the shot was solved in.
fn locate(
    s: f64,
    branch: &StableBranch,
    opts: &Options,
) -> Result<Option<(Shot, Chart)>, BridgeError> {
    check_gap(s)?;
    let pts = &branch.points;
    let charts = &branch.charts;
    if s > branch.fold.gap {
        return Ok(None);
    }
    if s == 0.0 {
        return Ok(Some((branch.contact, charts[0])));
    }
    // First segment [k, k+1] with S_k ≤ s ≤ S_{k+1} (S strictly increases along `points`).
    let k = pts.partition_point(|p| p.gap < s);
    if k == 0 {
        // s lies within rounding of the contact solution's own (≈ 0) gap.
        return Ok(Some((branch.contact, charts[0])));
    }
    if k >= pts.len() || pts[k].gap == s {
        let k = k.min(pts.len() - 1);
        return Ok(Some((pts[k], charts[k])));
    }
    let (a, b) = (pts[k - 1], pts[k]);
    // The segment was traced in the chart of its end point.
    let chart = charts[k];
    let cv = Curve {
        chart,
        fixed: Fixed::Volume,
        v: branch.volume,
        r: branch.ratio,
        theta: branch.theta,
        sd: chart.delta(&branch.contact),
        su: branch.su,
        opts,
    };
    let sh = cv.crossing(
        cv.x_of(&a),
        cv.x_of(&b),
        |sh| sh.gap - s,
        (a.gap - s, b.gap - s),
        1e-14,
    )?;
    Ok(Some((sh, chart)))
}

/// As [`solve`], on a traced branch (tables reuse it), with the step-doubling check.
pub fn solve_on_branch(
    s: f64,
    branch: &StableBranch,
    opts: &Options,
) -> Result<Option<Bridge>, BridgeError> {
    let Some((sh, chart)) = locate(s, branch, opts)? else {
        return Ok(None);
    };
    let mut b = to_bridge(sh);
    if opts.check_convergence {
        let fine = shoot_in(
            chart,
            sh.u,
            chart.delta(&sh),
            branch.ratio,
            branch.theta,
            2 * opts.steps,
        )?;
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
