//! `docs/outputs.md` documents the columns of `series.csv` from the column table itself: its
//! generated section must be what the table renders now.

use wetgran::analysis::columns;

const DOC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/outputs.md");
const BEGIN: &str = "<!-- BEGIN GENERATED series.csv columns -->\n";
const END: &str = "<!-- END GENERATED series.csv columns -->";

/// The document with its generated section replaced by the table's rendering.
fn rendered(doc: &str) -> String {
    let (before, rest) = doc
        .split_once(BEGIN)
        .unwrap_or_else(|| panic!("{DOC}: no line {BEGIN:?}"));
    let (_, after) = rest
        .split_once(END)
        .unwrap_or_else(|| panic!("{DOC}: no line {END:?} after the BEGIN line"));
    format!("{before}{BEGIN}{}{END}{after}", columns::markdown())
}

#[test]
fn outputs_doc_matches_the_column_table() {
    let doc = std::fs::read_to_string(DOC).unwrap_or_else(|e| panic!("{DOC}: {e}"));
    let want = rendered(&doc);
    if std::env::var_os("UPDATE_DOCS").is_some() {
        if want != doc {
            std::fs::write(DOC, &want).unwrap_or_else(|e| panic!("{DOC}: {e}"));
        }
        return;
    }
    assert!(
        want == doc,
        "docs/outputs.md is out of date with the column table (src/analysis/columns.rs); \
         regenerate it with `UPDATE_DOCS=1 cargo test --test outputs_doc`"
    );
}

/// Every column of the table has a unit and a meaning in the rendering, and the generated
/// table has one line per column (the per-wall family once, as `<wall>_…`).
#[test]
fn every_column_is_documented() {
    let md = columns::markdown();
    let one_wall = columns::header(&["w".to_string()]);
    for name in one_wall.split(',') {
        let documented = match name.strip_prefix("w_") {
            Some(suffix) => format!("| `<wall>_{suffix}` |"),
            None => format!("| `{name}` |"),
        };
        let line = md
            .lines()
            .find(|l| l.starts_with(&documented))
            .unwrap_or_else(|| panic!("column {name} is not in the rendering:\n{md}"));
        let cells: Vec<&str> = line.split(" | ").collect();
        assert!(
            cells.len() == 3 && cells.iter().all(|c| !c.trim_matches('|').trim().is_empty()),
            "{line}"
        );
    }
    assert_eq!(md.lines().count(), 2 + one_wall.split(',').count());
}
