//! Deterministic 3D Delaunay tetrahedralization of grain centres.
//!
//! Bowyer–Watson on Shewchuk's exact predicates (`robust`), BRIO + Hilbert insertion order and a
//! visibility walk (RUST_NOTES.md §1). After the build the cells are renumbered canonically (sorted
//! by their sorted vertex tuple) and faces and edges are numbered by their sorted vertex tuples,
//! so every id is a pure function of the input points and their order: replayable and stable.
//!
//! Degenerate inputs (lattices, cospherical and coplanar sets, coplanar hull faces) produce a
//! valid Delaunay triangulation with no zero-volume cell. Ties (five or more cospherical
//! points) are broken by symbolic perturbation by point index, so which of the equally valid
//! triangulations is returned depends only on the points and their indices, not on the
//! internal insertion order (lower index first reproduces TetGen's counts on lattices:
//! 6 cells per cube of a simple-cubic grid).
//!
//! Duplicate points are rejected ([`DelaunayError::Duplicate`]); near-duplicates are legal
//! input and handled exactly, though they make slivers.
//!
//! ```
//! use wetgran::geometry::delaunay::Triangulation;
//! let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let t = Triangulation::build(&pts).unwrap();
//! assert_eq!(t.num_cells(), 1);
//! ```

mod check;
mod kernel;
pub(crate) mod predicates;
pub mod sort;
mod topology;

use serde::{Deserialize, Serialize};

/// Hint that `x` will be read soon: a cache prefetch, which never faults and changes no
/// result. Why: the build's scattered reads (kernel slots in canonical order, cells around a
/// vertex, a conflict test's neighbour tets) miss the L2 cache on a 5 000-point input, and
/// on an AMD EPYC VM the prefetches below made builds 18 % faster (paired median of 150
/// interleaved builds, 2026-12-21; `benches/delaunay.md`).
#[inline(always)]
pub(crate) fn prefetch<T>(x: Option<&T>) {
    #[cfg(target_arch = "x86_64")]
    if let Some(x) = x {
        // SAFETY: a prefetch only hints the cache; it is defined for any address.
        unsafe {
            core::arch::x86_64::_mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>(
                (x as *const T).cast::<i8>(),
            )
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// "No element": a hull face has no cell on its outer side.
pub const NONE: u32 = u32::MAX;

/// Why a point set could not be triangulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DelaunayError {
    #[error("need at least 4 points for a tetrahedralization, got {0}")]
    TooFewPoints(usize),
    #[error("too many points ({0}); ids are u32")]
    TooManyPoints(usize),
    #[error("point {index} has a non-finite coordinate {coord:?}")]
    NonFinite { index: u32, coord: [f64; 3] },
    #[error("points {first} and {second} coincide at {coord:?}")]
    Duplicate {
        first: u32,
        second: u32,
        coord: [f64; 3],
    },
    #[error("all points are collinear: no tetrahedron can be formed")]
    Collinear,
    #[error("all points are coplanar: no tetrahedron can be formed")]
    Coplanar,
    #[error(
        "point {index} has a coordinate outside what the exact predicates take (nonzero \
         magnitudes from {COORD_MIN:e} to {COORD_MAX:e}; their products would underflow or \
         overflow): {coord:?}; change the length unit"
    )]
    OutOfRange { index: u32, coord: [f64; 3] },
    /// A consistency check failed; this is a bug, reported instead of a panic.
    #[error("internal error in the Delaunay kernel: {0}")]
    Internal(String),
}

/// Largest coordinate magnitude [`Triangulation::build`] takes: the insphere determinant is of
/// degree 5 in the coordinates, and (2 × 1e50)⁵ stays far below the largest double.
pub const COORD_MAX: f64 = 1e50;
/// Smallest nonzero coordinate magnitude [`Triangulation::build`] takes: below it the
/// products of coordinate differences in the exact predicates (and their error terms, another
/// factor 2⁻¹⁰⁶ or so) underflow and the exact arithmetic is lost. A value of 1e-200 beside
/// ordinary ones made the kernel's consistency checks fail, and so did lattices of spacing up
/// to 2.7e-49; this leaves nine orders of margin. Simulation positions never come near it.
pub const COORD_MIN: f64 = 1e-40;

