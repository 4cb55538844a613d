//! Delaunay build and pore-geometry refresh timings on a real packing.
//!
//! Run: `cargo bench --bench delaunay` (release profile, one thread).
//!
//! Inputs:
//! - **CD packing** (the headline figures): `tests/data/cd_n5000_e0.csv.zst`, the 5 000
//!   grains of `scenarios/study/n5000_prepare.toml` (Contact Dynamics compaction at σ = 20 in
//!   six walls, φ = 0.603) at the start of the dry σ3 = 20 shear, and `cd_n5000_e1.csv.zst`, the
//!   same grains at ε_A = 1 % of that shear (step 500): provenance in the files' `#` lines.
//!   Wall layers make it harder than a bulk set: centres against a wall are coplanar to the
//!   solver's tolerance, so flat cells, near ties and poke-through candidates are common.
//!   Builds use the simulation's ids and shuffled ids (worst case for memory locality:
//!   canonical cell numbering follows the ids). 100 000: the packing tiled 5 × 2 × 2, each copy
//!   shifted by the packing's extent plus one diameter, ids shuffled. Refresh: the network of
//!   the ε_A = 0 positions refreshed at ε_A = 1 % (grains moved as in the run, topology kept)
//!   and at ε_A = 0 itself, timed separately; it keeps the simulation's ids, which are in
//!   random spatial order (consecutive ids 21 R apart on average in a 33 R box), as shuffled as
//!   the lattice case's.
//! - **Liquid region** (`time_region`): one step's network work in a wet run between walls,
//!   `update_eligibility` for six walls one radius beyond the extreme centres, then
//!   `refresh(.., RefreshScope::Region)`, at ε_A = 1 % on the network of ε_A = 0; with the walls unchanged, with
//!   a few grains changing eligibility, and against the full refresh, interleaved.
//! - **Jittered FCC** (the first cases, kept for comparison): equal spheres (R = 1) on
//!   an FCC lattice dilated to φ = 0.55, each centre jittered uniformly by up to the clearance
//!   (seeded ChaCha8); refresh at positions moved by ±1e-3.
//! - **Unequal radii** (`cd_refresh_unequal`): the CD refresh with each radius drawn from
//!   [0.9, 1] R, the path a polydisperse (e.g. tomography) packing takes.
//!
//! Builds are timed after one untimed build of the same input, the 5 000-point cases before
//! the 100 000-point ones (see `time_builds`: the allocator's state changes the count of fresh
//! pages a build touches). To time them in a heap that glibc does not trim, run the binary with
//! `MALLOC_TRIM_THRESHOLD_=4000000000 MALLOC_MMAP_THRESHOLD_=4000000000
//! MALLOC_TOP_PAD_=64000000`.
//!
//! One case, run once (for `valgrind --tool=callgrind` instruction counts): pass `build5k`,
//! `build100k`, `refresh5k` (CD packing: build with shuffled ids, tiled build, refresh of the
//! network with simulation ids at ε_A = 1 %) or
//! `lattice-build5k`, `lattice-build100k`, `lattice-refresh5k`, e.g.
//! `valgrind --tool=callgrind $CARGO_TARGET_DIR/release/deps/delaunay-<hash> build5k`.
//! `*refresh5k` builds (outside the measurement when callgrind is run with
//! `--toggle-collect=*refresh_avx2*`, or `*refresh_baseline*` without AVX2; valgrind hides
//! AVX-512 from the program, so the AVX-512 build cannot be counted) and refreshes once.
//! `region5k` builds the CD network and runs one region step at ε_A = 1 % (with
//! `--toggle-collect=*refresh_avx2*` callgrind counts the build's full refresh and the region
//! refresh). For `perf record`: `region5k-perf` runs 2 000 region steps, `refresh5k-perf`
//! refreshes the CD network 2 000 times (ε_A = 1 % and 0 alternately; `unequal-refresh5k-perf`
//! the same with unequal radii, `unequal-refresh5k` once) and `build5k-perf`
//! builds it (shuffled ids) 300 times.

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::time::Instant;
use wetgran::geometry::delaunay::Triangulation;
use wetgran::geometry::pore::{PoreNetwork, RefreshScope, WallExclusion, WallPlane};
use wetgran::geometry::samples::{self, jittered_fcc_points, uniform as unif};

