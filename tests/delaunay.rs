//! Delaunay tetrahedralization: exact answers on lattices, brute-force oracles on random sets,
//! topology invariants, determinism and error cases.

// Index loops over parallel arrays read more clearly than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robust::{insphere, orient3d, Coord3D};
use wetgran::geometry::delaunay::{DelaunayError, Triangulation, LOCAL_EDGES, NONE};

fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn unif(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

fn random_points(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| [unif(&mut rng), unif(&mut rng), unif(&mut rng)])
        .collect()
}

fn grid(m: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                p.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    p
}

fn fcc_subset(m: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                if (i + j + k) % 2 == 0 {
                    p.push([i as f64, j as f64, k as f64]);
                }
            }
        }
    }
    p
}

/// Six times the signed volume, in the usual right-handed sense.
fn vol6(p: &[[f64; 3]], c: [u32; 4]) -> f64 {
    let a = p[c[0] as usize];
    let d = |i: usize| {
        let q = p[c[i] as usize];
        [q[0] - a[0], q[1] - a[1], q[2] - a[2]]
    };
    let (x, y, z) = (d(1), d(2), d(3));
    x[0] * (y[1] * z[2] - y[2] * z[1]) - x[1] * (y[0] * z[2] - y[2] * z[0])
        + x[2] * (y[0] * z[1] - y[1] * z[0])
}

fn orient(p: &[[f64; 3]], c: [u32; 4]) -> f64 {
    let q = |i: usize| c3(p[c[i] as usize]);
    orient3d(q(0), q(1), q(2), q(3))
}

/// Structural invariants of a triangulation of a convex ball, independent of how it was built.
fn check_topology(t: &Triangulation, p: &[[f64; 3]]) {
    let nc = t.num_cells();
    for (c, w) in t.cells.iter().enumerate() {
        assert!(
            orient(p, *w) > 0.0,
            "cell {c} {w:?} not positively oriented"
        );
        let mut s = *w;
        s.sort_unstable();
        assert!(s.windows(2).all(|x| x[0] < x[1]));
        for k in 0..4 {
            let u = t.cell_neighbors[c][k];
            let f = t.cell_faces[c][k];
            let mut tri: Vec<u32> = (0..4).filter(|&j| j != k).map(|j| w[j]).collect();
            tri.sort_unstable();
            assert_eq!(t.faces[f as usize].to_vec(), tri);
            if u == NONE {
                assert_eq!(t.face_cells[f as usize], [c as u32, NONE]);
            } else {
                // Symmetric, and the two cells share exactly the face opposite slot k.
                let back = t.cell_neighbors[u as usize]
                    .iter()
                    .position(|&x| x == c as u32)
                    .expect("asymmetric adjacency");
                assert_eq!(t.cell_faces[u as usize][back], f);
                let other = t.cells[u as usize][back];
                assert!(!w.contains(&other));
                let fc = t.face_cells[f as usize];
                assert_eq!(fc, [(c as u32).min(u), (c as u32).max(u)]);
            }
        }
        for (e, &[i, j]) in LOCAL_EDGES.iter().enumerate() {
            let ed = t.edges[t.cell_edges[c][e] as usize];
            assert_eq!(ed, [w[i].min(w[j]), w[i].max(w[j])]);
        }
    }
    // Sorted, unique keys: canonical numbering.
    assert!(t.cells.windows(2).all(|x| {
        let (mut a, mut b) = (x[0], x[1]);
        a.sort_unstable();
        b.sort_unstable();
        a < b
    }));
    assert!(t.faces.windows(2).all(|x| x[0] < x[1]));
    assert!(t.edges.windows(2).all(|x| x[0] < x[1]));
    // Euler characteristic of a triangulated 3-ball: V - E + F - C = 1.
    let v = t.num_vertices as i64;
    let chi = v - t.num_edges() as i64 + t.num_faces() as i64 - nc as i64;
    assert_eq!(chi, 1, "Euler characteristic");
    // Edge rings: consecutive cells share a face containing the edge; interior rings close.
    for e in 0..t.num_edges() as u32 {
        let ring = t.edge_cells(e);
        let [a, b] = t.edges[e as usize];
        if nc < 3000 {
            // Brute force: the ring holds exactly the cells containing both endpoints.
            let mut sorted = ring.to_vec();
            sorted.sort_unstable();
            let expect: Vec<u32> = (0..nc as u32)
                .filter(|&c| t.cells[c as usize].contains(&a) && t.cells[c as usize].contains(&b))
                .collect();
            assert_eq!(sorted, expect);
        } else {
            assert!(ring
                .iter()
                .all(|&c| t.cells[c as usize].contains(&a) && t.cells[c as usize].contains(&b)));
            let mut sorted = ring.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), ring.len());
        }
        let closed = !t.edge_on_hull[e as usize];
        let pairs = if closed { ring.len() } else { ring.len() - 1 };
        for i in 0..pairs {
            let (c0, c1) = (ring[i], ring[(i + 1) % ring.len()]);
            assert!(t.cell_neighbors[c0 as usize].contains(&c1), "ring broken");
        }
        if closed {
            assert_eq!(ring[0], *ring.iter().min().unwrap());
            assert!(ring.len() >= 3);
        }
    }
    // Every (cell, edge) incidence sits in exactly one ring.
    assert_eq!(t.edge_ring.len(), 6 * nc);
    for vtx in 0..t.num_vertices {
        for &c in t.vertex_cells(vtx) {
            assert!(t.cells[c as usize].contains(&vtx));
        }
    }
    let total: usize = (0..t.num_vertices).map(|v| t.vertex_cells(v).len()).sum();
    assert_eq!(total, 4 * nc);
}

