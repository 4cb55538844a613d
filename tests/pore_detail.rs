//! Per-element detail of the pore network (`face_detail`, `cell_detail`, edge arrays) on
//! pseudo-random polydisperse point sets, element by element. `tests/pore_geometry.rs` checks
//! these values on the regular tetrahedron and through closure sums (Σ Ω = 4π, Σ φ = 2π); here
//! every individual value is compared with an independent computation written in this file with
//! plain `[f64; 3]` algebra and different formulas (circumradius abc/4A, dihedrals from face
//! normals, solid angles by Girard's theorem, face–edge angles from height and projection), never
//! with the crate's formula functions.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use wetgran::geometry::delaunay::LOCAL_EDGES;
use wetgran::geometry::pore::PoreNetwork;
use wetgran::math::Vec3;

type P = [f64; 3];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P, b: P) -> P {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: P) -> f64 {
    dot(a, a).sqrt()
}
fn dist(a: P, b: P) -> f64 {
    norm(sub(a, b))
}
/// Angle between two vectors, atan2(|a × b|, a · b) (accurate near 0 and π, unlike acos).
fn angle(a: P, b: P) -> f64 {
    libm::atan2(norm(cross(a, b)), dot(a, b))
}

/// Seeds of the point sets; each gives about 1 300 cells and 2 700 faces.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// 200 uniform centres in a box of side 8 (mean spacing ≈ 1.4, so both gaps and overlaps
/// occur), radii uniform in [0.3, 0.6]. Continuous random coordinates: no exactly degenerate
/// (coplanar, cospherical) configurations, though flat slivers do occur.
fn sample(seed: u64) -> (Vec<P>, Vec<f64>, PoreNetwork) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unif = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let pts: Vec<P> = (0..200)
        .map(|_| [8.0 * unif(), 8.0 * unif(), 8.0 * unif()])
        .collect();
    let r: Vec<f64> = (0..200).map(|_| 0.3 + 0.3 * unif()).collect();
    let net = PoreNetwork::build(&pts, &r).unwrap();
    (pts, r, net)
}

