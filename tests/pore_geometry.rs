//! Pore-body and throat geometry: analytic answers, closure identities (Σ solid angles = 4π,
//! Σ dihedrals = 2π, volume balance), Monte Carlo volumes/areas, refresh behaviour.

// Index loops over parallel arrays read more clearly than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use wetgran::geometry::delaunay::LOCAL_EDGES;
use wetgran::geometry::pore::{
    formulas, PoreNetwork, RefreshScope, WallExclusion, WallPlane, CELL_CLAMPED, CELL_INVERTED,
    CELL_POKE_THROUGH, FACE_NON_DELAUNAY, FACE_POKE_THROUGH,
};
use wetgran::geometry::samples::{jittered_fcc, uniform as unif};
use wetgran::math::Vec3;

mod common;

/// Counts allocations (`common::allocations`).
#[global_allocator]
static GLOBAL: common::Counting = common::Counting;

/// Radius-1 spheres on a dilated FCC lattice (solid fraction `phi`), jittered without overlap.
fn packing(m: usize, phi: f64, seed: u64) -> Vec<[f64; 3]> {
    jittered_fcc(m, phi, &mut ChaCha8Rng::seed_from_u64(seed))
}

fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn regular_touching_tetrahedron_matches_closed_forms() {
    // Edge 2: the vertices (±1, ±1, ±1) with an even number of minus signs, scaled by 1/√2.
    let s = 1.0 / 2f64.sqrt();
    let pts = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
    let r = [1.0; 4];
    let net = PoreNetwork::build(&pts, &r).unwrap();
    assert_eq!(net.topology().num_cells(), 1);
    // Closed forms for edge a = 2, R = 1.
    let a = 2.0f64;
    let v_tet = a * a * a / (6.0 * 2f64.sqrt());
    let dihedral = libm::acos(1.0 / 3.0);
    let omega = 3.0 * dihedral - PI; // Girard: Ω = Σ dihedrals at the vertex − π
    let v_pore = v_tet - 4.0 * omega / 3.0;
    let r_circ = a * 6f64.sqrt() / 4.0;
    let r_cc = a / 3f64.sqrt();
    let a_void = 3f64.sqrt() * a * a / 4.0 - PI / 2.0;
    let face_edge = libm::asin((2.0f64 / 3.0).sqrt());
    // The brief's printed values (§2.4), to their 6 digits. Its V_pore = 0.207764 is 2.4e-6 above
    // the closed form 2√2/3 − (4/3)(3 acos(1/3) − π) = 0.2077616, so it is checked separately.
    assert!((v_pore - 0.207764).abs() < 3e-6);
    assert!((v_pore - 0.207_761_6).abs() < 1e-7);
    for (x, y) in [
        (v_tet, 0.942809),
        (omega, 0.551286),
        (r_cc, 1.154701),
        (r_circ, 1.224745),
        (a_void, 0.161254),
    ] {
        assert!((x - y).abs() < 5e-7, "{x} vs {y}");
    }
    assert!((face_edge.to_degrees() - 54.7356).abs() < 5e-5);
    let c = net.cells();
    assert!(close(c.volume[0], v_tet, 1e-14));
    assert!(close(c.pore_volume[0], v_pore, 1e-13));
    assert!(close(c.circumradius[0], r_circ, 1e-14));
    assert!(close(c.pore_radius[0], r_circ - 1.0, 1e-13));
    assert_eq!(c.flags[0], 0);
    for f in 0..4 {
        assert!(close(net.faces().throat_radius[f], r_cc - 1.0, 1e-13));
        assert!(close(net.faces().void_area[f], a_void, 1e-13));
        let fd = net.face_detail(f as u32, &pts, &r);
        assert!(fd.angles.iter().all(|&x| close(x, PI / 3.0, 1e-14)));
        assert!(close(fd.circumradius, r_cc, 1e-14));
    }
    for e in 0..6 {
        assert!(close(net.edges().gap[e], 0.0, 1e-14));
    }
    let d = net.cell_detail(0, &pts, &r);
    assert!(d.solid_angles.iter().all(|&x| close(x, omega, 1e-13)));
    assert!(d.dihedral_angles.iter().all(|&x| close(x, dihedral, 1e-13)));
    assert!(d
        .face_edge_angles
        .iter()
        .flatten()
        .all(|&x| close(x, face_edge, 1e-13)));
    // Unequal-radius path with equal values must agree with the equal-radius fast path.
    let hot = formulas::cell_hot(pts.map(v3), r);
    let r2 = [1.0, 1.0, 1.0, 1.0 + 1e-300];
    let hot2 = formulas::cell_hot(pts.map(v3), r2);
    assert!(close(hot.pore_volume, hot2.pore_volume, 1e-13));
}

