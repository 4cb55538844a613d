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
