//! The filled-throat meniscus (Gladkikh's spherical meniscus) against the regular-throat numbers
//! of liquid_model.md §2.4, §3.2, §4 and §6, closed forms, and its invariances.
//! Brief numbers are printed to 4–5 digits; each tolerance is half a unit of the last digit
//! given, so a perturbed formula fails.

// Vertex-indexed loops over the three grains read as the formulas do.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;
use wetgran::params::ClusterParams;
use wetgran::step::liquid::laws::gladkikh2005::{
    self as g, CylinderRadius, Meniscus, MeniscusError, Throat,
};

const DEG: f64 = PI / 180.0;
const THETA: f64 = 5.0 * DEG;
const C_MEN: f64 = 2.0;

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
fn dist(a: V3, b: V3) -> f64 {
    norm(sub(a, b))
}

/// Regular tetrahedron of touching unit spheres (edge 2): the face and its fourth vertex.
fn regular_cell() -> ([V3; 3], V3) {
    let s3 = 3f64.sqrt();
    (
        [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, s3, 0.0]],
        [1.0, s3 / 3.0, (8.0f64 / 3.0).sqrt()],
    )
}

fn regular() -> Throat {
    let (p, l) = regular_cell();
    Throat::new(p, [1.0; 3], l).unwrap()
}

fn men(t: &Throat, r_men: f64) -> Meniscus {
    g::meniscus(t, r_men, THETA)
        .unwrap()
        .expect("meniscus exists")
}

fn close(x: f64, want: f64, tol: f64, what: &str) {
    assert!((x - want).abs() <= tol, "{what}: {x} vs {want} (tol {tol})");
}

fn close3(x: V3, want: V3, tol: f64, what: &str) {
    assert!(dist(x, want) <= tol, "{what}: {x:?} vs {want:?}");
}

fn dp(r_men: f64) -> f64 {
    g::pressure_of_r_men(r_men, C_MEN, 1.0).unwrap()
}

/// liquid_model.md §2.4: r_cc, r_t and the throat void area of the regular throat.
#[test]
fn regular_throat_geometry() {
    let t = regular();
    close(t.circumradius(), 1.154701, 5e-7, "r_cc");
    close(t.inscribed_radius().unwrap(), 0.154701, 5e-7, "r_t");
    // Equal radii: r_t = r_cc − R exactly.
    close(
        t.inscribed_radius().unwrap(),
        t.circumradius() - 1.0,
        1e-14,
        "r_t = r_cc − R",
    );
    close(t.void_area(), 0.161254, 5e-7, "A_t");
    close(t.area(), 3f64.sqrt(), 1e-14, "A_tri");
    close(t.face_angle(0).unwrap(), PI / 3.0, 1e-14, "face angle");
    close3(
        t.normal(),
        [0.0, 0.0, 1.0],
        1e-15,
        "n_c points to the 4th vertex",
    );
    // The other side: same face, fourth vertex mirrored.
    let (p, l) = regular_cell();
    let below = Throat::new(p, [1.0; 3], [l[0], l[1], -l[2]]).unwrap();
    close3(below.normal(), [0.0, 0.0, -1.0], 1e-15, "n_c flips");
    close(
        g::cylinder_radius(&t, CylinderRadius::VoidAreaEquivalent).unwrap(),
        (0.161254 / PI).sqrt(),
        5e-7,
        "R_cyl = √(A_t/π)",
    );
}

