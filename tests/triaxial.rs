//! The triaxial protocol on the small dry scenario (scenarios/triaxial_small_dry.toml).

mod common;
use common::*;
use wetgran::scenario::Scenario;

fn small() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/triaxial_small_dry.toml"
    ))
    .unwrap()
}

/// The whole protocol runs: gas → compaction → shear to ε_A = 4 %, with a q_max read-out;
/// an insta snapshot of the rounded summary guards regressions.
#[test]
fn small_dry_triaxial_runs_all_phases() {
    let dir = temp_dir("triaxial-small");
    let sc = Scenario::parse(&small(), "small").unwrap();
    let out = wetgran::run::Runner::new(sc, &dir)
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert!(out.finished);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let phases = s["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 2);
    assert!(dir.join("checkpoints/phase_0_compact.wgc").exists());
    assert!(dir.join("checkpoints/phase_1_shear.wgc").exists());
    let t = &s["triaxial"];
    let q = t["q_max"].as_f64().unwrap();
    assert!(q > 0.0 && q < 3.0 * 20.0, "q_max = {q}");
    assert!(t["q_max_stderr"].as_f64().unwrap() > 0.0);
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let header: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "eps_a").unwrap();
    let last: f64 = series
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .parse()
        .unwrap();
    assert!((0.04..0.0401).contains(&last), "final ε_A = {last}");
    let r = |x: &serde_json::Value, d: i32| {
        let m = 10f64.powi(d);
        (x.as_f64().unwrap() * m).round() / m
    };
    let snap = serde_json::json!({
        "phases": phases,
        "q_max": r(&t["q_max"], 1),
        "samples": t["samples"],
        "final_step": s["final_step"],
    });
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_json_snapshot!("triaxial_small_dry_summary", snap);
    });
}

/// Momentum balance of every stress-controlled side wall during shear, exactly:
/// M (V_end − V_start) = Σ_steps (σ3 A(t) − F_contacts(t)) dt, to round-off. This is what
/// makes the measured wall stress equal the applied σ3 on time average.
#[test]
fn side_walls_balance_the_confining_stress() {
    let text = small()
        .replace(
            "max_steps = 2500, min_steps = 300",
            "max_steps = 400, min_steps = 300",
        )
        .replace(
            "max_steps = 5000, axial_strain",
            "max_steps = 300, axial_strain",
        );
    let (mut w, p, mut ws) = setup(&text);
    advance(&mut w, &p, &mut ws, 400);
    let sides: Vec<usize> = (0..4).collect(); // x_min, x_max, y_min, y_max
    let v0: Vec<f64> = sides.iter().map(|&k| w.walls[k].velocity).collect();
    let mut impulse_balance = [0.0; 4];
    let mut applied = [0.0; 4];
    for _ in 0..300 {
        let areas: Vec<f64> = sides.iter().map(|&k| w.wall_area(k)).collect();
        wetgran::step::step(&mut w, &p, &mut ws).unwrap();
        for &k in &sides {
            applied[k] += 20.0 * areas[k] * w.clock.dt;
            impulse_balance[k] += (20.0 * areas[k] - ws.stats.solid.wall_force[k]) * w.clock.dt;
        }
    }
    assert_eq!(w.phase.index, 1, "must be shearing");
    for &k in &sides {
        let m = 8377.58;
        let dv = m * (w.walls[k].velocity - v0[k]);
        assert!(
            (dv - impulse_balance[k]).abs() < 1e-9 * applied[k],
            "wall {k}: M ΔV = {dv}, Σ(σA − F)dt = {}",
            impulse_balance[k]
        );
    }
}

/// The small scenario with every stress ×4 and, to stay on the same path, dt/2 and every speed
/// and rate ×2 (initial speeds, the top wall's strain rate).
fn stressed_4x(text: &str) -> String {
    text.replace("stress = 20.0", "stress = 80.0")
        .replace("dt = 0.01", "dt = 0.005")
        .replace("max_speed = 0.1", "max_speed = 0.2")
        .replace("rate = 2e-3", "rate = 4e-3")
}