/// `n` centres of radius-1 spheres at solid fraction `phi` (≤ 0.74), seeded.
fn lattice(n: usize, phi: f64, seed: u64, shuffle: bool) -> Vec<[f64; 3]> {
    jittered_fcc_points(n, phi, seed, shuffle)
}

/// Centres and radii of a packing file in `tests/data`.
fn cd_file(name: &str) -> (Vec<[f64; 3]>, Vec<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let s = wetgran::cli::network::load_spheres_csv(&path).unwrap_or_else(|e| panic!("{e}"));
    (s.pos.iter().map(|p| [p.x, p.y, p.z]).collect(), s.radius)
}

/// The CD packing at ε_A = 0 with its ids shuffled or not, or tiled to 100 000 (shuffled).
fn cd_packing(n: usize, shuffle: bool) -> Vec<[f64; 3]> {
    let (mut pts, _) = cd_file("cd_n5000_e0.csv.zst");
    if n == 100_000 {
        let (lo, hi) = pts
            .iter()
            .fold(([f64::MAX; 3], [f64::MIN; 3]), |(lo, hi), p| {
                (
                    [0, 1, 2].map(|k| lo[k].min(p[k])),
                    [0, 1, 2].map(|k| hi[k].max(p[k])),
                )
            });
        let step = [0, 1, 2].map(|k| hi[k] - lo[k] + 2.0);
        let base = pts.clone();
        pts.clear();
        for i in 0..5 {
            for j in 0..2 {
                for k in 0..2 {
                    let d = [i as f64 * step[0], j as f64 * step[1], k as f64 * step[2]];
                    pts.extend(base.iter().map(|p| [p[0] + d[0], p[1] + d[1], p[2] + d[2]]));
                }
            }
        }
    } else {
        assert_eq!(n, pts.len());
    }
    if shuffle {
        samples::shuffle(&mut pts, &mut ChaCha8Rng::seed_from_u64(42));
    }
    pts
}

fn stats(mut t: Vec<f64>) -> (f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    (t[0], t[t.len() / 2], t[t.len() - 1])
}

/// A network with two position sets to refresh it at: (network, moved, original, radii).
struct RefreshCase {
    net: PoreNetwork,
    moved: Vec<[f64; 3]>,
    built: Vec<[f64; 3]>,
    radius: Vec<f64>,
}

/// The CD network at ε_A = 0 and the grains at ε_A = 1 %.
fn cd_refresh() -> RefreshCase {
    let (built, radius) = cd_file("cd_n5000_e0.csv.zst");
    let (moved, r1) = cd_file("cd_n5000_e1.csv.zst");
    assert_eq!(radius, r1, "the two files hold the same grains");
    let tri = Triangulation::build(&built).expect("packing triangulates");
    let net = PoreNetwork::new(tri, &built, &radius).expect("valid radii");
    RefreshCase {
        net,
        moved,
        built,
        radius,
    }
}

/// The CD case with unequal radii, each grain's radius drawn uniformly from [0.9, 1] (seeded):
/// the refresh's path for polydisperse packings (tomography input), which gathers a radius
/// per vertex and finishes every cell and face in scalar code. Shrunk radii keep the centres a
/// valid packing; the time is what this input is for (its geometry is not a CD packing's).
fn cd_refresh_unequal() -> RefreshCase {
    let mut c = cd_refresh();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    c.radius = c
        .radius
        .iter()
        .map(|r| r * (1.0 - 0.1 * unif(&mut rng)))
        .collect();
    c.net = PoreNetwork::new(c.net.topology().clone(), &c.built, &c.radius).expect("valid radii");
    c
}

