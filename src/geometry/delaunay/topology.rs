//! Canonical numbering and adjacency tables, built from the kernel's tet pool.
//!
//! Every table is produced by sorting integer keys (no hash maps), so ids depend only on the
//! set of cells, never on the kernel's internal slot reuse.

use super::kernel::Kernel;
use super::{DelaunayError, Triangulation, LOCAL_EDGES, NONE};
use robust::{insphere, orient3d, Coord3D};

#[inline(always)]
fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Sorts `v` in place and returns whether an odd number of swaps was needed.
fn sort4_parity(v: &mut [u32; 4]) -> bool {
    let mut odd = false;
    for i in 1..4 {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            v.swap(j - 1, j);
            odd = !odd;
            j -= 1;
        }
    }
    odd
}

/// Parity (odd = true) of the permutation taking slot order 0..4 to `p`.
fn perm_odd(p: [usize; 4]) -> bool {
    let mut odd = false;
    for i in 0..4 {
        for j in i + 1..4 {
            if p[i] > p[j] {
                odd = !odd;
            }
        }
    }
    odd
}

pub(super) fn assemble(pts: &[[f64; 3]], k: &Kernel<'_>) -> Result<Triangulation, DelaunayError> {
    let n = pts.len() as u32;
    // 1. Canonical cells: sorted tuple as key; stored tuple keeps the positive orientation.
    let mut keyed: Vec<([u32; 4], u32)> = k
        .finite_tets()
        .map(|t| {
            let mut s = k.v[t as usize];
            let _ = sort4_parity(&mut s);
            (s, t)
        })
        .collect();
    keyed.sort_unstable();
    let mut map = vec![NONE; k.v.len()];
    let mut cells = Vec::with_capacity(keyed.len());
    for (c, (s, t)) in keyed.iter().enumerate() {
        map[*t as usize] = c as u32;
        let mut w = k.v[*t as usize];
        let odd = sort4_parity(&mut w);
        debug_assert_eq!(&w, s);
        if odd {
            w.swap(2, 3);
        }
        cells.push(w);
    }
    let nc = cells.len();

    // 2. Neighbours, remapped; infinite and dead tets map to NONE.
    let mut cell_neighbors = vec![[NONE; 4]; nc];
    for (c, (_, t)) in keyed.iter().enumerate() {
        let kv = k.v[*t as usize];
        for j in 0..4 {
            let i = kv
                .iter()
                .position(|&x| x == cells[c][j])
                .ok_or_else(|| DelaunayError::Internal("cell vertex lost in renumbering".into()))?;
            cell_neighbors[c][j] = map[k.nb[*t as usize][i] as usize];
        }
    }
    for c in 0..nc {
        for j in 0..4 {
            let u = cell_neighbors[c][j];
            if u != NONE && !cell_neighbors[u as usize].contains(&(c as u32)) {
                return Err(DelaunayError::Internal(format!(
                    "adjacency not symmetric between cells {c} and {u}"
                )));
            }
        }
    }

    // 3. Faces, numbered by sorted vertex triple.
    let mut fl: Vec<([u32; 3], u32, u32)> = Vec::with_capacity(2 * nc + 8);
    for c in 0..nc {
        for j in 0..4 {
            let u = cell_neighbors[c][j];
            if u == NONE || (c as u32) < u {
                let mut tri = [0u32; 3];
                let mut m = 0;
                for (s, &vs) in cells[c].iter().enumerate() {
                    if s != j {
                        tri[m] = vs;
                        m += 1;
                    }
                }
                tri.sort_unstable();
                fl.push((tri, c as u32, u));
            }
        }
    }
    fl.sort_unstable();
    let mut faces = Vec::with_capacity(fl.len());
    let mut face_cells = Vec::with_capacity(fl.len());
    let mut cell_faces = vec![[NONE; 4]; nc];
    for (f, (tri, c, u)) in fl.iter().enumerate() {
        faces.push(*tri);
        face_cells.push([*c, *u]);
        for &cc in [*c, *u].iter().filter(|&&x| x != NONE) {
            let slot = cells[cc as usize]
                .iter()
                .position(|x| !tri.contains(x))
                .ok_or_else(|| DelaunayError::Internal("face not in its cell".into()))?;
            cell_faces[cc as usize][slot] = f as u32;
        }
    }

    // 4. Edges, numbered by sorted vertex pair; grouped cells come out in increasing id order.
    let mut el: Vec<([u32; 2], u32, u8)> = Vec::with_capacity(6 * nc);
    for (c, w) in cells.iter().enumerate() {
        for (e, &[i, j]) in LOCAL_EDGES.iter().enumerate() {
            let (a, b) = (w[i].min(w[j]), w[i].max(w[j]));
            el.push(([a, b], c as u32, e as u8));
        }
    }
    el.sort_unstable();
    let mut edges: Vec<[u32; 2]> = Vec::new();
    let mut cell_edges = vec![[NONE; 6]; nc];
    let mut group_start: Vec<u32> = Vec::new();
    for (i, (pair, c, e)) in el.iter().enumerate() {
        if edges.last() != Some(pair) {
            edges.push(*pair);
            group_start.push(i as u32);
        }
        cell_edges[*c as usize][*e as usize] = (edges.len() - 1) as u32;
    }
    group_start.push(el.len() as u32);

    // 5. Ordered rings around each edge.
    let mut edge_ring_offsets = Vec::with_capacity(edges.len() + 1);
    let mut edge_ring = Vec::with_capacity(el.len());
    let mut edge_on_hull = vec![false; edges.len()];
    edge_ring_offsets.push(0u32);
    for (ei, pair) in edges.iter().enumerate() {
        let g0 = group_start[ei] as usize;
        let g1 = group_start[ei + 1] as usize;
        let count = g1 - g0;
        let start = el[g0].1;
        // Walk backwards to the start of an open chain (hull edge), if any.
        let mut first = start;
        let mut closed = false;
        for _ in 0..count {
            let p = step(&cells, &cell_neighbors, first, pair[0], pair[1], false);
            if p == NONE {
                break;
            }
            if p == start {
                closed = true;
                break;
            }
            first = p;
        }
        let mut c = if closed { start } else { first };
        let mut len = 0;
        loop {
            edge_ring.push(c);
            len += 1;
            let nx = step(&cells, &cell_neighbors, c, pair[0], pair[1], true);
            if nx == NONE || (closed && nx == start) || len > count {
                break;
            }
            c = nx;
        }
        if len != count {
            return Err(DelaunayError::Internal(format!(
                "edge {pair:?}: ring has {len} cells, {count} expected"
            )));
        }
        edge_on_hull[ei] = !closed;
        edge_ring_offsets.push(edge_ring.len() as u32);
    }

    // 6. Cells per vertex (counting sort; cells visited in increasing id order).
    let mut vertex_cell_offsets = vec![0u32; n as usize + 1];
    for w in &cells {
        for &v in w {
            vertex_cell_offsets[v as usize + 1] += 1;
        }
    }
    for i in 0..n as usize {
        vertex_cell_offsets[i + 1] += vertex_cell_offsets[i];
    }
    let mut fill = vertex_cell_offsets.clone();
    let mut vertex_cell_list = vec![0u32; 4 * nc];
    for (c, w) in cells.iter().enumerate() {
        for &v in w {
            vertex_cell_list[fill[v as usize] as usize] = c as u32;
            fill[v as usize] += 1;
        }
    }
    let mut vertex_on_hull = vec![false; n as usize];
    for (f, fc) in face_cells.iter().enumerate() {
        if fc[1] == NONE {
            for &v in &faces[f] {
                vertex_on_hull[v as usize] = true;
            }
        }
    }

    Ok(Triangulation {
        num_vertices: n,
        cells,
        cell_neighbors,
        cell_faces,
        cell_edges,
        faces,
        face_cells,
        edges,
        edge_ring_offsets,
        edge_ring,
        edge_on_hull,
        vertex_cell_offsets,
        vertex_cell_list,
        vertex_on_hull,
    })
}

