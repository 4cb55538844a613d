//! Contact Dynamics cost on a dense frictional packing of 5000 spheres.
//!
//! `cargo bench --bench cd_sweep [-- N STEPS THREADS]`: builds a dense random packing (overlap
//! relaxation, φ ≈ 0.55) in a box of six walls, confines it at σ = 20 with stress-controlled
//! walls (mass 2000 m_p) and μ = 0.3, lets the contact network form, then times warm-started
//! steps for each sweep order, plain and with Nesterov acceleration. Prints contacts, sweeps per
//! step, ns per contact update (NLGS time divided by sweeps × contacts; a Nesterov sweep includes
//! its extrapolation) and steps per second, with the inputs. Steps/s is the figure to compare.

mod common;

use std::time::Instant;
use wetgran::params::{Acceleration, SweepOrder};
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::{step, Workspace};

fn scenario(n: u32, phi: f64) -> String {
    common::dense_confined(
        "bench-dense",
        n,
        phi,
        "tolerance = 1e-5\nmax_norm_tolerance = 1e-3\nmax_sweeps = 5000",
        "",
    )
}

fn main() {
    let args: Vec<String> = std::env::args().filter(|a| !a.starts_with('-')).collect();
    let n: u32 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(5000);
    let steps: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(50);
    let warmup = 200;
    let phi = 0.55;
    println!("# cd_sweep: N = {n}, phi0 = {phi}, mu = 0.3, sigma = 20, dt = 0.005, tol = 1e-5 (L1) / 1e-3 (max), {warmup} warm-up steps, {steps} timed steps per order");
    let t = Instant::now();
    let sc = Scenario::parse(&scenario(n, phi), "bench").unwrap();
    let world0 = build_world(&sc).unwrap();
    println!(
        "packing: {} grains by overlap relaxation in {:.2} s",
        world0.particles.len(),
        t.elapsed().as_secs_f64()
    );
    // Warm up once (random order), then time each order from the same state.
    let params = sc.params();
    let mut world = world0;
    let mut ws = Workspace::default();
    let t = Instant::now();
    for _ in 0..warmup {
        step(&mut world, &params, &mut ws).unwrap();
    }
    println!(
        "warm-up: {warmup} steps in {:.1} s, {} contacts ({} closed), {} sweeps in the last step",
        t.elapsed().as_secs_f64(),
        ws.stats.solve.contacts,
        ws.stats.solid.closed,
        ws.stats.solve.sweeps
    );
    let threads: u32 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(2);
    println!("order              contacts  closed  sweeps/step  max_sweeps  unconverged  ns/contact-update  steps/s  nlgs_share");
    let (plain, nesterov) = (Acceleration::None, Acceleration::Nesterov);
    for (order, th, accel) in [
        (SweepOrder::Random, 1, plain),
        (SweepOrder::RandomGrains, 1, plain),
        (SweepOrder::Coloured, 1, plain),
        (SweepOrder::Coloured, threads, plain),
        (SweepOrder::Sorted, 1, plain),
        (SweepOrder::Random, 1, nesterov),
        (SweepOrder::Coloured, threads, nesterov),
    ] {
        let mut p = params.clone();
        p.solver.order = order;
        p.solver.acceleration = accel;
        p.threads = th;
        let mut w = world.clone();
        let mut ws = Workspace::default();
        let (mut updates, mut sweeps, mut max_sweeps, mut unconv) = (0u64, 0u64, 0u32, 0u32);
        let mut contacts = 0u64;
        let t = Instant::now();
        for _ in 0..steps {
            step(&mut w, &p, &mut ws).unwrap();
            let s = ws.stats.solve;
            updates += s.sweeps as u64 * s.contacts as u64;
            sweeps += s.sweeps as u64;
            contacts += s.contacts as u64;
            max_sweeps = max_sweeps.max(s.sweeps);
            unconv += (!s.converged) as u32;
        }
        let wall = t.elapsed().as_secs_f64();
        let nlgs = ws.timers.nlgs.as_secs_f64();
        println!(
            "{:<18} {:>8} {:>7} {:>12.1} {:>11} {:>12} {:>18.1} {:>8.2} {:>10.2}",
            format!(
                "{order:?}/{th}{}",
                if accel == nesterov { "/nesterov" } else { "" }
            ),
            contacts / steps,
            ws.stats.solid.closed,
            sweeps as f64 / steps as f64,
            max_sweeps,
            unconv,
            nlgs * 1e9 / updates as f64,
            steps as f64 / wall,
            nlgs / wall
        );
    }
}