/// The jittered-FCC network and its centres moved by up to ±1e-3.
fn lattice_refresh() -> RefreshCase {
    let built = lattice(5_000, 0.55, 42, true);
    let radius = vec![1.0; built.len()];
    let tri = Triangulation::build(&built).expect("packing triangulates");
    let net = PoreNetwork::new(tri, &built, &radius).expect("valid radii");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let moved: Vec<[f64; 3]> = built
        .iter()
        .map(|p| {
            let mut d = || (2.0 * unif(&mut rng) - 1.0) * 1e-3;
            [p[0] + d(), p[1] + d(), p[2] + d()]
        })
        .collect();
    RefreshCase {
        net,
        moved,
        built,
        radius,
    }
}

/// Six wall planes against the outer grains of `pts` (R = 1), as in the CD compaction that
/// made the packing: each one radius beyond the extreme centres.
fn walls_around(pts: &[[f64; 3]]) -> Vec<WallPlane> {
    WallPlane::box_around(pts, 1.0)
        .expect("finite packing")
        .to_vec()
}

/// One step's network work in a wet run between walls: the eligibility for the walls at these
/// positions, then the liquid-region refresh.
fn region_step(c: &mut RefreshCase, p: &[[f64; 3]], walls: &[WallPlane]) -> usize {
    c.net
        .update_eligibility(p, walls, WallExclusion::for_radius(1.0))
        .expect("valid planes");
    let r = c
        .net
        .refresh(p, &c.radius, RefreshScope::Region)
        .expect("valid input");
    std::hint::black_box(r).inverted_cells as usize
}

/// A single case, run once (see the module docs).
fn single(case: &str) {
    let build = |pts: Vec<[f64; 3]>| {
        let t = Triangulation::build(&pts).expect("packing triangulates");
        println!("{case}: {} cells", t.num_cells());
    };
    let refresh = |mut c: RefreshCase| {
        let report = c
            .net
            .refresh(&c.moved, &c.radius, RefreshScope::All)
            .expect("valid input");
        println!("{case}: {report:?}");
    };
    match case {
        "build5k" => build(cd_packing(5_000, true)),
        "build100k" => build(cd_packing(100_000, true)),
        "refresh5k" => refresh(cd_refresh()),
        "region5k" => {
            let mut c = cd_refresh();
            let w = walls_around(&c.moved);
            let moved = c.moved.clone();
            region_step(&mut c, &moved, &w);
            println!("{case}: {:?}", c.net.last_refresh());
        }
        "build5k-perf" => {
            let pts = cd_packing(5_000, true);
            for _ in 0..300 {
                std::hint::black_box(Triangulation::build(&pts).expect("packing triangulates"));
            }
        }
        "unequal-refresh5k" => refresh(cd_refresh_unequal()),
        "refresh5k-perf" | "unequal-refresh5k-perf" => {
            let mut c = if case == "refresh5k-perf" {
                cd_refresh()
            } else {
                cd_refresh_unequal()
            };
            for k in 0..2000 {
                let p = if k % 2 == 0 { &c.moved } else { &c.built };
                std::hint::black_box(c.net.refresh(p, &c.radius, RefreshScope::All).unwrap());
            }
        }
        "lattice-build5k" => build(lattice(5_000, 0.55, 42, true)),
        "lattice-build100k" => build(lattice(100_000, 0.55, 42, true)),
        "lattice-refresh5k" => refresh(lattice_refresh()),
        "region5k-perf" => {
            let mut c = cd_refresh();
            let (moved, built) = (c.moved.clone(), c.built.clone());
            let w = [walls_around(&moved), walls_around(&built)];
            for k in 0..2000 {
                let p = if k % 2 == 0 { &moved } else { &built };
                region_step(&mut c, p, &w[k % 2]);
            }
        }
        _ => panic!(
            "unknown case {case:?}: build5k, build100k, refresh5k, unequal-refresh5k, region5k, \
             build5k-perf, refresh5k-perf, unequal-refresh5k-perf, region5k-perf, \
             lattice-build5k, lattice-build100k, lattice-refresh5k"
        ),
    }
}

