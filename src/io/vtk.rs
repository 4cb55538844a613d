//! Hand-written VTK XML UnstructuredGrid (`.vtu`, ASCII) writer.
//!
//! General on purpose: points, cells of any VTK type, and named point/cell data arrays, so the
//! same writer serves the pore network (tets), throats (triangles), and later grains (vertices
//! with radius) and bridges (lines). ASCII keeps files diffable and trivially readable by other
//! tools; floats are written in Rust's shortest round-trip exponent form, so reading a file back
//! gives the exact f64 values.
//!
//! ```no_run
//! use wetgran::io::vtk::{UnstructuredGrid, VTK_TETRA};
//! let mut g = UnstructuredGrid::new(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
//! g.push_cell(VTK_TETRA, &[0, 1, 2, 3]);
//! g.add_cell_data_f64("volume", vec![1.0 / 6.0]).unwrap();
//! g.write_file(std::path::Path::new("one.vtu")).unwrap();
//! ```

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// VTK cell type ids (vtkCellType.h).
pub const VTK_VERTEX: u8 = 1;
pub const VTK_POLY_VERTEX: u8 = 2;
pub const VTK_LINE: u8 = 3;
pub const VTK_TRIANGLE: u8 = 5;
pub const VTK_TETRA: u8 = 10;

/// Values of one data array.
#[derive(Debug, Clone, PartialEq)]
pub enum DataValues {
    F64(Vec<f64>),
    I32(Vec<i32>),
    U32(Vec<u32>),
    U8(Vec<u8>),
}

impl DataValues {
    fn len(&self) -> usize {
        match self {
            DataValues::F64(v) => v.len(),
            DataValues::I32(v) => v.len(),
            DataValues::U32(v) => v.len(),
            DataValues::U8(v) => v.len(),
        }
    }
    fn as_vals(&self) -> Vals<'_> {
        match self {
            DataValues::F64(v) => Vals::F64(v),
            DataValues::I32(v) => Vals::I32(v),
            DataValues::U32(v) => Vals::U32(v),
            DataValues::U8(v) => Vals::U8(v),
        }
    }
    fn vtk_type(&self) -> &'static str {
        match self {
            DataValues::F64(_) => "Float64",
            DataValues::I32(_) => "Int32",
            DataValues::U32(_) => "UInt32",
            DataValues::U8(_) => "UInt8",
        }
    }
}

/// A named array with `components` values per point or cell.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    pub name: String,
    pub components: u32,
    pub values: DataValues,
}

/// Why a grid could not be written.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    #[error("data array {name:?}: {got} values, expected {expected} ({components} per entry)")]
    Length {
        name: String,
        expected: usize,
        got: usize,
        components: u32,
    },
    #[error("data array name {0:?} is empty or used twice")]
    Name(String),
    #[error("cell {cell} refers to point {point}, but the grid has {points} points")]
    PointIndex {
        cell: usize,
        point: u32,
        points: usize,
    },
    #[error("writing {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Points, cells and data of one `.vtu` piece.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UnstructuredGrid {
    pub points: Vec<[f64; 3]>,
    /// Point ids of all cells, concatenated.
    pub connectivity: Vec<u32>,
    /// End offset of each cell in `connectivity` (VTK convention).
    pub offsets: Vec<u32>,
    /// VTK type id of each cell.
    pub types: Vec<u8>,
    pub point_data: Vec<DataArray>,
    pub cell_data: Vec<DataArray>,
}

impl UnstructuredGrid {
    pub fn new(points: Vec<[f64; 3]>) -> Self {
        UnstructuredGrid {
            points,
            ..Default::default()
        }
    }

    /// Grid whose cells all have type `ty` and `N` points each.
    pub fn with_cells<const N: usize>(points: Vec<[f64; 3]>, cells: &[[u32; N]], ty: u8) -> Self {
        let mut g = Self::new(points);
        g.connectivity.reserve(N * cells.len());
        for c in cells {
            g.push_cell(ty, c);
        }
        g
    }

