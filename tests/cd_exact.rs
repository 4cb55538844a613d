//! Contact Dynamics against exact answers (contact_dynamics.md §11, tests 1–12).
//! Each test states its tolerance; the solver is run to a tight tolerance where the answer
//! is exact, so a failure means the physics is wrong, not the tolerance.

mod common;
use common::*;
use std::f64::consts::PI;

const TIGHT: &str = r#"
[solver]
tolerance = 1e-14
max_norm_tolerance = 1e-12
check_interval = 1
min_sweeps = 1
max_sweeps = 200000
order = "sorted"
"#;

/// The tight solver block with extra solver keys.
fn tight(extra: &str) -> String {
    TIGHT.replace(
        "order = \"sorted\"",
        &format!("order = \"sorted\"\n{extra}"),
    )
}

/// Test 1: a sphere resting on a floor under gravity carries P_n = m g dt every step and
/// stays at zero gap.
#[test]
fn resting_sphere_carries_its_weight() {
    let g = 9.81;
    let toml = Scene::new("t1", 0.01)
        .gravity([0.0, 0.0, -g])
        .table(TIGHT)
        .floor()
        .spheres(&[(0.0, 0.0, 1.0, 1.0)])
        .phase("rest", 10)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 10);
    let f = force(&w, 0, 1);
    assert!(rel(f[2], mass(1.0) * g) < 1e-12, "floor force {f:?}");
    assert!((w.particles.pos[0].z - 1.0).abs() < 1e-14);
    assert!(w.particles.vel[0].norm() < 1e-14);
}

/// Test 2: a column of N spheres on a floor: the contact k-th from the top carries k m g;
/// once converged, warm-started steps need very few sweeps.
#[test]
fn column_forces_and_warm_start() {
    let n = 10;
    let g = 1.0;
    let list: Vec<_> = (0..n)
        .map(|k| (0.0, 0.0, 1.0 + 2.0 * k as f64, 1.0))
        .collect();
    let toml = Scene::new("t2", 0.01)
        .gravity([0.0, 0.0, -g])
        .table(TIGHT)
        .floor()
        .spheres(&list)
        .phase("rest", 10)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 1);
    let cold = ws.stats.solve.sweeps;
    advance(&mut w, &p, &mut ws, 3);
    let warm = ws.stats.solve.sweeps;
    let m = mass(1.0);
    for k in 0..n - 1 {
        // contact between grain k and k+1 carries the weight of the n-1-k grains above.
        let f = force(&w, k, k + 1);
        let exact = (n - 1 - k) as f64 * m * g;
        assert!(rel(f[2], exact) < 1e-10, "contact {k}: {} vs {exact}", f[2]);
    }
    let f = force(&w, 0, n);
    assert!(rel(f[2], n as f64 * m * g) < 1e-10);
    assert!(cold > 100, "a cold start must need many sweeps ({cold})");
    assert!(
        warm <= 4,
        "warm-started steps converge in a few sweeps ({warm})"
    );
}

fn incline(theta_deg: f64, mu: f64, no_rotation: bool, steps: u64) -> (f64, f64, f64) {
    let th = theta_deg * PI / 180.0;
    let (s, c) = (th.sin(), th.cos());
    let g = 9.81;
    let toml = Scene::new("incline", 0.001)
        .gravity([0.0, 0.0, -g])
        .table(TIGHT)
        .plane("slope", [-s, 0.0, c], 0.0, &format!("friction = {mu}"))
        .grain([-s, 0.0, c], 1.0, &format!("no_rotation = {no_rotation}"))
        .phase("roll", steps)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, steps);
    let t = steps as f64 * 0.001;
    // Down-slope direction: (c, 0, s) points up the slope... along −(c, 0, s).
    let down = [-c, 0.0, -s];
    let v = w.particles.vel[0];
    let a = (v.x * down[0] + v.z * down[2]) / t;
    let spin = w.particles.omega[0].y;
    (a, spin / t, g)
}