/// Times `reps` builds after one untimed build: glibc's allocator adapts its mmap and trim
/// thresholds to the first large blocks freed, so the first build of a size pays more fresh
/// pages than the rest (≈ 1 µs each here), and without the warm-up the first case measured
/// would pay for it and the later ones not.
fn time_builds(what: &str, pts: &[[f64; 3]], reps: usize) {
    std::hint::black_box(Triangulation::build(pts).expect("packing triangulates"));
    let mut times = Vec::new();
    let mut cells = 0;
    for _ in 0..reps {
        let t0 = Instant::now();
        let t = Triangulation::build(pts).expect("packing triangulates");
        times.push(t0.elapsed().as_secs_f64());
        cells = t.num_cells();
        std::hint::black_box(&t);
    }
    let (lo, med, hi) = stats(times);
    println!(
        "delaunay build  n={:>6} {what:<32} {cells:>7} cells  min {:.2} ms  median {:.2} ms  max {:.2} ms",
        pts.len(),
        lo * 1e3,
        med * 1e3,
        hi * 1e3
    );
}

/// Refreshes at the moved and at the built positions, each by `refresh` (the widest
/// instruction-set build this CPU runs) and by the scalar reference (the baseline build),
/// whose results are the same bits; interleaved so machine noise hits them all alike.
fn time_refreshes(what: &str, c: &mut RefreshCase, reps: usize) {
    let builds = [PoreNetwork::refresh_build(), "baseline"];
    let ni = builds.len();
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); 2 * ni];
    let mut reports = [None; 2];
    for r in 0..2 * ni * reps {
        let (at, k) = ((r / ni) % 2, r % ni);
        let p = if at == 0 { &c.moved } else { &c.built };
        let t0 = Instant::now();
        let report = if k == 0 {
            c.net.refresh(p, &c.radius, RefreshScope::All)
        } else {
            c.net.refresh_reference(p, &c.radius, RefreshScope::All)
        };
        times[at * ni + k].push(t0.elapsed().as_secs_f64());
        reports[at] = Some(std::hint::black_box(report).expect("valid input"));
    }
    let t = c.net.topology();
    let (nc, nf, ne) = (t.num_cells(), t.num_faces(), t.num_edges());
    for (slot, times) in times.into_iter().enumerate() {
        let (at, isa) = (slot / ni, builds[slot % ni]);
        let (lo, med, hi) = stats(times);
        let pos = if at == 0 { "moved" } else { "as built" };
        let widest = if slot % ni == 0 {
            ", what refresh takes here"
        } else {
            ", the reference"
        };
        println!(
            "pore refresh    n={:>6} {what:<20} {pos:<9} {nc:>6} cells {nf:>6} faces {ne:>6} edges  min {:.3} ms  median {:.3} ms  max {:.3} ms  ({isa} build{widest})",
            c.built.len(),
            lo * 1e3,
            med * 1e3,
            hi * 1e3
        );
        if slot % ni == ni - 1 {
            println!("                report: {:?}", reports[at].unwrap());
        }
    }
}

