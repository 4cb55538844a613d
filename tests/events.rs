//! The instability event log, keyframes and replay on a small wet pour (60 grains, 300 steps:
//! bridges form and rupture): replayed records equal the stored ones bit for bit, the log is
//! snapshot, lineage and volumes are consistent, a truncated log reads up to its last complete
//! record, and a resumed run writes the same log bytes.

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use wetgran::io::event_log;
use wetgran::step::events::Criterion;

/// θ = 10° keeps the i1 check (exact table, θ = 5° only) out of the way: no table build.
fn wet_pour() -> String {
    // No wall-clock keyframes: the resume test compares the keyframe index byte for byte.
    format!("{WET_POUR}contact_angle_deg = 10.0\n[output]\nseries_every = 10\ncheckpoint_every = 50\nkeyframe_seconds = 0.0\n")
}

fn scenario() -> wetgran::scenario::Scenario {
    wetgran::scenario::Scenario::parse(&wet_pour(), "wet-pour").unwrap()
}

/// One full run shared by the tests of this file.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = temp_dir("events-run");
        let out = wetgran::run::Runner::new(scenario(), &dir)
            .unwrap()
            .run(&Default::default())
            .unwrap();
        assert!(out.finished);
        dir
    })
}

fn log() -> event_log::EventLog {
    event_log::read(&run_dir().join(event_log::FILE_NAME)).unwrap()
}

#[test]
fn replay_of_random_events_matches_their_records() {
    let log = log();
    let n = log.records.len() as u64;
    assert!(n > 30, "{n} events");
    // A few events drawn by a fixed LCG (reproducible), plus the first d3.
    let mut x = 12345u64;
    let mut ids: Vec<u64> = (0..3)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 33) % n
        })
        .collect();
    ids.push(
        log.records
            .iter()
            .find(|r| r.criterion == Criterion::D3)
            .unwrap()
            .id,
    );
    for id in ids {
        let r = wetgran::cli::replay::replay(run_dir(), id).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.record.id, id);
        assert_eq!(
            r.before.clock.step, r.record.step,
            "stopped inside the step"
        );
        assert!(r.steps < 50, "nearest keyframe: {} steps", r.steps);
        // The after state holds exactly the record's after volumes; the before state lacks
        // the created structures.
        let find = |w: &wetgran::world::World, id: u64| {
            let l = w.liquid.as_ref().unwrap();
            l.bridges.iter().find(|b| b.id == id).map(|b| b.volume)
        };
        for s in &r.record.after {
            assert_eq!(find(&r.after, s.id), Some(s.volume), "event {id}");
        }
        for s in &r.record.before {
            assert_eq!(find(&r.before, s.id), Some(s.volume), "event {id}");
        }
    }
}

/// A record whose stored digest was altered (checksum made valid again) fails replay.
#[test]
fn a_tampered_record_fails_replay() {
    let dir = temp_dir("events-tamper");
    std::fs::create_dir_all(dir.join("checkpoints")).unwrap();
    for e in std::fs::read_dir(run_dir().join("checkpoints")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("checkpoints").join(e.file_name())).unwrap();
    }
    let log = log();
    let k = log
        .records
        .iter()
        .position(|r| r.criterion == Criterion::Formation)
        .unwrap();
    let mut bytes = log.bytes.clone();
    let span = log.payloads[k].clone();
    let r = &log.records[k];
    let digest_at = span.start
        + bytes[span.clone()]
            .windows(32)
            .position(|w| w == r.digest)
            .expect("the digest is in the record");
    bytes[digest_at] ^= 1;
    let sum = blake3::hash(&bytes[span.clone()]);
    bytes[span.end..span.end + 8].copy_from_slice(&sum.as_bytes()[..8]);
    std::fs::write(dir.join(event_log::FILE_NAME), &bytes).unwrap();
    assert_eq!(
        event_log::read(&dir.join(event_log::FILE_NAME))
            .unwrap()
            .records
            .len(),
        log.records.len()
    );
    let e = wetgran::cli::replay::replay(&dir, log.records[k].id)
        .err()
        .expect("mismatch");
    assert!(e.to_string().contains("differs from the stored one"), "{e}");
}

/// A log written by the version-1 encoder (`tests/data/events_v1_wet_pour.wge`: this file's
/// run, written before the records carried tagged fields) still reads, to exactly the records
/// this build writes for the same run.
#[test]
fn a_version_one_log_still_reads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/events_v1_wet_pour.wge");
    let old = event_log::read(&path).unwrap();
    assert_eq!(old.version, 1);
    assert!(old.truncation.is_none());
    let new = log();
    assert_eq!(new.version, event_log::LOG_VERSION);
    assert!(new.version > 1);
    assert_eq!(old.records.len(), new.records.len());
    assert!(old.records.iter().any(|r| r.criterion == Criterion::D3));
    for (a, b) in old.records.iter().zip(&new.records) {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        event_log::encode_into(&mut x, a);
        event_log::encode_into(&mut y, b);
        assert_eq!(x, y, "event {}", a.id);
    }
}

#[test]
fn event_log_snapshot() {
    let log = log();
    let lines: Vec<String> = log.records.iter().map(wetgran::cli::events::line).collect();
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("events_wet_pour_log", lines.join("\n"));
    });
}

