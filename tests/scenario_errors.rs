//! Bad scenarios are refused before step 0 with the key and line of the problem.

use wetgran::scenario::{Scenario, ScenarioError};

const GOOD: &str = r#"name = "ok"
dt = 0.01

[solver]
tolerance = 1e-5

[particles]
kind = "random"
count = 10
radius = 0.5
min = [0.0, 0.0, 0.0]
max = [5.0, 5.0, 5.0]

[[phases]]
name = "a"
stop = { max_steps = 10 }

[[phases]]
name = "b"
stop = { max_steps = 10 }
"#;

fn err(text: &str) -> ScenarioError {
    Scenario::parse(text, "s.toml").unwrap_err()
}

#[test]
fn good_scenario_parses_and_resolves_round_trip() {
    let sc = Scenario::parse(GOOD, "s.toml").unwrap();
    let again = Scenario::parse(&sc.resolved_toml(), "resolved").unwrap();
    assert_eq!(sc, again);
    assert_eq!(sc.hash_hex(), again.hash_hex());
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let text = GOOD.replace("tolerance = 1e-5", "tolerance = 1e-5\ntolerence = 2");
    let e = err(&text).to_string();
    assert!(e.contains("tolerence") && e.contains("line 6"), "{e}");
}

#[test]
fn out_of_range_values_name_key_and_line() {
    let cases = [
        (
            "tolerance = 1e-5",
            "tolerance = -1.0",
            "solver.tolerance",
            5,
        ),
        ("dt = 0.01", "dt = 0.0", "dt", 2),
        ("radius = 0.5", "radius = -0.5", "particles.radius", 10),
        (
            "name = \"b\"\nstop = { max_steps = 10 }",
            "name = \"b\"\nstop = { max_steps = 0 }",
            "phases[1].stop.max_steps",
            20,
        ),
    ];
    for (from, to, key, line) in cases {
        let text = GOOD.replace(from, to);
        match err(&text) {
            ScenarioError::Invalid {
                key: k, line: l, ..
            } => {
                assert_eq!(k, key);
                assert_eq!(l, Some(line), "{key}");
            }
            other => panic!("{key}: {other:?}"),
        }
    }
}

#[test]
fn semantic_errors_are_refused() {
    let bad_wall = GOOD.replace(
        "name = \"a\"\n",
        "name = \"a\"\nwalls.nowhere = { control = \"fixed\" }\n",
    );
    assert!(err(&bad_wall)
        .to_string()
        .contains("no wall named `nowhere`"));
    let relax = GOOD.replace("tolerance = 1e-5", "tolerance = 1e-5\nrelaxation = 2.0");
    assert!(err(&relax).to_string().contains("solver.relaxation"));
    let nan = GOOD.replace("dt = 0.01", "dt = nan");
    assert!(err(&nan).to_string().contains("`dt`"));
    let crowded = GOOD.replace("count = 10", "count = 100000");
    let sc = Scenario::parse(&crowded, "s.toml").unwrap();
    let e = wetgran::scenario::build_world(&sc).unwrap_err().to_string();
    assert!(e.contains("random placement needs"), "{e}");
    let order = GOOD.replace("tolerance = 1e-5", "order = \"spiral\"");
    assert!(err(&order).to_string().contains("spiral"));
    let accel = GOOD.replace("tolerance = 1e-5", "acceleration = \"anderson\"");
    assert!(err(&accel).to_string().contains("anderson"));
    let rate = GOOD.replace(
        "stop = { max_steps = 10 }\n\n[[phases]]",
        "stop = { max_steps = 10, solid_fraction_rate = 1e-4 }\n\n[[phases]]",
    );
    let e = err(&rate).to_string();
    assert!(
        e.contains("phases[0].stop.solid_fraction_rate") && e.contains("needs [walls.box]"),
        "{e}"
    );
}

/// Every scenario shipped in scenarios/ parses, validates and builds its initial world.
#[test]
fn every_shipped_scenario_is_valid() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("paper"), root.join("study")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    // Each distinct packing is generated once (a dense 5000-grain start costs seconds, and the
    // paper and study files share theirs); every file is parsed and validated.
    let mut built: Vec<String> = Vec::new();
    for f in files {
        let sc = Scenario::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let key = format!("{:?} {:?}", sc.particles, sc.walls);
        if built.contains(&key) {
            continue;
        }
        let w = wetgran::scenario::build_world(&sc).unwrap_or_else(|e| panic!("{e}"));
        assert!(!w.particles.is_empty());
        built.push(key);
    }
}