/// Next (`forward`) or previous cell around edge (a, b) from cell `c`.
///
/// With the other two vertices x, y named so that (a, b, x, y) is an even permutation of the
/// positive stored tuple, `orient3d(a, b, x, y) > 0`, i.e. (b−a)·(x⊥ × y⊥) < 0: turning from y to
/// x is right-handed about a → b. Forward therefore crosses the face (a, b, x), opposite y.
fn step(cells: &[[u32; 4]], nbs: &[[u32; 4]], c: u32, a: u32, b: u32, forward: bool) -> u32 {
    let w = cells[c as usize];
    let ia = w.iter().position(|&v| v == a).unwrap_or(0);
    let ib = w.iter().position(|&v| v == b).unwrap_or(1);
    let mut rest = [0usize; 2];
    let mut m = 0;
    for s in 0..4 {
        if s != ia && s != ib {
            rest[m] = s;
            m += 1;
        }
    }
    let (ix, iy) = if perm_odd([ia, ib, rest[0], rest[1]]) {
        (rest[1], rest[0])
    } else {
        (rest[0], rest[1])
    };
    if forward {
        nbs[c as usize][iy]
    } else {
        nbs[c as usize][ix]
    }
}

/// Whether interior face `f` is locally non-Delaunay for the points `pts`: the far vertex of one
/// cell lies strictly inside the circumsphere of the other (sign-corrected for the current
/// orientation, so an inverted cell does not flip the answer; a flat cell answers `false`).
pub(super) fn face_violates_delaunay(t: &Triangulation, pts: &[[f64; 3]], f: u32) -> bool {
    let [c, u] = t.face_cells[f as usize];
    if u == NONE {
        return false;
    }
    let w = t.cells[c as usize];
    let tri = t.faces[f as usize];
    let far = match t.cells[u as usize].iter().find(|v| !tri.contains(v)) {
        Some(&v) => v,
        None => return false,
    };
    let p = |i: u32| c3(pts[i as usize]);
    let o = orient3d(p(w[0]), p(w[1]), p(w[2]), p(w[3]));
    let s = insphere(p(w[0]), p(w[1]), p(w[2]), p(w[3]), p(far));
    (o > 0.0 && s > 0.0) || (o < 0.0 && s < 0.0)
}