/// Apollonius circle against Descartes' theorem for three mutually tangent circles:
/// k_4 = k_1 + k_2 + k_3 + 2√(k_1k_2 + k_2k_3 + k_3k_1).
#[test]
fn inscribed_radius_matches_descartes() {
    // Radii 1, 2, 3: a 3-4-5 triangle, inner circle 6/23.
    let t = Throat::new(
        [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]],
        [1.0, 2.0, 3.0],
        [0.0, 0.0, 1.0],
    )
    .unwrap();
    close(t.inscribed_radius().unwrap(), 6.0 / 23.0, 1e-14, "6/23");
    // Radii 0.8, 1, 1 touching: sides 1.8, 1.8, 2.
    let (k1, k2, k3): (f64, f64, f64) = (1.25, 1.0, 1.0);
    let want = 1.0 / (k1 + k2 + k3 + 2.0 * (k1 * k2 + k2 * k3 + k3 * k1).sqrt());
    let y = (1.8f64 * 1.8 - 1.0).sqrt();
    let t = Throat::new(
        [[0.0, y, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        [0.8, 1.0, 1.0],
        [0.0, 0.3, 1.0],
    )
    .unwrap();
    let rt = t.inscribed_radius().unwrap();
    close(rt, want, 1e-14, "Descartes 0.8, 1, 1");
    close(rt, 0.143028, 5e-7, "r_t(0.8, 1, 1)");
    // The same circle is the θ = 0 meniscus at h_O = 0 (the in-plane sphere tangent to all
    // three), found by the independent root search of the construction.
    let e = g::entry_radius(&t, 0.0).unwrap().unwrap();
    close(e, rt, 1e-12, "r_t = θ = 0 entry radius");
    // Grains that overlap enough to close the throat give 0.
    let closed = Throat::new(
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.8, 0.0]],
        [1.0; 3],
        [0.5, 0.3, 1.0],
    )
    .unwrap();
    assert_eq!(closed.inscribed_radius().unwrap(), 0.0);
    assert_eq!(g::entry_radius(&closed, THETA).unwrap(), Some(0.0));
}

/// liquid_model.md §4 threshold table (θ = 5°, c_men = 2, R_cyl = r_t).
#[test]
fn regular_throat_thresholds() {
    let t = regular();
    let (_, l) = regular_cell();
    // d2 / throat entry, h_O = 0.
    let entry = g::entry_radius(&t, THETA).unwrap().unwrap();
    close(entry, 0.15521, 5e-6, "R_entry");
    close(dp(entry), -12.886, 5e-4, "ΔP entry");
    let closed_form = g::entry_radius_equal(t.circumradius(), 1.0, THETA).unwrap();
    close(entry, closed_form, 1e-13, "entry = closed form");
    let m = men(&t, entry);
    close(m.h_o2, 0.0, 1e-14, "h_O² at entry");
    close(m.h_men, -entry, 1e-7, "H_men = −R_men at entry");

    // H_men = 0: h_O = R_men ⇔ 2R_men cos θ = r_cc² − 1 = 1/3.
    let r0 = g::radius_at_height(&t, THETA, 0.0).unwrap().unwrap();
    close(r0, 0.16730, 5e-6, "R_men(H = 0)");
    close(
        r0,
        1.0 / (6.0 * THETA.cos()),
        1e-13,
        "R_men(H = 0) closed form",
    );
    close(dp(r0), -11.954, 5e-4, "ΔP(H = 0)");

    // d1: H_men = 0.15 R.
    let kappa = ClusterParams::default().drainage_height;
    let rd1 = g::d1_radius(&t, THETA, kappa).unwrap().unwrap();
    close(rd1, 0.21026, 5e-6, "R_men(d1)");
    close(dp(rd1), -9.512, 5e-4, "ΔP(d1)");
    let m = men(&t, rd1);
    close(m.h_men, 0.15, 1e-12, "H_men at d1");
    let vcyl = g::cylinder_volume(&t, &m, CylinderRadius::InscribedThroat).unwrap();
    close(vcyl, 0.01128, 5e-6, "V_cyl at d1");
    assert!(!g::d1_drains(&men(&t, rd1 * (1.0 + 1e-9)), kappa));
    assert!(g::d1_drains(&men(&t, rd1 * (1.0 - 1e-9)), kappa));

    // i4: the meniscus reaches the fourth grain.
    let ri4 = g::i4_radius(&t, l, 1.0, THETA).unwrap().unwrap();
    close(ri4, 0.22545, 5e-6, "R_men(i4)");
    close(dp(ri4), -8.871, 5e-4, "ΔP(i4)");
    close(men(&t, ri4).h_men, 0.1828, 5e-5, "H_men at i4");
    // Regular cell: O is then the circumcentre of the tetrahedron (R_circ = √1.5).
    close(
        dist(men(&t, ri4).centre, l),
        1.5f64.sqrt(),
        1e-12,
        "|O − P_l|",
    );
    assert!(g::i4_touches(&men(&t, ri4 * (1.0 + 1e-9)), l, 1.0).unwrap());
    assert!(!g::i4_touches(&men(&t, ri4 * (1.0 - 1e-9)), l, 1.0).unwrap());
}