    pub fn push_cell(&mut self, ty: u8, point_ids: &[u32]) {
        self.connectivity.extend_from_slice(point_ids);
        self.offsets.push(self.connectivity.len() as u32);
        self.types.push(ty);
    }

    pub fn num_cells(&self) -> usize {
        self.types.len()
    }

    fn check(
        &self,
        name: &str,
        values: &DataValues,
        components: u32,
        n: usize,
        existing: &[DataArray],
    ) -> Result<(), VtkError> {
        if name.is_empty() || existing.iter().any(|a| a.name == name) {
            return Err(VtkError::Name(name.to_string()));
        }
        let expected = n * components as usize;
        if values.len() != expected || components == 0 {
            return Err(VtkError::Length {
                name: name.to_string(),
                expected,
                got: values.len(),
                components,
            });
        }
        Ok(())
    }

    /// Adds a point data array (`components` values per point).
    pub fn add_point_data(
        &mut self,
        name: &str,
        components: u32,
        values: DataValues,
    ) -> Result<(), VtkError> {
        self.check(
            name,
            &values,
            components,
            self.points.len(),
            &self.point_data,
        )?;
        self.point_data.push(DataArray {
            name: name.to_string(),
            components,
            values,
        });
        Ok(())
    }

    /// Adds a cell data array (`components` values per cell).
    pub fn add_cell_data(
        &mut self,
        name: &str,
        components: u32,
        values: DataValues,
    ) -> Result<(), VtkError> {
        self.check(name, &values, components, self.num_cells(), &self.cell_data)?;
        self.cell_data.push(DataArray {
            name: name.to_string(),
            components,
            values,
        });
        Ok(())
    }

    /// Scalar f64 cell data, the common case.
    pub fn add_cell_data_f64(&mut self, name: &str, values: Vec<f64>) -> Result<(), VtkError> {
        self.add_cell_data(name, 1, DataValues::F64(values))
    }

    /// Scalar f64 point data, the common case.
    pub fn add_point_data_f64(&mut self, name: &str, values: Vec<f64>) -> Result<(), VtkError> {
        self.add_point_data(name, 1, DataValues::F64(values))
    }

