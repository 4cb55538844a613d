//! Stage 1 (detect) and stage 2 (external forces → free velocities).

use super::{Body, SolidWorkspace};
use crate::params::SolverParams;
use crate::world::World;

/// Alert distance for this step: the configured distance plus a bound on how far two bodies
/// can approach each other in one step (largest particle speed twice, plus the fastest wall).
pub fn alert_distance(world: &World, sp: &SolverParams) -> f64 {
    let mut vmax2: f64 = 0.0;
    for v in &world.particles.vel {
        vmax2 = vmax2.max(v.norm_squared());
    }
    let vwall = world
        .walls
        .iter()
        .map(|w| w.velocity.abs())
        .fold(0.0, f64::max);
    let g = world.gravity.norm() * world.clock.dt;
    sp.alert_distance
        + sp.alert_velocity_factor * (2.0 * vmax2.sqrt() + vwall + 2.0 * g) * world.clock.dt
}

/// Stage 1: all sphere–sphere and sphere–wall pairs with gap below the alert distance,
/// sorted by key, with their start-of-step gap and normal.
pub fn detect(world: &World, sp: &SolverParams, ws: &mut SolidWorkspace) {
    let p = &world.particles;
    let n = p.len() as u32;
    let alert = alert_distance(world, sp);
    ws.grid.pairs(&p.pos, &p.radius, alert, &mut ws.pairs);
    ws.keys.clear();
    ws.gap.clear();
    ws.normal.clear();
    // Merge the (sorted) sphere pairs of particle i with its (sorted) wall contacts, whose ids
    // N + w sort after every particle: for each i, sphere partners first, then walls.
    let mut k = 0;
    for i in 0..n {
        while k < ws.pairs.len() && ws.pairs[k].i == i {
            let pr = ws.pairs[k];
            let d = p.pos[pr.j as usize] - p.pos[i as usize];
            let nrm = d / d.norm();
            ws.keys.push(crate::world::contact_key(i, pr.j));
            ws.gap.push(pr.gap);
            ws.normal.push([nrm.x, nrm.y, nrm.z]);
            k += 1;
        }
        for (w, wall) in world.walls.iter().enumerate() {
            let gap = wall.distance(&p.pos[i as usize]) - p.radius[i as usize];
            if gap < alert {
                ws.keys.push(crate::world::contact_key(i, n + w as u32));
                ws.gap.push(gap);
                ws.normal
                    .push([wall.normal.x, wall.normal.y, wall.normal.z]);
            }
        }
    }
}

/// Stage 2: free velocities. Particles get gravity, body forces and the explicit pair forces;
/// a stress-controlled wall gets σ·A(t)/M; walls are bodies N..N+W of the solve.
pub fn free_velocities(world: &World, ws: &mut SolidWorkspace) {
    let p = &world.particles;
    let dt = world.clock.dt;
    let n = p.len();
    ws.bodies.clear();
    for i in 0..n {
        let im = p.inv_mass[i];
        let r = p.radius[i];
        let mut v = p.vel[i];
        if im > 0.0 {
            v += world.gravity * dt;
        }
        let s = p.omega[i] * r;
        ws.bodies.push(Body {
            v: [v.x, v.y, v.z],
            s: [s.x, s.y, s.z],
            im,
            irot: r * r * p.inv_inertia[i],
        });
    }
    for bf in world
        .coupling
        .body_forces
        .iter()
        .chain(&world.coupling.meniscus_forces)
    {
        let b = &mut ws.bodies[bf.particle as usize];
        for k in 0..3 {
            b.v[k] += dt * b.im * bf.force[k];
        }
    }
    for pf in &world.coupling.pair_forces {
        let (i, j) = (pf.i as usize, pf.j as usize);
        let d = p.pos[j] - p.pos[i];
        let e = d / d.norm();
        let f = e * (pf.attraction * dt);
        for k in 0..3 {
            ws.bodies[i].v[k] += ws.bodies[i].im * f[k];
            ws.bodies[j].v[k] -= ws.bodies[j].im * f[k];
        }
    }
    for (w, wall) in world.walls.iter().enumerate() {
        let mut speed = wall.velocity;
        let im = wall.inv_mass();
        match wall.control {
            crate::world::WallControl::Fixed => speed = 0.0,
            crate::world::WallControl::Velocity { speed: s } => speed = s,
            crate::world::WallControl::Stress { stress, mass } => {
                speed += dt * stress * world.wall_area(w) / mass;
            }
        }
        let v = wall.normal * speed;
        ws.bodies.push(Body {
            v: [v.x, v.y, v.z],
            s: [0.0; 3],
            im,
            irot: 0.0,
        });
    }
}