/// liquid_model.md §6 i2 at R_men = 0.2103: ψ = 17.33°, φ = 54.74°, ω ≈ 0.87°; the seed test
/// needs δ_vl > 37.40°, the exact 3-D form δ_vl > 36.53°.
#[test]
fn regular_throat_i2() {
    let t = regular();
    let (p, l) = regular_cell();
    let m = men(&t, 0.2103);
    for v in 0..3 {
        close(m.psi[v] / DEG, 17.33, 5e-3, "ψ");
        let phi = t.face_edge_angle(v, l).unwrap();
        close(phi / DEG, 54.74, 5e-3, "φ");
        close(phi, 2f64.sqrt().atan(), 1e-14, "φ = atan √2");
        close(m.omega[v] / DEG, 0.87, 5e-3, "ω");
        // Brief's cos ω from the distances matches the stored ω.
        let d = m.dist[v];
        let cos_w = (1.0 + d * d - m.r_men * m.r_men) / (2.0 * d);
        close(cos_w, m.omega[v].cos(), 1e-12, "cos ω");
        close((phi - m.psi[v]) / DEG, 37.40, 5e-3, "seed i2 threshold");
        let u_vl = sub(l, p[v]);
        let dmin = g::i2_min_delta(&m, v, u_vl).unwrap();
        close(dmin / DEG, 36.53, 5e-3, "exact i2 threshold");
        // Here C_v, P_l and n_c are coplanar: the exact form is the seed form minus ω.
        close(dmin, phi - m.psi[v] - m.omega[v], 1e-13, "exact = seed − ω");
        assert!(g::i2_touches(&m, v, u_vl, dmin + 1e-9).unwrap());
        assert!(!g::i2_touches(&m, v, u_vl, dmin - 1e-9).unwrap());
        let seed = phi - m.psi[v];
        assert!(g::i2_seed_touches(&t, &m, v, l, seed + 1e-9).unwrap());
        assert!(!g::i2_seed_touches(&t, &m, v, l, seed - 1e-9).unwrap());
    }
}

/// H_men rises with R_men towards R cos θ (equal radii; liquid_model.md §3.2).
#[test]
fn h_men_tends_to_r_cos_theta() {
    let t = regular();
    let mut last = f64::NEG_INFINITY;
    for k in 0..40 {
        let r = 0.16 * 1.5f64.powi(k);
        let h = men(&t, r).h_men;
        assert!(h > last, "H_men not increasing at R_men = {r}");
        last = h;
    }
    // H_men = R cos θ − (r_cc² − R² + R² cos²θ)/(2 R_men) + O(R_men⁻²).
    let c = THETA.cos();
    close(men(&t, 1e8).h_men, c, 1e-8, "H_men(1e8)");
    let lead = |r: f64| c - (t.circumradius().powi(2) - 1.0 + c * c) / (2.0 * r);
    close(men(&t, 1e3).h_men, lead(1e3), 1e-6, "H_men(1e3)");
    close(men(&t, 1e5).h_men, lead(1e5), 1e-10, "H_men(1e5)");
}

