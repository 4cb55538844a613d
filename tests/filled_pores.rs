//! Filled pore bodies on the regular tetrahedron of four touching unit spheres (liquid_model.md
//! §3.3, §4, §6; θ = 5°, c_men = 2): the thresholds of the brief's table (d2 / throat entry at
//! R_men = 0.15521, i4 ≡ i3 at 0.22545), a tetrahedral cluster's volume, a filled cell's four
//! forces, trapping, filling by i4 (and its refusal by the anti-oscillation rule) and draining
//! by d2 — liquid volume conserved throughout.

mod common;
use common::*;
use wetgran::step::liquid::laws::gladkikh2005 as g;
use wetgran::step::liquid::pressure::Body;
use wetgran::world::{Cluster, World};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn sqrt3() -> f64 {
    3.0f64.sqrt()
}

/// The four touching grains of the regular cell.
fn tetra() -> [[f64; 3]; 4] {
    let h = (2.0f64 / 3.0).sqrt() * 2.0;
    [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.0, sqrt3(), 0.0],
        [1.0, sqrt3() / 3.0, h],
    ]
}

fn centroid() -> [f64; 3] {
    let t = tetra();
    let mut c = [0.0; 3];
    for p in t {
        for k in 0..3 {
            c[k] += p[k] / 4.0;
        }
    }
    c
}

/// The regular cell and one grain beyond each of its faces, 3 R out along the face normal and
/// clear of everything (so the cell is interior: each face has a cell on both sides). All
/// fixed: the geometry is exact.
fn scene(film: f64) -> String {
    let mut s = Scene::new("pore", 0.01).table(&format!(
        "[liquid]\nfilm_volume = {film:?}\nwall_exclusion_radii = 0.0\n"
    ));
    let t = tetra();
    let c = centroid();
    for p in t {
        s = s.grain(p, 1.0, "fixed = true");
    }
    for p in t {
        // The face opposite p: its centre is c + (c − p)/3; out along (c − p).
        let d: Vec<f64> = (0..3).map(|k| c[k] - p[k]).collect();
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let q = [0, 1, 2].map(|k| c[k] + d[k] / 3.0 + 3.0 * d[k] / n);
        s = s.grain(q, 1.0, "fixed = true");
    }
    s.phase("go", 20).toml()
}

fn liquid(w: &World) -> &wetgran::world::Liquid {
    w.liquid.as_ref().expect("wet")
}

/// The central cell (grains 0–3) and its four faces (sorted).
fn cell(w: &World) -> (u32, Vec<u32>) {
    let topo = network(w).topology();
    let c = (0..topo.cells.len() as u32)
        .find(|&c| {
            let mut v = topo.cells[c as usize];
            v.sort_unstable();
            v == [0, 1, 2, 3]
        })
        .expect("the regular cell is a Delaunay cell");
    let mut f = topo.cell_faces[c as usize].to_vec();
    f.sort_unstable();
    (c, f)
}

/// A wet scene after one step (network built, bridges at the six contacts), with every
/// structure's liquid moved to the first outer grain's film (it touches nothing: it keeps it).
fn bare() -> (World, wetgran::params::Params, wetgran::step::Workspace) {
    let (mut w, p, mut ws) = setup(&scene(0.02));
    advance(&mut w, &p, &mut ws, 1);
    let l = w.liquid.as_mut().unwrap();
    let moved: f64 = l.bridges.iter().map(|b| b.volume).sum::<f64>()
        + l.clusters.iter().map(|c| c.volume).sum::<f64>();
    l.bridges.clear();
    l.clusters.clear();
    l.film[4] += moved;
    (w, p, ws)
}

/// Puts a cluster of `faces` and `cells` holding `volume`, taken from the reservoir film.
fn put(w: &mut World, faces: Vec<u32>, cells: Vec<u32>, volume: f64) {
    let l = w.liquid.as_mut().unwrap();
    if l.film[4] < volume {
        l.film[4] += volume;
        l.total += volume;
    }
    l.film[4] -= volume;
    let id = l.new_structure_id();
    l.clusters.push(Cluster {
        id,
        volume,
        faces,
        cells,
        pressure: -5.0,
        clamp: Default::default(),
    });
}

