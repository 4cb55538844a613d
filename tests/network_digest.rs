//! Bit-level regression guard for the Delaunay build and the pore-geometry refresh.
//!
//! Why: performance work on the kernel, the topology assembly and the refresh must not change a
//! single id or a single bit of any refreshed value. The reference digests below were computed
//! with the code as of commit c6bfea4 (before the delaunay-perf optimisations), in the same
//! session that made those optimisations.

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use wetgran::geometry::delaunay::Triangulation;
use wetgran::geometry::pore::{
    PoreNetwork, RefreshScope, WallExclusion, WallPlane, FACE_NON_DELAUNAY,
};
use wetgran::geometry::samples::{jittered_fcc_points, uniform as unif};

/// FNV-1a over 64-bit words: simple, stable across platforms and Rust versions.
struct Fnv(u64);
impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn u32s(&mut self, v: impl IntoIterator<Item = u32>) {
        let mut n = 0u64;
        for x in v {
            self.word(u64::from(x));
            n += 1;
        }
        self.word(n);
    }
    fn f64s(&mut self, v: impl IntoIterator<Item = f64>) {
        let mut n = 0u64;
        for x in v {
            self.word(x.to_bits());
            n += 1;
        }
        self.word(n);
    }
}

/// The benchmark's packing: jittered dilated FCC (φ = 0.55), ids shuffled.
fn packing(n: usize, seed: u64) -> Vec<[f64; 3]> {
    jittered_fcc_points(n, 0.55, seed, true)
}

fn topo_digest(t: &Triangulation, h: &mut Fnv) {
    h.word(u64::from(t.num_vertices));
    h.u32s(t.cells.iter().flatten().copied());
    h.u32s(t.cell_neighbors.iter().flatten().copied());
    h.u32s(t.cell_faces.iter().flatten().copied());
    h.u32s(t.cell_edges.iter().flatten().copied());
    h.u32s(t.faces.iter().flatten().copied());
    h.u32s(t.face_cells.iter().flatten().copied());
    h.u32s(t.edges.iter().flatten().copied());
    h.u32s(t.edge_ring_offsets.iter().copied());
    h.u32s(t.edge_ring.iter().copied());
    h.u32s(t.edge_on_hull.iter().map(|&b| u32::from(b)));
    h.u32s(t.vertex_cell_offsets.iter().copied());
    h.u32s(t.vertex_cell_list.iter().copied());
    h.u32s(t.vertex_on_hull.iter().map(|&b| u32::from(b)));
}

fn net_digest(net: &PoreNetwork, h: &mut Fnv) {
    let c = net.cells();
    h.f64s(c.volume.iter().copied());
    h.f64s(c.grain_volume.iter().copied());
    h.f64s(c.pore_volume.iter().copied());
    h.f64s(c.circumcentre.iter().flatten().copied());
    h.f64s(c.circumradius.iter().copied());
    h.f64s(c.pore_radius.iter().copied());
    h.u32s(c.flags.iter().map(|&x| u32::from(x)));
    let f = net.faces();
    h.f64s(f.area.iter().copied());
    h.f64s(f.void_area.iter().copied());
    h.f64s(f.throat_radius.iter().copied());
    // FACE_NON_DELAUNAY (added in b815060) is masked so the reference digests still guard every
    // other bit; the flag itself is checked against the report's count.
    h.u32s(f.flags.iter().map(|&x| u32::from(x & !FACE_NON_DELAUNAY)));
    let flagged = f
        .flags
        .iter()
        .filter(|&&x| x & FACE_NON_DELAUNAY != 0)
        .count();
    assert_eq!(flagged as u32, net.last_refresh().non_delaunay_faces);
    let e = net.edges();
    h.f64s(e.length.iter().copied());
    h.f64s(e.gap.iter().copied());
    let r = net.last_refresh();
    h.u32s([
        r.inverted_cells,
        r.non_delaunay_faces,
        r.poke_through_cells,
        r.clamped_cells,
        r.overlap_cells,
        r.poke_through_faces,
    ]);
}