/// Topology of a Delaunay tetrahedralization: cells, faces, edges and their adjacency.
///
/// All ids are `u32`; [`NONE`] stands for "outside the hull". Cells are positively oriented in
/// `robust`'s convention (`orient3d(v0, v1, v2, v3) > 0`, i.e. v3 below the plane of v0, v1, v2
/// seen counter-clockwise): the stored tuple is the sorted vertex tuple, with the last two
/// entries swapped when needed for that orientation.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Triangulation {
    /// Number of input points (vertices), including any not used by a cell (none for a DT).
    pub num_vertices: u32,
    /// Vertices of each cell.
    pub cells: Vec<[u32; 4]>,
    /// `cell_neighbors[c][k]`: the cell across the face opposite `cells[c][k]`, or [`NONE`].
    pub cell_neighbors: Vec<[u32; 4]>,
    /// `cell_faces[c][k]`: id of the face opposite `cells[c][k]`.
    pub cell_faces: Vec<[u32; 4]>,
    /// `cell_edges[c][e]`: id of local edge `e` of cell `c`, local edges in [`LOCAL_EDGES`] order.
    pub cell_edges: Vec<[u32; 6]>,
    /// Sorted vertex triple of each face; faces are sorted by it.
    pub faces: Vec<[u32; 3]>,
    /// The two cells of a face, `[lower id, higher id]`; a hull face has `[c, NONE]`.
    pub face_cells: Vec<[u32; 2]>,
    /// Sorted vertex pair of each edge; edges are sorted by it.
    pub edges: Vec<[u32; 2]>,
    /// CSR offsets into `edge_ring` (length `edges.len() + 1`).
    pub edge_ring_offsets: Vec<u32>,
    /// Cells around each edge in rotation order (right-handed about `edges[e][0] → edges[e][1]`).
    /// Interior edges: a closed ring starting at the lowest cell id. Hull edges: an open chain
    /// from one hull face to the other.
    pub edge_ring: Vec<u32>,
    /// Whether the edge lies on the convex hull.
    pub edge_on_hull: Vec<bool>,
    /// CSR offsets into `vertex_cell_list` (length `num_vertices + 1`).
    pub vertex_cell_offsets: Vec<u32>,
    /// Cells incident to each vertex, in increasing id order.
    pub vertex_cell_list: Vec<u32>,
    /// Whether the vertex lies on the convex hull.
    pub vertex_on_hull: Vec<bool>,
}