/// The face circumcentre is equidistant from the three vertices and lies in the face
/// plane; `circumradius` is |cc − p0| and equals the independent abc / (4A).
///
/// Tolerance: 1e-12 of the face's longest edge L (observed ≤ 3e-14 on these sets). The centre's
/// rounding error grows with R_cc / L on obtuse slivers; were a set to hold extreme ones,
/// max(L, R_cc) would be the scale to use.
#[test]
fn face_circumcentre_is_equidistant_and_in_plane() {
    let (mut worst_eq, mut worst_plane, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
    for seed in SEEDS {
        let (pts, r, net) = sample(seed);
        let t = net.topology();
        for f in 0..t.num_faces() {
            let p = t.faces[f].map(|v| pts[v as usize]);
            let d = net.face_detail(f as u32, &pts, &r);
            let cc = [d.circumcentre.x, d.circumcentre.y, d.circumcentre.z];
            let (a, b, c) = (dist(p[1], p[2]), dist(p[2], p[0]), dist(p[0], p[1]));
            // Normal from p1 (the crate's uses p0 as the base vertex).
            let n = cross(sub(p[2], p[1]), sub(p[0], p[1]));
            let area = 0.5 * norm(n);
            let rcc = a * b * c / (4.0 * area);
            let s = a.max(b).max(c);
            let dv = p.map(|q| dist(cc, q));
            let eq = (dv[0] - dv[1]).abs().max((dv[1] - dv[2]).abs()) / s;
            let plane = dot(sub(cc, p[1]), n).abs() / norm(n) / s;
            let rel_r = (d.circumradius - rcc).abs() / s;
            assert!(eq <= 1e-12, "seed {seed} face {f}: distances {dv:?}");
            assert!(plane <= 1e-12, "seed {seed} face {f}: off plane {plane:e}");
            assert!(
                rel_r <= 1e-12,
                "seed {seed} face {f}: {} vs {rcc}",
                d.circumradius
            );
            // The reported radius is |cc − p0|, the same operations: bitwise.
            let p0 = Vec3::new(p[0][0], p[0][1], p[0][2]);
            assert_eq!(d.circumradius, (d.circumcentre - p0).norm());
            (worst_eq, worst_plane, worst_r) =
                (worst_eq.max(eq), worst_plane.max(plane), worst_r.max(rel_r));
        }
    }
    eprintln!("max rel: equidistance {worst_eq:e}, plane {worst_plane:e}, radius {worst_r:e}");
}

/// Face–edge angles (`CellDetail::face_edge_angles[k][m]`, brief §2.2: the angle between
/// the face opposite slot k and the edge from its m-th vertex to vertex k) against
/// atan2(height, projected length), the height of vertex k over the face plane taken from an
/// unnormalized normal; and the face's interior angles (`FaceDetail::angles`) against the law
/// of cosines in half-angle form. Tolerance 1e-12 rad absolute (the angles are O(1)).
#[test]
fn face_edge_and_interior_angles_match_vector_algebra() {
    let (mut worst_fe, mut worst_in) = (0.0f64, 0.0f64);
    for seed in SEEDS {
        let (pts, r, net) = sample(seed);
        let t = net.topology();
        for c in 0..t.num_cells() {
            let p = t.cells[c].map(|v| pts[v as usize]);
            let d = net.cell_detail(c as u32, &pts, &r);
            for k in 0..4 {
                let o: Vec<usize> = (0..4).filter(|&i| i != k).collect();
                let n = cross(sub(p[o[2]], p[o[1]]), sub(p[o[0]], p[o[1]]));
                for (m, &v) in o.iter().enumerate() {
                    let e = sub(p[k], p[v]);
                    let h = dot(e, n).abs() / norm(n);
                    let inplane = sub(e, n.map(|x| x * dot(e, n) / dot(n, n)));
                    let want = libm::atan2(h, norm(inplane));
                    let err = (d.face_edge_angles[k][m] - want).abs();
                    assert!(
                        err <= 1e-12,
                        "seed {seed} cell {c} face {k} vertex {m}: {err:e}"
                    );
                    worst_fe = worst_fe.max(err);
                }
            }
        }
        for f in 0..t.num_faces() {
            let p = t.faces[f].map(|v| pts[v as usize]);
            let d = net.face_detail(f as u32, &pts, &r);
            let l = [dist(p[1], p[2]), dist(p[2], p[0]), dist(p[0], p[1])];
            let s = 0.5 * (l[0] + l[1] + l[2]);
            for i in 0..3 {
                // tan(α_i / 2) = √((s − b)(s − c) / (s (s − a))), a opposite vertex i.
                let (a, b, c) = (l[i], l[(i + 1) % 3], l[(i + 2) % 3]);
                let want = 2.0 * libm::atan2(((s - b) * (s - c)).sqrt(), (s * (s - a)).sqrt());
                let err = (d.angles[i] - want).abs();
                // s − a cancels on flat faces (observed error still ≤ 3e-14 rad here).
                assert!(err <= 1e-12, "seed {seed} face {f} vertex {i}: {err:e}");
                worst_in = worst_in.max(err);
            }
        }
    }
    eprintln!("max abs: face-edge {worst_fe:e} rad, interior {worst_in:e} rad");
}

/// Dihedral angles against π − (angle between the outward normals of the two faces at
/// the edge), and solid angles against Girard's theorem Ω_v = Σ (dihedrals at v's three edges)
/// − π with those independent dihedrals (not Van Oosterom–Strackee, which the crate uses).
/// Tolerance 1e-12 rad / sr absolute.
#[test]
fn dihedral_and_solid_angles_match_independent_formulas() {
    let (mut worst_dh, mut worst_om) = (0.0f64, 0.0f64);
    for seed in SEEDS {
        let (pts, r, net) = sample(seed);
        let t = net.topology();
        for c in 0..t.num_cells() {
            let p = t.cells[c].map(|v| pts[v as usize]);
            let d = net.cell_detail(c as u32, &pts, &r);
            let mut dh = [0.0; 6];
            for (k, &[v, w]) in LOCAL_EDGES.iter().enumerate() {
                let o: Vec<usize> = (0..4).filter(|&i| i != v && i != w).collect();
                let (a, b) = (p[o[0]], p[o[1]]);
                let e = sub(p[w], p[v]);
                // Normal of face (v, w, a) pointing away from b, and of (v, w, b) away from a.
                let mut na = cross(e, sub(a, p[v]));
                if dot(na, sub(b, p[v])) > 0.0 {
                    na = na.map(|x| -x);
                }
                let mut nb = cross(e, sub(b, p[v]));
                if dot(nb, sub(a, p[v])) > 0.0 {
                    nb = nb.map(|x| -x);
                }
                dh[k] = PI - angle(na, nb);
                let err = (d.dihedral_angles[k] - dh[k]).abs();
                assert!(err <= 1e-12, "seed {seed} cell {c} edge {k}: {err:e}");
                worst_dh = worst_dh.max(err);
            }
            for v in 0..4 {
                let at_v: f64 = (0..6)
                    .filter(|&k| LOCAL_EDGES[k].contains(&v))
                    .map(|k| dh[k])
                    .sum();
                let err = (d.solid_angles[v] - (at_v - PI)).abs();
                assert!(err <= 1e-12, "seed {seed} cell {c} vertex {v}: {err:e}");
                worst_om = worst_om.max(err);
            }
        }
    }
    eprintln!("max abs: dihedral {worst_dh:e} rad, solid angle {worst_om:e} sr");
}

/// Every edge's `length` is |P_i − P_j| and `gap` is |P_i − P_j| − R_i − R_j, on a
/// polydisperse set with both gaps and overlaps. The crate's norm (nalgebra) may sum the squares
/// in another order than this file, so length is compared to 2 ulp (4.5e-16 relative); gap to
/// 2 ulp of the largest term, max(length, R_i + R_j), since the subtraction cancels. Given the
/// crate's own length, the gap is the same two subtractions in the same order: bitwise.
#[test]
fn edge_lengths_and_gaps_match_centre_distances() {
    let (mut worst_l, mut worst_g) = (0.0f64, 0.0f64);
    let (mut gaps, mut overlaps) = (0, 0);
    for seed in SEEDS {
        let (pts, r, net) = sample(seed);
        let (t, e) = (net.topology(), net.edges());
        assert_eq!(e.length.len(), t.num_edges());
        for (k, &[i, j]) in t.edges.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let l = dist(pts[j], pts[i]);
            let want = l - r[i] - r[j];
            let el = (e.length[k] - l).abs() / l;
            let eg = (e.gap[k] - want).abs() / l.max(r[i] + r[j]);
            assert!(el <= 2.0 * f64::EPSILON, "seed {seed} edge {k}: {el:e}");
            assert!(eg <= 2.0 * f64::EPSILON, "seed {seed} edge {k}: {eg:e}");
            assert_eq!(e.gap[k], e.length[k] - r[i] - r[j], "seed {seed} edge {k}");
            (worst_l, worst_g) = (worst_l.max(el), worst_g.max(eg));
            if want > 0.0 {
                gaps += 1;
            } else {
                overlaps += 1;
            }
        }
    }
    assert!(
        gaps > 1000 && overlaps > 100,
        "{gaps} gaps, {overlaps} overlaps"
    );
    eprintln!("max rel: length {worst_l:e}, gap {worst_g:e} ({gaps} gaps, {overlaps} overlaps)");
}
