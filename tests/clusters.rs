//! Liquid clusters on the pore network: a trimer forms by criterion i1 where three touching
//! bridges meet, holds its volume at one solved pressure, and drains (d1) back into three
//! bridges at a common pressure when it holds too little; liquid volume conserved throughout.

mod common;
use common::*;
use wetgran::step::liquid::pressure::Body;
use wetgran::world::World;

/// Three touching unit grains in an equilateral triangle (the throat), and one grain above and
/// one below its plane, clear of the others (so that the throat is an interior face with a
/// cell on each side). All fixed: the geometry is exact.
fn triangle(film: f64) -> String {
    let h = 3.0f64.sqrt();
    let c = [1.0, h / 3.0, 0.0];
    let mut s = Scene::new("trimer", 0.01).table(&format!(
        "[liquid]\nfilm_volume = {film:?}\nwall_exclusion_radii = 0.0\n"
    ));
    for p in [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, h, 0.0]] {
        s = s.grain(p, 1.0, "fixed = true");
    }
    for z in [3.0, -3.0] {
        s = s.grain([c[0], c[1], z], 1.0, "fixed = true");
    }
    s.phase("go", 20).toml()
}

fn liquid(w: &World) -> &wetgran::world::Liquid {
    w.liquid.as_ref().expect("wet")
}

#[test]
fn touching_bridges_form_a_trimer_that_holds_its_volume() {
    // Each grain of the triangle has two contacts: each bridge takes the two half films.
    let film = 0.08;
    let (mut w, p, mut ws) = setup(&triangle(film));
    advance(&mut w, &p, &mut ws, 3);
    let l = liquid(&w);
    assert_eq!(l.clusters.len(), 1, "one trimer: {:?}", l.clusters);
    let c = &l.clusters[0];
    assert_eq!(c.faces.len(), 1);
    assert!(l.bridges.is_empty(), "bridges absorbed: {:?}", l.bridges);
    assert!((c.volume - 3.0 * film).abs() < 1e-15);
    assert!((l.volume() - l.total).abs() <= 1e-12 * l.total);
    assert!(c.pressure < 0.0, "suction: {}", c.pressure);
    eprintln!("trimer pressure {}", c.pressure);
}

/// The throat of the triangle (the face of grains 0, 1, 2).
fn throat(w: &World) -> u32 {
    common::network(w)
        .topology()
        .find_face(0, 1, 2)
        .expect("the triangle is a face")
}

/// Brief §4, regular throat of touching unit spheres, θ = 5°, c_men = 2: at the d1 level
/// (R_men = 0.21026, ΔP = −9.512) the apex is 0.15 R above the throat and an isolated trimer
/// holds V = 2 V_cyl + (1 + 2ε) Σ V_lb = 0.0971 R³ (V_lb = 0.02180 each).
#[test]
fn the_minimal_stable_trimer_holds_the_briefs_volume() {
    let (mut w, p, mut ws) = setup(&triangle(0.08));
    advance(&mut w, &p, &mut ws, 1);
    let f = throat(&w);
    let (h, v, vb) = with_laws(&p, &ws, |laws| {
        let dp = laws.pressure_of(0.21026);
        let side = laws.side(&w, f, 0.21026);
        let vb = laws.bridge(&w, 0, 1, dp).unwrap().volume;
        (
            side.h_men,
            laws.cluster_volume(&w, Body::faces(&[f]), dp).unwrap(),
            vb,
        )
    });
    assert!((laws_dp() - -9.512).abs() < 1e-3);
    assert!((h - 0.15).abs() < 2e-5, "H_men = {h}");
    assert!((vb - 0.02180).abs() < 5e-5, "V_lb = {vb}");
    assert!((v - 0.0971).abs() < 1e-4, "V_trimer,min = {v}");
}

fn laws_dp() -> f64 {
    -2.0 / 0.21026
}

/// Volume → pressure → volume: the solve returns the pressure at which the cluster holds its
/// stored volume, to 1e-12 relative.
#[test]
fn a_clusters_pressure_gives_back_its_volume() {
    let (mut w, p, mut ws) = setup(&triangle(0.08));
    advance(&mut w, &p, &mut ws, 2);
    let c = liquid(&w).clusters[0].clone();
    for v in [0.1, 0.13, c.volume, 0.3] {
        let back = with_laws(&p, &ws, |laws| {
            let (dp, clamp) = laws.solve(&w, Body::of(&c), &[], v).unwrap();
            assert_eq!(clamp, wetgran::world::Clamp::Solved, "V = {v}");
            // From a nearby guess (the step's warm start) and from a far one: the same root.
            for guess in [dp * (1.0 + 1e-5), dp * 3.0, -0.5] {
                let (dw, cw) = laws
                    .solve_near(&w, Body::of(&c), &[], v, Some(guess))
                    .unwrap();
                assert_eq!(cw, clamp);
                let back = laws.cluster_volume(&w, Body::of(&c), dw).unwrap();
                assert!(
                    (back - v).abs() <= 1e-12 * v,
                    "V = {v} from {guess}: {back}"
                );
            }
            laws.cluster_volume(&w, Body::of(&c), dp).unwrap()
        });
        assert!((back - v).abs() <= 1e-12 * v, "V = {v}: back {back}");
    }
}