/// liquid_model.md §3.2: regular throat, R_men = 0.2103, δ = 22.23°: A_eff = 0.0406 R² and
/// |F| ≈ 0.39 γR per grain, pointing from each grain to the circumcentre; the sum vanishes.
#[test]
fn regular_throat_meniscus_force() {
    let t = regular();
    let r_men = 0.2103;
    let m = men(&t, r_men);
    let delta = [[22.23 * DEG; 3]; 3];
    let suction = -dp(r_men);
    let f = g::meniscus_forces(&t, &m, &delta, suction).unwrap();
    // Hand form: A_v1, A_v2 at ±β = ±(30° − δ) about the bisector, C_v at elevation ψ over it.
    let beta = 30.0 * DEG - 22.23 * DEG;
    let psi = m.psi[0];
    let hand = beta.sin() * ((beta.cos() - psi.cos()).powi(2) + psi.sin().powi(2)).sqrt();
    let cc = t.circumcentre();
    let mut sum = [0.0; 3];
    for v in 0..3 {
        close(f.area[v], 0.0406, 5e-5, "A_eff");
        close(f.area[v], hand, 1e-13, "A_eff hand form");
        let fv = f.force[v];
        close(norm(fv), 0.39, 5e-3, "|F|");
        close(norm(fv), suction * f.area[v], 1e-14, "|F| = |ΔP| A_eff");
        let e = sub(cc, t.p()[v]);
        close(
            dot(fv, e) / (norm(fv) * norm(e)),
            1.0,
            1e-14,
            "F along P_v → T",
        );
        close(fv[2], 0.0, 1e-15, "F in the face plane");
        for k in 0..3 {
            sum[k] += fv[k];
        }
    }
    close(norm(sum), 0.0, 1e-14, "Σ F");
    // Bridges whose contact lines meet in the face plane leave no meniscus area.
    let f = g::meniscus_forces(&t, &m, &[[30.001 * DEG; 3]; 3], suction).unwrap();
    assert_eq!(f.area, [0.0; 3]);
    let f = g::meniscus_forces(&t, &m, &[[29.9 * DEG; 3]; 3], suction).unwrap();
    assert!(f.area[0] > 0.0 && f.area[0] < 1e-3);
}

/// A generic throat with unequal radii and gaps, its fourth vertex, and bridge angles.
fn generic() -> ([V3; 3], [f64; 3], V3, [[f64; 3]; 3]) {
    (
        [[0.1, -0.2, 0.05], [2.05, 0.1, -0.1], [0.9, 1.85, 0.2]],
        [0.8, 1.0, 1.1],
        [1.0, 0.6, 1.9],
        [[0.0, 0.35, 0.31], [0.28, 0.0, 0.33], [0.26, 0.30, 0.0]],
    )
}

