//! Convergence trace of the NLGS solve: runs a scenario from a packing for some steps and
//! prints, for the chosen steps, the residuals at every check (sweep, relative L1 change,
//! max-norm change), then the distribution of sweeps per step.
//!
//! `cargo run --release --example conv_trace -- SCENARIO.toml PACKING.wgc STEPS [TRACE_EVERY]`
//!
//! With `TRACE_EVERY = budget`, after STEPS steps it instead repeats the next step from the
//! same state with fixed budgets of K sweeps and prints the error of the wall forces, of the
//! contact impulses and of the grain velocities against a 30 000-sweep solve (how much a
//! budget K buys in one step);
//! `budget:none` / `budget:nesterov` choose the acceleration of those solves.

use std::path::Path;
use wetgran::scenario::Scenario;
use wetgran::step::{step, Workspace};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() >= 4,
        "usage: conv_trace SCENARIO.toml PACKING.wgc STEPS [TRACE_EVERY]"
    );
    let sc = Scenario::load(Path::new(&args[1]))?;
    let steps: u64 = args[3].parse()?;
    // `budget` or `budget:none` / `budget:nesterov` (the budget solves then use that
    // acceleration, the STEPS before them the scenario's).
    let budget = args.get(4).is_some_and(|a| a.starts_with("budget"));
    let accel = match args.get(4).map(String::as_str) {
        Some("budget:none") => Some(wetgran::params::Acceleration::None),
        Some("budget:nesterov") => Some(wetgran::params::Acceleration::Nesterov),
        _ => None,
    };
    let every: u64 = match args.get(4) {
        Some(a) if !budget => a.parse()?,
        _ => 0,
    };
    let mut world = wetgran::run::packing_world(&sc, Path::new(&args[2]))?;
    let params = sc.params();
    let mut ws = Workspace::default();
    let mut sweeps = Vec::new();
    for s in 0..steps {
        let traced = every > 0 && (s + 1) % every == 0;
        ws.solid.trace = traced.then(Vec::new);
        step(&mut world, &params, &mut ws)?;
        sweeps.push(ws.stats.solve.sweeps);
        if let Some(t) = ws.solid.trace.take() {
            println!(
                "# step {} contacts {} sweeps {} converged {}",
                world.clock.step,
                ws.stats.solve.contacts,
                ws.stats.solve.sweeps,
                ws.stats.solve.converged
            );
            for (k, l1, mx) in t {
                println!("{k} {l1:.3e} {mx:.3e}");
            }
        }
    }
    if budget {
        let mut p = params.clone();
        if let Some(a) = accel {
            p.solver.acceleration = a;
        }
        return budget_errors(&world, &p);
    }
    sweeps.sort_unstable();
    let n = sweeps.len();
    let mean = sweeps.iter().map(|&s| s as f64).sum::<f64>() / n as f64;
    println!(
        "sweeps per step over {n} steps: mean {mean:.1}, median {}, p90 {}, max {}",
        sweeps[n / 2],
        sweeps[(9 * n) / 10],
        sweeps[n - 1]
    );
    Ok(())
}

/// Wall forces, contact keys, impulses and grain velocities after one step.
type Solved = (Vec<f64>, Vec<u64>, Vec<[f64; 3]>, Vec<[f64; 3]>);

/// One step from the same state with K sweeps, against a 30 000-sweep reference.
fn budget_errors(
    world: &wetgran::world::World,
    params: &wetgran::params::Params,
) -> anyhow::Result<()> {
    let solve = |k: u32| -> anyhow::Result<Solved> {
        let mut w = world.clone();
        let mut p = params.clone();
        p.solver.tolerance = 0.0;
        p.solver.max_norm_tolerance = 0.0;
        p.solver.max_sweeps = k;
        p.solver.min_sweeps = 1;
        let mut ws = Workspace::default();
        step(&mut w, &p, &mut ws)?;
        let imp = w.contacts.impulse.iter().map(|v| [v.x, v.y, v.z]).collect();
        let vel = w.particles.vel.iter().map(|v| [v.x, v.y, v.z]).collect();
        Ok((
            ws.stats.solid.wall_force.clone(),
            w.contacts.keys.clone(),
            imp,
            vel,
        ))
    };
    let (f_ref, k_ref, p_ref, v_ref) = solve(30_000)?;
    let len = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let v_rms = (v_ref.iter().map(|&v| len(v) * len(v)).sum::<f64>() / v_ref.len() as f64).sqrt();
    let mean_f = f_ref.iter().map(|f| f.abs()).sum::<f64>() / f_ref.len() as f64;
    let sum_p: f64 = p_ref
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .sum();
    println!("# reference wall forces {f_ref:.3?}; rms grain speed {v_rms:.3e}");
    println!("K  max_wall_force_error/mean  L1_impulse_error/L1  rms_velocity_error/rms_speed");
    for k in [10u32, 30, 100, 200, 300, 500, 1000, 3000, 10_000] {
        let (f, keys, p, v) = solve(k)?;
        let v_err = (v
            .iter()
            .zip(&v_ref)
            .map(|(a, b)| {
                let d = len([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
                d * d
            })
            .sum::<f64>()
            / v.len() as f64)
            .sqrt()
            / v_rms;
        let fe = f
            .iter()
            .zip(&f_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / mean_f;
        // Impulse error over the union of contacts (missing = zero), keys sorted in both.
        let (mut i, mut j, mut err) = (0, 0, 0.0);
        while i < keys.len() || j < k_ref.len() {
            let (a, b) = if j >= k_ref.len() || (i < keys.len() && keys[i] < k_ref[j]) {
                i += 1;
                (p[i - 1], [0.0; 3])
            } else if i >= keys.len() || k_ref[j] < keys[i] {
                j += 1;
                ([0.0; 3], p_ref[j - 1])
            } else {
                i += 1;
                j += 1;
                (p[i - 1], p_ref[j - 1])
            };
            let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            err += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        }
        println!("{k} {fe:.3e} {:.3e} {v_err:.3e}", err / sum_p);
    }
    Ok(())
}