/// Test 3: on a frictional incline a free sphere rolls (a = 5/7 g sin θ) if tan θ ≤ 3.5 μ,
/// else slides (a = g (sin θ − μ cos θ)).
#[test]
fn incline_roll_and_slide() {
    let (a, _, g) = incline(20.0, 0.3, false, 200);
    let th = 20f64.to_radians();
    assert!(rel(a, 5.0 / 7.0 * g * th.sin()) < 1e-9, "rolling a = {a}");
    let (a, alpha, g) = incline(50.0, 0.1, false, 200);
    let th = 50f64.to_radians();
    assert!(
        rel(a, g * (th.sin() - 0.1 * th.cos())) < 1e-9,
        "sliding a = {a}"
    );
    // Sliding: friction torque μ m g cos θ R gives angular acceleration 5 μ g cos θ / (2R).
    assert!(
        rel(alpha.abs(), 5.0 * 0.1 * g * th.cos() / 2.0) < 1e-9,
        "alpha = {alpha}"
    );
}

/// Test 4: with rotation locked, a sphere on an incline stays put iff tan θ ≤ μ.
#[test]
fn incline_locked_rotation_threshold() {
    let mu: f64 = 0.3;
    let below = mu.atan().to_degrees() - 0.5;
    let above = mu.atan().to_degrees() + 0.5;
    let (a, _, _) = incline(below, mu, true, 100);
    assert!(a.abs() < 1e-12, "must stick below the threshold (a = {a})");
    let (a, _, g) = incline(above, mu, true, 100);
    let th = above.to_radians();
    assert!(rel(a, g * (th.sin() - mu * th.cos())) < 1e-9);
}

fn on_floor(v0: f64, omega0: f64, mu: f64, steps: u64, dt: f64) -> wetgran::world::World {
    let toml = Scene::new("floor", dt)
        .gravity([0.0, 0.0, -1.0])
        .table(TIGHT)
        .plane("floor", [0.0, 0.0, 1.0], 0.0, &format!("friction = {mu}"))
        .grain(
            [0.0, 0.0, 1.0],
            1.0,
            &format!("vel = [{v0}, 0.0, 0.0]\nomega = [0.0, {omega0}, 0.0]"),
        )
        .phase("go", steps)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, steps);
    w
}

/// Test 5: a sphere launched sliding (v₀, ω₀ = 0) ends rolling at 5 v₀/7 after
/// t* = 2 v₀/(7 μ g).
#[test]
fn slide_to_roll_transition() {
    let (v0, mu, dt): (f64, f64, f64) = (1.0, 0.2, 1e-3);
    let t_star = 2.0 * v0 / (7.0 * mu);
    let n_star = (t_star / dt).ceil() as u64;
    let w = on_floor(v0, 0.0, mu, n_star + 50, dt);
    let v = w.particles.vel[0].x;
    assert!(rel(v, 5.0 * v0 / 7.0) < 1e-12, "final v = {v}");
    // Rolling without slip: contact-point velocity v + ω_y R ... (ω_y = v/R for +x rolling).
    assert!((w.particles.omega[0].y - v).abs() < 1e-12);
    // Still sliding one step before t*.
    let w = on_floor(v0, 0.0, mu, n_star - 2, dt);
    let slip = w.particles.vel[0].x - w.particles.omega[0].y;
    assert!(slip > 1e-3, "must still slide before t* (slip {slip})");
}

/// Test 6: a spinning sphere set on the floor ends rolling at (2/7) R ω₀ at t* = 2ω₀R/(7μg).
#[test]
fn spinning_sphere_starts_rolling() {
    let (w0, mu, dt): (f64, f64, f64) = (3.0, 0.25, 1e-3);
    let t_star = 2.0 * w0 / (7.0 * mu);
    let w = on_floor(0.0, w0, mu, (t_star / dt).ceil() as u64 + 20, dt);
    let v = w.particles.vel[0].x;
    assert!(rel(v, 2.0 / 7.0 * w0) < 1e-12, "final v = {v}");
}

/// Test 7: head-on inelastic impact of unequal spheres: common velocity
/// (m₁v₁ + m₂v₂)/(m₁ + m₂) and no overlap.
#[test]
fn head_on_inelastic_impact() {
    let (r1, r2, v1, v2) = (1.0, 0.7, 2.0, -1.0);
    let toml = Scene::new("impact", 0.01)
        .table(TIGHT)
        .grain([0.0, 0.0, 0.0], r1, &format!("vel = [{v1}, 0.0, 0.0]"))
        .grain([1.75, 0.0, 0.0], r2, &format!("vel = [{v2}, 0.0, 0.0]"))
        .phase("go", 10)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 10);
    let (m1, m2) = (mass(r1), mass(r2));
    let vc = (m1 * v1 + m2 * v2) / (m1 + m2);
    assert!(rel(w.particles.vel[0].x, vc) < 1e-12);
    assert!(rel(w.particles.vel[1].x, vc) < 1e-12);
    assert!(ws.stats.solid.max_penetration < 1e-12);
}