/// Rigid grains without gravity or cohesion are scale-free in stress: compaction at 4σ with
/// dt/2 (and initial speeds ×2) follows exactly the same path, bit for bit, with velocities
/// exactly doubled — so one prepared packing serves every σ3.
#[test]
fn compaction_scales_with_stress() {
    let base = small().replace(
        "max_steps = 2500, min_steps = 300",
        "max_steps = 300, min_steps = 300",
    );
    let scaled = stressed_4x(&base);
    let (mut a, pa, mut wa) = setup(&base);
    let (mut b, pb, mut wb) = setup(&scaled);
    advance(&mut a, &pa, &mut wa, 300);
    advance(&mut b, &pb, &mut wb, 300);
    assert!(a.particles.kinetic_energy() > 0.0);
    for i in 0..a.particles.len() {
        assert_eq!(a.particles.pos[i], b.particles.pos[i], "grain {i}");
        assert_eq!(a.particles.vel[i] * 2.0, b.particles.vel[i], "grain {i}");
    }
    for (x, y) in a.walls.iter().zip(&b.walls) {
        assert_eq!(x.offset, y.offset);
    }
}

/// The same scale freedom through the shear phase, with friction, stress-controlled side walls
/// and the strain-driven top wall: σ ×4, ε̇ ×2, dt/2 (and initial speeds ×2) gives the same
/// positions bit for bit and exactly 4× the wall forces. So a run at (σ3, ε̇, dt) *is* the run at
/// σ3' = 20 with ε̇' = ε̇·√(20/σ3) and dt' = dt·√(σ3/20): comparing the three σ3 of the paper at
/// one ε̇ and dt compares one sample at three inertial numbers and three time steps.
#[test]
fn shear_scales_with_stress() {
    let base = small()
        .replace(
            "max_steps = 2500, min_steps = 300",
            "max_steps = 300, min_steps = 300",
        )
        .replace(
            "max_steps = 5000, axial_strain",
            "max_steps = 200, axial_strain",
        );
    let scaled = stressed_4x(&base);
    let (mut a, pa, mut wa) = setup(&base);
    let (mut b, pb, mut wb) = setup(&scaled);
    advance(&mut a, &pa, &mut wa, 301);
    advance(&mut b, &pb, &mut wb, 301);
    assert_eq!((a.phase.index, b.phase.index), (1, 1), "must be shearing");
    let mut sliding = 0.0;
    for _ in 0..150 {
        wetgran::step::step(&mut a, &pa, &mut wa).unwrap();
        wetgran::step::step(&mut b, &pb, &mut wb).unwrap();
        let (fa, fb) = (&wa.stats.solid.wall_force, &wb.stats.solid.wall_force);
        for k in 0..6 {
            assert_eq!(
                fa[k] * 4.0,
                fb[k],
                "wall {k} force at step {}",
                a.clock.step
            );
        }
        sliding += wa.stats.solid.sliding_fraction;
    }
    assert!(
        sliding > 0.0,
        "friction must be active (some contacts slide)"
    );
    for i in 0..a.particles.len() {
        assert_eq!(a.particles.pos[i], b.particles.pos[i], "grain {i}");
        assert_eq!(a.particles.vel[i] * 2.0, b.particles.vel[i], "grain {i}");
    }
    for (x, y) in a.walls.iter().zip(&b.walls) {
        assert_eq!(x.offset, y.offset);
        assert_eq!(x.velocity * 2.0, y.velocity);
    }
}

