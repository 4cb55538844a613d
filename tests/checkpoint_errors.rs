//! Bad checkpoints are rejected with the right typed error, never a panic.

mod common;
use common::*;
use wetgran::io::checkpoint::{self, CheckpointError};

fn sample() -> Vec<u8> {
    let (mut w, p, mut ws) = setup(SMALL_POUR);
    advance(&mut w, &p, &mut ws, 20);
    let h = checkpoint::header_for(&w, "small-pour", "abc", "pour");
    checkpoint::encode(&h, &w, "toml text")
}

#[test]
fn round_trip_is_exact() {
    let b = sample();
    let ck = checkpoint::decode(&b, "mem").unwrap();
    let again = checkpoint::encode(&ck.header, &ck.world, &ck.scenario_toml);
    assert_eq!(b, again);
    assert_eq!(ck.scenario_toml, "toml text");
}

#[test]
fn every_truncation_is_rejected_as_truncated() {
    let b = sample();
    for len in (0..b.len()).step_by(7).chain([b.len() - 1]) {
        match checkpoint::decode(&b[..len], "cut") {
            Err(CheckpointError::Truncated { .. }) => {}
            Err(CheckpointError::NotACheckpoint { .. }) if len < 8 => {}
            other => panic!("length {len}: {other:?}"),
        }
    }
}

#[test]
fn every_flipped_byte_is_rejected() {
    let b = sample();
    for i in 0..b.len() {
        let mut c = b.clone();
        c[i] ^= 0x10;
        let r = checkpoint::decode(&c, "flip");
        match (i, r) {
            (0..=7, Err(CheckpointError::NotACheckpoint { .. })) => {}
            (8..=11, Err(CheckpointError::VersionMismatch { found, .. })) => {
                assert_ne!(found, checkpoint::FORMAT_VERSION)
            }
            // A flipped length byte may promise more bytes than the file has.
            (_, Err(CheckpointError::Truncated { .. })) => {}
            (_, Err(CheckpointError::Corrupted { .. })) => {}
            (i, other) => panic!("byte {i}: {other:?}"),
        }
    }
}

#[test]
fn trailing_bytes_and_scenario_mismatch() {
    let mut b = sample();
    b.push(0);
    assert!(matches!(
        checkpoint::decode(&b, "x"),
        Err(CheckpointError::Corrupted { .. })
    ));
    let dir = temp_dir("ck-mismatch");
    let path = dir.join("a.wgc");
    checkpoint::write_atomic(&path, &sample()).unwrap();
    assert!(checkpoint::load_for(&path, "abc").is_ok());
    let e = checkpoint::load_for(&path, "other").unwrap_err();
    assert!(matches!(e, CheckpointError::ScenarioMismatch { .. }), "{e}");
    // No temporary file is left behind by the atomic write.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let e = checkpoint::load(&dir.join("missing.wgc")).unwrap_err();
    assert!(matches!(e, CheckpointError::Io { .. }));
}

/// A NaN appearing mid-run stops the run with a diagnostic and a loadable last good checkpoint
/// whose state is the one before the failing step.
#[test]
fn nan_mid_run_leaves_a_last_good_checkpoint() {
    let dir = temp_dir("nan-run");
    let sc = wetgran::scenario::Scenario::parse(SMALL_POUR, "small").unwrap();
    let mut r = wetgran::run::Runner::new(sc, &dir).unwrap();
    r.world
        .coupling
        .body_forces
        .push(wetgran::world::BodyForce {
            particle: 3,
            force: wetgran::math::Vec3::new(0.0, f64::NAN, 0.0),
        });
    let e = r.run(&Default::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("non-finite") && msg.contains("last_good.wgc"),
        "{msg}"
    );
    let ck = checkpoint::load(&dir.join("checkpoints/last_good.wgc")).unwrap();
    assert_eq!(ck.world.clock.step, 0);
    assert!(ck
        .world
        .particles
        .pos
        .iter()
        .all(|p| p.iter().all(|x| x.is_finite())));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(s["error"].as_str().unwrap().contains("non-finite"));
}