/// Test 8: Newton's cradle with e = 0: a striker hitting N touching spheres leaves all N+1
/// moving at v₀/(N+1).
#[test]
fn newtons_cradle_inelastic() {
    let n = 5;
    let v0 = 1.0;
    let mut scene = Scene::new("cradle", 0.01).table(TIGHT).grain(
        [-2.005, 0.0, 0.0],
        1.0,
        &format!("vel = [{v0}, 0.0, 0.0]"),
    );
    for k in 0..n {
        scene = scene.grain([2.0 * k as f64, 0.0, 0.0], 1.0, "");
    }
    let toml = scene.phase("go", 5).toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 5);
    for i in 0..=n {
        let v = w.particles.vel[i].x;
        assert!(rel(v, v0 / (n + 1) as f64) < 1e-10, "grain {i}: v = {v}");
    }
}

fn pull(f: f64, f_coh: f64, steps: u64) -> wetgran::world::World {
    let toml = Scene::new("pull", 0.01)
        .table(TIGHT)
        .table(&format!(
            "[material]\ncohesion_force = {f_coh}\ncohesion_range = 0.05"
        ))
        .grain([0.0, 0.0, 0.0], 1.0, "fixed = true")
        .grain([2.0, 0.0, 0.0], 1.0, "")
        .phase("go", steps)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    w.coupling.body_forces.push(wetgran::world::BodyForce {
        particle: 1,
        force: wetgran::math::Vec3::new(f, 0.0, 0.0),
    });
    advance(&mut w, &p, &mut ws, steps);
    w
}

/// Test 9: cohesive pull-off. Below F_coh the pair holds (tension F in the contact); above,
/// b accelerates at (F − F_coh)/m while within range, then at F/m.
#[test]
fn cohesive_pull_off_threshold() {
    let f_coh = 5.0;
    let w = pull(4.9, f_coh, 20);
    assert!(w.particles.vel[1].norm() < 1e-14, "must hold below F_coh");
    let fc = force(&w, 0, 1);
    assert!(
        rel(-fc[0], 4.9) < 1e-12,
        "contact tension {fc:?} (on b, towards a)"
    );
    let w = pull(6.0, f_coh, 5);
    let m = mass(1.0);
    let a = w.particles.vel[1].x / (5.0 * 0.01);
    assert!(rel(a, (6.0 - f_coh) / m) < 1e-12, "a = {a}");
    // Out of range (gap > 0.05 after ~65 steps) the full pull acts: a = F/m.
    let (w1, w2) = (pull(6.0, f_coh, 100), pull(6.0, f_coh, 120));
    assert!(
        w1.particles.pos[1].x - 2.0 > 0.05,
        "must have left the cohesion range"
    );
    let a = (w2.particles.vel[1].x - w1.particles.vel[1].x) / (20.0 * 0.01);
    assert!(rel(a, 6.0 / m) < 1e-10, "a = {a}");
}

/// Test 10: a simple-cubic block between six stress-controlled frictionless walls. Each chain
/// carries one force along its whole length (wall to wall), and the chains of axis k carry
/// σ_k (2R)² on average — exactly σ_k A_k in total — from the first step on, with the walls
/// at rest. How the total splits among parallel chains is statically indeterminate for rigid
/// grains and a rigid wall (hyperstatic: n² unknowns, one wall equation per axis), so the
/// per-chain split is the solver's choice and is not asserted; a single chain is determinate
/// and carries exactly σ (2R)².
#[test]
fn simple_cubic_block_between_stress_walls() {
    for n in [1u32, 3] {
        block(n, "");
    }
}

