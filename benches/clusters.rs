//! The cluster model on a real packing: the liquid content the N = 5000 Contact Dynamics
//! packing reaches before a pore-filling criterion fires, and the cost of a wet shear step
//! against a dry one.
//!
//! `cargo bench --bench clusters [-- k=STEPS]`: the packing of `tests/data/cd_n5000_e0.csv.zst`
//! in box walls just enclosing it, settled once under σ = 20 on six stress walls, then cloned
//! for every case of the shear (z_min fixed, z_max at constant strain rate):
//! 1. the liquid put in at a high target with `pore_filling = "stop"`: the criterion that fires
//!    and the W_c reached, with the bridges and clusters then;
//! 2. K shear steps dry, and wet at 0.98, 1.0 and 1.2 × that W_c with `pore_filling = "pin"`,
//!    the first shear step (the wetting) timed apart: per-stage seconds, per-step mean, the
//!    liquid stages' share and wet/dry.
//!
//! `cargo bench --bench clusters -- sweep [wc=0.01,0.03,…] [max_s=SECONDS] [k=STEPS]`: the
//! condensation with filled pores (`pore_filling = "fill"`) to each liquid content in turn,
//! from the same settled packing: structures by morphology, the liquid's share in isolated
//! bridges, the largest cluster, filled and trapped cells, and the time it took; then K shear
//! steps at the last content reached against K dry ones. A content whose wetting takes longer
//! than `max_s` (default 3600) ends the sweep.

use std::time::Instant;
use wetgran::analysis::observe::{coordination, liquid_counts};
use wetgran::params::Params;
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::{step, StageTimers, StepError, Workspace};
use wetgran::world::World;

const SIGMA: f64 = 20.0;
/// 2000 m_p of a unit grain.
const WALL_MASS: f64 = 8377.58;
const DT: f64 = 0.01;
const RATE: f64 = 2e-3;
const SETTLE_STEPS: u64 = 30;
/// Liquid content asked for in case 1: above what the packing holds without filled pores.
const TARGET: f64 = 0.2;
/// The wet cases' liquid content, × the W_c reached (`pore_filling = "pin"`).
const WET_FACTORS: [f64; 3] = [0.98, 1.0, 1.2];
const SOLVER: &str = "tolerance = 1e-4\nmax_norm_tolerance = 1e-2\nmax_sweeps = 2000\n\
                      acceleration = \"nesterov\"\n";

fn load() -> (Vec<[f64; 3]>, Vec<f64>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cd_n5000_e0.csv.zst");
    let s = wetgran::cli::network::load_spheres_csv(&path).unwrap_or_else(|e| panic!("{e}"));
    (s.pos.iter().map(|p| [p.x, p.y, p.z]).collect(), s.radius)
}

/// The scenario: a `list` packing, phases settle and shear, and `liquid` as the `[liquid]`
/// table's extra keys (None: dry).
fn scenario(
    pos: &[[f64; 3]],
    radius: &[f64],
    lo: [f64; 3],
    hi: [f64; 3],
    liquid: Option<&str>,
) -> String {
    let mut s = format!(
        "name = \"clusters-n5000\"\nseed = 11\ndt = {DT:?}\n[material]\ndensity = 1.0\n\
         friction = 0.3\n[solver]\n{SOLVER}[walls.box]\nmin = {lo:?}\nmax = {hi:?}\n"
    );
    if let Some(extra) = liquid {
        s += &format!(
            "[liquid]\nstart_phase = \"shear\"\ncontact_angle_deg = 5.0\nlaw = \"willett\"\n{extra}\n"
        );
    }
    s += "[particles]\nkind = \"list\"\n";
    for (p, r) in pos.iter().zip(radius) {
        s += &format!("[[particles.grains]]\npos = {p:?}\nradius = {r:?}\n");
    }
    let stress = format!("{{ control = \"stress\", stress = {SIGMA:?}, mass = {WALL_MASS:?} }}");
    s += &format!("[[phases]]\nname = \"settle\"\nstop = {{ max_steps = {SETTLE_STEPS} }}\n");
    for w in ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"] {
        s += &format!("walls.{w} = {stress}\n");
    }
    s += "[[phases]]\nname = \"shear\"\nstop = { max_steps = 1000000 }\n";
    s += "walls.z_min = { control = \"fixed\" }\n";
    s += &format!("walls.z_max = {{ control = \"strain_rate\", rate = {RATE:?} }}\n");
    for w in ["x_min", "x_max", "y_min", "y_max"] {
        s += &format!("walls.{w} = {stress}\n");
    }
    s
}

