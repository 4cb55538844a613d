//! `wetgran network` end to end: outputs, a read-back of the .vtu files by an independent XML
//! parser, and error messages that name the file and line.

// Index loops over parallel arrays read more clearly than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use wetgran::cli::network::{run, Args};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("network_cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A fresh directory `name` holding `in.csv` with `content`: returns that file and DIR/out.
fn input(name: &str, content: impl AsRef<[u8]>) -> (PathBuf, PathBuf) {
    let dir = tmp(name);
    let csv = dir.join("in.csv");
    std::fs::write(&csv, content).unwrap();
    (csv, dir.join("out"))
}

fn args(spheres: &Path, out: &Path) -> Args {
    Args {
        spheres: spheres.to_path_buf(),
        out: out.to_path_buf(),
        walls: Vec::new(),
        wall_distance: 2.0,
    }
}

/// A VTU file read back by an independent XML parser (`roxmltree`, not the writer's code) and
/// checked against the structure ParaView's reader expects of an ASCII UnstructuredGrid:
/// `VTKFile type="UnstructuredGrid"` > `UnstructuredGrid` > one `Piece` with
/// `NumberOfPoints`/`NumberOfCells`; `Points` with one 3-component array of one tuple per
/// point; `Cells` with `connectivity`, `offsets` (strictly increasing, the last one the
/// connectivity's length) and `types` (triangles 5 or tetrahedra 10, each with its number of
/// points), every connectivity id a point; every `PointData` / `CellData` array one tuple of
/// `NumberOfComponents` values per point / cell. Returns the sizes and every DataArray's type
/// and values by name.
struct Vtu {
    points: usize,
    cells: usize,
    arrays: BTreeMap<String, (String, Vec<String>)>,
}

/// The element children of `n`.
fn elements<'a, 'i>(n: roxmltree::Node<'a, 'i>) -> Vec<roxmltree::Node<'a, 'i>> {
    n.children().filter(|c| c.is_element()).collect()
}

fn read_vtu(path: &Path) -> Vtu {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
    assert!(root.attribute("version").is_some());
    let grid = elements(root);
    assert_eq!(grid.len(), 1);
    assert_eq!(grid[0].tag_name().name(), "UnstructuredGrid");
    let pieces = elements(grid[0]);
    assert_eq!(pieces.len(), 1, "one Piece");
    let piece = pieces[0];
    assert_eq!(piece.tag_name().name(), "Piece");
    let size = |name: &str| -> usize { piece.attribute(name).unwrap().parse().unwrap() };
    let (points, cells) = (size("NumberOfPoints"), size("NumberOfCells"));
    let mut arrays = BTreeMap::new();
    for section in elements(piece) {
        let tuples = match section.tag_name().name() {
            "Points" | "PointData" => points,
            "Cells" | "CellData" => cells,
            other => panic!("unexpected section {other}"),
        };
        for a in elements(section) {
            assert_eq!(a.tag_name().name(), "DataArray");
            assert_eq!(a.attribute("format"), Some("ascii"));
            let name = a.attribute("Name").unwrap().to_string();
            let ty = a.attribute("type").unwrap().to_string();
            assert!(
                ["Float64", "Float32", "Int64", "Int32", "UInt8"].contains(&ty.as_str()),
                "{name}: type {ty}"
            );
            let comps: usize = a
                .attribute("NumberOfComponents")
                .map_or(1, |c| c.parse().unwrap());
            let values: Vec<String> = a
                .text()
                .unwrap_or("")
                .split_whitespace()
                .map(str::to_string)
                .collect();
            let want = match (section.tag_name().name(), name.as_str()) {
                ("Points", _) => {
                    assert_eq!(comps, 3, "Points have 3 components");
                    3 * points
                }
                ("Cells", "connectivity") => values.len(),
                ("Cells", "offsets" | "types") => cells,
                ("Cells", other) => panic!("unexpected Cells array {other}"),
                _ => tuples * comps,
            };
            assert_eq!(values.len(), want, "{name}: values");
            if ty.starts_with("Float") {
                assert!(values.iter().all(|v| v.parse::<f64>().is_ok()), "{name}");
            }
            assert!(
                arrays.insert(name, (ty, values)).is_none(),
                "duplicate array"
            );
        }
    }
    let ints =
        |name: &str| -> Vec<usize> { arrays[name].1.iter().map(|x| x.parse().unwrap()).collect() };
    let (conn, offs, types) = (ints("connectivity"), ints("offsets"), ints("types"));
    assert_eq!(offs.last().copied().unwrap_or(0), conn.len());
    let mut prev = 0;
    for (k, (&o, &t)) in offs.iter().zip(&types).enumerate() {
        let n = match t {
            5 => 3,
            10 => 4,
            _ => panic!("cell {k}: VTK type {t} not written here"),
        };
        assert_eq!(o - prev, n, "cell {k}: {n} points for type {t}");
        prev = o;
    }
    assert!(
        conn.iter().all(|&i| i < points),
        "connectivity names a point"
    );
    Vtu {
        points,
        cells,
        arrays,
    }
}