/// Unequal radii (0.8, 1, 1 and a generic face): Q is the equal-power point, not the
/// circumcentre, and O meets every grain at θ.
#[test]
fn unequal_radii_power_point() {
    let y = (1.8f64 * 1.8 - 1.0).sqrt();
    let t = Throat::new(
        [[0.0, y, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        [0.8, 1.0, 1.0],
        [0.0, 0.5, 1.5],
    )
    .unwrap();
    let (p, r, l, _) = generic();
    let t2 = Throat::new(p, r, l).unwrap();
    for (t, r_men) in [(t, 0.25), (t2, 0.35)] {
        let m = men(&t, r_men);
        assert!(dist(m.q, t.circumcentre()) > 1e-3, "Q = circumcentre");
        close(
            dot(sub(m.q, t.p()[0]), t.normal()),
            0.0,
            1e-14,
            "Q in plane",
        );
        for v in 0..3 {
            let rv = t.r()[v];
            let rho2 = rv * rv + r_men * r_men + 2.0 * rv * r_men * THETA.cos();
            let d = sub(m.centre, t.p()[v]);
            close(dot(d, d), rho2, 1e-12, "|O − P_v|² = ρ_v²");
            close(dist(m.contact[v], t.p()[v]), rv, 1e-14, "C_v on grain v");
            close(dot(d, t.normal()) / norm(d), m.psi[v].sin(), 1e-14, "sin ψ");
        }
        close(m.h_men, m.h_o - r_men, 1e-14, "H_men = h_O − R_men");
    }
    // ρ_0 < ρ_1 = ρ_2: equal power puts Q nearer the small grain P_0 than the circumcentre.
    let t = Throat::new(
        [[0.0, y, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        [0.8, 1.0, 1.0],
        [0.0, 0.5, 1.5],
    )
    .unwrap();
    let m = men(&t, 0.25);
    assert!(dist(m.q, t.p()[0]) < dist(t.circumcentre(), t.p()[0]));
    // Thresholds exist and are ordered entry < H = 0 < d1 < ∞.
    let e = g::entry_radius(&t, THETA).unwrap().unwrap();
    let h0 = g::radius_at_height(&t, THETA, 0.0).unwrap().unwrap();
    let d1 = g::d1_radius(&t, THETA, 0.15).unwrap().unwrap();
    assert!(0.0 < e && e < h0 && h0 < d1, "{e} {h0} {d1}");
    close(men(&t, d1).h_men, 0.15, 1e-12, "H_men at d1 (unequal)");
    close(men(&t, e).h_o2, 0.0, 1e-14, "h_O² at entry (unequal)");
}

/// liquid_model.md §4 [DERIVED, re-checked]: for unequal radii Q drifts with R_men, so H_men
/// peaks at R_men of order 10 R and is negative at R_men = 2000 (hence the bounded searches).
#[test]
fn unequal_radii_h_men_peaks() {
    let y = (1.8f64 * 1.8 - 1.0).sqrt();
    let t = Throat::new(
        [[0.0, y, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        [0.8, 1.0, 1.0],
        [0.0, 0.5, 1.5],
    )
    .unwrap();
    let h = |r: f64| men(&t, r).h_men;
    assert!(h(2.0) < h(8.0) && h(8.0) > h(30.0), "no peak near 8 R");
    assert!(h(2000.0) < 0.0, "{}", h(2000.0));
    // Equal radii at the same R_men stay near R cos θ.
    assert!(men(&regular(), 2000.0).h_men > 0.99);
}

fn rotate(rm: &[[f64; 3]; 3], shift: V3, x: V3) -> V3 {
    let mut y = [0.0; 3];
    for i in 0..3 {
        y[i] = rm[i][0] * x[0] + rm[i][1] * x[1] + rm[i][2] * x[2] + shift[i];
    }
    y
}

/// Translating and rotating a throat moves O, Q, C_v and the forces with it and leaves every
/// scalar unchanged; permuting the grains permutes the outputs.
#[test]
fn invariances() {
    let (p, r, l, delta) = generic();
    let r_men = 0.35;
    let t = Throat::new(p, r, l).unwrap();
    let m = men(&t, r_men);
    let f = g::meniscus_forces(&t, &m, &delta, 2.0 / r_men).unwrap();
    let vols = |t: &Throat, m: &Meniscus| {
        (
            g::cylinder_volume(t, m, CylinderRadius::InscribedThroat).unwrap(),
            g::entry_radius(t, THETA).unwrap().unwrap(),
            g::d1_radius(t, THETA, 0.15).unwrap().unwrap(),
        )
    };
    let base = vols(&t, &m);
    assert!(f.area.iter().all(|&a| a > 1e-3), "{:?}", f.area);

    // Rotation about an oblique axis (Rodrigues) and a translation.
    let (ax, ang) = ([1.0 / 3f64.sqrt(); 3], 1.1f64);
    let (c, s) = (ang.cos(), ang.sin());
    let mut rm = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let eps = |i: usize, j: usize, k: usize| -> f64 {
                match (i, j, k) {
                    (0, 1, 2) | (1, 2, 0) | (2, 0, 1) => 1.0,
                    (0, 2, 1) | (2, 1, 0) | (1, 0, 2) => -1.0,
                    _ => 0.0,
                }
            };
            let kx: f64 = (0..3).map(|k| -eps(i, j, k) * ax[k]).sum();
            rm[i][j] = if i == j { c } else { 0.0 } + (1.0 - c) * ax[i] * ax[j] + s * kx;
        }
    }
    let shift = [3.0, -7.5, 11.25];
    let rot = |x: V3| rotate(&rm, shift, x);
    let rotv = |x: V3| rotate(&rm, [0.0; 3], x);
    let tr = Throat::new([rot(p[0]), rot(p[1]), rot(p[2])], r, rot(l)).unwrap();
    let mr = men(&tr, r_men);
    let fr = g::meniscus_forces(&tr, &mr, &delta, 2.0 / r_men).unwrap();
    let br = vols(&tr, &mr);
    close(br.0, base.0, 1e-12, "V_cyl");
    close(br.1, base.1, 1e-12, "entry");
    close(br.2, base.2, 1e-12, "d1");
    close(mr.h_men, m.h_men, 1e-12, "H_men");
    close3(mr.centre, rot(m.centre), 1e-12, "O");
    close3(mr.q, rot(m.q), 1e-12, "Q");
    for v in 0..3 {
        close3(mr.contact[v], rot(m.contact[v]), 1e-12, "C_v");
        close3(fr.force[v], rotv(f.force[v]), 1e-12, "F_v");
        close(mr.psi[v], m.psi[v], 1e-12, "ψ");
        close(fr.area[v], f.area[v], 1e-12, "A_eff");
    }

    // Every permutation σ of the grains: output v of the permuted throat = output σ(v).
    for perm in [[1, 2, 0], [2, 0, 1], [1, 0, 2], [0, 2, 1], [2, 1, 0]] {
        let pp = [p[perm[0]], p[perm[1]], p[perm[2]]];
        let rp = [r[perm[0]], r[perm[1]], r[perm[2]]];
        let mut dperm = [[0.0; 3]; 3];
        for v in 0..3 {
            for w in 0..3 {
                dperm[v][w] = delta[perm[v]][perm[w]];
            }
        }
        let tp = Throat::new(pp, rp, l).unwrap();
        let mp = men(&tp, r_men);
        let fp = g::meniscus_forces(&tp, &mp, &dperm, 2.0 / r_men).unwrap();
        let bp = vols(&tp, &mp);
        close(bp.0, base.0, 1e-12, "V_cyl perm");
        close(bp.1, base.1, 1e-12, "entry perm");
        close(bp.2, base.2, 1e-12, "d1 perm");
        close3(mp.centre, m.centre, 1e-12, "O perm");
        close3(mp.q, m.q, 1e-12, "Q perm");
        close3(tp.normal(), t.normal(), 1e-15, "n_c perm");
        for v in 0..3 {
            close3(mp.contact[v], m.contact[perm[v]], 1e-12, "C_v perm");
            close3(fp.force[v], f.force[perm[v]], 1e-12, "F_v perm");
            close(mp.omega[v], m.omega[perm[v]], 1e-14, "ω perm");
        }
    }
}

/// ΔP ↔ R_men, c_men options and the meniscus volume (liquid_model.md §1.2, §3.2).
#[test]
fn pressure_and_volume() {
    close(dp(0.25), -8.0, 1e-15, "ΔP = −2γ/R_men");
    let seed = 1.0;
    close(
        g::pressure_of_r_men(0.25, seed, 1.0).unwrap(),
        -4.0,
        1e-15,
        "seed-literal ΔP",
    );
    close(
        g::r_men_of_pressure(-9.512, C_MEN, 1.0).unwrap(),
        0.21026,
        5e-6,
        "R_men(ΔP = −9.512)",
    );
    let r = g::r_men_of_pressure(dp(0.3), C_MEN, 1.0).unwrap();
    close(r, 0.3, 1e-15, "round trip");
    let m = g::meniscus_at_pressure(&regular(), -9.512, THETA, C_MEN, 1.0)
        .unwrap()
        .unwrap();
    close(m.h_men, 0.15, 5e-5, "H_men at ΔP(d1)");
    assert_eq!(ClusterParams::default().curvature, 2.0);
    assert_eq!(ClusterParams::default().excess, 0.07);
    assert_eq!(
        ClusterParams::default().cylinder,
        CylinderRadius::InscribedThroat
    );
    // d1 point: V_cyl = 0.01128, V_lb = 0.02180 per bridge (liquid_model.md §4); an isolated
    // trimer holds two menisci: 2V_cyl + (1 + 2ε)ΣV_lb = 0.0971.
    let vm = g::meniscus_volume(0.01128, [0.02180; 3], 0.07).unwrap();
    close(vm, 0.01128 + 0.57 * 3.0 * 0.02180, 1e-15, "V_men");
    close(2.0 * vm, 0.0971, 5e-5, "V_trimer,min");
    assert!(matches!(
        g::meniscus_volume(0.01, [0.01; 3], f64::NAN),
        Err(MeniscusError::InvalidParameter { .. })
    ));
    // Equal-radii entry closed form on a gapped face (edge 2.1).
    let s3 = 3f64.sqrt();
    let t = Throat::new(
        [[0.0, 0.0, 0.0], [2.1, 0.0, 0.0], [1.05, 1.05 * s3, 0.0]],
        [1.0; 3],
        [1.05, 0.35 * s3, 1.0],
    )
    .unwrap();
    let e = g::entry_radius(&t, THETA).unwrap().unwrap();
    let rcc: f64 = 2.1 / s3;
    let want = (rcc * rcc - THETA.sin().powi(2)).sqrt() - THETA.cos();
    close(e, want, 1e-13, "entry (gap 0.1)");
}
