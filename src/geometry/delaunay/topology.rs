//! Canonical numbering and adjacency tables, built from the kernel's tet pool.
//!
//! Every table is produced by sorting integer keys (no hash maps), so ids depend only on the
//! set of cells, never on the kernel's internal slot reuse.

use super::kernel::Kernel;
use super::predicates::c3;
use super::{DelaunayError, Triangulation, NONE};
use robust::{insphere, orient3d};

/// Compare-exchange of slots i < j of `v` (and the same move on `nb`), as selects rather than
/// branches: on shuffled ids the comparisons are coin flips, and mispredicted branches cost
/// more than the sort itself. Returns whether it swapped.
#[inline(always)]
fn cmp_swap(v: &mut [u32; 4], nb: &mut [u32; 4], i: usize, j: usize) -> bool {
    let s = v[i] > v[j];
    let m = 0u32.wrapping_sub(u32::from(s));
    let d = (v[i] ^ v[j]) & m;
    v[i] ^= d;
    v[j] ^= d;
    let d = (nb[i] ^ nb[j]) & m;
    nb[i] ^= d;
    nb[j] ^= d;
    s
}

/// Sorts `v` in place (distinct values), applying the same permutation to `nb`, and returns
/// whether it is odd. A five-comparator sorting network: the sorting permutation of distinct
/// values is unique, so this is the same result as any other sort, and its parity is the
/// parity of the number of exchanges.
#[inline(always)]
fn sort4_parity_with(v: &mut [u32; 4], nb: &mut [u32; 4]) -> bool {
    let mut odd = false;
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        odd ^= cmp_swap(v, nb, i, j);
    }
    odd
}

/// Sorts `v` in place (distinct values) and returns whether the permutation was odd.
#[inline(always)]
fn sort4_parity(v: &mut [u32; 4]) -> bool {
    let mut nb = [0u32; 4];
    sort4_parity_with(v, &mut nb)
}

/// Slot of vertex `x` in cell `w` (which holds it), computed without a search loop.
#[inline(always)]
fn slot_of(w: &[u32; 4], x: u32) -> usize {
    usize::from(w[1] == x) + 2 * usize::from(w[2] == x) + 3 * usize::from(w[3] == x)
}

/// How many iterations ahead the scattered reads of the assembly are prefetched.
const PREFETCH_AHEAD: usize = 8;

/// Local edge index of the slot pair (i, j), in `LOCAL_EDGES` order (diagonal unused).
const EDGE_OF_SLOTS: [[u8; 4]; 4] = [[6, 0, 1, 2], [0, 6, 3, 4], [1, 3, 6, 5], [2, 4, 5, 6]];