/// A trimer left with less liquid than its minimal stable volume drains (d1): three isolated
/// bridges at one common pressure, the volume conserved exactly.
#[test]
fn a_starved_trimer_drains_into_three_bridges() {
    let (mut w, p, mut ws) = setup(&triangle(0.08));
    advance(&mut w, &p, &mut ws, 2);
    // Move liquid from the trimer to the top grain's film (it has no contact: it keeps it).
    let l = w.liquid.as_mut().unwrap();
    let keep = 0.09;
    let moved = l.clusters[0].volume - keep;
    l.clusters[0].volume = keep;
    l.film[3] += moved;
    let total = l.total;
    advance(&mut w, &p, &mut ws, 1);
    let l = liquid(&w);
    assert!(l.clusters.is_empty(), "drained: {:?}", l.clusters);
    assert_eq!(l.bridges.len(), 3);
    let sum: f64 = l.bridges.iter().map(|b| b.volume).sum();
    assert!((sum - keep).abs() <= 1e-15, "Σ bridges {sum} vs {keep}");
    // Equal bridges by symmetry (equal gaps, one pressure).
    for b in &l.bridges {
        assert!((b.volume - keep / 3.0).abs() < 1e-9, "{:?}", l.bridges);
    }
    assert!((l.volume() - total).abs() <= 1e-12 * total);
}

/// The trimer's forces for the next step: its three member bridges pull by Willett's law with
/// the volume each holds at the cluster's pressure, and its two menisci pull each grain
/// towards the throat's centre (in the face plane, summing to zero by symmetry).
#[test]
fn a_trimer_pulls_its_grains_by_bridges_and_menisci() {
    let (mut w, p, mut ws) = setup(&triangle(0.08));
    advance(&mut w, &p, &mut ws, 2);
    let c = liquid(&w).clusters[0].clone();
    let pf = &w.coupling.pair_forces;
    assert_eq!(pf.len(), 3, "{pf:?}");
    let vb = with_laws(&p, &ws, |laws| {
        laws.bridge(&w, 0, 1, c.pressure).unwrap().volume
    });
    let want = wetgran::step::liquid::law_for(p.liquid.as_ref().unwrap().law)
        .force_between(0.0, vb, 1.0, 1.0, 5f64.to_radians(), 1.0)
        .unwrap();
    for f in pf {
        assert!(
            (f.attraction - want).abs() <= 1e-12 * want,
            "{f:?} vs {want}"
        );
    }
    let mf = &w.coupling.meniscus_forces;
    assert_eq!(mf.len(), 3, "{mf:?}");
    let centre = (w.particles.pos[0] + w.particles.pos[1] + w.particles.pos[2]) / 3.0;
    let mut sum = wetgran::math::Vec3::zeros();
    for m in mf {
        let to = centre - w.particles.pos[m.particle as usize];
        let cos = m.force.dot(&to) / (m.force.norm() * to.norm());
        assert!(cos > 1.0 - 1e-12, "towards the throat: {m:?}");
        assert!(m.force.z.abs() < 1e-12, "in the face plane");
        sum += m.force;
    }
    // Zero up to the tolerance of the bridge solves (the three gaps differ by round-off).
    assert!(sum.norm() < 1e-9 * mf[0].force.norm(), "Σ = {sum:?}");
    assert!(mf[0].force.norm() > 0.0);
}

