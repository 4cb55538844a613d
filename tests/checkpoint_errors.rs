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
            (8..=11, Err(CheckpointError::VersionMismatch { found, .. })) => assert_ne!(found, 1),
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
