//! Delaunay build and pore-geometry refresh timings on a realistic packing.
//!
//! Run: `cargo bench --bench delaunay` (release profile, one thread). Packing: equal spheres
//! (R = 1) on an FCC lattice dilated to solid fraction 0.55, each centre jittered uniformly by up
//! to the clearance so grains never overlap (seeded ChaCha8). Ids are shuffled (worst case for
//! memory locality: canonical cell numbering follows the ids) and, for 5 000, also left in
//! generation (lattice) order.
//!
//! One case, run once (for `valgrind --tool=callgrind` instruction counts): pass `build5k`,
//! `build100k` or `refresh5k` as an argument, e.g.
//! `valgrind --tool=callgrind $CARGO_TARGET_DIR/release/deps/delaunay-<hash> build5k`.
//! `build*` time one build; `refresh5k` builds (outside the measurement when callgrind is run with
//! `--toggle-collect=*refresh_avx2*`, or `*refresh_baseline*` without AVX2) and refreshes once.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use wetgran::geometry::delaunay::Triangulation;
use wetgran::geometry::pore::PoreNetwork;

fn unif(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// `n` centres of radius-1 spheres at solid fraction `phi` (≤ 0.74), seeded.
fn packing(n: usize, phi: f64, seed: u64, shuffle: bool) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = libm::cbrt(0.740_480_489_693_061 / phi);
    let a = 2.0 * 2f64.sqrt() * s; // cubic FCC cell edge: nearest neighbours at 2s
    let m = libm::ceil(libm::cbrt(n as f64 / 4.0)) as usize;
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let half = (s - 1.0) / 3f64.sqrt();
    let mut pts = Vec::with_capacity(4 * m * m * m);
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                for b in &basis {
                    let mut jit = || (2.0 * unif(&mut rng) - 1.0) * half;
                    pts.push([
                        (i as f64 + b[0]) * a + jit(),
                        (j as f64 + b[1]) * a + jit(),
                        (k as f64 + b[2]) * a + jit(),
                    ]);
                }
            }
        }
    }
    pts.truncate(n);
    let last = if shuffle { pts.len() } else { 0 };
    for i in (1..last).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        pts.swap(i, j);
    }
    pts
}

fn stats(mut t: Vec<f64>) -> (f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    (t[0], t[t.len() / 2], t[t.len() - 1])
}

/// A single case, run once (see the module docs).
fn single(case: &str) {
    match case {
        "build5k" | "build100k" => {
            let n = if case == "build5k" { 5_000 } else { 100_000 };
            let pts = packing(n, 0.55, 42, true);
            let t = Triangulation::build(&pts).expect("packing triangulates");
            println!("{case}: {} cells", t.num_cells());
        }
        "refresh5k" => {
            let (mut net, moved, radius) = refresh_setup();
            let report = net.refresh(&moved, &radius).expect("valid input");
            println!("{case}: {report:?}");
        }
        _ => panic!("unknown case {case:?}: build5k, build100k or refresh5k"),
    }
}

/// The 5 000-grain network and a slightly moved copy of its positions (as between two steps).
fn refresh_setup() -> (PoreNetwork, Vec<[f64; 3]>, Vec<f64>) {
    let pts = packing(5_000, 0.55, 42, true);
    let radius = vec![1.0; pts.len()];
    let tri = Triangulation::build(&pts).expect("packing triangulates");
    let net = PoreNetwork::new(tri, &pts, &radius).expect("valid radii");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let moved: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| {
            let mut d = || (2.0 * unif(&mut rng) - 1.0) * 1e-3;
            [p[0] + d(), p[1] + d(), p[2] + d()]
        })
        .collect();
    (net, moved, radius)
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument names a single case.
    if let Some(case) = std::env::args().skip(1).find(|a| !a.starts_with('-')) {
        single(&case);
        return;
    }
    for &(n, reps, shuffle) in &[
        (5_000usize, 30usize, true),
        (5_000, 30, false),
        (100_000, 5, true),
    ] {
        let pts = packing(n, 0.55, 42, shuffle);
        let mut times = Vec::new();
        let mut cells = 0;
        for _ in 0..reps {
            let t0 = Instant::now();
            let t = Triangulation::build(&pts).expect("packing triangulates");
            times.push(t0.elapsed().as_secs_f64());
            cells = t.num_cells();
            std::hint::black_box(&t);
        }
        let (lo, med, hi) = stats(times);
        println!(
            "delaunay build  n={n:>6} ({}): {cells:>7} cells  min {:.2} ms  median {:.2} ms  max {:.2} ms",
            if shuffle { "shuffled ids " } else { "lattice order" },
            lo * 1e3,
            med * 1e3,
            hi * 1e3
        );
    }

    let pts = packing(5_000, 0.55, 42, true);
    let (mut net, moved, radius) = refresh_setup();
    // The dispatched refresh (AVX2 build where the CPU has it) and the baseline build, whose
    // results are the same bits; interleaved so machine noise hits both alike.
    let (mut fast, mut base) = (Vec::new(), Vec::new());
    for r in 0..400 {
        let p = if (r / 2) % 2 == 0 { &moved } else { &pts };
        let t0 = Instant::now();
        let report = if r % 2 == 0 {
            net.refresh(p, &radius)
        } else {
            net.refresh_portable(p, &radius)
        };
        let dt = t0.elapsed().as_secs_f64();
        if r % 2 == 0 {
            fast.push(dt);
        } else {
            base.push(dt);
        }
        let _ = std::hint::black_box(report);
    }
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    for (what, times) in [
        (if avx2 { "AVX2 build" } else { "dispatched" }, fast),
        ("baseline build", base),
    ] {
        let (lo, med, hi) = stats(times);
        println!(
            "pore refresh    n={:>6}: {:>7} cells {:>7} faces {:>7} edges  min {:.3} ms  median {:.3} ms  max {:.3} ms  ({what})",
            pts.len(),
            net.topology().num_cells(),
            net.topology().num_faces(),
            net.topology().num_edges(),
            lo * 1e3,
            med * 1e3,
            hi * 1e3
        );
    }
}