fn params(text: &str) -> (Scenario, Params) {
    let sc = Scenario::parse(text, "clusters bench").unwrap_or_else(|e| panic!("{e}"));
    let p = sc.params();
    (sc, p)
}

fn print_liquid(world: &World) {
    let Some(l) = &world.liquid else {
        return;
    };
    let c = liquid_counts(world);
    println!(
        "  bridges {}, clusters {} (trimers {}, pentamers {}, heptamers {}, larger {}), \
         cluster volume fraction {:.4}, largest cluster volume {:.4}",
        l.bridges.len(),
        l.clusters.len(),
        c.trimers,
        c.pentamers,
        c.heptamers,
        c.larger,
        c.cluster_fraction,
        c.largest
    );
}

/// What K shear steps after the first cost.
struct Run {
    first_s: f64,
    total_s: f64,
    timers: StageTimers,
    sweeps: u64,
}

/// From the settled world: the first shear step timed apart, then `k` steps.
fn shear(name: &str, settled: &World, p: &Params, k: u64) -> (Run, World) {
    let mut w = settled.clone();
    let mut ws = Workspace::default();
    let t = Instant::now();
    step(&mut w, p, &mut ws).unwrap_or_else(|e| panic!("first shear step: {e}"));
    let first_s = t.elapsed().as_secs_f64();
    if w.liquid.is_some() {
        let rounds = ws.stats.bridges.map_or(0, |b| b.condense_rounds);
        println!("  {name} after its wetting step ({rounds} condensation rounds):");
        print_liquid(&w);
    }
    let mut ev = [0u64; 4];
    ws.timers = StageTimers::default();
    ws.total_sweeps = 0;
    let t = Instant::now();
    for _ in 0..k {
        step(&mut w, p, &mut ws).unwrap_or_else(|e| panic!("shear step: {e}"));
        if let Some(b) = ws.stats.bridges {
            ev[0] += b.clusters_formed as u64;
            ev[1] += b.throats_drained as u64;
            ev[2] += b.pinned as u64;
            ev[3] += b.sweep_cap_reached as u64;
        }
    }
    if w.liquid.is_some() {
        println!(
            "  {name} over the {k} steps: throats filled {}, drained {}, steps with a pinned \
             meniscus {}, steps at the event-sweep cap {}",
            ev[0], ev[1], ev[2], ev[3]
        );
    }
    let run = Run {
        first_s,
        total_s: t.elapsed().as_secs_f64(),
        timers: ws.timers.clone(),
        sweeps: ws.total_sweeps,
    };
    (run, w)
}

