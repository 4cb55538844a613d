//! The exact local solve of one sphere contact (contact_dynamics.md §4).
//!
//! For spheres the Delassus block is W = w_n I + (w_t − w_n)(I − n nᵀ): normal and tangential
//! problems decouple, so open / stick / slide has a closed form. Friction is true Coulomb with
//! the non-associated flow rule (no normal separation while sliding), not a cone projection.
//! Cohesion is the shifted-Signorini form: the repulsive part P̃_n = P_n + S ≥ 0 obeys the
//! Signorini law and sets the friction limit μ P̃_n.

use super::{Body, Row};

#[inline(always)]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Relative velocity of b with respect to a at the contact point:
/// u = v_b − v_a − (s_a + s_b) × n.
#[inline(always)]
pub fn relative_velocity(ba: &Body, bb: &Body, n: [f64; 3]) -> [f64; 3] {
    let s = [ba.s[0] + bb.s[0], ba.s[1] + bb.s[1], ba.s[2] + bb.s[2]];
    let w = cross(s, n);
    [
        bb.v[0] - ba.v[0] - w[0],
        bb.v[1] - ba.v[1] - w[1],
        bb.v[2] - ba.v[2] - w[2],
    ]
}

/// Applies impulse `dp` (on b; −dp on a) to both bodies.
#[inline(always)]
pub fn apply(ba: &mut Body, bb: &mut Body, n: [f64; 3], dp: [f64; 3]) {
    let t = cross(n, dp);
    for k in 0..3 {
        bb.v[k] += bb.im * dp[k];
        bb.s[k] -= bb.irot * t[k];
        ba.v[k] -= ba.im * dp[k];
        ba.s[k] -= ba.irot * t[k];
    }
}

/// New impulse for one contact given the current relative velocity `u` (which already
/// contains this contact's current impulse `row.p`).
///
/// `relax` = ω scales the unconstrained local step before the projection (projected SOR):
/// the result is admissible for every ω (P̃_n ≥ 0, |P_t| ≤ μ P̃_n), and ω = 1 is the exact
/// local solve. ω > 1 over-relaxes the slow, diffusive modes of a dense packing.
#[inline(always)]
pub fn solve(row: &Row, u: [f64; 3], relax: f64) -> [f64; 3] {
    let n = row.n;
    let p = row.p;
    let pn_old = dot(p, n);
    let pt_old = [
        p[0] - pn_old * n[0],
        p[1] - pn_old * n[1],
        p[2] - pn_old * n[2],
    ];
    let un = dot(u, n);
    // Repulsive part that makes u_n = −bias at the end of the step (with cohesion shift).
    let mut dn = -(un + row.bias) * row.inv_wn;
    if relax != 1.0 {
        dn *= relax;
    }
    let pn_tilde = pn_old + row.coh + dn;
    let ut = [un * n[0], un * n[1], un * n[2]];
    let mut ut = sub(u, ut);
    if relax != 1.0 {
        ut = [relax * ut[0], relax * ut[1], relax * ut[2]];
    }
    let stick = [
        pt_old[0] - ut[0] * row.inv_wt,
        pt_old[1] - ut[1] * row.inv_wt,
        pt_old[2] - ut[2] * row.inv_wt,
    ];
    match project(n, pn_tilde, stick, row.mu, row.coh) {
        Projected::Inside => {
            let pn = pn_tilde - row.coh;
            [
                pn * n[0] + stick[0],
                pn * n[1] + stick[1],
                pn * n[2] + stick[2],
            ]
        }
        Projected::Onto(p) => p,
    }
}

/// Where the Coulomb projection put an impulse: already admissible, or onto this value.
pub enum Projected {
    Inside,
    Onto([f64; 3]),
}

/// The Coulomb projection of an impulse with repulsive normal part `pn_tilde` (P̃_n = P_n + S,
/// cohesion budget S = `coh`) and tangential part `t` ⟂ n: open (−S n) when P̃_n ≤ 0; the
/// tangential part scaled down to |t| = μ P̃_n when it exceeds the cone (radial return, no
/// normal change: the non-associated law); else inside, i.e. (P̃_n − S) n + t unchanged.
/// Shared by the local solve and the Nesterov extrapolation.
#[inline(always)]
pub fn project(n: [f64; 3], pn_tilde: f64, t: [f64; 3], mu: f64, coh: f64) -> Projected {
    if pn_tilde <= 0.0 {
        return Projected::Onto([-coh * n[0], -coh * n[1], -coh * n[2]]);
    }
    let lim = mu * pn_tilde;
    let t2 = dot(t, t);
    if t2 <= lim * lim {
        return Projected::Inside;
    }
    let scale = lim / t2.sqrt();
    let pn = pn_tilde - coh;
    Projected::Onto([
        pn * n[0] + scale * t[0],
        pn * n[1] + scale * t[1],
        pn * n[2] + scale * t[2],
    ])
}