#[test]
fn solid_angles_close_to_4pi_and_dihedrals_to_2pi() {
    let pts = packing(4, 0.55, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // Polydisperse radii: exercises the per-vertex (unequal) formulas as well.
    let r: Vec<f64> = (0..pts.len()).map(|_| 0.8 + 0.2 * unif(&mut rng)).collect();
    let net = PoreNetwork::build(&pts, &r).unwrap();
    let t = net.topology();
    let mut omega = vec![0.0; pts.len()];
    let mut dihedral = vec![0.0; t.num_edges()];
    for c in 0..t.num_cells() {
        let d = net.cell_detail(c as u32, &pts, &r);
        for k in 0..4 {
            omega[t.cells[c][k] as usize] += d.solid_angles[k];
        }
        for k in 0..6 {
            dihedral[t.cell_edges[c][k] as usize] += d.dihedral_angles[k];
        }
        // Hot path (no per-vertex angles stored) agrees with the detailed formulas.
        assert!(close(net.cells().grain_volume[c], d.grain_volume, 1e-12));
        assert!(close(net.cells().pore_volume[c], d.pore_volume, 1e-12));
        let _ = LOCAL_EDGES;
    }
    let mut interior = 0;
    for v in 0..pts.len() {
        if !t.vertex_on_hull[v] {
            interior += 1;
            assert!(
                (omega[v] - 4.0 * PI).abs() < 1e-11,
                "vertex {v}: {}",
                omega[v]
            );
        } else {
            assert!(omega[v] < 4.0 * PI - 1e-6);
        }
    }
    assert!(interior > 20);
    for e in 0..t.num_edges() {
        if !t.edge_on_hull[e] {
            assert!(
                (dihedral[e] - 2.0 * PI).abs() < 1e-11,
                "edge {e}: {}",
                dihedral[e]
            );
        }
    }
    for f in 0..t.num_faces() {
        let d = net.face_detail(f as u32, &pts, &r);
        assert!((d.angles.iter().sum::<f64>() - PI).abs() < 1e-13);
        assert!(close(net.faces().void_area[f], d.void_area, 1e-12));
    }
}

#[test]
fn volume_balance_on_a_touching_cubic_lattice_box() {
    // Spheres of radius 1 at spacing 2 (touching): hull = (2(m−1))³; a sphere contributes the
    // fraction of it inside the box (1/2 per boundary coordinate), Σ = (m−1)³ · 4π/3.
    let m = 6;
    let mut pts = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                pts.push([2.0 * i as f64, 2.0 * j as f64, 2.0 * k as f64]);
            }
        }
    }
    let r = vec![1.0; pts.len()];
    let net = PoreNetwork::build(&pts, &r).unwrap();
    let side = 2.0 * (m - 1) as f64;
    let hull = side * side * side;
    let cubes = ((m - 1) * (m - 1) * (m - 1)) as f64;
    let grains = cubes * 4.0 * PI / 3.0;
    assert!(net.cells().flags.iter().all(|&f| f == 0));
    assert!(close(net.total_cell_volume(), hull, 1e-13));
    assert!(close(net.hull_volume(&pts), hull, 1e-13));
    assert!(close(net.total_grain_volume(), grains, 1e-12));
    assert!(close(net.total_pore_volume(), hull - grains, 1e-12));
}