/// Local Delaunay on every interior face (exact), which for a triangulation implies the global
/// empty-sphere property.
fn check_local_delaunay(t: &Triangulation, p: &[[f64; 3]]) {
    assert_eq!(t.count_non_delaunay_faces(p), 0);
    // Independent restatement with the raw predicate.
    for (f, &[c, u]) in t.face_cells.iter().enumerate() {
        if u == NONE {
            continue;
        }
        let w = t.cells[c as usize];
        let far = *t.cells[u as usize]
            .iter()
            .find(|v| !t.faces[f].contains(v))
            .unwrap();
        let q = |i: u32| c3(p[i as usize]);
        assert!(insphere(q(w[0]), q(w[1]), q(w[2]), q(w[3]), q(far)) <= 0.0);
    }
}

/// Brute force: no input point strictly inside any cell's circumsphere.
fn check_empty_spheres(t: &Triangulation, p: &[[f64; 3]]) {
    for w in &t.cells {
        let q = |i: u32| c3(p[i as usize]);
        for (i, &x) in p.iter().enumerate() {
            if w.contains(&(i as u32)) {
                continue;
            }
            assert!(insphere(q(w[0]), q(w[1]), q(w[2]), q(w[3]), c3(x)) <= 0.0);
        }
    }
}

fn total_volume(t: &Triangulation, p: &[[f64; 3]]) -> f64 {
    t.cells.iter().map(|&c| -vol6(p, c)).sum::<f64>() / 6.0
}

fn sorted_cells(t: &Triangulation) -> Vec<[u32; 4]> {
    let mut v: Vec<[u32; 4]> = t
        .cells
        .iter()
        .map(|c| {
            let mut s = *c;
            s.sort_unstable();
            s
        })
        .collect();
    v.sort_unstable();
    v
}

#[test]
fn single_tetrahedron_and_orientation() {
    let p = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
    ];
    let t = Triangulation::build(&p).unwrap();
    assert_eq!(t.num_cells(), 1);
    assert_eq!(t.num_faces(), 4);
    assert_eq!(t.num_edges(), 6);
    assert!(t.vertex_on_hull.iter().all(|&h| h));
    check_topology(&t, &p);
    assert!((total_volume(&t, &p) - 1.0 / 6.0).abs() < 1e-15);
}