/// Local edges of a cell as pairs of local vertex slots.
pub const LOCAL_EDGES: [[usize; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];

impl Triangulation {
    /// Delaunay tetrahedralization of `pts` (grain centres).
    ///
    /// Errors: fewer than 4 points, non-finite coordinates, coordinates beyond ±[`COORD_MAX`] or
    /// nonzero below [`COORD_MIN`] in magnitude (where the exact predicates' products would
    /// overflow or underflow), duplicate points, all points collinear or coplanar.
    /// Deterministic: the same input (values and order) gives the same result.
    pub fn build(pts: &[[f64; 3]]) -> Result<Self, DelaunayError> {
        let n = pts.len();
        if n < 4 {
            return Err(DelaunayError::TooFewPoints(n));
        }
        if n >= (u32::MAX - 2) as usize {
            return Err(DelaunayError::TooManyPoints(n));
        }
        for (i, p) in pts.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(DelaunayError::NonFinite {
                    index: i as u32,
                    coord: *p,
                });
            }
            if p.iter()
                .any(|c| c.abs() > COORD_MAX || (*c != 0.0 && c.abs() < COORD_MIN))
            {
                return Err(DelaunayError::OutOfRange {
                    index: i as u32,
                    coord: *p,
                });
            }
        }
        check_duplicates(pts)?;
        let order = sort::insertion_order(pts);
        Self::build_in_order(pts, &order)
    }

    /// Bowyer–Watson over validated points in the given insertion order (a permutation).
    fn build_in_order(pts: &[[f64; 3]], order: &[u32]) -> Result<Self, DelaunayError> {
        let first = initial_tet(pts, order)?;
        let mut k = kernel::Kernel::new(pts, first);
        for &i in order {
            if !first.contains(&i) {
                k.insert(i)?;
            }
        }
        topology::assemble(pts, k)
    }

    pub fn num_cells(&self) -> usize {
        self.cells.len()
    }
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// Cells around edge `e` in rotation order.
    pub fn edge_cells(&self, e: u32) -> &[u32] {
        let a = self.edge_ring_offsets[e as usize] as usize;
        let b = self.edge_ring_offsets[e as usize + 1] as usize;
        &self.edge_ring[a..b]
    }

    /// Cells incident to vertex `v`, increasing ids.
    pub fn vertex_cells(&self, v: u32) -> &[u32] {
        let a = self.vertex_cell_offsets[v as usize] as usize;
        let b = self.vertex_cell_offsets[v as usize + 1] as usize;
        &self.vertex_cell_list[a..b]
    }

    /// Id of the edge with endpoints `a`, `b` (any order), by binary search.
    pub fn find_edge(&self, a: u32, b: u32) -> Option<u32> {
        let key = if a < b { [a, b] } else { [b, a] };
        self.edges.binary_search(&key).ok().map(|i| i as u32)
    }

    /// The three edge ids of face `f`, in the order (v0v1, v0v2, v1v2) of its sorted vertices
    /// (a face's edges are edges of the triangulation by construction; [`NONE`] otherwise).
    pub fn face_edges(&self, f: u32) -> [u32; 3] {
        let [a, b, c] = self.faces[f as usize];
        let e = |x, y| self.find_edge(x, y).unwrap_or(NONE);
        [e(a, b), e(a, c), e(b, c)]
    }

    /// Id of the face with vertices `a`, `b`, `c` (any order), by binary search.
    pub fn find_face(&self, a: u32, b: u32, c: u32) -> Option<u32> {
        let mut key = [a, b, c];
        key.sort_unstable();
        self.faces.binary_search(&key).ok().map(|i| i as u32)
    }

    /// Whether face `f` lies on the convex hull.
    pub fn face_on_hull(&self, f: u32) -> bool {
        self.face_cells[f as usize][1] == NONE
    }

    /// Count of cells whose circumsphere strictly contains the opposite vertex of a neighbour,
    /// i.e. interior faces violating the local Delaunay property (exact predicate). Zero for a
    /// Delaunay triangulation of `pts`; grows as the points move away from it.
    pub fn count_non_delaunay_faces(&self, pts: &[[f64; 3]]) -> usize {
        (0..self.faces.len() as u32)
            .filter(|&f| self.face_violates_delaunay(pts, f))
            .count()
    }

    /// Whether interior face `f` violates the local Delaunay property for `pts` (exact
    /// predicate, one face at a time: the reference the refresh's filtered test is checked
    /// against).
    pub fn face_violates_delaunay(&self, pts: &[[f64; 3]], f: u32) -> bool {
        topology::face_violates_delaunay(self, pts, f)
    }
}

