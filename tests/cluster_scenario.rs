//! The small cluster scene (`scenarios/clusters_small.toml`, 300 grains): the liquid put in at
//! the start of the shear condenses into trimers, pentamers and larger clusters that persist
//! while the sample shears; the liquid volume is conserved every step (the step refuses a
//! violation); the run is bitwise reproducible — repeated, resumed from a checkpoint in the
//! middle of the shear (fresh workspace, geometry rebuilt), and on two threads. The same with
//! filled pores: at W_c = 5 % with `pore_filling = "fill"` pore bodies fill (and drain) while
//! it shears, with the same guarantees.

mod common;
use common::*;
use std::path::Path;
use wetgran::diag::world_digest;
use wetgran::world::World;

/// The scene with a shorter shear (0.4 % axial strain) and the coloured sweep order, which
/// the threaded solve needs.
fn scenario() -> wetgran::scenario::Scenario {
    wetgran::scenario::Scenario::load_with_overrides(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/clusters_small.toml"
        )),
        &[
            "phases.shear.stop.axial_strain=0.004".to_string(),
            "solver.order=\"coloured\"".to_string(),
        ],
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The settled packing, one step before the liquid goes in (built once: the dense packing
/// takes seconds to generate).
fn settled() -> &'static (World, wetgran::params::Params) {
    static S: std::sync::OnceLock<(World, wetgran::params::Params)> = std::sync::OnceLock::new();
    S.get_or_init(|| {
        let sc = scenario();
        let mut w = wetgran::scenario::build_world(&sc).unwrap_or_else(|e| panic!("{e}"));
        let p = sc.params();
        let mut ws = wetgran::step::Workspace::default();
        advance(&mut w, &p, &mut ws, 300);
        assert!(w.liquid.is_none());
        (w, p)
    })
}

const SHEAR: u64 = 200;
/// Shear steps of the filled-pore case (its steps cost more).
const SHEAR_FILLED: u64 = 40;

/// Digests after every shear step, and the world at the end.
fn shear(threads: u32, resume_at: Option<u64>) -> (Vec<[u8; 32]>, World) {
    shear_with(threads, resume_at, SHEAR, |_| {})
}

/// W_c = 5 % with filled pores.
fn filled(p: &mut wetgran::params::Params) {
    let l = p.liquid.as_mut().expect("wet");
    l.liquid_content = Some(0.05);
    l.clusters.pore_filling = wetgran::params::PoreFilling::Fill;
}

fn shear_with(
    threads: u32,
    resume_at: Option<u64>,
    steps: u64,
    edit: impl Fn(&mut wetgran::params::Params),
) -> (Vec<[u8; 32]>, World) {
    let (w0, p0) = settled();
    let (mut w, mut p) = (w0.clone(), p0.clone());
    p.threads = threads;
    edit(&mut p);
    let mut ws = wetgran::step::Workspace::default();
    let mut out = Vec::new();
    for k in 0..steps {
        if resume_at == Some(k) {
            let h = wetgran::io::checkpoint::header_for(&w, "clusters", "hash", "shear");
            let bytes = wetgran::io::checkpoint::encode(&h, &w, "");
            w = wetgran::io::checkpoint::decode(&bytes, "mem")
                .unwrap()
                .world;
            ws = wetgran::step::Workspace::default();
        }
        wetgran::step::step(&mut w, &p, &mut ws).unwrap_or_else(|e| panic!("{e}"));
        out.push(world_digest(&w));
    }
    (out, w)
}

#[test]
fn clusters_form_persist_and_conserve_the_liquid() {
    let (_, w) = shear(1, None);
    let l = w.liquid.as_ref().expect("wet");
    let counts = wetgran::analysis::observe::liquid_counts(&w);
    assert!(
        counts.trimers > 0 && counts.pentamers > 0,
        "trimers and pentamers after the shear: {counts:?}"
    );
    assert!(counts.cluster_fraction > 0.05, "{counts:?}");
    assert!((l.volume() - l.total).abs() <= 1e-12 * l.total);
    // Every cluster's pressure gives back its volume (it was solved on these positions).
    for c in &l.clusters {
        assert_eq!(c.clamp, wetgran::world::Clamp::Solved, "cluster {}", c.id);
        assert!(c.pressure < 0.0);
    }
}

#[test]
fn repeated_resumed_and_threaded_shears_are_identical() {
    let (a, _) = shear(1, None);
    let (b, _) = shear(1, None);
    assert_eq!(a, b, "repeat");
    let (r, _) = shear(1, Some(SHEAR / 2));
    assert_eq!(a, r, "resumed at step {} of the shear", SHEAR / 2);
    let (t, _) = shear(2, None);
    assert_eq!(a, t, "two threads");
}

#[test]
fn pores_fill_under_shear_reproducibly() {
    let (a, w) = shear_with(1, None, SHEAR_FILLED, filled);
    let l = w.liquid.as_ref().expect("wet");
    let counts = wetgran::analysis::observe::liquid_counts(&w);
    assert!(counts.filled_cells > 0, "{counts:?}");
    assert!(counts.cluster_fraction > 0.5, "{counts:?}");
    assert!((l.volume() - l.total).abs() <= 1e-12 * l.total);
    let (r, _) = shear_with(1, Some(SHEAR_FILLED / 2), SHEAR_FILLED, filled);
    assert_eq!(a, r, "resumed at step {} of the shear", SHEAR_FILLED / 2);
    let (t, _) = shear_with(2, None, SHEAR_FILLED, filled);
    assert_eq!(a, t, "two threads");
}

/// The events of the condensation (the wetting step) are recorded, after the wetting record,
/// and replay bit for bit from the keyframe before that step: trimers forming and pores
/// filling while the liquid goes in.
#[test]
fn condensation_events_are_recorded_and_replay() {
    let sc = wetgran::scenario::Scenario::load_with_overrides(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/clusters_small.toml"
        )),
        &[
            "phases.shear.stop.max_steps=1".to_string(),
            "liquid.liquid_content=0.05".to_string(),
            "liquid.pore_filling=\"fill\"".to_string(),
        ],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let dir = temp_dir("condensation-events");
    let log = run_logged(sc, &dir);
    use wetgran::step::events::Criterion;
    let wet = &log.records[0];
    assert_eq!(wet.criterion, Criterion::Wetting);
    let in_step: Vec<_> = log.records.iter().filter(|r| r.step == wet.step).collect();
    let first = |c: Criterion| in_step.iter().find(|r| r.criterion == c).copied();
    let i1 = first(Criterion::I1).expect("trimers form while the liquid goes in");
    let fill = [Criterion::I2, Criterion::I3, Criterion::I4]
        .into_iter()
        .find_map(first)
        .expect("pores fill while the liquid goes in");
    for r in [i1, fill, *in_step.last().unwrap()] {
        let back = wetgran::cli::replay::replay(&dir, r.id).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.record.id, r.id);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