fn lattice_csv(m: usize) -> String {
    let mut s = String::from("# touching unit spheres on a cubic lattice\nx, y, z, r\n\n");
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                s.push_str(&format!("{},{},{},1\n", 2 * i, 2 * j, 2 * k));
                if k == 1 {
                    s.push_str("   # a comment between data lines\n");
                }
            }
        }
    }
    s
}

#[test]
fn lattice_end_to_end_with_independent_readback() {
    let dir = tmp("lattice");
    let csv = dir.join("spheres.csv");
    let m = 4;
    std::fs::write(&csv, lattice_csv(m)).unwrap();
    let out = dir.join("out");
    run(&args(&csv, &out)).unwrap();

    // cells.csv: sorted grain indices, tet volume, pore volume.
    let cells = std::fs::read_to_string(out.join("cells.csv")).unwrap();
    let mut lines = cells.lines();
    assert_eq!(lines.next(), Some("a,b,c,d,tet_volume,pore_volume"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let cubes = (m - 1) * (m - 1) * (m - 1);
    assert_eq!(
        rows.len(),
        6 * cubes,
        "SoS splits every lattice cube into 6 tets"
    );
    let mut tet_sum = 0.0;
    let mut pore_sum = 0.0;
    for r in &rows {
        let ids: Vec<u32> = r[..4].iter().map(|x| x.parse().unwrap()).collect();
        assert!(ids.windows(2).all(|w| w[0] < w[1]));
        assert!(ids[3] < (m * m * m) as u32);
        tet_sum += r[4].parse::<f64>().unwrap();
        pore_sum += r[5].parse::<f64>().unwrap();
    }
    let side = 2.0 * (m - 1) as f64;
    let hull = side * side * side;
    let cubes_f = cubes as f64;
    let grains = cubes_f * 4.0 * PI / 3.0;
    assert!((tet_sum - hull).abs() < 1e-10);
    assert!((pore_sum - (hull - grains)).abs() < 1e-10);

    // summary.json
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(js["grains"], (m * m * m) as u64);
    assert_eq!(js["cells"], rows.len() as u64);
    assert!((js["hull_volume"].as_f64().unwrap() - hull).abs() < 1e-10);
    assert!((js["grain_volume_in_hull"].as_f64().unwrap() - grains).abs() < 1e-10);
    assert!((js["total_pore_volume"].as_f64().unwrap() - (hull - grains)).abs() < 1e-10);
    assert!((js["unclamped_pore_volume"].as_f64().unwrap() - (hull - grains)).abs() < 1e-10);
    assert_eq!(js["flagged_cells"]["degenerate"], 0);
    assert!(js["timing_s"]["triangulate"].as_f64().unwrap() >= 0.0);
    assert!(
        js.get("geometry_build").is_none(),
        "the kernel's instruction-set build is not an output"
    );

    // network.vtu read back independently; its pore volumes equal cells.csv exactly.
    let v = read_vtu(&out.join("network.vtu"));
    assert_eq!(v.points, m * m * m);
    assert_eq!(v.cells, rows.len());
    let (ty, types) = &v.arrays["types"];
    assert_eq!(ty, "UInt8");
    assert!(types.iter().all(|t| t == "10"));
    let conn = &v.arrays["connectivity"].1;
    assert_eq!(conn.len(), 4 * v.cells);
    let offs: Vec<usize> = v.arrays["offsets"]
        .1
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(offs, (1..=v.cells).map(|i| 4 * i).collect::<Vec<_>>());
    let pts: Vec<f64> = v.arrays["Points"]
        .1
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(pts.len(), 3 * v.points);
    assert_eq!(&pts[..6], &[0.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
    let pore: Vec<f64> = v.arrays["pore_volume"]
        .1
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(pore[i], r[5].parse::<f64>().unwrap());
        let mut ids: Vec<u32> = conn[4 * i..4 * i + 4]
            .iter()
            .map(|x| x.parse().unwrap())
            .collect();
        ids.sort_unstable();
        let csv_ids: Vec<u32> = r[..4].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(ids, csv_ids);
    }
    assert_eq!(v.arrays["radius"].1.len(), v.points);
    assert_eq!(v.arrays["flags"].0, "UInt8");

    let th = read_vtu(&out.join("throats.vtu"));
    assert!(th.arrays["types"].1.iter().all(|t| t == "5"));
    assert_eq!(th.arrays["connectivity"].1.len(), 3 * th.cells);
    assert_eq!(th.cells, js["faces"].as_u64().unwrap() as usize);
    let rt: Vec<f64> = th.arrays["throat_radius"]
        .1
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    // Lattice throats: square-face halves (r_cc = √2, r_t = √2 − 1) and diagonal triangles.
    assert!(rt.iter().all(|&r| r >= 2f64.sqrt() - 1.0 - 1e-12));
}

#[test]
fn walls_switch_off_eligibility_near_them() {
    let (csv, out) = input("walls", lattice_csv(6));
    let mut a = args(&csv, &out);
    // Walls touching the outer grains: x = -1 and x = 11; 2R = 2 excludes the outer layer only.
    a.walls = vec![parse("1,0,0,-1"), parse("1,0,0,11")];
    run(&a).unwrap();
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // Eligible: cells with every vertex at x ∈ [1, 9], i.e. lattice x-index 1..4: 3 cube layers.
    assert_eq!(js["liquid_eligible_cells"], 6 * 3 * 5 * 5);
}

fn parse(s: &str) -> wetgran::geometry::pore::WallPlane {
    let v: Vec<f64> = s.split(',').map(|x| x.parse().unwrap()).collect();
    wetgran::geometry::pore::WallPlane::new([v[0], v[1], v[2]], v[3]).unwrap()
}

fn error_of(name: &str, content: &str) -> String {
    let (csv, out) = input(name, content);
    let e = run(&args(&csv, &out)).unwrap_err();
    format!("{e:#}")
}

#[test]
fn bad_files_name_file_and_line() {
    let e = error_of("nan_text", "x,y,z,r\n0,0,0,1\n# c\n1,zwei,0,1\n");
    assert!(
        e.contains("in.csv:4:") && e.contains("column y") && e.contains("\"zwei\""),
        "{e}"
    );

    let e = error_of("cols", "x,y,z,r\n0,0,0,1\n1,2,3\n");
    assert!(e.contains("in.csv:3:") && e.contains("found 3"), "{e}");

    let e = error_of("neg", "x,y,z,r\n0,0,0,1\n1,2,3,-0.5\n");
    assert!(e.contains("in.csv:3:") && e.contains("-0.5"), "{e}");

    let e = error_of("nan", "x,y,z,r\n0,0,0,1\n1,NaN,3,1\n");
    assert!(
        e.contains("in.csv:3:") && e.contains("not a finite number"),
        "{e}"
    );

    let e = error_of(
        "dup",
        "x,y,z,r\n0,0,0,1\n3,0,0,1\n\n0,3,0,1\n3,0,0,1\n0,0,3,1\n",
    );
    assert!(e.contains("in.csv:6:") && e.contains("line 3"), "{e}");

    let e = error_of("few", "x,y,z,r\n0,0,0,1\n3,0,0,1\n0,3,0,1\n");
    assert!(e.contains("in.csv: ") && e.contains("3 spheres"), "{e}");

    let e = error_of(
        "flat",
        "x,y,z,r\n0,0,0,1\n3,0,0,1\n0,3,0,1\n3,3,0,1\n5,1,0,1\n",
    );
    assert!(e.contains("coplanar"), "{e}");

    let e = error_of("noheader", "0,0,0,1\n3,0,0,1\n");
    assert!(e.contains("in.csv:1:") && e.contains("header"), "{e}");

    let e = error_of("badheader", "x,y,radius,z\n0,0,0,1\n");
    assert!(e.contains("in.csv:1:") && e.contains("header"), "{e}");

    let dir = tmp("missing");
    let e = run(&args(&dir.join("nope.csv"), &dir)).unwrap_err();
    assert!(format!("{e}").contains("nope.csv"), "{e}");
}

#[test]
fn header_columns_may_come_in_any_order() {
    let dir = tmp("order");
    let csv = dir.join("s.csv");
    std::fs::write(
        &csv,
        "R,Z,Y,X\r\n1,0,0,0\r\n1,0,0,3\r\n1,0,3,0\r\n1,3,0,0\r\n",
    )
    .unwrap();
    let out = dir.join("out");
    run(&args(&csv, &out)).unwrap();
    let v = read_vtu(&out.join("network.vtu"));
    let pts: Vec<f64> = v.arrays["Points"]
        .1
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(&pts[3..6], &[3.0, 0.0, 0.0]);
    assert_eq!(v.cells, 1);
}

#[test]
fn zstd_compressed_csv_reads_like_plain_and_bad_data_is_named() {
    let dir = tmp("zstd");
    let text = lattice_csv(3);
    let plain = dir.join("s.csv");
    std::fs::write(&plain, &text).unwrap();
    // A misleading name on purpose: the format is told by the magic bytes.
    let packed = dir.join("s.dat");
    let z = zstd::encode_all(text.as_bytes(), 3).unwrap();
    std::fs::write(&packed, &z).unwrap();
    run(&args(&plain, &dir.join("a"))).unwrap();
    run(&args(&packed, &dir.join("b"))).unwrap();
    let cells = |d: &str| std::fs::read_to_string(dir.join(d).join("cells.csv")).unwrap();
    assert!(cells("a").lines().count() > 10);
    assert_eq!(cells("a"), cells("b"));

    let cut = dir.join("cut.csv.zst");
    std::fs::write(&cut, &z[..z.len() / 2]).unwrap();
    let e = format!("{:#}", run(&args(&cut, &dir.join("c"))).unwrap_err());
    assert!(e.contains("cut.csv.zst") && e.contains("zstd"), "{e}");

    let bin = dir.join("bin.csv");
    std::fs::write(&bin, b"x,y,z,r\n0,0,0,1\n1,\xff,0,1\n").unwrap();
    let e = format!("{:#}", run(&args(&bin, &dir.join("d"))).unwrap_err());
    assert!(e.contains("bin.csv:3:") && e.contains("UTF-8"), "{e}");
}

/// `cells.csv` of `run` on `content`, or the error.
fn cells_of(name: &str, content: &[u8]) -> Result<String, String> {
    let (csv, out) = input(name, content);
    run(&args(&csv, &out)).map_err(|e| format!("{e:#}"))?;
    Ok(std::fs::read_to_string(out.join("cells.csv")).unwrap())
}

/// Tables as tomography and spreadsheet tools write them read like the plain CSV: a byte-order
/// mark, CR line ends, quoted names, other separators, extra columns (ignored).
#[test]
fn common_table_dialects_read_like_plain_csv() {
    let plain = lattice_csv(3);
    let want = cells_of("plain", plain.as_bytes()).unwrap();
    let rows: Vec<&str> = plain
        .lines()
        .filter(|l| l.trim().chars().next().is_some_and(|c| c.is_ascii_digit()))
        .collect();
    let table = |header: &str, sep: &str, extra: bool, eol: &str| {
        let mut s = format!("{header}{eol}");
        for (i, r) in rows.iter().enumerate() {
            let f: Vec<&str> = r.split(',').collect();
            let id = if extra {
                format!("{i}{sep}")
            } else {
                String::new()
            };
            s.push_str(&format!("{id}{}{eol}", f.join(sep)));
        }
        s
    };
    let cases = [
        (
            "bom",
            format!("\u{feff}{}", table("x,y,z,r", ",", false, "\r\n")),
        ),
        ("cr", table("x,y,z,r", ",", false, "\r")),
        ("quoted", table("\"x\",\"y\",\"z\",\"r\"", ",", false, "\n")),
        ("tab", table("x\ty\tz\tr", "\t", false, "\n")),
        ("semicolon", table("x;y;z;r", ";", false, "\n")),
        ("spaces", table("x   y   z   r", "   ", false, "\n")),
        ("id", table("id,X,Y,Z,R", ",", true, "\n")),
    ];
    for (name, text) in cases {
        assert_eq!(
            cells_of(name, text.as_bytes()).as_ref(),
            Ok(&want),
            "{name}"
        );
    }
}

/// Values outside what the exact predicates take, and long fields, get a short message that
/// quotes the text as written.
#[test]
fn out_of_range_values_are_named_as_written() {
    let base = "x,y,z,r\n0,0,0,1\n3,0,0,1\n0,3,0,1\n";
    for (row, col) in [
        ("0,0,1e400,1", "column z"),
        ("1e-60,0,3,1", "column x"),
        ("0,0,3,1e60", "column r"),
    ] {
        let e = error_of("range", &format!("{base}{row}\n"));
        let text = row.split(',').find(|f| f.contains('e')).unwrap();
        assert!(
            e.contains("in.csv:5:") && e.contains(col) && e.contains(text),
            "{e}"
        );
        assert!(e.contains("out of range"), "{e}");
    }
    let long = "1".repeat(100_000);
    let e = error_of("long", &format!("{base}{long}x,0,3,1\n"));
    assert!(
        e.contains("in.csv:5:") && e.len() < 400,
        "{}",
        &e[..400.min(e.len())]
    );
    let e = error_of("comma", "x;y;z;r\n0;0;0;1\n1,5;0;0;1\n");
    assert!(
        e.contains("in.csv:3:") && e.contains("decimal comma"),
        "{e}"
    );
    for inf in ["inf", "-Infinity", "+INF"] {
        let e = error_of("inf", &format!("{base}0,{inf},3,1\n"));
        assert!(e.contains("not a finite number") && e.contains(inf), "{e}");
    }
    let e = error_of("missing", "id,x,y,r\n0,0,0,1\n");
    assert!(
        e.contains("in.csv:1:") && e.contains("no column named \"z\""),
        "{e}"
    );
    let e = error_of("twice", "x,y,z,r,R\n0,0,0,1,1\n");
    assert!(e.contains("\"r\" more than once"), "{e}");
}

/// Centres in one plane up to rounding are refused (they would give zero-volume cells and
/// infinite pore radii); a far outlier row is not mistaken for that: it is warned about, by
/// line, and the hull volume stays exact.
#[test]
fn flat_input_is_refused_and_an_outlier_row_is_named() {
    let mut tilted = String::from("x,y,z,r\n");
    for i in 0..7 {
        for j in 0..7 {
            let (x, y) = (
                1.37 * f64::from(i) + 0.1 * f64::from(j * j),
                1.1 * f64::from(j),
            );
            tilted.push_str(&format!("{x},{y},{},0.3\n", 0.1 * x + 0.2 * y + 1.0));
        }
    }
    let e = error_of("tilted", &tilted);
    assert!(e.contains("in one plane"), "{e}");
    // The same monolayer written with 6 decimals (off the plane by ≈ 1e-6): still a plane.
    let six: String = tilted
        .lines()
        .map(|l| {
            match l
                .split(',')
                .map(str::parse::<f64>)
                .collect::<Result<Vec<_>, _>>()
            {
                Ok(v) => format!("{:.6},{:.6},{:.6},{}\n", v[0], v[1], v[2], v[3]),
                Err(_) => format!("{l}\n"),
            }
        })
        .collect();
    let e = error_of("tilted6", &six);
    assert!(e.contains("in one plane"), "{e}");

    // A 6 × 6 × 6 grid on the unit cube, and one row at x = 1e12: the hull is the cube and a
    // pyramid on its face x = 1, 1 + (1e12 − 1)/3.
    let mut s = String::from("x,y,z,r\n");
    for k in 0..216 {
        let c = |d: i32| f64::from(d) / 5.0;
        s.push_str(&format!(
            "{},{},{},0.05\n",
            c(k % 6),
            c(k / 6 % 6),
            c(k / 36)
        ));
    }
    s.push_str("1e12,0.5,0.5,0.05\n");
    let (csv, out) = input("outlier", &s);
    run(&args(&csv, &out)).unwrap();
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let exact = 1.0 + (1e12 - 1.0) / 3.0;
    let hull = js["hull_volume"].as_f64().unwrap();
    assert!((hull - exact).abs() <= 1e-14 * exact, "{hull} vs {exact}");
    let w = js["warnings"].to_string();
    assert!(w.contains("line 218") && w.contains("bad rows"), "{w}");
    // Far enough that the hull is a needle: still a 3D packing with a bad row, not a plane.
    let far = s.replace("1e12,0.5,0.5", "1e20,0.5,0.5");
    std::fs::write(&csv, far).unwrap();
    run(&args(&csv, &out)).unwrap();
}

/// A pipe is read once (the checkpoint test looks at the same bytes).
#[cfg(unix)]
#[test]
fn a_pipe_reads_like_a_file() {
    let dir = tmp("pipe");
    let fifo = dir.join("in.fifo");
    let ok = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(ok.success());
    let text = lattice_csv(3);
    let writer = {
        let (fifo, text) = (fifo.clone(), text.clone());
        std::thread::spawn(move || std::fs::write(fifo, text).unwrap())
    };
    run(&args(&fifo, &dir.join("a"))).unwrap();
    writer.join().unwrap();
    let plain = dir.join("in.csv");
    std::fs::write(&plain, &text).unwrap();
    run(&args(&plain, &dir.join("b"))).unwrap();
    let cells = |d: &str| std::fs::read_to_string(dir.join(d).join("cells.csv")).unwrap();
    assert_eq!(cells("a"), cells("b"));
}

/// The four outputs are written together or not at all; a bad --out or wall distance is an
/// error before any work.
#[test]
fn outputs_are_all_or_nothing() {
    let dir = tmp("atomic");
    let csv = dir.join("in.csv");
    std::fs::write(&csv, lattice_csv(3)).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("cells.csv")).unwrap();
    let e = format!("{:#}", run(&args(&csv, &out)).unwrap_err());
    assert!(e.contains("cells.csv") && e.contains("directory"), "{e}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("cells.csv")],
        "{left:?}"
    );

    // A write that fails midway (here the temporary cells.csv is taken by a directory) leaves
    // the old set and no temporary files.
    std::fs::remove_dir(out.join("cells.csv")).unwrap();
    run(&args(&csv, &out)).unwrap();
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let tmp = out.join(format!("cells.csv.tmp.{}", std::process::id()));
    std::fs::create_dir(&tmp).unwrap();
    std::fs::write(&csv, lattice_csv(4)).unwrap();
    assert!(run(&args(&csv, &out)).is_err());
    std::fs::remove_dir(&tmp).unwrap();
    let mut left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(
        left,
        ["cells.csv", "network.vtu", "summary.json", "throats.vtu"]
    );
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before
    );

    let file = dir.join("a_file");
    std::fs::write(&file, b"").unwrap();
    assert!(run(&args(&csv, &file)).is_err());
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let mut a = args(&csv, &dir.join("w"));
        a.wall_distance = bad;
        let e = format!("{:#}", run(&a).unwrap_err());
        assert!(e.contains("--wall-distance"), "{e}");
    }
}