/// The per-step network work of a wet run between walls ([`region_step`]) against the full
/// refresh, interleaved, all at the ε_A = 1 % positions: with the walls unchanged (the usual
/// step: no grain crosses the exclusion distance), with the top wall moved by ±0.05 R (about
/// 75 steps of the shear's wall motion, so a few grains change eligibility each time) and
/// with the walls of the ε_A = 0 packing and back (most wall-layer grains change: the
/// eligibility is recomputed from scratch).
fn time_region(c: &mut RefreshCase, reps: usize) {
    let moved = c.moved.clone();
    let wm = walls_around(&moved);
    let mut shifted = wm.clone();
    // Plane 5 is the top wall, −z = −hi: lower it by 0.05.
    shifted[5].offset += 0.05;
    let wb = walls_around(&c.built);
    region_step(c, &moved, &wm);
    let before = c.net.vertex_eligible().to_vec();
    // Grains whose eligibility differs from `before`.
    let changed = |c: &RefreshCase| {
        let now = c.net.vertex_eligible();
        before.iter().zip(now).filter(|(a, b)| a != b).count()
    };
    region_step(c, &moved, &shifted);
    let few = changed(c);
    region_step(c, &moved, &wb);
    let many = changed(c);
    let mut times: [Vec<f64>; 4] = Default::default();
    region_step(c, &moved, &wm);
    let mut timed = |k: usize, c: &mut RefreshCase, w: Option<&[WallPlane]>| {
        let t0 = Instant::now();
        match w {
            Some(w) => {
                region_step(c, &moved, w);
            }
            None => {
                std::hint::black_box(
                    c.net
                        .refresh(&moved, &c.radius, RefreshScope::All)
                        .expect("valid input"),
                );
            }
        }
        times[k].push(t0.elapsed().as_secs_f64());
    };
    for _ in 0..reps {
        timed(0, c, Some(&wm));
        timed(1, c, Some(&shifted));
        timed(1, c, Some(&wm));
        region_step(c, &moved, &wb);
        timed(2, c, Some(&wm));
        timed(3, c, None);
    }
    region_step(c, &moved, &wm);
    let rep = c.net.last_refresh();
    let d = c.net.eligible_defects();
    let size = c.net.region_size();
    let n_el = c.net.cells().eligible.iter().filter(|&&e| e).count();
    let labels = [
        "region step, walls unchanged".to_string(),
        format!("region step, {few} grains change"),
        format!("region step, {many} grains change"),
        "full refresh".to_string(),
    ];
    for (k, what) in labels.iter().enumerate() {
        let (lo, med, hi) = stats(std::mem::take(&mut times[k]));
        println!(
            "pore refresh    n={:>6} CD, ε_A 1 %, walls   {what:<34} min {:.3} ms  median {:.3} ms  max {:.3} ms",
            moved.len(),
            lo * 1e3,
            med * 1e3,
            hi * 1e3
        );
    }
    println!(
        "                {} build; region {size:?}, eligible cells {n_el}",
        PoreNetwork::refresh_build()
    );
    println!("                region report: {rep:?}; eligible defects {d:?}");
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument names a single case.
    if let Some(case) = std::env::args().skip(1).find(|a| !a.starts_with('-')) {
        single(&case);
        return;
    }
    // The 5 000-point cases first, so that none runs in the heap a 100 000-point build leaves.
    time_builds("CD packing, simulation ids", &cd_packing(5_000, false), 30);
    time_builds("CD packing, shuffled ids", &cd_packing(5_000, true), 30);
    time_builds(
        "jittered FCC, shuffled ids",
        &lattice(5_000, 0.55, 42, true),
        30,
    );
    time_builds(
        "jittered FCC, lattice ids",
        &lattice(5_000, 0.55, 42, false),
        30,
    );
    time_builds(
        "CD packing tiled, shuffled ids",
        &cd_packing(100_000, true),
        5,
    );
    time_builds(
        "jittered FCC, shuffled ids",
        &lattice(100_000, 0.55, 42, true),
        5,
    );
    time_refreshes("CD, ε_A 0 -> 1 %", &mut cd_refresh(), 100);
    time_region(&mut cd_refresh(), 100);
    time_refreshes("jittered FCC ±1e-3", &mut lattice_refresh(), 100);
    time_refreshes("CD, radii 0.9-1", &mut cd_refresh_unequal(), 100);
}
