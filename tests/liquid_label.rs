//! The liquid content a triaxial read-out reports (summary.json's `triaxial.liquid_content`,
//! by which `wetgran envelope` groups runs) is the liquid put in; the old separate label is
//! still read, and refused where it disagrees with the liquid.

mod common;
use common::*;
use std::path::Path;
use wetgran::run::{RunOptions, Runner};
use wetgran::scenario::Scenario;

fn scenario_text(name: &str) -> String {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The small wet triaxial test in 100 steps: 60 of compaction, 40 of shear, all of them in the
/// q_max window (enough for a q_max, not for a meaningful one).
fn short_wet() -> String {
    scenario_text("triaxial_small_wet.toml")
        .replace(
            "max_steps = 2500, min_steps = 300",
            "max_steps = 60, min_steps = 60",
        )
        .replace("max_steps = 5000, axial_strain = 0.04", "max_steps = 40")
        .replace("window = [0.015, 0.035]", "window = [0.0, 1.0]")
}

/// The wet scenario text as it was written before the label was derived: with
/// `triaxial.liquid_content` beside the liquid's.
fn with_old_label(text: &str, label: &str) -> String {
    text.replace(
        "window = [0.0, 1.0]\n",
        &format!("window = [0.0, 1.0]\nliquid_content = {label}\n"),
    )
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn run(sc: Scenario, dir: &Path, until_step: Option<u64>) -> serde_json::Value {
    Runner::new(sc, dir)
        .unwrap()
        .run(&RunOptions {
            until_step,
            progress: false,
        })
        .unwrap();
    summary(dir)
}

fn with_sets(text: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse_with_overrides(text, "s.toml", &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// `--set liquid.liquid_content` changes the reported W_c with the physics; a dry triaxial run
/// reports 0. (The label is the scenario's, so one step is enough to see it.)
#[test]
fn the_summary_reports_the_liquid_put_in() {
    let dir = temp_dir("label-summary");
    let wet = short_wet();
    let cases = [
        (with_sets(&wet, &[]), 0.002),
        (with_sets(&wet, &["liquid.liquid_content=0.001"]), 0.001),
        (
            with_sets(&scenario_text("triaxial_small_dry.toml"), &[]),
            0.0,
        ),
    ];
    for (k, (sc, want)) in cases.into_iter().enumerate() {
        let s = run(sc, &dir.join(format!("r{k}")), Some(1));
        assert_eq!(s["triaxial"]["liquid_content"], want, "case {k}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An old label that agrees with the liquid is accepted and kept as written (so the scenario
/// hashes as it did); one that disagrees is a one-line error naming the key and both values,
/// whether the disagreement is in the file or comes from a `--set` of the liquid's.
#[test]
fn an_old_label_must_agree_with_the_liquid() {
    let wet = short_wet();
    let old = with_old_label(&wet, "0.002");
    let sc = Scenario::parse(&old, "old.toml").unwrap();
    assert_eq!(sc.triaxial.as_ref().unwrap().liquid_content, Some(0.002));
    let again = Scenario::parse(&sc.resolved_toml(), "resolved").unwrap();
    assert_eq!(again.hash_hex(), sc.hash_hex());
    assert!(sc.resolved_toml().contains("liquid_content = 0.002\n"));
    // New scenarios carry no label, and their resolved TOML writes none.
    let new = Scenario::parse(&wet, "new.toml").unwrap();
    assert_eq!(new.triaxial.as_ref().unwrap().liquid_content, None);

    let sets = vec!["liquid.liquid_content=0.005".to_string()];
    let e = Scenario::parse_with_overrides(&old, "old.toml", &sets)
        .unwrap_err()
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    for part in ["old.toml:", "`triaxial.liquid_content`", "0.002", "0.005"] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
    let e = Scenario::parse(&with_old_label(&wet, "0.01"), "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("0.01 disagrees with liquid.liquid_content = 0.002"),
        "{e}"
    );
    // A dry run's label can only be 0.
    let dry = scenario_text("triaxial_small_dry.toml");
    let labelled = |w: &str| {
        dry.replace(
            "window = [0.015, 0.035]\n",
            &format!("window = [0.015, 0.035]\nliquid_content = {w}\n"),
        )
    };
    assert!(Scenario::parse(&labelled("0.0"), "dry.toml").is_ok());
    let e = Scenario::parse(&labelled("0.01"), "dry.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`triaxial.liquid_content`") && e.contains("none: the run reports 0"),
        "{e}"
    );
}

/// A film volume gives no liquid content to label a triaxial read-out with: refused.
#[test]
fn a_film_liquid_has_no_label() {
    let text = short_wet().replace("liquid_content = 0.002\n", "film_volume = 0.001\n");
    let e = Scenario::parse(&text, "films.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("`liquid.film_volume`") && e.contains("liquid.liquid_content"),
        "{e}"
    );
}

/// A checkpoint written before the change, whose embedded scenario carries a disagreeing
/// label (a `--set` of the liquid's), still resumes: it hashes as written, the stale label is
/// dropped, and the summary reports the liquid put in.
#[test]
fn an_old_checkpoint_with_a_stale_label_resumes() {
    let dir = temp_dir("label-resume");
    let first = dir.join("first");
    run(
        with_sets(&short_wet(), &["liquid.liquid_content=0.001"]),
        &first,
        Some(2),
    );
    let path = first.join("checkpoints/ckpt_0000000002.wgc");
    let ck = wetgran::io::checkpoint::load(&path).unwrap();
    // The scenario as the old code wrote it: the file's label beside the overridden liquid.
    let mut old = Scenario::parse(&ck.scenario_toml, "embedded").unwrap();
    old.triaxial.as_mut().unwrap().liquid_content = Some(0.002);
    let h = &ck.header;
    let header =
        wetgran::io::checkpoint::header_for(&ck.world, &h.scenario_name, &old.hash_hex(), &h.phase);
    let stale = dir.join("stale.wgc");
    let bytes = wetgran::io::checkpoint::encode(&header, &ck.world, &old.resolved_toml());
    wetgran::io::checkpoint::write_atomic(&stale, &bytes).unwrap();

    let out = dir.join("resumed");
    let mut r = Runner::resume(&stale, &out).unwrap_or_else(|e| panic!("{e}"));
    r.run(&RunOptions {
        until_step: Some(3),
        progress: false,
    })
    .unwrap();
    assert_eq!(summary(&out)["triaxial"]["liquid_content"], 0.001);
    let resolved = std::fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    let triaxial = resolved.split("[triaxial]").nth(1).unwrap();
    assert!(!triaxial.contains("liquid_content"), "{triaxial}");
    // Its hash is still checked.
    let header = wetgran::io::checkpoint::header_for(
        &ck.world,
        &h.scenario_name,
        &h.scenario_hash,
        &h.phase,
    );
    let wrong = dir.join("wrong_hash.wgc");
    let bytes = wetgran::io::checkpoint::encode(&header, &ck.world, &old.resolved_toml());
    wetgran::io::checkpoint::write_atomic(&wrong, &bytes).unwrap();
    let e = Runner::resume(&wrong, &dir.join("no"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("written by scenario"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `wetgran envelope` groups real runs by the liquid they were given on the command line:
/// two runs of the wet scenario with `--set liquid.liquid_content=0.001`, at σ3 = 20 and 40,
/// are one group of W_c = 0.001 (the file's 0.002 is not theirs).
#[test]
fn envelope_groups_runs_by_the_liquid_put_in() {
    let dir = temp_dir("label-envelope");
    let mut runs = Vec::new();
    for s3 in ["20.0", "40.0"] {
        let mut sets = vec!["liquid.liquid_content=0.001".to_string()];
        sets.push(format!("triaxial.sigma3={s3}"));
        for w in ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"] {
            sets.push(format!("phases.compact.walls.{w}.stress={s3}"));
        }
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let out = dir.join(format!("s{s3}"));
        run(with_sets(&short_wet(), &sets), &out, None);
        runs.push(out);
    }
    let groups = wetgran::analysis::envelope::evaluate(&runs, false).unwrap();
    assert_eq!(groups.len(), 1);
    assert_eq!(groups[0].liquid_content, 0.001);
    assert_eq!(groups[0].points.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}
