//! Pendular liquid: bridge formation from films, rupture d3 with redistribution, capillary
//! forces on the grains, conservation of liquid volume.

mod common;
use common::*;
use wetgran::math::Vec3;
use wetgran::world::contact_key;

const LIQUID: &str = "[liquid]\nfilm_volume = 0.01\nwall_exclusion_radii = 0.0\n";

/// Unit grains (x, y, z, fixed, v_x) added to `scene`.
fn grains(scene: Scene, list: &[(f64, f64, f64, bool, f64)]) -> Scene {
    list.iter().fold(scene, |s, &(x, y, z, fixed, vx)| {
        s.grain(
            [x, y, z],
            1.0,
            &format!("fixed = {fixed}\nvel = [{vx}, 0.0, 0.0]"),
        )
    })
}

fn bridge(w: &wetgran::world::World, i: u32, j: u32) -> Option<f64> {
    let l = w.liquid.as_ref().unwrap();
    l.bridges
        .iter()
        .find(|b| b.key == contact_key(i, j))
        .map(|b| b.volume)
}

/// Films go into the bridges forming at contact (shared over the bridges forming on a grain);
/// a rupture gives half of the volume to each grain, shared over its other bridges, or to its
/// film when it has none. Volumes exact.
#[test]
fn formation_and_rupture_redistribute_exactly() {
    let scene = Scene::new("p", 0.01).table(LIQUID);
    let toml = grains(
        scene,
        &[
            (0.0, 0.0, 0.0, true, 0.0),
            (2.0, 0.0, 0.0, false, 5.0),
            (0.0, 2.0, 0.0, true, 0.0),
        ],
    )
    .phase("go", 100)
    .toml();
    let (mut w, p, mut ws) = setup(&toml);
    // Grain 1 leaves at once: hold it for the first step so that both bridges form.
    w.particles.vel[1] = Vec3::zeros();
    advance(&mut w, &p, &mut ws, 1);
    let f = 0.01;
    let v01 = f / 2.0 + f / 1.0;
    assert_eq!(bridge(&w, 0, 1), Some(v01));
    assert_eq!(bridge(&w, 0, 2), Some(f / 2.0 + f / 1.0));
    assert_eq!(w.liquid.as_ref().unwrap().film, vec![0.0; 3]);
    // Capillary forces for the next step: Willett at contact, 2πR cos θ.
    let pf = &w.coupling.pair_forces;
    assert_eq!(pf.len(), 2);
    assert!(
        rel(
            pf[0].attraction,
            2.0 * std::f64::consts::PI * (5f64.to_radians()).cos()
        ) < 1e-12
    );
    // Now pull grain 1 away fast: bridge (0,1) ruptures at Willett's S_c.
    w.particles.vel[1] = Vec3::new(5.0, 0.0, 0.0);
    let mut steps = 0;
    while bridge(&w, 0, 1).is_some() {
        advance(&mut w, &p, &mut ws, 1);
        steps += 1;
        assert!(steps < 100, "bridge never ruptured");
    }
    let gap = (w.particles.pos[1] - w.particles.pos[0]).norm() - 2.0;
    let th = 5f64.to_radians();
    let sc = (1.0 + th / 2.0) * (v01.cbrt() + v01.cbrt() * v01.cbrt() / 10.0);
    assert!(gap >= sc * (1.0 - 1e-9), "ruptured at gap {gap} < S_c {sc}");
    assert_eq!(bridge(&w, 0, 2), Some(v01 / 2.0 + (f / 2.0 + f)));
    assert_eq!(w.liquid.as_ref().unwrap().film, vec![0.0, v01 / 2.0, 0.0]);
    assert_eq!(ws.stats.bridges.unwrap().ruptured, 1);
}