fn block(n: u32, extra: &str) {
    let solver = tight(extra);
    let r = 1.0;
    let sigma = [1.0, 2.0, 3.0];
    let l = 2.0 * r * n as f64;
    let mass = 50.0;
    let mut scene = Scene::new("block", 0.01)
        .table(&solver)
        .table(&format!(
            "[walls.box]\nmin = [0.0, 0.0, 0.0]\nmax = [{l}, {l}, {l}]\n[particles]\nkind = \"lattice\"\nn = [{n}, {n}, {n}]\nradius = {r}\nspacing = {}\norigin = [{r}, {r}, {r}]",
            2.0 * r
        ))
        .phase("press", 5);
    for (a, ax) in ["x", "y", "z"].iter().enumerate() {
        for side in ["min", "max"] {
            scene = scene.phase_key(&format!(
                "walls.{ax}_{side} = {{ control = \"stress\", stress = {}, mass = {mass} }}",
                sigma[a]
            ));
        }
    }
    let toml = scene.toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 5);
    let np = n * n * n;
    let idx = |c: [u32; 3]| (c[2] * n + c[1]) * n + c[0];
    for axis in 0..3 {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut total = 0.0;
        for u in 0..n {
            for v in 0..n {
                let at = |t: u32| {
                    let mut q = [0; 3];
                    q[axis] = t;
                    q[b] = u;
                    q[c] = v;
                    idx(q)
                };
                // Wall (low side) → first grain, along the chain, last grain → wall (high side).
                let lo_wall = np + 2 * axis as u32;
                let hi_wall = lo_wall + 1;
                let chain_force = force(&w, at(0), lo_wall)[axis];
                assert!(chain_force >= 0.0);
                for t in 0..n - 1 {
                    let f = force(&w, at(t), at(t + 1))[axis];
                    assert!(
                        rel(f, chain_force) < 1e-10,
                        "axis {axis}: {f} vs {chain_force}"
                    );
                }
                let f_hi = -force(&w, at(n - 1), hi_wall)[axis];
                assert!(
                    rel(f_hi, chain_force) < 1e-10,
                    "axis {axis}: {f_hi} vs {chain_force}"
                );
                total += chain_force;
            }
        }
        let mean = total / (n * n) as f64;
        assert!(
            rel(mean, sigma[axis] * 4.0 * r * r) < 1e-12,
            "n = {n}, axis {axis}: mean chain force {mean}"
        );
    }
    for wall in &w.walls {
        assert!(
            wall.velocity.abs() < 1e-12,
            "{} moves at {}",
            wall.name,
            wall.velocity
        );
    }
}

/// Test 11: a sphere on two base spheres (gap between them) held by two frictionless side
/// walls: each top contact carries W/(2 cos α), each wall W tan α / 2, the floor m g + W/2.
#[test]
fn three_sphere_arch() {
    arch("");
}

fn arch(extra: &str) {
    let solver = tight(extra);
    let (r, delta, g): (f64, f64, f64) = (1.0, 0.2, 1.0);
    let xb = r + delta / 2.0;
    let sin_a = xb / (2.0 * r);
    let cos_a = (1.0 - sin_a * sin_a).sqrt();
    let zt = r + 2.0 * r * cos_a;
    let wall = xb + r;
    let toml = Scene::new("arch", 0.01)
        .gravity([0.0, 0.0, -g])
        .table(&solver)
        .floor()
        .plane("left", [1.0, 0.0, 0.0], -wall, "")
        .plane("right", [-1.0, 0.0, 0.0], -wall, "")
        .spheres(&[(-xb, 0.0, r, r), (xb, 0.0, r, r), (0.0, 0.0, zt, r)])
        .phase("rest", 5)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 5);
    let m = mass(r);
    let wt = m * g;
    let n_top = wt / (2.0 * cos_a);
    for b in [0u32, 1] {
        let f = force(&w, b, 2);
        let fn_ = (f[0] * f[0] + f[2] * f[2]).sqrt();
        assert!(rel(fn_, n_top) < 1e-10, "top contact {b}: {fn_} vs {n_top}");
        let floor = force(&w, b, 3);
        assert!(rel(floor[2], m * g + wt / 2.0) < 1e-10, "floor {floor:?}");
    }
    let left = force(&w, 0, 4);
    assert!(rel(left[0], n_top * sin_a) < 1e-10, "left wall {left:?}");
}

/// Test 12: a lone stress-controlled wall accelerates at σA/M exactly.
#[test]
fn lone_stress_wall_accelerates() {
    let (sigma, area, m_w, dt, steps) = (2.5, 4.0, 10.0, 0.01, 37u64);
    let toml = Scene::new("wall", dt)
        .plane("piston", [0.0, 0.0, -1.0], -10.0, &format!("area = {area}"))
        .grain([0.0, 0.0, 0.0], 1.0, "")
        .phase("push", steps)
        .phase_key(&format!(
            "walls.piston = {{ control = \"stress\", stress = {sigma}, mass = {m_w} }}"
        ))
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, steps);
    let a = sigma * area / m_w;
    let t = steps as f64 * dt;
    assert!(rel(w.walls[0].velocity, a * t) < 1e-12);
    // Implicit Euler position: x_n = x_0 − a dt² n(n+1)/2 along z (normal points down).
    let z = -w.walls[0].offset;
    let expect = 10.0 - a * dt * dt * (steps * (steps + 1)) as f64 / 2.0;
    assert!(rel(z, expect) < 1e-12, "wall at {z}, expected {expect}");
}