/// The report's poke-through counts are the flagged faces and cells (a face or cell with two
/// hit candidates counts once), on random packings with the lane finish (one radius).
#[test]
fn poke_through_counts_match_the_flags() {
    let mut rng = ChaCha8Rng::seed_from_u64(12_345);
    let pts: Vec<[f64; 3]> = (0..3000)
        .map(|_| [0; 3].map(|_| unif(&mut rng) * 10.0))
        .collect();
    for r in [0.3, 0.5, 0.8] {
        let net = PoreNetwork::build(&pts, &vec![r; pts.len()]).unwrap();
        let rep = net.last_refresh();
        let faces = net.faces().flags.iter();
        let cells = net.cells().flags.iter();
        let f = faces.filter(|&&x| x & FACE_POKE_THROUGH != 0).count() as u32;
        let c = cells.filter(|&&x| x & CELL_POKE_THROUGH != 0).count() as u32;
        assert!(f > 100 && c > 100, "r {r}: {f} faces, {c} cells");
        assert_eq!(
            (rep.poke_through_faces, rep.poke_through_cells),
            (f, c),
            "r {r}"
        );
    }
}

/// The hull volume of integer points with one far outlier row (a missing decimal point, say)
/// against the exact one: the cells partition the hull, and with integer coordinates each
/// tetrahedron's determinant is an exact i128.
#[test]
fn hull_volume_is_exact_with_a_far_outlier() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // One outlier, then two in different directions (the faces around the one that is not
    // the apex are long and thin; its cones are large).
    for (far, two) in [
        (1e6, false),
        (1e9, false),
        (1e12, false),
        (1e9, true),
        (1e12, true),
    ] {
        let mut pts: Vec<[f64; 3]> = (0..60)
            .map(|_| [0; 3].map(|_| (unif(&mut rng) * 1000.0).floor()))
            .collect();
        // The farthest one last, the other first (lowest id, so first in the stored cells).
        pts.push([far; 3]);
        if two {
            pts.insert(0, [-far / 2.0, far / 4.0, 300.0]);
        }
        let net = PoreNetwork::build(&pts, &vec![1.0; pts.len()]).unwrap();
        let t = net.topology();
        let six: i128 = t
            .cells
            .iter()
            .map(|w| {
                let p = w.map(|v| pts[v as usize].map(|x| x as i128));
                let d = |a: usize| [0, 1, 2].map(|k| p[a][k] - p[0][k]);
                let (x, y, z) = (d(1), d(2), d(3));
                let det = x[0] * (y[1] * z[2] - y[2] * z[1]) - x[1] * (y[0] * z[2] - y[2] * z[0])
                    + x[2] * (y[0] * z[1] - y[1] * z[0]);
                det.abs()
            })
            .sum();
        let exact = six as f64 / 6.0;
        let hull = net.hull_volume(&pts);
        assert!(
            close(hull, exact, 1e-14),
            "far {far:e}: {hull:e} vs {exact:e}"
        );
    }
}