/// A saved pore network (topology and eligibility) that decodes but does not hold together
/// (a table of the wrong length, an id out of range) is an error naming the table, never a
/// panic in a later refresh: every table the refresh and the liquid region index is checked
/// when the network is deserialized. JSON here so that single entries can be changed; a
/// checkpoint's bincode goes through the same `TryFrom`.
#[test]
fn inconsistent_saved_pore_network_is_an_error() {
    use serde_json::Value;
    use wetgran::geometry::delaunay::Triangulation;
    use wetgran::world::Network;
    type Tamper = Box<dyn Fn(&mut Value)>;
    // 80 grains at pseudo-random places in a box of side 12 (a fixed LCG: no ties).
    let mut x = 12345u64;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 12.0
    };
    let pts: Vec<[f64; 3]> = (0..80).map(|_| [next(), next(), next()]).collect();
    let net = Network::new(Triangulation::build(&pts).unwrap());
    let t = net.topology();
    let (nv, nc, nf, ne) = (80u64, t.num_cells(), t.num_faces(), t.num_edges());
    let inner = (0..nf as u32).find(|&f| !t.face_on_hull(f)).unwrap() as usize;
    let good = serde_json::to_value(&net).unwrap();
    assert!(serde_json::from_value::<Network>(good.clone()).is_ok());

    let pop = |path: &[&str]| {
        let path: Vec<String> = path.iter().map(|s| s.to_string()).collect();
        Box::new(move |v: &mut Value| {
            let mut a = &mut *v;
            for k in &path {
                a = &mut a[k.as_str()];
            }
            a.as_array_mut().unwrap().pop();
        }) as Tamper
    };
    let set = |path: &[&str], idx: &[usize], to: u64| {
        let path: Vec<String> = path.iter().map(|s| s.to_string()).collect();
        let idx = idx.to_vec();
        Box::new(move |v: &mut Value| {
            let mut a = &mut *v;
            for k in &path {
                a = &mut a[k.as_str()];
            }
            for &i in &idx {
                a = &mut a[i];
            }
            *a = Value::from(to);
        }) as Tamper
    };
    let none = u64::from(u32::MAX);
    let cases: Vec<(&str, Tamper)> = vec![
        ("cell_neighbors: ", pop(&["topology", "cell_neighbors"])),
        (
            "cell_neighbors: id",
            set(&["topology", "cell_neighbors"], &[0, 0], nc as u64 + 7),
        ),
        (
            "cell_faces: id",
            set(&["topology", "cell_faces"], &[0, 1], nf as u64),
        ),
        ("cell_faces: ", pop(&["topology", "cell_faces"])),
        (
            "cell_edges: id",
            set(&["topology", "cell_edges"], &[3, 5], ne as u64),
        ),
        ("cells: id", set(&["topology", "cells"], &[2, 0], nv)),
        ("faces: id", set(&["topology", "faces"], &[1, 2], nv + 1)),
        ("edges: id", set(&["topology", "edges"], &[4, 1], none)),
        (
            "face_cells (first)",
            set(&["topology", "face_cells"], &[0, 0], none),
        ),
        (
            "face_cells (second)",
            set(&["topology", "face_cells"], &[inner, 1], nc as u64),
        ),
        (
            "edge_ring: id",
            set(&["topology", "edge_ring"], &[0], nc as u64),
        ),
        (
            "edge_ring_offsets",
            set(&["topology", "edge_ring_offsets"], &[1], 0x7fff_ffff),
        ),
        ("edge_on_hull", pop(&["topology", "edge_on_hull"])),
        (
            "vertex_cell_list: id",
            set(&["topology", "vertex_cell_list"], &[0], nc as u64),
        ),
        (
            "vertex_cell_offsets",
            pop(&["topology", "vertex_cell_offsets"]),
        ),
        (
            "vertex_cell_offsets",
            set(&["topology", "vertex_cell_offsets"], &[0], 1),
        ),
        ("vertex_on_hull", pop(&["topology", "vertex_on_hull"])),
        ("vertex eligibility", pop(&["vertex_eligible"])),
    ];
    for (want, tamper) in cases {
        let mut v = good.clone();
        tamper(&mut v);
        assert_ne!(v, good, "{want}: the tamper changed nothing");
        let e = match serde_json::from_value::<Network>(v) {
            Ok(_) => panic!("{want}: the tampered network was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            e.contains("pore network") && e.contains(want),
            "{want}: {e}"
        );
    }
}