/// Two grains held by a bridge against a pulling force stay together below the bridge force
/// (2πRγ cos θ at contact) and separate above it.
#[test]
fn bridge_holds_below_its_force_and_lets_go_above() {
    let f_bridge = 2.0 * std::f64::consts::PI * (5f64.to_radians()).cos();
    for (pull, holds) in [(0.97 * f_bridge, true), (1.03 * f_bridge, false)] {
        let scene = Scene::new("p", 0.01)
            .table("[solver]\ntolerance = 1e-12\nmax_norm_tolerance = 1e-10\ncheck_interval = 1\nmin_sweeps = 1\nmax_sweeps = 1000")
            .table(LIQUID);
        let toml = grains(
            scene,
            &[(0.0, 0.0, 0.0, true, 0.0), (2.0, 0.0, 0.0, false, 0.0)],
        )
        .phase("go", 500)
        .toml();
        let (mut w, p, mut ws) = setup(&toml);
        advance(&mut w, &p, &mut ws, 1);
        assert!(bridge(&w, 0, 1).is_some());
        w.coupling.body_forces.push(wetgran::world::BodyForce {
            particle: 1,
            force: Vec3::new(pull, 0.0, 0.0),
        });
        advance(&mut w, &p, &mut ws, 300);
        let gap = (w.particles.pos[1] - w.particles.pos[0]).norm() - 2.0;
        if holds {
            assert!(
                gap.abs() < 1e-12 && bridge(&w, 0, 1).is_some(),
                "pull {pull}: gap {gap}"
            );
        } else {
            assert!(
                gap > 0.1 && bridge(&w, 0, 1).is_none(),
                "pull {pull}: gap {gap}"
            );
            // The bridge's volume went back to the two films, half each.
            let film = &w.liquid.as_ref().unwrap().film;
            assert_eq!(film[0], film[1]);
            assert!(rel(film[0] + film[1], 0.02) < 1e-15);
        }
    }
}

/// A small wet pour: bridges form and break, the liquid volume is conserved to round-off at
/// every step (the step itself refuses a violation), and the run is bitwise reproducible and
/// resumable with liquid in the state.
#[test]
fn wet_pour_conserves_liquid_and_resumes_exactly() {
    let toml = WET_POUR;
    let run = |k: Option<u64>| {
        let (mut w, p, mut ws) = setup(toml);
        let mut digests = Vec::new();
        let (mut formed, mut ruptured) = (0, 0);
        for s in 0..300u64 {
            if Some(s) == k {
                let b = wetgran::io::checkpoint::encode(
                    &wetgran::io::checkpoint::header_for(&w, "x", "h", "p"),
                    &w,
                    "t",
                );
                w = wetgran::io::checkpoint::decode(&b, "mem").unwrap().world;
                ws = wetgran::step::Workspace::default();
            }
            wetgran::step::step(&mut w, &p, &mut ws).unwrap();
            let b = ws.stats.bridges.unwrap();
            assert!(b.volume_error.abs() < 1e-12);
            formed += b.formed;
            ruptured += b.ruptured;
            digests.push(wetgran::diag::world_digest(&w));
        }
        (digests, formed, ruptured)
    };
    let (a, formed, ruptured) = run(None);
    eprintln!("formed {formed}, ruptured {ruptured}");
    assert!(formed > 20, "formed {formed}");
    assert!(ruptured > 0, "ruptured {ruptured}");
    let (b, _, _) = run(Some(137));
    assert_eq!(a, b);
    // A dry scene carries no liquid and its event stage does nothing.
    let (mut w, p, mut ws) = setup(SMALL_POUR);
    advance(&mut w, &p, &mut ws, 3);
    assert!(w.liquid.is_none() && ws.stats.bridges.is_none());
}