#[test]
fn matches_brute_force_oracle_on_random_sets() {
    for seed in 0..6u64 {
        let n = 12 + 4 * seed as usize;
        let p = random_points(n, 100 + seed);
        let t = Triangulation::build(&p).unwrap();
        check_topology(&t, &p);
        // Oracle: all 4-subsets with an empty circumsphere (general position: unique DT).
        let mut oracle = Vec::new();
        let q = |i: usize| c3(p[i]);
        for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    for d in c + 1..n {
                        let o = orient3d(q(a), q(b), q(c), q(d));
                        assert!(o != 0.0);
                        let (b2, c2) = if o > 0.0 { (b, c) } else { (c, b) };
                        let empty = (0..n).all(|e| {
                            e == a
                                || e == b
                                || e == c
                                || e == d
                                || insphere(q(a), q(b2), q(c2), q(d), q(e)) < 0.0
                        });
                        if empty {
                            oracle.push([a as u32, b as u32, c as u32, d as u32]);
                        }
                    }
                }
            }
        }
        assert_eq!(sorted_cells(&t), oracle, "seed {seed}");
    }
}

#[test]
fn random_cloud_is_delaunay_with_exact_hull_volume() {
    // 8 cube corners fix the hull to the unit cube, volume exactly 1.
    let mut p = random_points(3000, 7);
    for i in 0..8 {
        p.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
    }
    let t = Triangulation::build(&p).unwrap();
    check_topology(&t, &p);
    check_local_delaunay(&t, &p);
    assert!((total_volume(&t, &p) - 1.0).abs() < 1e-12);
    let small = random_points(400, 8);
    let ts = Triangulation::build(&small).unwrap();
    check_empty_spheres(&ts, &small);
}

#[test]
fn simple_cubic_lattice_8000_gives_41154_cells_none_flat() {
    let p = grid(20);
    let t = Triangulation::build(&p).unwrap();
    assert_eq!(t.num_cells(), 41_154);
    assert!(t.cells.iter().all(|&c| vol6(&p, c) != 0.0));
    check_topology(&t, &p);
    check_local_delaunay(&t, &p);
    // Hull = the 19^3 box; lattice coordinates make every volume exact in f64.
    assert_eq!(total_volume(&t, &p), 6859.0);
    let hull_vertices = t.vertex_on_hull.iter().filter(|&&h| h).count();
    assert_eq!(hull_vertices, 20 * 20 * 20 - 18 * 18 * 18);
}

#[test]
fn fcc_subset_gives_20575_cells_none_flat() {
    let p = fcc_subset(20);
    assert_eq!(p.len(), 4000);
    let t = Triangulation::build(&p).unwrap();
    assert_eq!(t.num_cells(), 20_575);
    assert!(t.cells.iter().all(|&c| vol6(&p, c) != 0.0));
    check_topology(&t, &p);
    check_local_delaunay(&t, &p);
    // Box 19^3 minus the 4 corner tets cut off at odd corners (each 1/6).
    assert!((total_volume(&t, &p) - (6859.0 - 4.0 / 6.0)).abs() < 1e-9);
}

#[test]
fn small_degenerate_sets_are_empty_sphere_everywhere() {
    // Cube corners (8 cospherical points), a 6^3 grid, and points on a sphere + centre.
    let cube: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let t = Triangulation::build(&cube).unwrap();
    check_topology(&t, &cube);
    check_empty_spheres(&t, &cube);
    assert_eq!(total_volume(&t, &cube), 1.0);
    assert!(t.num_cells() == 5 || t.num_cells() == 6);

    let g = grid(6);
    let t = Triangulation::build(&g).unwrap();
    check_topology(&t, &g);
    check_empty_spheres(&t, &g);
    assert_eq!(total_volume(&t, &g), 125.0);

    // Octahedron vertices, cube corners scaled to the same sphere... all cospherical, plus
    // coplanar rings of points.
    let s = 1.0 / 3f64.sqrt();
    let mut sph = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 0.0],
    ];
    for i in 0..8 {
        let sg = |b: i32| if i & b != 0 { s } else { -s };
        sph.push([sg(1), sg(2), sg(4)]);
    }
    let t = Triangulation::build(&sph).unwrap();
    check_topology(&t, &sph);
    check_empty_spheres(&t, &sph);
    assert!(t.cells.iter().all(|&c| vol6(&sph, c) != 0.0));
}