/// The "solid fraction stable" stop: φ̇ from the walls equals the exact derivative of
/// φ = V_s/(L_x L_y L_z) for walls at known speeds, and a compaction stopped by it ends early
/// with |φ̇| below the threshold.
#[test]
fn solid_fraction_rate_stop() {
    use wetgran::step::phase::solid_fraction_rate;
    // Velocity walls: L_a(t) = L_a0 − (v_lo + v_hi) t, so φ̇/φ = Σ_a (v_lo + v_hi)/L_a.
    let moving = small()
        .replace("max_steps = 2500, min_steps = 300", "max_steps = 3")
        .replace(
            "control = \"stress\", stress = 20.0, mass = 8377.58",
            "control = \"velocity\", speed = 0.01",
        );
    let (mut w, p, mut ws) = setup(&moving);
    advance(&mut w, &p, &mut ws, 2);
    let ext: Vec<f64> = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(a, _)| w.box_extents()[a].unwrap())
        .collect();
    let phi = w.particles.volume() / (ext[0] * ext[1] * ext[2]);
    let exact = phi * (0.02 / ext[0] + 0.02 / ext[1] + 0.02 / ext[2]);
    let got = solid_fraction_rate(&w).unwrap();
    assert!((got - exact).abs() < 1e-14 * exact, "{got} vs {exact}");
    // Compaction by stress walls, stopped by φ̇ alone.
    let stopped = small().replace(
        "max_steps = 2500, min_steps = 300, kinetic_energy_per_grain = 1e-5, wall_speed = 1e-4",
        "max_steps = 2500, min_steps = 100, solid_fraction_rate = 1e-3",
    );
    assert_ne!(stopped, small(), "the compaction stop line changed");
    let (mut w, p, mut ws) = setup(&stopped);
    let mut steps = 0;
    while w.phase.index == 0 && !w.phase.ended && steps < 2500 {
        advance(&mut w, &p, &mut ws, 1);
        steps += 1;
    }
    assert!(steps < 2500, "the φ̇ stop never held");
    assert!(steps >= 100, "ended before min_steps: {steps}");
    let r = solid_fraction_rate(&w).unwrap();
    assert!(r.abs() < 1e-3, "ended at step {steps} with φ̇ = {r}");
}

/// Frictionless compaction at a tight solver tolerance reaches an isostatic packing:
/// constraint-counting coordination of non-rattlers within 2 % of 6 (exactly 6 + 12/N_nr when
/// isostatic with six mobile walls). Long (≈ 2 min in release): run with `--ignored`.
#[test]
#[ignore]
fn frictionless_compaction_is_isostatic() {
    let text = r#"
name = "iso"
seed = 2
dt = 0.01
[solver]
tolerance = 1e-7
max_norm_tolerance = 1e-5
max_sweeps = 20000
[walls.box]
min = [0.0, 0.0, 0.0]
max = [15.0, 15.0, 15.0]
[particles]
kind = "random"
count = 150
radius = 1.0
min = [0.0, 0.0, 0.0]
max = [15.0, 15.0, 15.0]
max_speed = 0.1
[[phases]]
name = "compact"
walls.x_min = { control = "stress", stress = 20.0, mass = 8377.58 }
walls.x_max = { control = "stress", stress = 20.0, mass = 8377.58 }
walls.y_min = { control = "stress", stress = 20.0, mass = 8377.58 }
walls.y_max = { control = "stress", stress = 20.0, mass = 8377.58 }
walls.z_min = { control = "stress", stress = 20.0, mass = 8377.58 }
walls.z_max = { control = "stress", stress = 20.0, mass = 8377.58 }
stop = { max_steps = 4000 }
"#;
    let (mut w, p, mut ws) = setup(text);
    advance(&mut w, &p, &mut ws, 4000);
    let (z, nr) = wetgran::analysis::observe::constraint_coordination(&w);
    assert!(nr > 120, "non-rattlers {nr}");
    assert!(
        (z - 6.0).abs() / 6.0 < 0.02,
        "Z = {z} with {nr} non-rattlers (isostatic: {})",
        6.0 + 12.0 / nr as f64
    );
}