/// The condensation with filled pores to each of `contents`, then `k` wet steps at the last.
#[allow(clippy::too_many_arguments)]
fn sweep(
    pos: &[[f64; 3]],
    radius: &[f64],
    lo: [f64; 3],
    hi: [f64; 3],
    settled: &World,
    dry: &Params,
    contents: &[f64],
    max_s: f64,
    k: u64,
) {
    println!(
        "{:>6} {:>8} {:>7} {:>8} {:>7} {:>6} {:>7} {:>6} {:>6} {:>8} {:>9} {:>7} {:>7} {:>8} {:>9}",
        "W_c",
        "time_s",
        "rounds",
        "isolated",
        "trimers",
        "penta",
        "hepta",
        "larger",
        "tetra",
        "pore_cl",
        "bridge_sh",
        "largest",
        "filled",
        "trapped",
        "refused"
    );
    let mut last = None;
    for &wc in contents {
        let (_, wet) = params(&scenario(
            pos,
            radius,
            lo,
            hi,
            Some(&format!("liquid_content = {wc:?}\npore_filling = \"fill\"")),
        ));
        let mut w = settled.clone();
        let mut ws = Workspace::default();
        let t = Instant::now();
        let r = step(&mut w, &wet, &mut ws);
        let secs = t.elapsed().as_secs_f64();
        if let Err(e) = r {
            println!("{wc:>6} wetting failed after {secs:.1} s: {e}");
            break;
        }
        let l = w.liquid.as_ref().expect("wet");
        let c = liquid_counts(&w);
        let b = ws.stats.bridges.unwrap_or_default();
        let in_bridges: f64 = l.bridges.iter().map(|b| b.volume).sum();
        println!(
            "{wc:>6} {secs:>8.1} {:>7} {:>8} {:>7} {:>6} {:>7} {:>6} {:>6} {:>8} {:>9.4} {:>7.2} {:>7} {:>8} {:>9}",
            b.condense_rounds,
            l.bridges.len(),
            c.trimers,
            c.pentamers,
            c.heptamers,
            c.larger,
            c.tetrahedral,
            c.pore_clusters,
            in_bridges / l.total,
            c.largest,
            c.filled_cells,
            c.trapped_cells,
            b.refused_fills
        );
        last = Some((wc, wet));
        if secs > max_s {
            println!("  the wetting took over max_s = {max_s} s: the sweep ends here");
            break;
        }
    }
    println!(
        "W_c = V_liquid / V_void; bridge_sh: the liquid's share in isolated bridges; largest: the \
         largest cluster's volume (R³); refused: pore-filling criteria holding at cells where \
         liquid may not live (wall layers, degenerate cells), left pinned"
    );
    if let (Some((wc, wet)), true) = (last, k > 0) {
        let (d, _) = shear("dry", settled, dry, k);
        let name = format!("wet {wc}");
        let (r, _) = shear(&name, settled, &wet, k);
        println!(
            "K = {k} shear steps: dry {:.3} s, wet at W_c = {wc} {:.3} s (wet/dry {:.3}; goal <= 1.3); \
             stages wet: {:?}",
            d.total_s,
            r.total_s,
            r.total_s / d.total_s,
            r.timers
                .named()
                .map(|(n, t)| (n, (t.as_secs_f64() * 1000.0).round() / 1000.0))
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |key: &str| {
        args.iter()
            .find_map(|a| a.strip_prefix(key).map(str::to_string))
    };
    let k: u64 = arg("k=").map_or(50, |v| v.parse().expect("k=STEPS"));
    let sweep_mode = args.iter().any(|a| a == "sweep");
    let (pos, radius) = load();
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, r) in pos.iter().zip(&radius) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a] - r);
            hi[a] = hi[a].max(p[a] + r);
        }
    }
    let side: Vec<f64> = (0..3).map(|a| hi[a] - lo[a]).collect();
    println!(
        "clusters: N = {}, R_max = {rmax}, box {lo:.4?} .. {hi:.4?} (sides {side:.4?}), \
         μ = 0.3, σ = {SIGMA} (wall mass {WALL_MASS}), dt = {DT}, solver nesterov \
         (tol 1e-4, max-norm 1e-2, ≤ 2000 sweeps), settle {SETTLE_STEPS} steps, shear \
         z_max rate {RATE}, K = {k} steps, θ = 5°, willett",
        pos.len()
    );

    let (dry_sc, dry) = params(&scenario(&pos, &radius, lo, hi, None));
    let mut world = build_world(&dry_sc).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = Workspace::default();
    let t = Instant::now();
    for _ in 0..SETTLE_STEPS {
        step(&mut world, &dry, &mut ws).unwrap_or_else(|e| panic!("settle: {e}"));
    }
    let (z, carrying) = coordination(&world);
    println!(
        "settle: {SETTLE_STEPS} steps in {:.2} s, coordination {z:.3} over the {carrying} \
         grains with ≥ 4 force-carrying contacts, mean sweeps {:.1}",
        t.elapsed().as_secs_f64(),
        ws.total_sweeps as f64 / SETTLE_STEPS as f64
    );
    let settled = world;
    if sweep_mode {
        let contents: Vec<f64> =
            arg("wc=").map_or(vec![0.01, 0.03, 0.06, 0.12, 0.22, 0.30, 0.40], |v| {
                v.split(',')
                    .map(|x| x.parse().expect("wc=W1,W2,…"))
                    .collect()
            });
        let max_s = arg("max_s=").map_or(3600.0, |v| v.parse().expect("max_s=SECONDS"));
        sweep(&pos, &radius, lo, hi, &settled, &dry, &contents, max_s, k);
        return;
    }

    // 1. The W_c reached before a pore-filling criterion fires.
    let (_, stop) = params(&scenario(
        &pos,
        &radius,
        lo,
        hi,
        Some(&format!(
            "liquid_content = {TARGET:?}\npore_filling = \"stop\""
        )),
    ));
    let mut w = settled.clone();
    let mut ws = Workspace::default();
    let t = Instant::now();
    let r = step(&mut w, &stop, &mut ws);
    let wet_s = t.elapsed().as_secs_f64();
    let rounds = ws.stats.bridges.map_or(0, |b| b.condense_rounds);
    let reached = match &r {
        Err(e @ StepError::FilledPoreNeeded { criterion, .. }) => {
            let wc = ws
                .stats
                .bridges
                .and_then(|b| b.imbibition)
                .and_then(|i| i.liquid_content);
            println!("W_c: target {TARGET}, criterion {criterion} fires, W_c reached {wc:?}");
            println!("  error: {e}");
            wc.unwrap_or_else(|| panic!("the criterion fired after the wetting: {e}"))
        }
        Err(e) => panic!("wetting: {e}"),
        Ok(()) => {
            println!("W_c: target {TARGET} reached without a pore-filling criterion");
            TARGET
        }
    };
    println!("  wetting step {wet_s:.3} s, condensation rounds {rounds}");
    print_liquid(&w);

    // 2. Wet against dry. Just below the W_c reached the packing may hold bridges only (the
    // clusters form in the last condensation rounds), so the wet step is also timed at the W_c
    // reached and above it, with the menisci where i2/i4 hold pinned.
    let (d, _) = shear("dry", &settled, &dry, k);
    let mut runs = vec![("dry".to_string(), d)];
    for f in WET_FACTORS {
        let wc = f * reached;
        let (_, wet) = params(&scenario(
            &pos,
            &radius,
            lo,
            hi,
            Some(&format!("liquid_content = {wc:?}\npore_filling = \"pin\"")),
        ));
        let name = format!("wet {f} W_c");
        let (r, w) = shear(&name, &settled, &wet, k);
        println!("  {name} after the {k} steps:");
        print_liquid(&w);
        runs.push((name, r));
    }
    let names = StageTimers::default().named().map(|(n, _)| n);
    print!(
        "{:<13} {:>8} {:>9} {:>9}",
        "case", "first_s", "total_s", "sweeps/st"
    );
    for n in names {
        print!(" {n:>9}");
    }
    println!(
        " {:>10} {:>12} {:>7}",
        "per_step_s", "liquid_share", "wet/dry"
    );
    let dry_s = runs[0].1.total_s;
    for (name, r) in &runs {
        let st = r.timers.named().map(|(_, t)| t.as_secs_f64());
        let staged: f64 = st.iter().sum();
        print!(
            "{name:<13} {:>8.3} {:>9.3} {:>9.1}",
            r.first_s,
            r.total_s,
            r.sweeps as f64 / k as f64
        );
        for x in st {
            print!(" {x:>9.4}");
        }
        println!(
            " {:>10.4} {:>12.4} {:>7.3}",
            r.total_s / k as f64,
            r.timers.liquid().as_secs_f64() / staged,
            r.total_s / dry_s
        );
    }
    println!(
        "first_s: the first shear step (the wetting, for the wet cases), not in total_s; \
         W_c reached {reached:.5}; goal wet/dry <= 1.3"
    );
}
