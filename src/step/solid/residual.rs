//! The natural-map residual of a finished solve (contact_dynamics.md §6 (c)): how far the
//! impulses and the end-of-step velocities are from obeying the contact law, measured on the
//! result itself rather than on the sweep-to-sweep change the solver stops on.
//!
//! Per contact, with the cohesion-shifted impulse r̃ = P + S n (S = `coh`), the relative velocity
//! u of b against a at the contact, the De Saxcé modified velocity
//! ũ = (u_n + g₀/dt + μ |u_t|) n + u_t and ρ = 1/w_n (impulse per velocity, so both terms are
//! impulses):
//!
//!   F = r̃ − P_K(r̃ − ρ ũ),   K = {x : |x_t| ≤ μ x_n} (the Coulomb cone).
//!
//! F = 0 exactly when the contact obeys the law the local solve enforces: Signorini on
//! u_n + g₀/dt with P̃_n, and Coulomb friction with the non-associated flow rule (no separation
//! while sliding) — any ρ > 0 gives the same zeros. Reported like the solver's change norm:
//! Σ|F| / Σ|P| and max|F| / mean|P| over the loaded contacts (dimensionless). Computing it
//! costs about one sweep without updates, so the runner takes it only on steps that write a
//! row of `series.csv`; it never feeds the physics.

use super::local::{dot, relative_velocity};
use super::nlgs::norm;
use super::SolidWorkspace;

/// The natural-map residual of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NaturalResidual {
    /// Σ|F| / Σ|P| (0 without load).
    pub relative: f64,
    /// max|F| / mean|P| over contacts with P ≠ 0 (0 without load).
    pub max: f64,
}

/// Projection of x (normal part `xn` along n, tangential part `xt` ⟂ n) onto the Coulomb cone
/// of friction coefficient `mu`, as a world vector.
#[inline(always)]
pub fn project_cone(n: [f64; 3], xn: f64, xt: [f64; 3], mu: f64) -> [f64; 3] {
    let t = norm(xt);
    if t <= mu * xn {
        return [xn * n[0] + xt[0], xn * n[1] + xt[1], xn * n[2] + xt[2]];
    }
    if mu * t <= -xn {
        return [0.0; 3];
    }
    // Onto the cone's surface: normal part a = (x_n + μ|x_t|)/(1 + μ²), tangential μ a along x_t.
    let a = (xn + mu * t) / (1.0 + mu * mu);
    let s = if t > 0.0 { mu * a / t } else { 0.0 };
    [
        a * n[0] + s * xt[0],
        a * n[1] + s * xt[1],
        a * n[2] + s * xt[2],
    ]
}

/// F of one contact (see the module text) from its row and the current body velocities.
#[inline(always)]
pub fn contact_residual(r: &super::Row, ba: &super::Body, bb: &super::Body) -> [f64; 3] {
    let n = r.n;
    let u = relative_velocity(ba, bb, n);
    let un = dot(u, n);
    let ut = [u[0] - un * n[0], u[1] - un * n[1], u[2] - un * n[2]];
    let ut_norm = norm(ut);
    let pn = dot(r.p, n);
    let rt = [r.p[0] - pn * n[0], r.p[1] - pn * n[1], r.p[2] - pn * n[2]];
    let rn = pn + r.coh;
    let rho = r.inv_wn;
    let xn = rn - rho * (un + r.bias + r.mu * ut_norm);
    let xt = [
        rt[0] - rho * ut[0],
        rt[1] - rho * ut[1],
        rt[2] - rho * ut[2],
    ];
    let proj = project_cone(n, xn, xt, r.mu);
    [
        rn * n[0] + rt[0] - proj[0],
        rn * n[1] + rt[1] - proj[1],
        rn * n[2] + rt[2] - proj[2],
    ]
}

/// The residual of the workspace's last solve (its rows and body velocities), summed in row
/// order.
pub fn natural_residual(ws: &SolidWorkspace) -> NaturalResidual {
    let (mut sum_f, mut max_f, mut sum_p, mut loaded) = (0.0f64, 0.0f64, 0.0f64, 0u32);
    for r in &ws.rows {
        let f = contact_residual(r, &ws.bodies[r.a as usize], &ws.bodies[r.b as usize]);
        let fm = norm(f);
        let pm = norm(r.p);
        sum_f += fm;
        max_f = max_f.max(fm);
        sum_p += pm;
        loaded += u32::from(pm > 0.0);
    }
    if sum_p == 0.0 {
        return NaturalResidual::default();
    }
    NaturalResidual {
        relative: sum_f / sum_p,
        max: max_f / (sum_p / loaded as f64),
    }
}