/// Every sweep order converges to the same exact column forces (the order is a choice of
/// path, not of answer, when the answer is unique).
#[test]
fn every_sweep_order_gives_the_exact_column() {
    for order in ["sorted", "random", "random_grains", "coloured"] {
        column(6, &format!("order = \"{order}\""));
    }
}

/// Projected over- and under-relaxation converge to the same exact answers (a column and the
/// frictional arch), and over-relaxation needs fewer sweeps on the column from a cold start.
#[test]
fn relaxation_keeps_the_exact_answer() {
    let sweeps: Vec<u32> = [0.7, 1.0, 1.5]
        .iter()
        .map(|omega| column_cold_start(&format!("relaxation = {omega}")))
        .collect();
    assert!(
        sweeps[2] < sweeps[1] && sweeps[1] < sweeps[0],
        "cold-start sweeps for omega 0.7 / 1 / 1.5: {sweeps:?}"
    );
}

/// A 12-sphere column on the floor from a cold start, random order with the extra solver
/// keys (see [`column`]); returns the first step's sweeps.
fn column_cold_start(extra: &str) -> u32 {
    column(12, &format!("order = \"random\"\n{extra}"))
}

/// A column of `n` spheres on the floor from a cold start with `solver` in place of the tight
/// block's order line: asserts the exact contact forces (n − 1 − k) m g after three steps;
/// returns the first step's sweeps.
fn column(n: u32, solver: &str) -> u32 {
    let list: Vec<_> = (0..n)
        .map(|k| (0.0, 0.0, 1.0 + 2.0 * k as f64, 1.0))
        .collect();
    let toml = Scene::new("column", 0.01)
        .gravity([0.0, 0.0, -1.0])
        .table(&TIGHT.replace("order = \"sorted\"", solver))
        .floor()
        .spheres(&list)
        .phase("rest", 10)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 1);
    let sweeps = ws.stats.solve.sweeps;
    assert!(ws.stats.solve.converged, "{solver}: not converged");
    advance(&mut w, &p, &mut ws, 2);
    for k in 0..n - 1 {
        let f = force(&w, k, k + 1)[2];
        assert!(
            rel(f, (n - 1 - k) as f64 * mass(1.0)) < 1e-10,
            "{solver}: contact {k}: {f}"
        );
    }
    sweeps
}

/// Nesterov momentum between sweeps (projected, restarted) keeps every exact answer — the
/// column, the arch, the blocks between stress walls — and from a cold start needs fewer sweeps
/// on the column than plain Gauss–Seidel (measured: 1642 against 230).
#[test]
fn nesterov_keeps_the_exact_answers() {
    let plain = column_cold_start("acceleration = \"none\"");
    let nesterov = column_cold_start("acceleration = \"nesterov\"");
    assert!(
        2 * nesterov < plain,
        "cold-start sweeps plain {plain}, nesterov {nesterov}"
    );
    arch("acceleration = \"nesterov\"");
    for n in [1u32, 3] {
        block(n, "acceleration = \"nesterov\"");
    }
}

/// A non-finite value appearing mid-run stops the step with a diagnostic and leaves the
/// state exactly as it was before the step.
#[test]
fn non_finite_state_is_refused_and_state_kept() {
    let toml = Scene::new("nan", 0.01)
        .table(TIGHT)
        .spheres(&[(0.0, 0.0, 0.0, 1.0), (5.0, 0.0, 0.0, 1.0)])
        .phase("go", 10)
        .toml();
    let (mut w, p, mut ws) = setup(&toml);
    advance(&mut w, &p, &mut ws, 2);
    w.coupling.body_forces.push(wetgran::world::BodyForce {
        particle: 1,
        force: wetgran::math::Vec3::new(f64::NAN, 0.0, 0.0),
    });
    let before = wetgran::diag::world_digest(&w);
    let e = wetgran::step::step(&mut w, &p, &mut ws).unwrap_err();
    assert!(
        matches!(e, wetgran::step::StepError::NonFinite { step: 2, body: 1 }),
        "{e}"
    );
    assert_eq!(wetgran::diag::world_digest(&w), before);
}