fn conserved(w: &World) {
    let l = liquid(w);
    assert!(
        (l.volume() - l.total).abs() <= 1e-12 * l.total,
        "Σ {} vs total {}",
        l.volume(),
        l.total
    );
}

/// Brief §4: d2 (the throat entry, h_O = 0) at R_men = 0.15521 (ΔP = −12.886); the analytic
/// entry radius of equal radii √(r_cc² − R² sin²θ) − R cos θ with r_cc = 2/√3.
#[test]
fn the_regular_throat_drains_its_pore_below_the_entry_radius() {
    let (w, p, ws) = bare();
    let (_, faces) = cell(&w);
    let th = 5.0 * DEG;
    let exact = (4.0 / 3.0 - th.sin().powi(2)).sqrt() - th.cos();
    assert!((exact - 0.15521).abs() < 5e-6, "{exact}");
    assert!((-2.0 / 0.15521 - -12.886f64).abs() < 1e-3);
    with_laws(&p, &ws, |laws| {
        for &f in &faces {
            assert!(laws.haines(&w, f, exact * (1.0 - 1e-9)), "below the entry");
            assert!(!laws.haines(&w, f, exact * (1.0 + 1e-9)), "above the entry");
            let r = laws.drain_radius(&w, f, true);
            assert!((r - exact).abs() < 1e-10, "cached entry radius {r}");
        }
    });
}