/// Sort-based duplicate detection: O(n log n), reports the two lowest indices of a coincident
/// pair. Points are sorted lexicographically by `f64::total_cmp` on each coordinate, with `-0.0`
/// mapped to `0.0` (they are the same point), then by index. The order is computed on integer
/// keys: `total_cmp` compares the bit patterns with the magnitude bits flipped for negative
/// values, as signed integers.
fn check_duplicates(pts: &[[f64; 3]]) -> Result<(), DelaunayError> {
    // Fast screen: an open-addressing table of point indices keyed by a 64-bit hash of the
    // coordinate keys (looked up only, never iterated, so the hash decides nothing but speed).
    // If two points really coincide, the full sort below finds and reports the pair exactly as
    // before; hash collisions of distinct points just probe on.
    let cap = (2 * pts.len()).next_power_of_two();
    let mask = cap - 1;
    let mut table = vec![u32::MAX; cap];
    for (i, p) in pts.iter().enumerate() {
        let k = p.map(total_order_key);
        let mut h = 0x243F_6A88_85A3_08D3u64;
        for x in k {
            h = (h ^ x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            h ^= h >> 29;
        }
        let mut slot = (h >> 32) as usize & mask;
        loop {
            let j = table[slot];
            if j == u32::MAX {
                table[slot] = i as u32;
                break;
            }
            if pts[j as usize].map(total_order_key) == k {
                return check_duplicates_exact(pts);
            }
            slot = (slot + 1) & mask;
        }
    }
    Ok(())
}

/// Signed-integer key with the order of `f64::total_cmp`, `-0.0` mapped to `0.0`.
#[inline]
fn total_order_key(x: f64) -> i64 {
    let b = (x + 0.0).to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

/// The full sort behind [`check_duplicates`], run only when two points coincide: it decides
/// which pair is reported.
#[cold]
fn check_duplicates_exact(pts: &[[f64; 3]]) -> Result<(), DelaunayError> {
    let ord = total_order_key;
    let mut keyed: Vec<([i64; 3], u32)> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| (p.map(ord), i as u32))
        .collect();
    keyed.sort_unstable();
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            let (first, second) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
            return Err(DelaunayError::Duplicate {
                first,
                second,
                coord: pts[first as usize],
            });
        }
    }
    Ok(())
}

/// First four affinely independent points along the insertion order (exact tests).
fn initial_tet(pts: &[[f64; 3]], order: &[u32]) -> Result<[u32; 4], DelaunayError> {
    use robust::{orient2d, orient3d, Coord, Coord3D};
    let p = |i: u32| pts[i as usize];
    let a = order[0];
    let b = order[1];
    let collinear = |c: u32| {
        let (pa, pb, pc) = (p(a), p(b), p(c));
        let o = |x: usize, y: usize| {
            orient2d(
                Coord { x: pa[x], y: pa[y] },
                Coord { x: pb[x], y: pb[y] },
                Coord { x: pc[x], y: pc[y] },
            )
        };
        o(0, 1) == 0.0 && o(1, 2) == 0.0 && o(2, 0) == 0.0
    };
    let c = *order[2..]
        .iter()
        .find(|&&c| !collinear(c))
        .ok_or(DelaunayError::Collinear)?;
    let c3 = |i: u32| {
        let q = p(i);
        Coord3D {
            x: q[0],
            y: q[1],
            z: q[2],
        }
    };
    let d = *order[2..]
        .iter()
        .find(|&&d| d != c && orient3d(c3(a), c3(b), c3(c), c3(d)) != 0.0)
        .ok_or(DelaunayError::Coplanar)?;
    Ok([a, b, c, d])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Symbolic perturbation makes the triangulation of cospherical sets a function of the point
    /// indices alone: any insertion order gives the same cells.
    #[test]
    fn lattice_result_does_not_depend_on_insertion_order() {
        let mut pts = Vec::new();
        for i in 0..6 {
            for j in 0..5 {
                for k in 0..4 {
                    pts.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        let a = Triangulation::build(&pts).unwrap();
        let n = pts.len() as u32;
        let reversed: Vec<u32> = (0..n).rev().collect();
        // A scrambled order: i ↦ 37 i mod 120 is a permutation since gcd(37, 120) = 1.
        let scrambled: Vec<u32> = (0..n).map(|i| (i * 37) % n).collect();
        let mut check = scrambled.clone();
        check.sort_unstable();
        assert!(check.iter().enumerate().all(|(i, &v)| v == i as u32));
        for order in [reversed, scrambled] {
            let b = Triangulation::build_in_order(&pts, &order).unwrap();
            assert_eq!(a, b);
        }
        assert_eq!(a.num_cells(), 6 * 5 * 4 * 3);
    }
}