#[test]
fn volume_balance_on_a_jittered_packing() {
    let pts = packing(5, 0.55, 3);
    let r = vec![1.0; pts.len()];
    let net = PoreNetwork::build(&pts, &r).unwrap();
    let hull = net.hull_volume(&pts);
    assert!(close(net.total_cell_volume(), hull, 1e-12));
    // Interior grains lie entirely inside the hull: per vertex Σ sectors = 4πR³/3 exactly when
    // no incident cell is degenerate.
    let t = net.topology();
    let mut g = vec![0.0; pts.len()];
    for c in 0..t.num_cells() {
        let d = net.cell_detail(c as u32, &pts, &r);
        for k in 0..4 {
            g[t.cells[c][k] as usize] += d.solid_angles[k] / 3.0;
        }
    }
    for v in 0..pts.len() {
        if !t.vertex_on_hull[v] {
            assert!(close(g[v], 4.0 * PI / 3.0, 1e-12));
        }
    }
    // Clamping: exactly the cells whose sectors exceed the tet, with pore volume 0.
    let c = net.cells();
    let clamped = c.flags.iter().filter(|&&f| f & CELL_CLAMPED != 0).count();
    assert!(
        clamped > 0,
        "this packing has slivers; the clamped branch must be exercised"
    );
    for i in 0..t.num_cells() {
        let negative = c.volume[i] < c.grain_volume[i];
        assert_eq!(c.flags[i] & CELL_CLAMPED != 0, negative);
        if negative {
            assert_eq!(c.pore_volume[i], 0.0);
            assert!(
                c.flags[i] & CELL_POKE_THROUGH != 0,
                "clamped but no poke-through"
            );
        } else {
            assert_eq!(c.pore_volume[i], c.volume[i] - c.grain_volume[i]);
        }
    }
}

/// Random cell with radii small enough that no grain reaches an opposite face and no two grains
/// overlap; pore volume by Monte Carlo (uniform points in the tet via sorted uniforms).
#[test]
fn pore_body_volume_agrees_with_monte_carlo() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for trial in 0..8 {
        let p: [Vec3; 4] = std::array::from_fn(|_| {
            Vec3::new(
                3.0 * unif(&mut rng),
                3.0 * unif(&mut rng),
                3.0 * unif(&mut rng),
            )
        });
        let mut p = p;
        let det = (p[1] - p[0]).dot(&(p[2] - p[0]).cross(&(p[3] - p[0])));
        if det > 0.0 {
            p.swap(2, 3); // stored cells are negative in the right-handed sense
        }
        // Largest admissible radius per vertex: distance to the opposite face and half the
        // shortest incident edge.
        let mut rmax = [f64::INFINITY; 4];
        for v in 0..4 {
            let o: Vec<usize> = (0..4).filter(|&i| i != v).collect();
            rmax[v] = formulas::point_triangle_distance(p[v], p[o[0]], p[o[1]], p[o[2]]);
            for &w in &o {
                rmax[v] = rmax[v].min(0.5 * (p[w] - p[v]).norm());
            }
        }
        let equal = trial % 2 == 0;
        let rmin = rmax.iter().cloned().fold(f64::INFINITY, f64::min);
        let r: [f64; 4] = std::array::from_fn(|v| {
            if equal {
                0.95 * rmin
            } else {
                (0.5 + 0.45 * unif(&mut rng)) * rmax[v]
            }
        });
        let h = formulas::cell_hot(p, r);
        assert_eq!(h.flags & (CELL_POKE_THROUGH | CELL_INVERTED), 0);
        let n = 400_000;
        let mut outside = 0u32;
        for _ in 0..n {
            let mut s = [unif(&mut rng), unif(&mut rng), unif(&mut rng)];
            s.sort_by(f64::total_cmp);
            let b = [s[0], s[1] - s[0], s[2] - s[1], 1.0 - s[2]];
            let x = p[0] * b[0] + p[1] * b[1] + p[2] * b[2] + p[3] * b[3];
            if (0..4).all(|v| (x - p[v]).norm_squared() > r[v] * r[v]) {
                outside += 1;
            }
        }
        let frac = f64::from(outside) / n as f64;
        let est = h.volume * frac;
        let sigma = h.volume * (frac * (1.0 - frac) / n as f64).sqrt();
        assert!(
            (est - h.pore_volume).abs() < 5.0 * sigma + 1e-12,
            "trial {trial}: MC {est} ± {sigma} vs {}",
            h.pore_volume
        );
    }
}