/// Takes the kernel by value: its tet pool (about 7 × 32 bytes per point) is freed as soon as
/// the cells are read out of it, so the allocator can hand that memory to the face and edge
/// tables instead of mapping fresh pages (a page fault costs about 1 µs here, and a build
/// touches some 1 800 pages).
pub(super) fn assemble(
    pts: &[[f64; 3]],
    mut k: Kernel<'_>,
) -> Result<Triangulation, DelaunayError> {
    let n = pts.len() as u32;
    // 1. Canonical cells: sorted vertex tuple as key; the stored tuple keeps the positive
    //    orientation. Counting sort on the lowest vertex (counted from the minimum alone), then
    //    a rank sort per bucket (about six cells share a lowest vertex) on the other three,
    //    packed as (v1 << 32 | v2, v3): linear time instead of one large comparison sort. The
    //    keys are unique (a cell occurs once in the kernel's pool).
    let mut start = vec![0u32; n as usize + 1];
    for t in k.finite_tets() {
        let v = k.t[t as usize].v;
        start[v[0].min(v[1]).min(v[2].min(v[3])) as usize + 1] += 1;
    }
    for i in 0..n as usize {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    // One buffer for the cell keys and, later, the face keys (nf = 2·nc + hull faces / 2 and
    // a hull has fewer than 2n faces): fresh pages cost about 1 µs each, so the face step
    // reuses the cell step's instead of touching new ones.
    let nc = start[n as usize] as usize;
    let mut keyed: Vec<(u64, u32, u32)> = Vec::with_capacity(2 * nc + n as usize + 1);
    keyed.resize(nc, (0, 0, 0));
    for t in k.finite_tets() {
        let mut s = k.t[t as usize].v;
        let _ = sort4_parity(&mut s);
        let slot = &mut fill[s[0] as usize];
        keyed[*slot as usize] = ((u64::from(s[1]) << 32) | u64::from(s[2]), s[3], t);
        *slot += 1;
    }
    drop(fill);
    for a in 0..n as usize {
        let bucket = &mut keyed[start[a] as usize..start[a + 1] as usize];
        small_sort_by_key(bucket, |e| (u128::from(e.0) << 32) | u128::from(e.1));
    }
    drop(start);
    // The kernel's mark array (one entry per pool slot, no longer needed) becomes the map.
    let mut map = k.take_marks();
    map.iter_mut().for_each(|m| *m = NONE);
    let mut cells = Vec::with_capacity(keyed.len());
    // Kernel-numbered neighbours, permuted with the vertices (so no vertex search is needed to
    // match them up), then remapped once `map` is complete; infinite tets map to NONE.
    let mut cell_neighbors = Vec::with_capacity(keyed.len());
    for (c, &(_, _, t)) in keyed.iter().enumerate() {
        // The kernel's slots in canonical order are scattered: fetch a few iterations ahead.
        super::prefetch(
            keyed
                .get(c + PREFETCH_AHEAD)
                .and_then(|e| k.t.get(e.2 as usize)),
        );
        map[t as usize] = c as u32;
        let mut w = k.t[t as usize].v;
        let mut nb = k.t[t as usize].nb;
        if sort4_parity_with(&mut w, &mut nb) {
            w.swap(2, 3);
            nb.swap(2, 3);
        }
        cells.push(w);
        cell_neighbors.push(nb);
    }
    let nc = cells.len();

    // 2. Neighbours, remapped; infinite and dead tets map to NONE.
    for nb in cell_neighbors.iter_mut() {
        *nb = nb.map(|u| map[u as usize]);
    }
    drop(map);
    drop(k);
    // Symmetry of the adjacency is checked by `number_faces` (every face's back link exists and
    // every cell slot gets a face), without a separate pass over all neighbours.

    // 3. Cells per vertex (counting sort; cells visited in increasing id order).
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
    drop(fill);

    // 4. Faces and edges, enumerated per lowest vertex a in increasing order, then by the
    //    remaining vertices: this is the sorted-tuple order, obtained with small per-vertex
    //    sorts instead of one large one. Faces come straight from the cells (each from its
    //    lower cell), edges from the cells around each vertex.
    let (faces, face_cells, cell_faces) = number_faces(n, &cells, &cell_neighbors, keyed)?;
    // 5. Edges with their rings, per lowest vertex: the ring walks read the cells around a,
    //    just read to enumerate its edges and so still in cache.
    let mut edges: Vec<[u32; 2]> = Vec::with_capacity(nc + n as usize);
    let mut cell_edges = vec![[NONE; 6]; nc];
    let mut edge_ring_offsets = Vec::with_capacity(nc + n as usize + 1);
    let mut edge_ring = Vec::with_capacity(6 * nc);
    let mut edge_on_hull = Vec::with_capacity(nc + n as usize);
    let mut back: Vec<u32> = Vec::new();
    edge_ring_offsets.push(0u32);
    // Unique edge partners b > a of the current vertex, with their first (lowest) cell and
    // cell count; `cells_of[b]` counts b's cells around a while vertex `a` is processed (valid
    // where `stamp[b]` = a).
    let mut ebuf: Vec<(u32, u32, u32)> = Vec::new();
    let mut stamp = vec![NONE; n as usize];
    let mut cells_of = vec![0u32; n as usize];
    for a in 0..n {
        ebuf.clear();
        let lo = vertex_cell_offsets[a as usize] as usize;
        let hi = vertex_cell_offsets[a as usize + 1] as usize;
        // Whether b > a is a coin flip; a new partner (about one visit in fourteen) is not, so
        // only that is a branch, and the cell count per partner is added as 0 or 1.
        for (i, &c) in vertex_cell_list[lo..hi].iter().enumerate() {
            // Scattered cells: their vertices are read here, their neighbours and edge slots
            // by the ring walks below.
            if let Some(&d) = vertex_cell_list.get(lo + i + PREFETCH_AHEAD) {
                super::prefetch(cells.get(d as usize));
                super::prefetch(cell_neighbors.get(d as usize));
                super::prefetch(cell_edges.get(d as usize));
            }
            let w = cells[c as usize];
            for &b in &w {
                let above = b > a;
                if above & (stamp[b as usize] != a) {
                    stamp[b as usize] = a;
                    cells_of[b as usize] = 0;
                    ebuf.push((b, c, 0));
                }
                cells_of[b as usize] += u32::from(above);
            }
        }
        for e in ebuf.iter_mut() {
            e.2 = cells_of[e.0 as usize];
        }
        insertion_sort_by_key(&mut ebuf, |e| u64::from(e.0));
        for &(b, start, count) in &ebuf {
            let ei = edges.len() as u32;
            edges.push([a, b]);
            let ring = Ring {
                cells: &cells,
                nbs: &cell_neighbors,
                edge: (a, b),
                id: ei,
            };
            let closed = ring.walk(
                start,
                count as usize,
                &mut edge_ring,
                &mut back,
                &mut cell_edges,
            )?;
            edge_on_hull.push(!closed);
            edge_ring_offsets.push(edge_ring.len() as u32);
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

/// Faces in sorted-triple order, their cells `[lower, higher]` and the face id of every cell
/// slot. Each face is listed once, by its lower cell (or its only cell on the hull); a counting
/// sort on the lowest vertex then a short insertion sort per vertex on the other two gives the
/// sorted order in linear time.
#[allow(clippy::type_complexity)]
fn number_faces(
    n: u32,
    cells: &[[u32; 4]],
    nbs: &[[u32; 4]],
    mut keyed: Vec<(u64, u32, u32)>,
) -> Result<(Vec<[u32; 3]>, Vec<[u32; 2]>, Vec<[u32; 4]>), DelaunayError> {
    // Stored cells are sorted but for a possible swap of the last two slots, so the face
    // opposite slot j has lowest vertex w[1] (j = 0) or w[0], and its other two vertices are
    // (min, max) of the remaining pair.
    // NONE (a hull face) is above every cell id.
    let owner = |c: usize, j: usize| nbs[c][j] as usize > c;
    let lowest = |w: &[u32; 4], j: usize| if j == 0 { w[1] } else { w[0] };
    let mut start = vec![0u32; n as usize + 1];
    // Ownership is a coin flip per slot, so both loops count and place without branching on
    // it: a non-owner slot adds 0 and parks its entry in a spare last element.
    for (c, w) in cells.iter().enumerate() {
        for j in 0..4 {
            start[lowest(w, j) as usize + 1] += u32::from(owner(c, j));
        }
    }
    for i in 0..n as usize {
        start[i + 1] += start[i];
    }
    let nf = start[n as usize] as usize;
    let mut fill = start.clone();
    keyed.clear();
    keyed.resize(nf + 1, (0, 0, 0));
    for (c, w) in cells.iter().enumerate() {
        for j in 0..4 {
            let own = owner(c, j);
            let (b, d) = match j {
                0 | 1 => (w[2].min(w[3]), w[2].max(w[3])),
                2 => (w[1], w[3]),
                _ => (w[1], w[2]),
            };
            let slot = &mut fill[lowest(w, j) as usize];
            let dst = if own { *slot as usize } else { nf };
            keyed[dst] = ((u64::from(b) << 32) | u64::from(d), c as u32, j as u32);
            *slot += u32::from(own);
        }
    }
    drop(fill);
    let mut faces = Vec::with_capacity(nf);
    let mut face_cells = Vec::with_capacity(nf);
    let mut cell_faces = vec![[NONE; 4]; cells.len()];
    for a in 0..n as usize {
        let bucket = &mut keyed[start[a] as usize..start[a + 1] as usize];
        insertion_sort_by_key(bucket, |e| e.0);
        for &(key, c, j) in bucket.iter() {
            let f = faces.len() as u32;
            let u = nbs[c as usize][j as usize];
            faces.push([a as u32, (key >> 32) as u32, key as u32]);
            face_cells.push([c, u]);
            cell_faces[c as usize][j as usize] = f;
            if u != NONE {
                let back = nbs[u as usize]
                    .iter()
                    .position(|&x| x == c)
                    .ok_or_else(|| DelaunayError::Internal("face without back link".into()))?;
                cell_faces[u as usize][back] = f;
            }
        }
    }
    // Every slot got a face: each owner slot (higher or no neighbour) by its own entry, each
    // other slot (c, j), with u = nbs[c][j] < c, as the back link of u's face towards c, which
    // exists only if nbs[u] holds c. With the back-link search above, that is the symmetry of
    // the adjacency.
    if let Some(c) = cell_faces.iter().position(|cf| cf.contains(&NONE)) {
        return Err(DelaunayError::Internal(format!(
            "adjacency not symmetric around cell {c}"
        )));
    }
    Ok((faces, face_cells, cell_faces))
}

/// Sorts a short slice by a unique integer key. Per-vertex lists hold a few dozen entries at
/// most: up to [`RANK_SORT_MAX`] each element's final place is its rank (the number of smaller
/// keys), counted without branches; a comparison sort on shuffled ids mispredicts about one
/// branch per element. Longer lists (rare) take an insertion sort.
fn small_sort_by_key<T: Copy>(v: &mut [T], key: impl Fn(&T) -> u128) {
    let n = v.len();
    if n < 2 {
        return;
    }
    if n > RANK_SORT_MAX {
        insertion_sort_by_key(v, key);
        return;
    }
    let mut keys = [0u128; RANK_SORT_MAX];
    let mut tmp = [v[0]; RANK_SORT_MAX];
    for i in 0..n {
        keys[i] = key(&v[i]);
        tmp[i] = v[i];
    }
    for i in 0..n {
        let ki = keys[i];
        let rank: usize = keys[..n].iter().map(|&kj| usize::from(kj < ki)).sum();
        v[rank] = tmp[i];
    }
}

/// Insertion sort of a short slice by a unique integer key.
fn insertion_sort_by_key<T: Copy, K: Ord>(v: &mut [T], key: impl Fn(&T) -> K) {
    for i in 1..v.len() {
        let x = v[i];
        let kx = key(&x);
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > kx {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// Longest list sorted by rank in [`small_sort_by_key`].
const RANK_SORT_MAX: usize = 48;

/// The ring of cells around one edge.
struct Ring<'a> {
    cells: &'a [[u32; 4]],
    nbs: &'a [[u32; 4]],
    edge: (u32, u32),
    /// The edge's id, written into `cell_edges` of every cell around it.
    id: u32,
}

impl Ring<'_> {
    /// Appends the ring to `ring` in rotation order: walk forward from `start` (the edge's
    /// lowest cell); if the walk leaves the hull, the edge is on the hull and the chain is
    /// completed by walking backward. Each cell around the edge is visited once, and the walk
    /// knows the edge's local slots there, so it also fills `cell_edges`. Returns whether the
    /// ring is closed; an error if it does not hold `count` cells.
    fn walk(
        &self,
        start: u32,
        count: usize,
        ring: &mut Vec<u32>,
        back: &mut Vec<u32>,
        cell_edges: &mut [[u32; 6]],
    ) -> Result<bool, DelaunayError> {
        let (a, b) = self.edge;
        let base = ring.len();
        let mut c = start;
        let mut closed = false;
        loop {
            ring.push(c);
            let (nx, le) = step(self.cells, self.nbs, c, a, b, true);
            cell_edges[c as usize][le as usize] = self.id;
            if nx == start {
                closed = true;
                break;
            }
            if nx == NONE || ring.len() - base > count {
                break;
            }
            c = nx;
        }
        if !closed {
            back.clear();
            let mut c = step(self.cells, self.nbs, start, a, b, false).0;
            while c != NONE && back.len() <= count {
                back.push(c);
                let (nx, le) = step(self.cells, self.nbs, c, a, b, false);
                cell_edges[c as usize][le as usize] = self.id;
                c = nx;
            }
            let fwd: Vec<u32> = ring.drain(base..).collect();
            ring.extend(back.iter().rev());
            ring.extend(fwd);
        }
        let len = ring.len() - base;
        if len != count {
            return Err(DelaunayError::Internal(format!(
                "edge {:?}: ring has {len} cells, {count} expected",
                [a, b]
            )));
        }
        Ok(closed)
    }
}

/// Next (`forward`) or previous cell around edge (a, b) from cell `c`.
///
/// With the other two vertices x, y named so that (a, b, x, y) is an even permutation of the
/// positive stored tuple, `orient3d(a, b, x, y) > 0`, i.e. (b−a)·(x⊥ × y⊥) < 0: turning from y to
/// x is right-handed about a → b. Forward therefore crosses the face (a, b, x), opposite y.
///
/// Also returns the local edge index of (a, b) in cell `c` (`LOCAL_EDGES` order).
fn step(cells: &[[u32; 4]], nbs: &[[u32; 4]], c: u32, a: u32, b: u32, forward: bool) -> (u32, u8) {
    let w = cells[c as usize];
    let (ia, ib) = (slot_of(&w, a), slot_of(&w, b));
    let (ix, iy) = RING_SLOTS[ia][ib];
    let next = if forward {
        nbs[c as usize][iy as usize]
    } else {
        nbs[c as usize][ix as usize]
    };
    (next, EDGE_OF_SLOTS[ia][ib])
}

/// `RING_SLOTS[ia][ib] = (ix, iy)`: the other two slots ordered so that (ia, ib, ix, iy) is an
/// even permutation (the parity depends only on ia and ib, so it is tabulated once). Also the
/// kernel's orientation rule for the faces of a new tet.
pub(super) const RING_SLOTS: [[(u8, u8); 4]; 4] = ring_slots();

const fn ring_slots() -> [[(u8, u8); 4]; 4] {
    let mut t = [[(0u8, 0u8); 4]; 4];
    let mut ia = 0;
    while ia < 4 {
        let mut ib = 0;
        while ib < 4 {
            if ia != ib {
                let mut rest = [0usize; 2];
                let mut m = 0;
                let mut s = 0;
                while s < 4 {
                    if s != ia && s != ib {
                        rest[m] = s;
                        m += 1;
                    }
                    s += 1;
                }
                let p = [ia, ib, rest[0], rest[1]];
                let mut odd = false;
                let mut i = 0;
                while i < 4 {
                    let mut j = i + 1;
                    while j < 4 {
                        if p[i] > p[j] {
                            odd = !odd;
                        }
                        j += 1;
                    }
                    i += 1;
                }
                t[ia][ib] = if odd {
                    (rest[1] as u8, rest[0] as u8)
                } else {
                    (rest[0] as u8, rest[1] as u8)
                };
            }
            ib += 1;
        }
        ia += 1;
    }
    t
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths of the small sort (by rank up to `RANK_SORT_MAX`, insertion beyond) sort by
    /// key, carrying the payload along.
    #[test]
    fn small_sort_sorts_short_and_long_lists() {
        for n in [0usize, 1, 2, 5, RANK_SORT_MAX, RANK_SORT_MAX + 1, 200] {
            // Distinct keys in a scrambled order: k ↦ 37 k mod p, p prime > n.
            let p = 211u64;
            let mut v: Vec<(u64, u32)> = (0..n as u64).map(|k| ((37 * k) % p, k as u32)).collect();
            let mut want = v.clone();
            want.sort_unstable();
            small_sort_by_key(&mut v, |e| u128::from(e.0));
            assert_eq!(v, want, "n = {n}");
        }
    }

    #[test]
    fn sort4_parity_is_the_permutation_parity() {
        let perms = [
            [0, 1, 2, 3],
            [1, 0, 2, 3],
            [3, 2, 1, 0],
            [1, 2, 3, 0],
            [2, 0, 3, 1],
        ];
        for p in perms {
            let mut v = p.map(|x| 10 * x + 7);
            let mut nb = p;
            let odd = sort4_parity_with(&mut v, &mut nb);
            assert_eq!(v, [7, 17, 27, 37]);
            assert_eq!(nb, [0, 1, 2, 3]);
            // Parity by counting inversions.
            let inv = (0..4)
                .flat_map(|i| (i + 1..4).map(move |j| (i, j)))
                .filter(|&(i, j)| p[i] > p[j])
                .count();
            assert_eq!(odd, inv % 2 == 1, "{p:?}");
        }
    }
}