/// 1e-10 jitter leaves every lattice cube nearly cospherical: the float filters fail and the
/// exact stages decide. In general position the Delaunay triangulation is unique, and a valid
/// triangulation (topology, exact volume) that is locally Delaunay on every face is it.
#[test]
fn jittered_lattice_is_the_unique_delaunay_triangulation() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let p: Vec<[f64; 3]> = grid(20)
        .into_iter()
        .map(|q| {
            let mut j = || (unif(&mut rng) - 0.5) * 2e-10;
            [q[0] + j(), q[1] + j(), q[2] + j()]
        })
        .collect();
    let t = Triangulation::build(&p).unwrap();
    check_topology(&t, &p);
    check_local_delaunay(&t, &p);
    assert!((total_volume(&t, &p) - 6859.0).abs() < 1e-6);
}

#[test]
fn build_is_deterministic_and_serializable() {
    let p = random_points(2000, 3);
    let a = Triangulation::build(&p).unwrap();
    let b = Triangulation::build(&p).unwrap();
    assert_eq!(a, b);
    let cfg = bincode::config::standard();
    let ba = bincode::serde::encode_to_vec(&a, cfg).unwrap();
    let bb = bincode::serde::encode_to_vec(&b, cfg).unwrap();
    assert_eq!(ba, bb);
    let (back, _): (Triangulation, usize) = bincode::serde::decode_from_slice(&ba, cfg).unwrap();
    assert_eq!(back, a);
    // Same point set in another order: same cells up to relabelling (unique DT, general position).
    let perm: Vec<usize> = (0..p.len()).rev().collect();
    let q: Vec<[f64; 3]> = perm.iter().map(|&i| p[i]).collect();
    let c = Triangulation::build(&q).unwrap();
    let mut relabelled: Vec<[u32; 4]> = c
        .cells
        .iter()
        .map(|w| {
            let mut s = w.map(|v| perm[v as usize] as u32);
            s.sort_unstable();
            s
        })
        .collect();
    relabelled.sort_unstable();
    assert_eq!(relabelled, sorted_cells(&a));
}