#[test]
fn throat_void_area_and_radius_agree_with_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for trial in 0..6 {
        let p: [Vec3; 3] = std::array::from_fn(|_| {
            Vec3::new(
                3.0 * unif(&mut rng),
                3.0 * unif(&mut rng),
                3.0 * unif(&mut rng),
            )
        });
        let mut rmax = [f64::INFINITY; 3];
        for i in 0..3 {
            let (a, b) = ((i + 1) % 3, (i + 2) % 3);
            rmax[i] = formulas::point_segment_distance(p[i], p[a], p[b])
                .min(0.5 * (p[a] - p[i]).norm())
                .min(0.5 * (p[b] - p[i]).norm());
        }
        let r: [f64; 3] = std::array::from_fn(|i| {
            if trial == 0 {
                0.9 * rmax.iter().cloned().fold(f64::INFINITY, f64::min)
            } else {
                (0.5 + 0.45 * unif(&mut rng)) * rmax[i]
            }
        });
        let h = formulas::face_hot(p, r);
        assert_eq!(h.flags, 0);
        // Void area: uniform samples in the triangle.
        let n = 400_000;
        let mut outside = 0u32;
        let mut best = f64::NEG_INFINITY;
        for _ in 0..n {
            let (mut u, mut v) = (unif(&mut rng), unif(&mut rng));
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            let x = p[0] + (p[1] - p[0]) * u + (p[2] - p[0]) * v;
            let clear = (0..3)
                .map(|i| (x - p[i]).norm() - r[i])
                .fold(f64::INFINITY, f64::min);
            if clear > 0.0 {
                outside += 1;
            }
            best = best.max(clear);
        }
        let frac = f64::from(outside) / n as f64;
        let sigma = h.area * (frac * (1.0 - frac) / n as f64).sqrt();
        assert!((h.area * frac - h.void_area).abs() < 5.0 * sigma + 1e-12);
        // The tangent circle's radius is the largest clearance in the face, when its centre
        // lies in the triangle (sampling approaches it from below).
        let d = formulas::face_detail(p, r);
        if d.angles.iter().all(|&a| a < PI / 2.0) && h.throat_radius > 0.0 {
            assert!(
                best <= h.throat_radius + 1e-12,
                "{best} > {}",
                h.throat_radius
            );
            assert!(
                best > h.throat_radius - 2e-2 * h.area.sqrt(),
                "{best} vs {}",
                h.throat_radius
            );
        }
    }
}