/// Builds, refreshes at the build positions, then at moved positions (as between time steps,
/// large enough to make some faces non-Delaunay); digests every stage.
fn digest(pts: &[[f64; 3]], radius: &[f64], step: f64) -> u64 {
    let mut h = Fnv::new();
    let tri = Triangulation::build(pts).expect("triangulates");
    topo_digest(&tri, &mut h);
    let mut net = PoreNetwork::new(tri, pts, radius).expect("valid radii");
    net_digest(&net, &mut h);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let moved: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| {
            let mut d = || (2.0 * unif(&mut rng) - 1.0) * step;
            [p[0] + d(), p[1] + d(), p[2] + d()]
        })
        .collect();
    net.refresh(&moved, radius, RefreshScope::All)
        .expect("refresh");
    net_digest(&net, &mut h);
    h.0
}

#[test]
fn equal_radii_packing_digest_is_unchanged() {
    let pts = packing(5_000, 42);
    let radius = vec![1.0; pts.len()];
    let d = digest(&pts, &radius, 0.05);
    println!("equal radii digest {d:#018x}");
    assert_eq!(d, EQUAL_RADII);
}

#[test]
fn polydisperse_packing_digest_is_unchanged() {
    let pts = packing(3_000, 43);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let radius: Vec<f64> = pts.iter().map(|_| 0.7 + 0.35 * unif(&mut rng)).collect();
    let d = digest(&pts, &radius, 0.05);
    println!("polydisperse digest {d:#018x}");
    assert_eq!(d, POLYDISPERSE);
}

/// Degenerate input (cospherical ties everywhere): exercises the symbolic perturbation.
#[test]
fn lattice_digest_is_unchanged() {
    let mut pts = Vec::new();
    for i in 0..12 {
        for j in 0..11 {
            for k in 0..10 {
                pts.push([i as f64 * 2.5, j as f64 * 2.5, k as f64 * 2.5]);
            }
        }
    }
    let radius = vec![1.0; pts.len()];
    let d = digest(&pts, &radius, 1e-3);
    println!("lattice digest {d:#018x}");
    assert_eq!(d, LATTICE);
}

/// The refresh this CPU runs (its widest instruction-set build) gives the scalar reference's
/// bits, for equal and for unequal radii (`geometry::pore`'s unit test compares every build
/// the CPU has).
#[test]
fn dispatched_and_reference_refresh_agree_bitwise() {
    for (n, seed, poly) in [(5_000, 42, false), (3_000, 43, true)] {
        let pts = packing(n, seed);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let radius: Vec<f64> = pts
            .iter()
            .map(|_| {
                if poly {
                    0.7 + 0.35 * unif(&mut rng)
                } else {
                    1.0
                }
            })
            .collect();
        let tri = Triangulation::build(&pts).expect("triangulates");
        let built = PoreNetwork::new(tri, &pts, &radius).expect("valid radii");
        let moved: Vec<[f64; 3]> = pts
            .iter()
            .map(|p| {
                let mut d = || (2.0 * unif(&mut rng) - 1.0) * 0.05;
                [p[0] + d(), p[1] + d(), p[2] + d()]
            })
            .collect();
        let mut base = built.clone();
        let rb = base
            .refresh_reference(&moved, &radius, RefreshScope::All)
            .expect("refresh");
        assert!(
            rb.non_delaunay_faces > 0 && rb.poke_through_cells > 0,
            "{rb:?}"
        );
        let mut hb = Fnv::new();
        net_digest(&base, &mut hb);
        let mut w = built.clone();
        let rw = w
            .refresh(&moved, &radius, RefreshScope::All)
            .expect("refresh");
        assert_eq!(rw, rb);
        let mut hw = Fnv::new();
        net_digest(&w, &mut hw);
        assert_eq!(
            hw.0,
            hb.0,
            "{} build: n = {n}, polydisperse = {poly}",
            PoreNetwork::refresh_build()
        );
    }
}