/// Ids are monotone; every structure an event reads or ends is alive; every parent existed;
/// volume (films + structures) balances across each event; the final bridges are exactly the
/// structures the log leaves alive, with their volumes.
#[test]
fn lineage_is_consistent_and_volumes_balance() {
    let log = log();
    let mut alive: BTreeMap<u64, f64> = BTreeMap::new();
    let mut counts = [0; 9];
    for (k, r) in log.records.iter().enumerate() {
        assert_eq!(r.id, k as u64, "monotone ids from 0");
        counts[r.criterion as usize] += 1;
        for s in &r.before {
            assert_eq!(
                alive.get(&s.id),
                Some(&s.volume),
                "event {}: {}",
                r.id,
                s.id
            );
        }
        for &(p, c) in &r.links {
            assert!(
                p == 0 || alive.contains_key(&p),
                "event {}: parent {p}",
                r.id
            );
            assert!(
                c == 0 || !alive.contains_key(&c),
                "event {}: child {c} reused",
                r.id
            );
        }
        let sum = |f: &[f64], s: &[wetgran::step::events::Structure]| {
            f.iter().sum::<f64>() + s.iter().map(|x| x.volume).sum::<f64>()
        };
        let (b, a) = (sum(&r.film_before, &r.before), sum(&r.film_after, &r.after));
        if r.criterion == Criterion::Wetting {
            assert_eq!(b, 0.0);
            assert!(rel(a, 60.0 * 0.002) < 1e-14);
        } else {
            assert!(
                (a - b).abs() <= 1e-15 * b.abs().max(1e-3),
                "event {}: {b} → {a}",
                r.id
            );
        }
        for s in &r.before {
            alive.remove(&s.id);
        }
        for s in &r.after {
            alive.insert(s.id, s.volume);
        }
    }
    assert!(counts[Criterion::D3 as usize] > 0 && counts[Criterion::Formation as usize] > 20);
    let ck = wetgran::io::checkpoint::load(&run_dir().join("checkpoints/final.wgc")).unwrap();
    let liq = ck.world.liquid.unwrap();
    let end: BTreeMap<u64, f64> = liq.bridges.iter().map(|b| (b.id, b.volume)).collect();
    assert_eq!(end, alive);
    assert_eq!(liq.next_event, log.records.len() as u64);
}

#[test]
fn a_truncated_log_reads_up_to_its_last_complete_record() {
    let log = log();
    let dir = temp_dir("events-truncated");
    let k = log.records.len() / 2;
    let cut = log.payloads[k].start + 10;
    std::fs::write(dir.join(event_log::FILE_NAME), &log.bytes[..cut]).unwrap();
    let short = event_log::read(&dir.join(event_log::FILE_NAME)).unwrap();
    // (Payload bytes, not records: a NaN pressure is not equal to itself.)
    assert_eq!(short.records.len(), k);
    assert!((0..k).all(|m| short.payload(m) == log.payload(m)));
    let t = short.truncation.expect("a warning");
    assert_eq!(t.offset, log.payloads[k].start as u64 - 4);
    // The command lists the complete records and warns on stderr.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wetgran"))
        .args(["events", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning") && err.contains("truncated record"),
        "{err}"
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1 + k);
}

/// A run stopped at step 130 and resumed from its keyframe at 100 into the same folder writes
/// the same event log and keyframe index as the uninterrupted run.
#[test]
fn resumed_run_writes_identical_log_bytes() {
    let dir = temp_dir("events-resume");
    let part = wetgran::run::Runner::new(scenario(), &dir)
        .unwrap()
        .run(&wetgran::run::RunOptions {
            until_step: Some(130),
            progress: false,
        })
        .unwrap();
    assert!(!part.finished);
    wetgran::run::Runner::resume(&dir.join("checkpoints/ckpt_0000000100.wgc"), &dir)
        .unwrap()
        .run(&Default::default())
        .unwrap();
    for f in [event_log::FILE_NAME, "checkpoints/index.json"] {
        let a = std::fs::read(run_dir().join(f)).unwrap();
        let b = std::fs::read(dir.join(f)).unwrap();
        assert!(a == b, "{f} differs after resume");
    }
}

#[test]
fn events_and_history_commands() {
    let run = run_dir().to_str().unwrap();
    let cmd = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_wetgran"))
            .args(args)
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        (
            o.status.success(),
            out,
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (ok, out, err) = cmd(&["events", run, "--criterion", "d3", "--steps", "0..299"]);
    assert!(ok, "{err}");
    assert!(out
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(3) == Some("d3")));
    assert!(out.lines().count() > 1);
    let first_d3: Vec<String> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let gone = first_d3[5].split(' ').next().unwrap().to_string();
    let (ok, out, err) = cmd(&["history", run, "--structure", &gone]);
    assert!(ok, "{err}");
    let rows: Vec<&str> = out.lines().collect();
    assert!(rows[1].contains(",formation,"), "{out}");
    assert!(rows.last().unwrap().contains(",d3,") && rows.last().unwrap().contains(",0,0,"));
    let (ok, out, err) = cmd(&["history", run, "--structure", &gone, "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v.as_array().unwrap().len(), rows.len() - 1);
    let replay_out = temp_dir("events-replay-cli");
    let (ok, out, err) = cmd(&[
        "replay",
        run,
        "--event",
        &first_d3[0],
        "--out",
        replay_out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("matches bit for bit"), "{out}");
    for f in ["event.json", "before.vtu", "after.vtu"] {
        assert!(replay_out.join(f).exists(), "{f}");
    }
    let (ok, _, err) = cmd(&["events", run, "--criterion", "nope"]);
    assert!(!ok && err.contains("--criterion"), "{err}");
    let (ok, _, err) = cmd(&["replay", run, "--event", "999999"]);
    assert!(!ok && err.contains("is not in"), "{err}");
}
