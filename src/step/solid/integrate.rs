//! Stage 4: positions from the end-of-step velocities (implicit Euler), walls, and the
//! contact impulses saved for the next step's warm start.

use super::SolidWorkspace;
use crate::math::{canon, canon3, Vec3};
use crate::world::{WallControl, World};

/// Per-step observables of the solid step (outputs read them; never saved).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolidStats {
    /// Contacts with a repulsive (or cohesion-held) impulse.
    pub closed: u32,
    /// Fraction of closed contacts at the Coulomb limit (frictionless contacts count as sliding).
    pub sliding_fraction: f64,
    /// Largest overlap after the step, measured on the new positions.
    pub max_penetration: f64,
    /// Normal reaction force of each wall on the grains, Σ P·n / dt.
    pub wall_force: Vec<f64>,
}

/// Returns the index of a body whose velocity is not finite, if any (checked before the
/// state is touched, so a failing step leaves the world as it was).
pub fn first_non_finite(ws: &SolidWorkspace) -> Option<usize> {
    ws.bodies
        .iter()
        .position(|b| !(b.v.iter().chain(b.s.iter()).all(|x| x.is_finite())))
}

pub fn commit(world: &mut World, ws: &mut SolidWorkspace, stats: &mut SolidStats) {
    let n = world.particles.len();
    let dt = world.clock.dt;
    // Statistics on the end-of-step velocities, before positions move.
    let mut closed = 0u32;
    let mut sliding = 0u32;
    stats.wall_force.clear();
    stats.wall_force.resize(world.walls.len(), 0.0);
    for r in &ws.rows {
        let pn = r.p[0] * r.n[0] + r.p[1] * r.n[1] + r.p[2] * r.n[2];
        let pn_tilde = pn + r.coh;
        if pn_tilde > 0.0 && (pn > 0.0 || r.coh > 0.0) {
            closed += 1;
            let pt2 = r.p[0] * r.p[0] + r.p[1] * r.p[1] + r.p[2] * r.p[2] - pn * pn;
            let lim = r.mu * pn_tilde;
            if pt2.max(0.0).sqrt() >= lim * (1.0 - 1e-9) {
                sliding += 1;
            }
        }
        if r.a as usize >= n {
            stats.wall_force[r.a as usize - n] += pn / dt;
        }
    }
    stats.closed = closed;
    stats.sliding_fraction = if closed > 0 {
        sliding as f64 / closed as f64
    } else {
        0.0
    };

    let p = &mut world.particles;
    for i in 0..n {
        let b = &ws.bodies[i];
        let v = Vec3::new(b.v[0], b.v[1], b.v[2]);
        let r = p.radius[i];
        p.vel[i] = canon3(v);
        p.omega[i] = canon3(Vec3::new(b.s[0], b.s[1], b.s[2]) / r);
        p.pos[i] = canon3(p.pos[i] + v * dt);
    }
    for (w, wall) in world.walls.iter_mut().enumerate() {
        let b = &ws.bodies[n + w];
        let speed = match wall.control {
            WallControl::Fixed => 0.0,
            WallControl::Velocity { speed } => speed,
            WallControl::Stress { .. } => {
                b.v[0] * wall.normal.x + b.v[1] * wall.normal.y + b.v[2] * wall.normal.z
            }
        };
        wall.velocity = canon(speed);
        wall.offset = canon(wall.offset + speed * dt);
    }

    // Save the impulses in sorted order for the next warm start (non-zero ones only).
    let nc = ws.rows.len();
    for (k, r) in ws.rows.iter().enumerate() {
        ws.rows_sorted[ws.order[k] as usize].p = r.p;
    }
    let c = &mut world.contacts;
    c.keys.clear();
    c.impulse.clear();
    for k in 0..nc {
        let pk = ws.rows_sorted[k].p;
        if pk != [0.0; 3] {
            c.keys.push(ws.keys[k]);
            c.impulse.push(canon3(Vec3::new(pk[0], pk[1], pk[2])));
        }
    }

    // True overlaps on the new positions.
    let mut max_pen: f64 = 0.0;
    for r in &ws.rows {
        let (a, b) = (r.a as usize, r.b as usize);
        let gap = if a < n {
            (p.pos[b] - p.pos[a]).norm() - p.radius[a] - p.radius[b]
        } else {
            world.walls[a - n].distance(&p.pos[b]) - p.radius[b]
        };
        max_pen = max_pen.max(-gap);
    }
    stats.max_penetration = max_pen;
}
