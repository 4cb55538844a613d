//! Convergence trace of the NLGS solve: runs a scenario from a packing for some steps and
//! prints, for the chosen steps, the residuals at every check (sweep, relative L1 change,
//! max-norm change), then the distribution of sweeps per step.
//!
//! `cargo run --release --example conv_trace -- SCENARIO.toml PACKING.wgc STEPS [TRACE_EVERY]`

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
    let every: u64 = args.get(4).map(|a| a.parse()).transpose()?.unwrap_or(0);
    let ck = wetgran::io::checkpoint::load(Path::new(&args[2]))?;
    let mut world = wetgran::scenario::build_world(&sc)?;
    world.particles = ck.world.particles;
    world.contacts = ck.world.contacts;
    for (w, old) in world.walls.iter_mut().zip(ck.world.walls) {
        w.offset = old.offset;
        w.normal = old.normal;
    }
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