    /// Writes the grid as ASCII VTK XML.
    pub fn write<W: Write>(&self, w: &mut W) -> std::io::Result<()> {
        let mut s =
            String::with_capacity(64 * (self.points.len() + self.connectivity.len()) + 1024);
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
        s.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.num_cells()
        );
        for (tag, arrays) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            let _ = writeln!(s, "      <{tag}>");
            for a in arrays {
                let _ = writeln!(
                    s,
                    "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">",
                    a.values.vtk_type(),
                    escape(&a.name),
                    a.components
                );
                write_values(&mut s, a.values.as_vals(), a.components.max(1) as usize);
                s.push_str("        </DataArray>\n");
            }
            let _ = writeln!(s, "      </{tag}>");
        }
        s.push_str("      <Points>\n");
        s.push_str("        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n");
        for p in &self.points {
            s.push_str("          ");
            for (i, x) in p.iter().enumerate() {
                if i > 0 {
                    s.push(' ');
                }
                push_f64(&mut s, *x);
            }
            s.push('\n');
        }
        s.push_str("        </DataArray>\n      </Points>\n      <Cells>\n");
        s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        write_values(&mut s, Vals::U32(&self.connectivity), 12);
        s.push_str("        </DataArray>\n");
        s.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
        write_values(&mut s, Vals::U32(&self.offsets), 12);
        s.push_str("        </DataArray>\n");
        s.push_str("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        write_values(&mut s, Vals::U8(&self.types), 24);
        s.push_str("        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        w.write_all(s.as_bytes())
    }

    /// Checks point ids, then writes `path` atomically (temporary file, then rename).
    pub fn write_file(&self, path: &Path) -> Result<(), VtkError> {
        let tmp = tmp_path(path);
        self.write_new_file(&tmp)?;
        std::fs::rename(&tmp, path).map_err(|source| VtkError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Checks point ids, then writes `path` in place: for a caller that renames several files
    /// into place together once all are written.
    pub fn write_new_file(&self, path: &Path) -> Result<(), VtkError> {
        for (cell, w) in self.offsets.iter().enumerate() {
            let start = if cell == 0 {
                0
            } else {
                self.offsets[cell - 1] as usize
            };
            for &point in &self.connectivity[start..*w as usize] {
                if point as usize >= self.points.len() {
                    return Err(VtkError::PointIndex {
                        cell,
                        point,
                        points: self.points.len(),
                    });
                }
            }
        }
        let io = |source| VtkError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        self.write(&mut f).map_err(io)?;
        f.flush().map_err(io)
    }
}

/// `dir/name.tmp.<pid>`: the project's ignore pattern for partial files.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp.{}", std::process::id()));
    path.with_file_name(name)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// Shortest round-trip exponent form; non-finite values as VTK's reader spells them.
fn push_f64(s: &mut String, x: f64) {
    if x.is_finite() {
        let _ = write!(s, "{:e}", x + 0.0);
    } else if x.is_nan() {
        s.push_str("nan");
    } else if x > 0.0 {
        s.push_str("inf");
    } else {
        s.push_str("-inf");
    }
}

/// Borrowed view of array values, so cell tables are written without copying.
#[derive(Clone, Copy)]
enum Vals<'a> {
    F64(&'a [f64]),
    I32(&'a [i32]),
    U32(&'a [u32]),
    U8(&'a [u8]),
}

fn write_values(s: &mut String, v: Vals<'_>, per_line: usize) {
    let n = match v {
        Vals::F64(x) => x.len(),
        Vals::I32(x) => x.len(),
        Vals::U32(x) => x.len(),
        Vals::U8(x) => x.len(),
    };
    for i in 0..n {
        if i % per_line == 0 {
            s.push_str("          ");
        } else {
            s.push(' ');
        }
        match v {
            Vals::F64(x) => push_f64(s, x[i]),
            Vals::I32(x) => {
                let _ = write!(s, "{}", x[i]);
            }
            Vals::U32(x) => {
                let _ = write!(s, "{}", x[i]);
            }
            Vals::U8(x) => {
                let _ = write!(s, "{}", x[i]);
            }
        }
        if i % per_line == per_line - 1 || i == n - 1 {
            s.push('\n');
        }
    }
}

/// The cells that draw the liquid clusters: per cluster (index into `liq.clusters`), its
/// filled pore bodies as tetrahedra, its filled throats as triangles and its member bridges
/// (the throats' distinct edges) as lines, with the grains mapped to point ids by `point` (an
/// element with an unmapped grain is left out). Cluster by cluster, pore bodies first, then
/// throats: the order a grid pushes them in.
pub fn cluster_cells(
    liq: &crate::world::Liquid,
    point: impl Fn(u32) -> Option<u32>,
) -> Vec<(u8, Vec<u32>, usize)> {
    let mut out = Vec::new();
    let Some(net) = &liq.network else {
        return out;
    };
    let topo = net.topology();
    for (k, c) in liq.clusters.iter().enumerate() {
        for &cell in &c.cells {
            if let Some(ids) = topo.cells[cell as usize]
                .iter()
                .map(|&v| point(v))
                .collect::<Option<Vec<u32>>>()
            {
                out.push((VTK_TETRA, ids, k));
            }
        }
        let mut edges: Vec<[u32; 2]> = Vec::new();
        for &f in &c.faces {
            let Some(ids) = topo.faces[f as usize]
                .iter()
                .map(|&v| point(v))
                .collect::<Option<Vec<u32>>>()
            else {
                continue;
            };
            edges.extend([[ids[0], ids[1]], [ids[0], ids[2]], [ids[1], ids[2]]]);
            out.push((VTK_TRIANGLE, ids, k));
        }
        edges.sort_unstable();
        edges.dedup();
        out.extend(edges.into_iter().map(|e| (VTK_LINE, e.to_vec(), k)));
    }
    out
}