/// A real packing (tests/data: 5 000 grains of a Contact Dynamics compaction in six walls, and
/// the same grains at 1 % axial strain of the dry shear): wall layers of coplanar centres give
/// flat cells, near ties and poke-through candidates that the lattice sets rarely reach, so the
/// exact fallbacks of the refresh are exercised thousands of times. Built at ε_A = 0,
/// refreshed there, at ε_A = 1 % (topology kept), and back; both ISA builds of the refresh.
#[test]
fn cd_packing_digest_is_unchanged() {
    let load = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(name);
        let s = wetgran::cli::network::load_spheres_csv(&path).unwrap_or_else(|e| panic!("{e}"));
        let pts: Vec<[f64; 3]> = s.pos.iter().map(|p| [p.x, p.y, p.z]).collect();
        (pts, s.radius)
    };
    let (e0, radius) = load("cd_n5000_e0.csv.zst");
    let (e1, r1) = load("cd_n5000_e1.csv.zst");
    assert_eq!((e0.len(), &radius), (5_000, &r1));
    let mut h = Fnv::new();
    let tri = Triangulation::build(&e0).expect("triangulates");
    topo_digest(&tri, &mut h);
    let mut net = PoreNetwork::new(tri, &e0, &radius).expect("valid radii");
    net_digest(&net, &mut h);
    let mut other = net.clone();
    let build = PoreNetwork::refresh_build();
    for p in [&e1, &e0] {
        let r = net
            .refresh_reference(p, &radius, RefreshScope::All)
            .expect("refresh");
        net_digest(&net, &mut h);
        let mut hn = Fnv::new();
        net_digest(&net, &mut hn);
        assert_eq!(
            r,
            other
                .refresh(p, &radius, RefreshScope::All)
                .expect("refresh")
        );
        let mut ho = Fnv::new();
        net_digest(&other, &mut ho);
        assert_eq!(hn.0, ho.0, "{build} and reference refresh differ");
    }
    // The case is as hard as described: at ε_A = 1 % cells have inverted and faces have
    // stopped being Delaunay, and poke-through cells are common at both strains.
    net.refresh_reference(&e1, &radius, RefreshScope::All)
        .expect("refresh");
    other
        .refresh(&e1, &radius, RefreshScope::All)
        .expect("refresh");
    assert_eq!(net.faces().flags, other.faces().flags, "{build}");
    let r = net.last_refresh();
    // Every face's non-Delaunay flag is the exact per-face answer (thousands of these faces
    // go through the queued exact path here), in every ISA build (the same flags, above).
    for (f, &fl) in net.faces().flags.iter().enumerate() {
        assert_eq!(
            fl & FACE_NON_DELAUNAY != 0,
            net.topology().face_violates_delaunay(&e1, f as u32),
            "face {f}"
        );
    }
    assert!(
        r.inverted_cells > 1000 && r.non_delaunay_faces > 1000 && r.poke_through_cells > 1000,
        "{r:?}"
    );
    // Inside the liquid region (more than 2R from walls placed against the outer grains) no
    // cell has inverted at 1 % strain: the inverted cells are the wall layers' flat cells.
    let walls = WallPlane::box_around(&e1, 1.0).unwrap();
    net.update_eligibility(&e1, &walls, WallExclusion::for_radius(1.0))
        .expect("valid planes");
    let d = net.eligible_defects();
    assert_eq!(d.inverted_cells, 0, "{d:?}");
    assert!(
        d.non_delaunay_faces > 0 && d.non_delaunay_faces < r.non_delaunay_faces / 2,
        "{d:?}"
    );
    println!("CD packing digest {:#018x}", h.0);
    assert_eq!(h.0, CD_PACKING);
}

const EQUAL_RADII: u64 = 0xfb16_690f_02df_8dfe;
const POLYDISPERSE: u64 = 0x605e_f707_11d0_8781;
const LATTICE: u64 = 0xfb41_a864_9c0d_d93c;
/// Computed with the code of bcbe725 (before the refresh changes of 2026-12-14).
const CD_PACKING: u64 = 0xca51_98ed_79b6_7e5b;