fn with(sets: &[&str]) -> Result<Scenario, ScenarioError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse_with_overrides(GOOD, "s.toml", &sets)
}

/// `--set` gives the scenario the edited file would give: same struct, same hash.
#[test]
fn set_overrides_equal_an_edited_file() {
    let sc = with(&[
        "seed=2017",
        "solver.tolerance = 1e-4",
        "phases.b.stop.max_steps=25",
        "phases.0.friction=0.3",
        "name=probe",
        "walls.box.min=[0.0, 0.0, 0.0]",
        "walls.box.max=[5.0, 5.0, 6.0]",
        "seed=2018",
    ])
    .unwrap();
    let edited = GOOD
        .replace("name = \"ok\"", "name = \"probe\"\nseed = 2018")
        .replace(
            "tolerance = 1e-5",
            "tolerance = 1e-4\n[walls.box]\nmin = [0.0, 0.0, 0.0]\nmax = [5.0, 5.0, 6.0]",
        )
        .replace(
            "name = \"a\"\nstop = { max_steps = 10 }",
            "name = \"a\"\nfriction = 0.3\nstop = { max_steps = 10 }",
        )
        .replace(
            "name = \"b\"\nstop = { max_steps = 10 }",
            "name = \"b\"\nstop = { max_steps = 25 }",
        );
    let file = Scenario::parse(&edited, "edited.toml").unwrap();
    assert_eq!(sc, file);
    assert_eq!(sc.hash_hex(), file.hash_hex());
    assert_eq!(sc.seed, 2018, "later overrides win");
    // A table created by --set must be complete: walls.box.min has no default.
    let e = with(&["walls.box.max=[5.0, 5.0, 6.0]"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("min") && e.contains("--set"), "{e}");
    // No overrides: exactly `parse`.
    assert_eq!(with(&[]).unwrap(), Scenario::parse(GOOD, "s.toml").unwrap());
}

/// Bad overrides are refused with the `--set` that caused them; errors elsewhere keep the
/// file's line.
#[test]
fn set_errors_name_the_override() {
    let msg = |sets: &[&str]| with(sets).unwrap_err().to_string();
    let e = msg(&["solver.tolerence=1e-4"]);
    assert!(
        e.contains("--set solver.tolerence=1e-4") && e.contains("tolerence"),
        "{e}"
    );
    match with(&["dt=-1"]).unwrap_err() {
        ScenarioError::Invalid {
            file, key, line, ..
        } => {
            assert_eq!(file, "--set dt=-1");
            assert_eq!(key, "dt");
            assert_eq!(line, None);
        }
        other => panic!("{other:?}"),
    }
    match with(&["phases.b.stop.max_steps=0"]).unwrap_err() {
        ScenarioError::Invalid { file, key, .. } => {
            assert_eq!(file, "--set phases.b.stop.max_steps=0");
            assert_eq!(key, "phases[1].stop.max_steps");
        }
        other => panic!("{other:?}"),
    }
    assert!(msg(&["phases.7.friction=0"]).contains("2 element(s), no index 7"));
    assert!(msg(&["phases.c.friction=0"]).contains("no element named `c`"));
    assert!(msg(&["dt.x=1"]).contains("`dt` is a float"));
    assert!(msg(&["seed"]).contains("expected KEY=VALUE"));
    assert!(msg(&["solver..tolerance=1"]).contains("empty component"));
    // A string where a number belongs: the type error, not a silent string.
    assert!(msg(&["dt=fast"]).contains("--set dt=fast"));
    // An error in the file itself still points at its line.
    let bad = GOOD.replace("radius = 0.5", "radius = -0.5");
    match Scenario::parse_with_overrides(&bad, "s.toml", &["seed=3".to_string()]).unwrap_err() {
        ScenarioError::Invalid { file, line, .. } => {
            assert_eq!(file, "s.toml");
            assert_eq!(line, Some(10));
        }
        other => panic!("{other:?}"),
    }
}