#[test]
fn bad_inputs_give_typed_errors() {
    assert_eq!(
        Triangulation::build(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        Err(DelaunayError::TooFewPoints(3))
    );
    let mut p = random_points(50, 1);
    p[17] = p[4];
    assert!(matches!(
        Triangulation::build(&p),
        Err(DelaunayError::Duplicate {
            first: 4,
            second: 17,
            ..
        })
    ));
    // -0.0 and 0.0 are the same point.
    let mut p = random_points(10, 2);
    p[0] = [0.0, 0.5, 0.5];
    p[9] = [-0.0, 0.5, 0.5];
    assert!(matches!(
        Triangulation::build(&p),
        Err(DelaunayError::Duplicate {
            first: 0,
            second: 9,
            ..
        })
    ));
    let mut p = random_points(10, 3);
    p[5][1] = f64::NAN;
    assert!(matches!(
        Triangulation::build(&p),
        Err(DelaunayError::NonFinite { index: 5, .. })
    ));
    // Magnitudes where the exact predicates' products would overflow or underflow.
    for (k, v) in [(4, 1e60), (6, -1e51), (2, 1e-200), (8, -1e-60)] {
        let mut p = random_points(10, 4);
        p[k][2] = v;
        assert!(
            matches!(Triangulation::build(&p), Err(DelaunayError::OutOfRange { index, .. }) if index == k as u32),
            "{v:e}"
        );
    }
    let tiny: Vec<[f64; 3]> = random_points(10, 5)
        .iter()
        .map(|p| p.map(|x| x * 1e-60))
        .collect();
    assert!(matches!(
        Triangulation::build(&tiny),
        Err(DelaunayError::OutOfRange { .. })
    ));
    // Inside the range, scaling by a power of two (exact) gives the same cells: the
    // predicates' products neither underflow nor overflow near its ends. Points in [1, 2)³.
    let pts: Vec<[f64; 3]> = random_points(400, 6)
        .iter()
        .map(|p| p.map(|x| 1.0 + x))
        .collect();
    let want = Triangulation::build(&pts).unwrap();
    for e in [-132, 165] {
        let s = 2f64.powi(e);
        let scaled: Vec<[f64; 3]> = pts.iter().map(|p| p.map(|x| x * s)).collect();
        assert!(scaled
            .iter()
            .flatten()
            .all(|x| x.abs() >= 1e-40 && x.abs() <= 1e50));
        assert_eq!(
            Triangulation::build(&scaled).unwrap().cells,
            want.cells,
            "2^{e}"
        );
    }
    let flat: Vec<[f64; 3]> = (0..30)
        .map(|i| [(i % 6) as f64, (i / 6) as f64, 0.0])
        .collect();
    assert_eq!(Triangulation::build(&flat), Err(DelaunayError::Coplanar));
    let line: Vec<[f64; 3]> = (0..10).map(|i| [i as f64, 2.0 * i as f64, 1.0]).collect();
    assert_eq!(Triangulation::build(&line), Err(DelaunayError::Collinear));
}

#[test]
fn edge_rings_turn_right_handed() {
    let p = random_points(300, 11);
    let t = Triangulation::build(&p).unwrap();
    for e in 0..t.num_edges() as u32 {
        if t.edge_on_hull[e as usize] {
            continue;
        }
        let [a, b] = t.edges[e as usize];
        let ring = t.edge_cells(e);
        let axis = sub(p[b as usize], p[a as usize]);
        // Consecutive cells share a face (a, b, s); successive s must turn positively about a→b.
        let shared = |c0: u32, c1: u32| -> u32 {
            *t.cells[c0 as usize]
                .iter()
                .find(|&&v| v != a && v != b && t.cells[c1 as usize].contains(&v))
                .unwrap()
        };
        let n = ring.len();
        for i in 0..n {
            let s0 = shared(ring[(i + n - 1) % n], ring[i]);
            let s1 = shared(ring[i], ring[(i + 1) % n]);
            let x = sub(p[s0 as usize], p[a as usize]);
            let y = sub(p[s1 as usize], p[a as usize]);
            assert!(
                dot(cross(x, y), axis) > 0.0,
                "edge {e} ring turns the wrong way"
            );
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Large inputs (run with `cargo test --release --test delaunay -- --ignored`): a 50³ grid
/// (125 000 cospherical-rich points, 6 cells per lattice cube under SoS) and 100 000 random
/// points, both checked for flat cells, local Delaunay on every face and exact volume.
#[test]
#[ignore]
fn large_grid_and_random_cloud() {
    let g = grid(50);
    let t = Triangulation::build(&g).unwrap();
    assert_eq!(t.num_cells(), 6 * 49 * 49 * 49);
    assert!(t.cells.iter().all(|&c| vol6(&g, c) != 0.0));
    check_local_delaunay(&t, &g);
    assert_eq!(total_volume(&t, &g), 49.0 * 49.0 * 49.0);
    check_topology(&t, &g);

    let mut p = random_points(100_000, 42);
    for i in 0..8 {
        p.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
    }
    let t = Triangulation::build(&p).unwrap();
    check_local_delaunay(&t, &p);
    assert!((total_volume(&t, &p) - 1.0).abs() < 1e-10);
    check_topology(&t, &p);
}
