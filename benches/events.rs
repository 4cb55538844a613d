//! Event-log overhead, archive size and replay time on a wet dense packing.
//!
//! `cargo bench --bench events [-- N STEPS]` (default 5000 grains, 100 steps): a dense random
//! packing (φ ≈ 0.55) confined at σ = 20 by six stress-controlled walls, μ = 0.3, every grain
//! wetted with a film so that bridges form at the contacts (thousands of formation events in
//! the first steps, ruptures after). The same steps run twice from the same state, with the
//! event log off and on (records encoded and appended to a file as the Runner does); the final
//! digests must agree. Prints the logging overhead as a fraction of step time, the log and
//! checkpoint sizes, the keyframe load time, and for a range of keyframe intervals the archive
//! size per 1000 steps and the replay time (load + steps from the keyframe + the event's step
//! twice), modelled from these measured costs. `-- scenario N` prints the scenario instead.

mod common;

use std::io::Write;
use std::time::{Duration, Instant};
use wetgran::diag::{hex, world_digest};
use wetgran::io::{checkpoint, event_log};
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::{step, step_recorded, Workspace};

fn scenario(n: u32) -> String {
    common::dense_confined(
        "bench-events",
        n,
        0.55,
        "tolerance = 1e-4\nmax_norm_tolerance = 1e-2\nmax_sweeps = 2000",
        "[liquid]\nfilm_volume = 0.001\nformation_gap = 0.02",
    )
}

struct Pass {
    total: Duration,
    events_stage: Duration,
    write: Duration,
    records: u64,
    bytes: u64,
    digest: String,
}

fn pass(w0: &wetgran::world::World, p: &wetgran::params::Params, steps: u64, log: bool) -> Pass {
    let mut w = w0.clone();
    let mut ws = Workspace::default();
    let mut records = event_log::EventBuffer {
        enabled: log,
        ..Default::default()
    };
    let path =
        std::env::temp_dir().join(format!("wetgran-bench-events-{}.wge", std::process::id()));
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(&event_log::header_bytes()).unwrap();
    let (mut write, mut count, mut bytes) = (Duration::ZERO, 0, 0);
    let t = Instant::now();
    for _ in 0..steps {
        records.clear();
        step_recorded(&mut w, p, &mut ws, &mut records).unwrap();
        let tw = Instant::now();
        if records.count > 0 {
            f.write_all(&records.bytes).unwrap();
            count += records.count as u64;
            bytes += records.bytes.len() as u64;
        }
        write += tw.elapsed();
    }
    let total = t.elapsed();
    let _ = std::fs::remove_file(&path);
    Pass {
        total,
        events_stage: ws.timers.events,
        write,
        records: count,
        bytes,
        digest: hex(&world_digest(&w)),
    }
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(5000) as u32;
    // `-- scenario N`: print the scenario (tools/replay_timing.sh runs it with the CLI).
    if std::env::args().any(|a| a == "scenario") {
        print!("{}", scenario(n));
        return;
    }
    let steps = args.get(1).copied().unwrap_or(100);
    let sc = Scenario::parse(&scenario(n), "bench").unwrap();
    let t = Instant::now();
    let w0 = build_world(&sc).unwrap();
    let p = sc.params();
    // The i1 check at wetting builds the exact bridge table once per process: not per pass.
    let _ = wetgran::step::liquid::laws::bridge_table::BridgeTable::default_table();
    println!(
        "N = {n}, {steps} steps; packing built in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    // Off, on, off again: the physics is the same, so the two off passes bound the noise.
    let off = pass(&w0, &p, steps, false);
    let on = pass(&w0, &p, steps, true);
    let off2 = pass(&w0, &p, steps, false);
    assert_eq!(off.digest, on.digest, "logging must not change the state");
    assert_eq!(off.digest, off2.digest);
    let s = |d: Duration| d.as_secs_f64();
    let total_off = 0.5 * (s(off.total) + s(off2.total));
    let ev_off = 0.5 * (s(off.events_stage) + s(off2.events_stage));
    let step_time = total_off / steps as f64;
    println!(
        "step time {:.4} s (off {:.2} / {:.2} s, on {:.2} s total; outside the events stage \
         off {:.2} / {:.2} s, on {:.2} s: the same work, so their spread is machine noise)",
        step_time,
        s(off.total),
        s(off2.total),
        s(on.total),
        s(off.total) - s(off.events_stage),
        s(off2.total) - s(off2.events_stage),
        s(on.total) - s(on.events_stage) - s(on.write),
    );
    println!(
        "events: {} records, {} bytes ({:.1} B/record); events stage {:.4} s off, {:.4} s on; write {:.4} s",
        on.records,
        on.bytes,
        on.bytes as f64 / on.records.max(1) as f64,
        ev_off,
        s(on.events_stage),
        s(on.write)
    );
    let overhead = (s(on.events_stage) - ev_off + s(on.write)) / total_off;
    println!(
        "logging overhead (encode + write) / step time = {:.3} % (raw total on/off − 1 = {:.2} %, noise between off passes {:.2} %)",
        100.0 * overhead,
        100.0 * (s(on.total) / total_off - 1.0),
        100.0 * (s(off.total) / s(off2.total) - 1.0).abs()
    );

    // Keyframe size and load time at the end state.
    let mut w = w0.clone();
    let mut ws = Workspace::default();
    for _ in 0..steps {
        step(&mut w, &p, &mut ws).unwrap();
    }
    let toml = sc.resolved_toml();
    let t = Instant::now();
    let bytes = checkpoint::encode(&checkpoint::header_for(&w, "b", "h", "p"), &w, &toml);
    let encode = s(t.elapsed());
    let t = Instant::now();
    let ck = checkpoint::decode(&bytes, "mem").unwrap();
    let load = s(t.elapsed());
    assert_eq!(hex(&world_digest(&ck.world)), off.digest);
    let ck_bytes = bytes.len() as f64;
    println!(
        "keyframe: {:.0} kB, encode {:.3} s, load + verify {:.3} s",
        ck_bytes / 1e3,
        encode,
        load
    );
    let log_per_1000 = on.bytes as f64 * 1000.0 / steps as f64;
    println!(
        "event log: {:.2} MB per 1000 steps at this event rate",
        log_per_1000 / 1e6
    );
    println!("interval  keyframes/1000  archive MB/1000 steps  replay mean s  replay max s");
    for k in [10u64, 20, 25, 50, 100, 250, 500, 1000] {
        let per = 1000.0 / k as f64;
        let mb = (per * ck_bytes + log_per_1000) / 1e6;
        let base = load + 2.0 * step_time;
        println!(
            "{k:8}  {per:14.1}  {mb:21.2}  {:13.1}  {:12.1}",
            base + 0.5 * (k - 1) as f64 * step_time,
            base + (k - 1) as f64 * step_time
        );
    }
}