/// The wetting phase condenses exactly W_c · V_void into bridges at the force-carrying contacts
/// of grains away from the walls, and the wet shear then conserves it.
#[test]
fn wetting_reaches_the_target_liquid_content_exactly() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/triaxial_small_wet.toml"
    ))
    .unwrap()
    .replace(
        "max_steps = 2500, min_steps = 300",
        "max_steps = 300, min_steps = 300",
    );
    let (mut w, p, mut ws) = setup(&text);
    while !w.phase.ended {
        advance(&mut w, &p, &mut ws, 1);
    }
    assert!(w.liquid.is_none(), "dry during compaction");
    let ext = w.box_extents();
    let v_void = ext[0].unwrap() * ext[1].unwrap() * ext[2].unwrap() - w.particles.volume();
    let n = w.particles.len() as u32;
    let eligible = |i: u32| {
        w.walls
            .iter()
            .all(|wall| wall.distance(&w.particles.pos[i as usize]) >= 2.0)
    };
    let expected: Vec<u64> = w
        .contacts
        .keys
        .iter()
        .copied()
        .filter(|&k| {
            let (i, j) = wetgran::world::split_key(k);
            j < n && eligible(i) && eligible(j)
        })
        .collect();
    advance(&mut w, &p, &mut ws, 1);
    let liq = w.liquid.as_ref().expect("wet from the shear phase on");
    assert!(
        rel(liq.total, 0.002 * v_void) < 1e-14,
        "{} vs {}",
        liq.total,
        0.002 * v_void
    );
    let i1 = wetgran::step::liquid::wetting::i1_pairs(&w, p.liquid.as_ref().unwrap());
    assert_eq!(i1.unwrap().unwrap(), 0, "pendular at 0.2 %");
    assert!(expected.len() > 20, "{} bridges", expected.len());
    let keys: Vec<u64> = liq.bridges.iter().map(|b| b.key).collect();
    // The first wet step may already form or break a few bridges at the edges of the contact set.
    let common = keys
        .iter()
        .filter(|k| expected.binary_search(k).is_ok())
        .count();
    assert!(common as f64 >= 0.9 * expected.len() as f64);
    advance(&mut w, &p, &mut ws, 50);
    assert!(ws.stats.bridges.unwrap().volume_error.abs() < 1e-12);
}

/// The run reports criterion i1 as it goes: every series row of a wet run carries the number of
/// touching bridge pairs on one grain, equal to a direct count on the state, and the summary
/// gives the largest count and the first step with pairs. Three touching grains in a triangle
/// with films of 0.08 R³ form three bridges of 0.08 R³ whose caps (≈ 32° half-angle each)
/// overlap on every grain (60° apart): 3 pairs from the step the bridges form.
#[test]
fn i1_pairs_are_reported_during_the_run() {
    let dir = temp_dir("i1-series");
    let h = 3f64.sqrt();
    let scene = Scene::new("i1", 0.01).table(
        "[liquid]\nfilm_volume = 0.08\nwall_exclusion_radii = 0.0\n[output]\nseries_every = 1",
    );
    let toml = grains(
        scene,
        &[
            (0.0, 0.0, 0.0, false, 0.0),
            (2.0, 0.0, 0.0, false, 0.0),
            (1.0, h, 0.0, false, 0.0),
        ],
    )
    .phase("rest", 5)
    .toml();
    let sc = wetgran::scenario::Scenario::parse(&toml, "i1").unwrap();
    let mut r = wetgran::run::Runner::new(sc, &dir).unwrap();
    r.run(&Default::default()).unwrap();
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "i1_pairs").unwrap();
    let cells: Vec<String> = lines
        .map(|l| l.split(',').nth(col).unwrap().to_string())
        .collect();
    // Only the step-0 row, written before the liquid is put in, may be empty.
    assert!(cells[1..].iter().all(|c| !c.is_empty()), "{cells:?}");
    let counts: Vec<u64> = cells.iter().filter_map(|c| c.parse().ok()).collect();
    assert_eq!(r.world.liquid.as_ref().unwrap().bridges.len(), 3);
    let direct =
        wetgran::step::liquid::wetting::i1_pairs(&r.world, r.params.liquid.as_ref().unwrap())
            .unwrap()
            .unwrap();
    assert_eq!(direct, 3);
    assert_eq!(*counts.last().unwrap(), 3, "{counts:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["i1"]["pairs_max"], 3);
    assert_eq!(summary["i1"]["rows"], counts.len() as u64);
    assert_eq!(summary["i1"]["first_step_with_pairs"], 1);
    // Smaller bridges (0.01 R³, caps ≈ 19°) on the same triangle do not touch.
    let small = toml.replace("film_volume = 0.08", "film_volume = 0.01");
    let sc = wetgran::scenario::Scenario::parse(&small, "i1").unwrap();
    let mut r = wetgran::run::Runner::new(sc, &dir.join("small")).unwrap();
    r.run(&Default::default()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("small/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["i1"]["pairs_max"], 0);
    assert!(summary["i1"]["first_step_with_pairs"].is_null());
}