/// Brief §4 and §6 i3: i4 (the meniscus reaches the fourth grain) at R_men = 0.22545
/// (ΔP = −8.871), and in the regular cell i3 at the same radius (two menisci meet at the
/// circumcentre); neither just below.
#[test]
fn i4_and_i3_fire_together_in_the_regular_cell() {
    let (w, p, ws) = bare();
    let (c, faces) = cell(&w);
    let topo = network(&w).topology();
    with_laws(&p, &ws, |laws| {
        let th = laws.liquid.contact_angle;
        let t0 = laws.throat_toward(&w, faces[0], c).unwrap();
        let t1 = laws.throat_toward(&w, faces[1], c).unwrap();
        let l = laws.fourth(faces[0], c);
        let pl = {
            let x = w.particles.pos[l as usize];
            [x.x, x.y, x.z]
        };
        let r4 = g::i4_radius(&t0, pl, 1.0, th).unwrap().unwrap();
        assert!((r4 - 0.22545).abs() < 5e-6, "i4 at {r4}");
        // The shared grains of faces 0 and 1, slot by slot.
        let (g0, g1) = (topo.faces[faces[0] as usize], topo.faces[faces[1] as usize]);
        let shared: Vec<(usize, usize)> = (0..3)
            .filter_map(|a| g1.iter().position(|&x| x == g0[a]).map(|b| (a, b)))
            .collect();
        assert_eq!(shared.len(), 2);
        for (r, want) in [(r4 * (1.0 + 1e-6), true), (r4 * (1.0 - 1e-6), false)] {
            let m0 = g::meniscus(&t0, r, th).unwrap().unwrap();
            assert_eq!(g::i4_touches(&m0, pl, 1.0).unwrap(), want, "i4 at {r}");
        }
        // i3: the two centres meet at the circumcentre, where the meniscus also reaches the
        // fourth grain; with the default τ = 0.5° 1 % of R_men before. Bisect where it first
        // holds.
        let i3 = |r: f64, tau: f64| {
            let m0 = g::meniscus(&t0, r, th).unwrap().unwrap();
            let m1 = g::meniscus(&t1, r, th).unwrap().unwrap();
            shared
                .iter()
                .any(|&(a, b)| g::i3_touches(&m0, a, &m1, b, tau).unwrap())
        };
        for (tau, lo_bound) in [(0.0, r4 * (1.0 - 1e-9)), (0.5 * DEG, r4 * (1.0 - 1.2e-2))] {
            assert!(i3(r4, tau), "i3 at the i4 radius, τ = {tau}");
            let (mut lo, mut hi) = (0.2, r4);
            assert!(!i3(lo, tau));
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if i3(m, tau) {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            eprintln!("i3 first at R_men = {hi} (τ = {tau}), i4 at {r4}");
            assert!(hi > lo_bound && hi <= r4, "i3 at {hi}, τ = {tau}");
        }
    });
}

/// Brief §3.2: a tetrahedral cluster holds V = V_pore + 4 V_cyl + (1 + 2ε) Σ₆ V_lb, here from
/// the regular cell's own numbers: V_pore = V_tet − 4 Ω R³/3 (Ω = 3 acos(1/3) − π),
/// V_cyl = π r_t² H_men (r_t = 2/√3 − 1, H_men = h_O − R_men,
/// h_O² = R² + R_men² + 2 R R_men cos θ − r_cc²), and the six contact bridges at the pressure.
#[test]
fn a_tetrahedral_cluster_holds_its_pore_four_menisci_and_six_bridges() {
    let (w, p, ws) = bare();
    let (c, faces) = cell(&w);
    let th = 5.0 * DEG;
    let v_tet = 8.0 / (6.0 * 2.0f64.sqrt());
    let omega = 3.0 * (1.0f64 / 3.0).acos() - std::f64::consts::PI;
    let v_pore = v_tet - 4.0 * omega / 3.0;
    let r_t = 2.0 / sqrt3() - 1.0;
    for r_men in [0.17, 0.2, 0.3, 0.5] {
        let h_o = (1.0 + r_men * r_men + 2.0 * r_men * th.cos() - 4.0 / 3.0).sqrt();
        let v_cyl = std::f64::consts::PI * r_t * r_t * (h_o - r_men);
        let (v, vb) = with_laws(&p, &ws, |laws| {
            let dp = laws.pressure_of(r_men);
            let body = Body {
                faces: &faces,
                cells: &[c],
            };
            let vb = laws.bridge(&w, 0, 1, dp).unwrap().volume;
            (laws.cluster_volume(&w, body, dp).unwrap(), vb)
        });
        let want = v_pore + 4.0 * v_cyl + (1.0 + 2.0 * 0.07) * 6.0 * vb;
        assert!(
            (v - want).abs() < 1e-12 * want,
            "R_men = {r_men}: {v} vs {want}"
        );
    }
}

/// Brief §3.3: each grain of a filled regular cell is pulled towards the centroid by
/// |ΔP| (R² Ω − 3 φ R² (1 − cos δ)), φ = acos(1/3) the dihedral angle, δ the bridges' filling
/// angle at the cluster's pressure: four equal forces summing to zero.
#[test]
fn a_filled_regular_cell_pulls_its_four_grains_equally_towards_its_centre() {
    let (w, p, ws) = bare();
    let (c, _) = cell(&w);
    let dp = -6.0;
    let (forces, delta) = with_laws(&p, &ws, |laws| {
        let mut out = Vec::new();
        wetgran::step::liquid::forces::pore_forces(&w, laws, c, dp, &[], &mut out).unwrap();
        (out, laws.bridge(&w, 0, 1, dp).unwrap().delta[0])
    });
    assert_eq!(forces.len(), 4);
    let omega = 3.0 * (1.0f64 / 3.0).acos() - std::f64::consts::PI;
    let phi = (1.0f64 / 3.0).acos();
    let want = 6.0 * (omega - 3.0 * phi * (1.0 - delta.cos()));
    assert!(want > 0.0);
    let cen = centroid();
    let mut sum = [0.0; 3];
    for f in &forces {
        let x = w.particles.pos[f.particle as usize];
        let to = [cen[0] - x.x, cen[1] - x.y, cen[2] - x.z];
        let n = (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt();
        let m = f.force.norm();
        // The two grains of an equal pair read their filling angles from the table's two
        // columns (δ1, δ2), equal to its interpolation round-off (≈ 1e-11).
        assert!((m - want).abs() < 1e-9 * want, "|F| = {m} vs {want}");
        let cos = (f.force.x * to[0] + f.force.y * to[1] + f.force.z * to[2]) / (m * n);
        assert!(cos > 1.0 - 1e-12, "towards the centroid: {f:?}");
        sum = [sum[0] + f.force.x, sum[1] + f.force.y, sum[2] + f.force.z];
    }
    let s = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
    assert!(s < 1e-9 * want, "Σ F = {sum:?}");
}

/// Brief §3.3, §6 i3: four filled throats around an empty cell enclose its gas; at a pressure
/// past i3 the cell is trapped, not filled.
#[test]
fn a_cell_enclosed_by_four_menisci_is_trapped() {
    let (mut w, p, mut ws) = bare();
    let (c, faces) = cell(&w);
    let v = with_laws(&p, &ws, |laws| {
        let dp = laws.pressure_of(0.24);
        laws.cluster_volume(&w, Body::faces(&faces), dp).unwrap()
    });
    put(&mut w, faces.clone(), Vec::new(), v);
    advance(&mut w, &p, &mut ws, 1);
    let l = liquid(&w);
    assert_eq!(l.trapped, vec![c], "{:?}", l.clusters);
    assert_eq!(l.clusters.len(), 1);
    assert!(l.clusters[0].cells.is_empty(), "not filled");
    assert_eq!(l.clusters[0].faces, faces);
    conserved(&w);
    // Below i3 (R_men < 0.22545 less its tolerance) nothing happens.
    let (mut w, p, mut ws) = bare();
    let v = with_laws(&p, &ws, |laws| {
        laws.cluster_volume(&w, Body::faces(&faces), laws.pressure_of(0.22))
            .unwrap()
    });
    put(&mut w, faces.clone(), Vec::new(), v);
    advance(&mut w, &p, &mut ws, 1);
    assert!(
        liquid(&w).trapped.is_empty(),
        "{:?} {:?}",
        liquid(&w).trapped,
        liquid(&w).clusters
    );
}

/// i4 fills the cell when the trimer's liquid can hold the filled cell without draining; with
/// too little liquid the anti-oscillation rule keeps the meniscus pinned; then d2 drains the
/// filled cell again when its liquid is taken away (Haines jump), into bridges.
#[test]
fn a_trimer_fills_its_pore_by_i4_and_the_pore_drains_by_d2() {
    let (mut w, p, mut ws) = bare();
    let (c, faces) = cell(&w);
    let f = faces[0];
    // Too little: a trimer just past i4 cannot fill the pore (V_pore ≈ 0.21 alone).
    let v = with_laws(&p, &ws, |laws| {
        laws.cluster_volume(&w, Body::faces(&[f]), laws.pressure_of(0.23))
            .unwrap()
    });
    put(&mut w, vec![f], Vec::new(), v);
    advance(&mut w, &p, &mut ws, 1);
    assert!(liquid(&w).clusters[0].cells.is_empty(), "pinned");
    conserved(&w);
    // Enough: the cell fills, with its four faces; the volume is kept.
    let (mut w, p, mut ws) = bare();
    put(&mut w, vec![f], Vec::new(), 0.5);
    advance(&mut w, &p, &mut ws, 1);
    let l = liquid(&w);
    assert_eq!(l.clusters.len(), 1, "{:?}", l.clusters);
    let k = &l.clusters[0];
    assert_eq!(k.cells, vec![c]);
    assert_eq!(k.faces, faces);
    assert_eq!(k.volume, 0.5);
    assert_eq!(k.clamp, wetgran::world::Clamp::Solved);
    let back = with_laws(&p, &ws, |laws| {
        laws.cluster_volume(&w, Body::of(k), k.pressure).unwrap()
    });
    assert!((back - 0.5).abs() < 1e-12, "V(ΔP) = {back}");
    conserved(&w);
    // Drain: leave less than the filled cell holds at its entry radius.
    let l = w.liquid.as_mut().unwrap();
    let keep = 0.22;
    l.film[4] += l.clusters[0].volume - keep;
    l.clusters[0].volume = keep;
    advance(&mut w, &p, &mut ws, 1);
    let l = liquid(&w);
    assert!(
        l.clusters.iter().all(|k| k.cells.is_empty()),
        "drained: {:?}",
        l.clusters
    );
    let held: f64 = l.bridges.iter().map(|b| b.volume).sum::<f64>()
        + l.clusters.iter().map(|k| k.volume).sum::<f64>();
    assert!((held - keep).abs() <= 1e-15, "{held} vs {keep}");
    conserved(&w);
}