/// A bridge rupturing next to a trimer shares its liquid with the trimer (d3: half to each
/// grain, over that grain's liquid contacts, a member bridge's share to its cluster): the
/// cluster gains exactly the half of the grain it shares, the departing grain's film the other
/// half.
#[test]
fn a_rupture_beside_a_trimer_feeds_the_cluster() {
    let h = 3.0f64.sqrt();
    let c = [1.0, h / 3.0, 0.0];
    let mut s = Scene::new("feed", 0.01)
        .table("[liquid]\nfilm_volume = 0.08\nwall_exclusion_radii = 0.0\n");
    for p in [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, h, 0.0]] {
        s = s.grain(p, 1.0, "fixed = true");
    }
    for z in [3.0, -3.0] {
        s = s.grain([c[0], c[1], z], 1.0, "fixed = true");
    }
    // Grain 5 touches grain 0 from outside the triangle and leaves.
    s = s.grain([-2.0, 0.0, 0.0], 1.0, "vel = [-5.0, 0.0, 0.0]");
    let (mut w, p, mut ws) = setup(&s.phase("go", 100).toml());
    w.particles.vel[5] = wetgran::math::Vec3::zeros();
    advance(&mut w, &p, &mut ws, 2);
    let l = liquid(&w);
    assert_eq!(l.clusters.len(), 1, "{:?}", l.clusters);
    let key = wetgran::world::contact_key(0, 5);
    let b = *l.bridges.iter().find(|b| b.key == key).expect("bridge 0–5");
    let (v_cluster, film5, total) = (l.clusters[0].volume, l.film[5], l.total);
    w.particles.vel[5] = wetgran::math::Vec3::new(-5.0, 0.0, 0.0);
    let mut ruptured = false;
    for _ in 0..50 {
        advance(&mut w, &p, &mut ws, 1);
        if !liquid(&w).bridges.iter().any(|x| x.key == key) {
            ruptured = true;
            break;
        }
    }
    assert!(ruptured, "the bridge must rupture");
    let l = liquid(&w);
    assert_eq!(l.clusters.len(), 1);
    let got = l.clusters[0].volume - v_cluster;
    assert!(
        (got - 0.5 * b.volume).abs() < 1e-15,
        "cluster gained {got}, half the bridge is {}",
        0.5 * b.volume
    );
    assert!((l.film[5] - (film5 + 0.5 * b.volume)).abs() < 1e-15);
    assert!((l.volume() - total).abs() <= 1e-12 * total);
}

/// A run of the trimer scene logs the bridges' formation and the trimer's birth (i1); each
/// replays bit for bit from the keyframes, and the trimer's history follows its lineage back to
/// the three bridges.
#[test]
fn cluster_events_replay_and_have_a_history() {
    let h = 3.0f64.sqrt();
    let c = [1.0, h / 3.0, 0.0];
    let mut s = Scene::new("feed-run", 0.01).table(
        "[liquid]\nfilm_volume = 0.08\nwall_exclusion_radii = 0.0\n\
         [output]\nseries_every = 5\ncheckpoint_every = 10\nkeyframe_seconds = 0.0\n",
    );
    for p in [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, h, 0.0]] {
        s = s.grain(p, 1.0, "fixed = true");
    }
    for z in [3.0, -3.0] {
        s = s.grain([c[0], c[1], z], 1.0, "fixed = true");
    }
    let sc = wetgran::scenario::Scenario::parse(&s.phase("go", 30).toml(), "feed-run").unwrap();
    let dir = temp_dir("cluster-events");
    let log = run_logged(sc, &dir);
    use wetgran::step::events::Criterion;
    let i1 = log
        .records
        .iter()
        .find(|r| r.criterion == Criterion::I1)
        .expect("a trimer forms");
    assert_eq!(i1.before.len(), 3, "three bridges merge: {i1:?}");
    assert_eq!(i1.after.len(), 1);
    assert_eq!((i1.after[0].bridges, i1.after[0].menisci), (3, 2));
    let trimer = i1.after[0].id;
    for r in &log.records {
        let back = wetgran::cli::replay::replay(&dir, r.id).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.record.id, r.id);
    }
    // The history of the trimer reaches back through its parents to their formation.
    let lineage = wetgran::cli::history::lineage(&log, trimer);
    for b in &i1.before {
        assert!(lineage.contains(&b.id), "parent {} in {lineage:?}", b.id);
    }
    let rows = wetgran::cli::history::history(&log, trimer, &[]).unwrap();
    assert!(
        rows.len() >= 4,
        "three formations and the birth: {}",
        rows.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Criterion i1 for touching equal spheres fires when the caps of two bridges meet at 60°,
/// i.e. at δ = 30° (V_b ≈ 0.0625 R³ at contact, θ = 5°, liquid_model.md §6 i1): bridges of
/// 0.060 R³ stay isolated, bridges of 0.066 R³ form the trimer.
#[test]
fn i1_fires_where_the_caps_meet() {
    for (film, trimer) in [(0.060, false), (0.066, true)] {
        let (mut w, p, mut ws) = setup(&triangle(film));
        advance(&mut w, &p, &mut ws, 3);
        let l = liquid(&w);
        assert_eq!(
            l.clusters.len() == 1,
            trimer,
            "film {film}: {:?}",
            l.clusters
        );
        assert_eq!(l.bridges.len(), if trimer { 0 } else { 3 });
    }
}