#[test]
fn refresh_is_allocation_free_reversible_and_counts_damage() {
    let pts = packing(4, 0.55, 5);
    let r = vec![1.0; pts.len()];
    let mut net = PoreNetwork::build(&pts, &r).unwrap();
    let original = net.clone();
    assert_eq!(net.last_refresh().inverted_cells, 0);
    assert_eq!(net.last_refresh().non_delaunay_faces, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let moved: Vec<Vec3> = pts
        .iter()
        .map(|p| {
            let mut d = || (2.0 * unif(&mut rng) - 1.0) * 0.4;
            Vec3::new(p[0] + d(), p[1] + d(), p[2] + d())
        })
        .collect();
    let before = common::allocations();
    let rep = net.refresh(&moved, &r, RefreshScope::All).unwrap();
    let after = common::allocations();
    assert_eq!(after, before, "refresh allocated");
    // The filtered count equals the exact count of the topology checker.
    let moved_arr: Vec<[f64; 3]> = moved.iter().map(|v| [v.x, v.y, v.z]).collect();
    assert_eq!(
        rep.non_delaunay_faces as usize,
        net.topology().count_non_delaunay_faces(&moved_arr)
    );
    // And the faces it flags are exactly the ones the exact checker finds.
    for (f, &fl) in net.faces().flags.iter().enumerate() {
        assert_eq!(
            fl & FACE_NON_DELAUNAY != 0,
            net.topology().face_violates_delaunay(&moved_arr, f as u32),
            "face {f}"
        );
    }
    assert!(
        rep.non_delaunay_faces > 0,
        "0.4 R moves should break some faces"
    );
    // Non-Delaunay cells: those with a face the exact checker finds violated (from either
    // side), counted independently here.
    let t = net.topology();
    let bad_cells = t
        .cell_faces
        .iter()
        .filter(|cf| cf.iter().any(|&f| t.face_violates_delaunay(&moved_arr, f)))
        .count();
    assert_eq!(net.non_delaunay_cells() as usize, bad_cells);
    assert!(
        bad_cells > rep.non_delaunay_faces as usize,
        "two cells per interior face"
    );
    // A fresh triangulation of the moved points is Delaunay again.
    let fresh = PoreNetwork::build(&moved, &r).unwrap();
    assert_eq!(fresh.last_refresh().non_delaunay_faces, 0);
    // Back to the original positions: bitwise the original state.
    net.refresh(&pts, &r, RefreshScope::All).unwrap();
    assert_eq!(net, original);
    // Length mismatch is an error, not a panic.
    assert!(net.refresh(&pts[1..], &r, RefreshScope::All).is_err());
}

#[test]
fn inverted_cell_is_counted_exactly() {
    let pts = [
        [0.0, 0.0, 0.0],
        [3.0, 0.0, 0.0],
        [0.0, 3.0, 0.0],
        [0.0, 0.0, 3.0],
    ];
    let r = [0.5; 4];
    let mut net = PoreNetwork::build(&pts, &r).unwrap();
    assert_eq!(net.last_refresh().inverted_cells, 0);
    let mut q = pts;
    q[3][2] = 0.0; // exactly flat
    assert_eq!(
        net.refresh(&q, &r, RefreshScope::All)
            .unwrap()
            .inverted_cells,
        1
    );
    q[3][2] = -1e-300; // through the opposite face by a hair
    let rep = net.refresh(&q, &r, RefreshScope::All).unwrap();
    assert_eq!(rep.inverted_cells, 1);
    assert!(rep.needs_retriangulation());
    q[3][2] = 1e-300;
    assert_eq!(
        net.refresh(&q, &r, RefreshScope::All)
            .unwrap()
            .inverted_cells,
        0
    );
}

#[test]
fn poke_through_is_flagged() {
    // Flat cell: vertex 3 sits 0.3 above the big opposite face, radius 1.
    let pts = [
        [0.0, 0.0, 0.0],
        [4.0, 0.0, 0.0],
        [0.0, 4.0, 0.0],
        [1.0, 1.0, 0.3],
    ];
    let r = [1.0; 4];
    let net = PoreNetwork::build(&pts, &r).unwrap();
    assert!(net.cells().flags[0] & CELL_POKE_THROUGH != 0);
    assert!(!net.cell_liquid_ok(0));
    assert_eq!(net.last_refresh().poke_through_cells, 1);
}

#[test]
fn wall_eligibility_matches_brute_force() {
    let pts = packing(4, 0.55, 7);
    let r = vec![1.0; pts.len()];
    let mut net = PoreNetwork::build(&pts, &r).unwrap();
    let hi = pts
        .iter()
        .fold(0.0f64, |m, p| m.max(p[0]).max(p[1]).max(p[2]))
        + 1.0;
    let mut planes = Vec::new();
    for a in 0..3 {
        let mut n = [0.0; 3];
        n[a] = 2.0; // unnormalized on purpose
        planes.push(WallPlane::new(n, -2.0).unwrap()); // x_a = -1
        planes.push(WallPlane::new(n, 2.0 * hi).unwrap()); // x_a = hi
    }
    let excl = WallExclusion::for_radius(1.0);
    assert_eq!(excl.distance, 2.0);
    net.update_eligibility(&pts, &planes, excl).unwrap();
    let ok = |v: u32| {
        let p = pts[v as usize];
        (0..3).all(|a| p[a] + 1.0 >= 2.0 && hi - p[a] >= 2.0)
    };
    let t = net.topology();
    let mut n_ok = 0;
    for c in 0..t.num_cells() {
        let e = t.cells[c].iter().all(|&v| ok(v));
        assert_eq!(net.cells().eligible[c], e);
        n_ok += usize::from(e);
    }
    assert!(n_ok > 0 && n_ok < t.num_cells());
    for (f, tri) in t.faces.iter().enumerate() {
        assert_eq!(net.faces().eligible[f], tri.iter().all(|&v| ok(v)));
    }
    for (e, pair) in t.edges.iter().enumerate() {
        assert_eq!(net.edges().eligible[e], pair.iter().all(|&v| ok(v)));
    }
    assert!(WallPlane::new([0.0; 3], 1.0).is_none());
    let bad = [WallPlane {
        normal: [f64::NAN, 0.0, 0.0],
        offset: 0.0,
    }];
    assert!(net.update_eligibility(&pts, &bad, excl).is_err());
}

/// The saved part (the world's `Network`: topology and eligibility) round-trips, the same
/// input builds the same bytes, and the geometry derived on a reloaded topology equals the
/// original network.
#[test]
fn network_serializes_and_rejects_bad_radii() {
    let pts = packing(3, 0.55, 9);
    let r = vec![1.0; pts.len()];
    let net = PoreNetwork::build(&pts, &r).unwrap();
    let saved = wetgran::world::Network::new(net.topology().clone());
    let cfg = bincode::config::standard();
    let bytes = bincode::serde::encode_to_vec(&saved, cfg).unwrap();
    let (back, _): (wetgran::world::Network, usize) =
        bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
    assert_eq!(back, saved);
    let derived = PoreNetwork::on_shared(back.topology().clone(), None, &pts, &r).unwrap();
    assert_eq!(derived, net);
    let again = PoreNetwork::build(&pts, &r).unwrap();
    let again = wetgran::world::Network::new(again.topology().clone());
    assert_eq!(bincode::serde::encode_to_vec(&again, cfg).unwrap(), bytes);
    let mut bad = r.clone();
    bad[3] = -1.0;
    assert!(PoreNetwork::build(&pts, &bad).is_err());
    bad[3] = f64::NAN;
    assert!(PoreNetwork::build(&pts, &bad).is_err());
    assert!(PoreNetwork::build(&pts, &r[1..]).is_err());
}

/// `WallPlane::box_around`: the six planes `margin` beyond the extreme centres, normals
/// pointing in, so every centre is at least `margin` from each and the extreme ones exactly.
#[test]
fn box_around_stands_margin_beyond_the_extreme_centres() {
    let pts = [[0.5, -2.0, 3.0], [4.0, 1.0, -1.0], [2.0, 0.0, 7.5]];
    let w = WallPlane::box_around(&pts, 1.0).unwrap();
    let lo = [0.5, -2.0, -1.0];
    let hi = [4.0, 1.0, 7.5];
    for k in 0..3 {
        let (a, b) = (w[2 * k], w[2 * k + 1]);
        assert_eq!(a.normal[k], 1.0);
        assert_eq!(b.normal[k], -1.0);
        assert_eq!((a.offset, b.offset), (lo[k] - 1.0, -(hi[k] + 1.0)));
        for p in &pts {
            for pl in [a, b] {
                // Inside: signed distance n·p − c ≥ margin.
                let s: f64 = (0..3).map(|i| pl.normal[i] * p[i]).sum::<f64>() - pl.offset;
                assert!(s >= 1.0 - 1e-12, "{p:?} {pl:?}");
            }
        }
        let dmin = |pl: WallPlane| {
            pts.iter()
                .map(|p| pl.distance(v3(*p)))
                .fold(f64::MAX, f64::min)
        };
        assert_eq!((dmin(a), dmin(b)), (1.0, 1.0));
    }
    assert!(WallPlane::box_around::<[f64; 3]>(&[], 1.0).is_none());
    assert!(WallPlane::box_around(&[[0.0, f64::NAN, 0.0], [1.0, 1.0, 1.0]], 1.0).is_none());
}
