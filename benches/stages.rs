//! Where a step's time goes, dry against wet ("a dry scene pays nothing"; the cost of the
//! liquid stages as a fraction of step time).
//!
//! `cargo bench --bench stages [-- SCENARIO.toml ...]` (default: the small dry and wet triaxial
//! scenarios): runs each scenario through all its phases and prints the wall time per stage
//! (every timer of `StageTimers`, in stage order; `phase` includes the wetting and its i1
//! check), the share of the liquid stages (geometry + events + forces) and the time outside
//! the stages.

use std::path::Path;
use std::time::Instant;
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::{phase, step, Workspace};

fn main() {
    let mut files: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a.ends_with(".toml"))
        .collect();
    if files.is_empty() {
        files = vec![
            "scenarios/triaxial_small_dry.toml".into(),
            "scenarios/triaxial_small_wet.toml".into(),
        ];
    }
    let names = wetgran::step::StageTimers::default()
        .named()
        .map(|(n, _)| n);
    print!("{:<27} {:>6} {:>9}", "scenario", "steps", "total_s");
    for n in names {
        print!(" {n:>9}");
    }
    println!(" {:>12} {:>16}", "liquid_share", "outside_stages_s");
    for f in files {
        let sc = Scenario::load(Path::new(&f)).unwrap_or_else(|e| panic!("{e}"));
        let params = sc.params();
        let mut world = build_world(&sc).unwrap_or_else(|e| panic!("{e}"));
        let mut ws = Workspace::default();
        let t = Instant::now();
        let mut steps = 0u64;
        while !phase::finished(&world, &params) {
            step(&mut world, &params, &mut ws).unwrap_or_else(|e| panic!("{f}: {e}"));
            steps += 1;
        }
        let total = t.elapsed().as_secs_f64();
        let st = ws.timers.named().map(|(_, d)| d.as_secs_f64());
        let staged: f64 = st.iter().sum();
        print!("{:<27} {:>6} {:>9.2}", sc.name, steps, total);
        for x in st {
            print!(" {x:>9.4}");
        }
        let liquid = ws.timers.liquid().as_secs_f64();
        println!(" {:>12.5} {:>16.2}", liquid / staged, total - staged);
    }
}
