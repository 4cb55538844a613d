//! Where a step's time goes, dry against wet (issue 5: "a dry scene pays nothing"; the cost
//! of the liquid stage as a fraction of step time).
//!
//! `cargo bench --bench stages [-- SCENARIO.toml ...]` (default: the small dry and wet triaxial
//! scenarios): runs each scenario through all its phases and prints the wall time per stage,
//! the share of the liquid + event stages, and the time outside the stages (wetting, i1 check).

use std::path::Path;
use std::time::Instant;
use wetgran::scenario::{build_world, phases, Scenario};
use wetgran::step::{step, Workspace};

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
    println!("scenario                     steps   total_s  detect  external     nlgs  integrate   liquid   events  liquid+events_share  outside_stages_s");
    for f in files {
        let sc = Scenario::load(Path::new(&f)).unwrap_or_else(|e| panic!("{e}"));
        let params = sc.params();
        let mut world = build_world(&sc).unwrap_or_else(|e| panic!("{e}"));
        let mut ws = Workspace::default();
        let t = Instant::now();
        let mut steps = 0u64;
        while !phases::finished(&world, &params) {
            step(&mut world, &params, &mut ws).unwrap_or_else(|e| panic!("{f}: {e}"));
            steps += 1;
        }
        let total = t.elapsed().as_secs_f64();
        let st = ws.timers.named().map(|(_, d)| d.as_secs_f64());
        let staged: f64 = st.iter().sum();
        println!(
            "{:<27} {:>6} {:>9.2} {:>7.3} {:>9.3} {:>8.2} {:>10.3} {:>8.4} {:>8.4} {:>19.5} {:>17.2}",
            sc.name,
            steps,
            total,
            st[0],
            st[1],
            st[2],
            st[3],
            st[4],
            st[5],
            (st[4] + st[5]) / staged,
            total - staged
        );
    }
}
