//! The passes of [`PoreNetwork::refresh`](super::PoreNetwork::refresh): edges, faces, cells,
//! local Delaunay check. `rad(v)` is the radius of grain v. Each pass visits either every
//! element ([`Every`], the full refresh) or the members of a bit set (the liquid region,
//! [`super::region`]); an element's values do not depend on which others are visited.

use super::lanes::{
    self, CellFinish, CellIn, CellOut, FaceIn, FaceOut, FaceUnequal, PokeQueue, SphereQueue, CH,
};
use super::{
    formulas, CellArrays, EdgeArrays, FaceArrays, Point3, RefreshReport, CELL_CLAMPED,
    CELL_INVERTED, CELL_OVERLAP, CELL_POKE_THROUGH, FACE_NON_DELAUNAY, FACE_POKE_THROUGH,
};
use crate::geometry::delaunay::{predicates, prefetch, Triangulation, NONE};
use crate::math::{fdlibm_atan2, Vec3};

/// How many cells ahead the cell pass prefetches the lengths and areas it gathers (measured
/// on an AMD EPYC VM: 0.90–0.93 of the refresh time, paired medians of 400 interleaved
/// refreshes with and without).
const PREFETCH_AHEAD: usize = 16;

/// The elements a pass visits, in increasing id order. The chunked passes take them `CH` at a
/// time: [`Ids::next_chunk`] says how many and [`Ids::id`] which (for [`Every`], `base + j`
/// with no index array, so the full refresh compiles as it did before the region existed).
pub(super) trait Ids: Copy {
    type Iter: Iterator<Item = usize>;
    fn iter(self) -> Self::Iter;

    /// Takes the next (up to) `CH` ids of `it`: returns `(base, m)` and fills what
    /// [`Ids::id`] reads.
    #[inline(always)]
    fn next_chunk(it: &mut Self::Iter, idx: &mut [usize; CH]) -> (usize, usize) {
        let mut m = 0;
        while m < CH {
            let Some(i) = it.next() else { break };
            idx[m] = i;
            m += 1;
        }
        (0, m)
    }

    /// Id `j` of the chunk taken last.
    #[inline(always)]
    fn id(idx: &[usize; CH], _base: usize, j: usize) -> usize {
        idx[j]
    }

    /// Whether a chunk's ids are `base..base + m`, so its outputs are one contiguous run.
    const CONTIGUOUS: bool = false;
}

/// Every element `0..n`.
#[derive(Clone, Copy)]
pub(super) struct Every(pub usize);

impl Ids for Every {
    type Iter = std::ops::Range<usize>;
    const CONTIGUOUS: bool = true;
    #[inline(always)]
    fn iter(self) -> Self::Iter {
        0..self.0
    }

    #[inline(always)]
    fn next_chunk(it: &mut Self::Iter, _idx: &mut [usize; CH]) -> (usize, usize) {
        let base = it.start;
        let m = (it.end - base).min(CH);
        it.start += m;
        (base, m)
    }

    #[inline(always)]
    fn id(_idx: &[usize; CH], base: usize, j: usize) -> usize {
        base + j
    }
}

/// Copies a chunk's lane results to its run of outputs (`dst.len()` ≤ `CH`); whole chunks by a
/// fixed-size copy the compiler inlines, not a `memcpy` call per array.
#[inline(always)]
fn put<T: Copy>(dst: &mut [T], src: &[T; CH]) {
    match <&mut [T; CH]>::try_from(&mut *dst) {
        Ok(d) => *d = *src,
        Err(_) => dst.copy_from_slice(&src[..dst.len()]),
    }
}

#[inline(always)]
pub(super) fn refresh_edges<P: Point3>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    e: &mut EdgeArrays,
    ids: impl Ids,
) {
    let ne = t.edges.len();
    let (edges, length, gap) = (&t.edges[..ne], &mut e.length[..ne], &mut e.gap[..ne]);
    for i in ids.iter() {
        let [a, b] = edges[i];
        let d = (pos[b as usize].vec3() - pos[a as usize].vec3()).norm();
        length[i] = d;
        gap[i] = d - rad(a) - rad(b);
    }
}

/// Face pass; returns the number of poke-through faces. With `lane_finish = Some(r)` (one
/// radius r for every grain, AVX2 build) and contiguous ids (the full refresh), a chunk is finished
/// lane-wise ([`lanes::face_finish_lanes`]) and stored as one run, and the poke-through
/// candidates take the exact test in lanes ([`lanes::face_poke_lanes`]). With `unequal` (the
/// radii differ), the two face angles and the Apollonius root of every face run in lanes
/// ([`lanes::face_unequal_lanes`]) and each face is finished from them
/// ([`formulas::face_finish_unequal`]). Same bits either way.
#[inline(always)]
pub(super) fn refresh_faces<P: Point3, I: Ids>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    f: &mut FaceArrays,
    ids: I,
    lane_finish: Option<f64>,
    unequal: bool,
) -> u32 {
    let nf = t.faces.len();
    let faces = &t.faces[..nf];
    let (area, void_area) = (&mut f.area[..nf], &mut f.void_area[..nf]);
    let (throat, flags) = (&mut f.throat_radius[..nf], &mut f.flags[..nf]);
    let gather = |tri: [u32; 3]| tri.map(|v| pos[v as usize].vec3());
    let (mut lin, mut lout) = (FaceIn::new(), FaceOut::new());
    let mut fu = FaceUnequal::new();
    let mut pq = PokeQueue::new();
    let mut poke = 0;
    let (mut it, mut idx) = (ids.iter(), [0usize; CH]);
    loop {
        let (base, m) = I::next_chunk(&mut it, &mut idx);
        if m == 0 {
            break;
        }
        for j in 0..m {
            for (v, &g) in faces[I::id(&idx, base, j)].iter().enumerate() {
                let q = pos[g as usize].vec3();
                lin.p[v][0][j] = q.x;
                lin.p[v][1][j] = q.y;
                lin.p[v][2][j] = q.z;
                if unequal {
                    fu.r[v][j] = rad(g);
                }
            }
        }
        lanes::face_lanes(&lin, &mut lout);
        if unequal {
            lanes::face_unequal_lanes(&lin, &lout, &mut fu);
        }
        if let (true, Some(r0)) = (I::CONTIGUOUS, lane_finish) {
            lanes::face_finish_lanes(&mut lout, r0);
            let out = base..base + m;
            put(&mut area[out.clone()], &lout.area);
            put(&mut void_area[out.clone()], &lout.void_area);
            put(&mut throat[out.clone()], &lout.throat);
            let fl = &mut flags[out];
            put(fl, &lout.flags);
            // Candidates are rare (≈ 2 000 of 61 000 faces on the CD packing, all in the wall
            // layers): queued and tested together in lanes, from the chunk's gathered
            // positions (paired medians 0.986–0.991 of the AVX2 refresh against one
            // `face_poke_exact` call per face with candidates).
            for j in 0..m {
                if lout.mask[j] != 0 {
                    pq.push_slots(j, lout.mask[j]);
                }
            }
            if pq.len > 0 {
                lanes::face_poke_lanes(&lin, &mut pq, r0);
            }
            for k in 0..pq.len {
                let j = pq.cell(k);
                let was = fl[j];
                let now = was | if pq.hit[k] { FACE_POKE_THROUGH } else { 0 };
                fl[j] = now;
                poke += u32::from(now != was);
            }
            pq.len = 0;
            continue;
        }
        for j in 0..m {
            let i = I::id(&idx, base, j);
            let tri = faces[i];
            let r = tri.map(&rad);
            let h = if r[0] == r[1] && r[1] == r[2] {
                formulas::face_finish_equal(|| gather(tri), r[0], &lout.base(j), lout.rcc[j])
            } else if unequal {
                formulas::face_finish_unequal(
                    || gather(tri),
                    r,
                    &lout.base(j),
                    [fu.a[0][j], fu.a[1][j]],
                    (fu.rho[j], fu.ok[j]),
                )
            } else {
                // Unequal radii without their lanes: not reached from `refresh_radii`, which
                // sets `unequal` whenever radii differ; kept so the pass is right for any call.
                formulas::face_hot(gather(tri), r)
            };
            (area[i], void_area[i], throat[i], flags[i]) =
                (h.area, h.void_area, h.throat_radius, h.flags);
            poke += u32::from(h.flags & FACE_POKE_THROUGH != 0);
        }
    }
    poke
}

/// Cell pass: the pieces of [`formulas::cell_hot_with`] (same operations, same bits), chunk by
/// chunk: gather a chunk into lane arrays, run its arithmetic lane-wise (SIMD) in
/// [`lanes::cell_lanes`], including the one `atan2` of an equal-radii cell, then set flags, store
/// and count per cell; then the chunk's poke-through candidates in lanes
/// ([`lanes::poke_lanes`]). The rare exact sign of a near-flat cell and the library `atan2`
/// outside the lane domain run out of line. With `lane_finish` and contiguous ids, as in
/// [`refresh_faces`], the per-cell finish runs lane-wise ([`lanes::cell_finish_lanes`]) and
/// only the cells it cannot decide (`redo`: near-flat, or `atan2` outside the lane domain)
/// take the scalar finish (measured on the EPYC VM: 12 % fewer instructions for the two
/// finishes together, 0.96–0.97 of the AVX2 refresh time in paired medians, and 1–2 % slower
/// in the baseline build, which therefore keeps the scalar finish). With `unequal`, the four
/// per-vertex solid angles of each cell run in lanes ([`lanes::half_angle_lanes`]) for the
/// scalar finish.
// The inputs are the pass's own (read-only tables, outputs, report, visited ids): bundling
// them into a struct would only move the list elsewhere.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn refresh_cells<P: Point3, I: Ids>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    e: &EdgeArrays,
    f: &FaceArrays,
    c: &mut CellArrays,
    rep: &mut RefreshReport,
    ids: I,
    lane_finish: Option<f64>,
    unequal: bool,
) {
    let nc = t.cells.len();
    let (cells, cell_edges, cell_faces) =
        (&t.cells[..nc], &t.cell_edges[..nc], &t.cell_faces[..nc]);
    let (volume, grain_volume) = (&mut c.volume[..nc], &mut c.grain_volume[..nc]);
    let (pore_volume, flags_out) = (&mut c.pore_volume[..nc], &mut c.flags[..nc]);
    let (centre, circumradius) = (&mut c.circumcentre[..nc], &mut c.circumradius[..nc]);
    let pore_radius = &mut c.pore_radius[..nc];
    let gather = |w: [u32; 4]| w.map(|v| pos[v as usize].vec3());
    let (mut lin, mut lout) = (CellIn::new(), CellOut::new());
    let mut poke = PokeQueue::new();
    let mut fin = CellFinish::new();
    let mut half = [[0.0f64; CH]; 4];
    let (mut it, mut idx) = (ids.iter(), [0usize; CH]);
    loop {
        let (base, m) = I::next_chunk(&mut it, &mut idx);
        if m == 0 {
            break;
        }
        for j in 0..m {
            let i = I::id(&idx, base, j);
            for (v, &g) in cells[i].iter().enumerate() {
                let q = pos[g as usize].vec3();
                lin.p[v][0][j] = q.x;
                lin.p[v][1][j] = q.y;
                lin.p[v][2][j] = q.z;
            }
            // The lengths and areas a cell reads are scattered over the edge and face
            // arrays (ids follow vertex tuples, not space): fetch them half a chunk ahead.
            if let Some(ahead) = cell_edges.get(i + PREFETCH_AHEAD) {
                for &ei in ahead {
                    prefetch(e.length.get(ei as usize));
                }
            }
            if let Some(ahead) = cell_faces.get(i + PREFETCH_AHEAD) {
                for &fi in ahead {
                    prefetch(f.area.get(fi as usize));
                }
            }
            for (k, &ei) in cell_edges[i].iter().enumerate() {
                lin.l[k][j] = e.length[ei as usize];
            }
            for (k, &fi) in cell_faces[i].iter().enumerate() {
                lin.area[k][j] = f.area[fi as usize];
            }
        }
        lanes::cell_lanes(&lin, &mut lout);
        if unequal {
            lanes::half_angle_lanes(&lin, &lout, &mut half);
        }
        let lane_radius = match lane_finish {
            Some(r0) if I::CONTIGUOUS => {
                lanes::cell_finish_lanes(&lin, &lout, r0, &mut fin);
                let out = base..base + m;
                put(&mut circumradius[out.clone()], &lout.circumradius);
                put(&mut pore_radius[out.clone()], &fin.pore_radius);
                put(&mut volume[out.clone()], &fin.volume);
                put(&mut grain_volume[out.clone()], &fin.grain_volume);
                put(&mut pore_volume[out.clone()], &fin.pore_volume);
                put(&mut flags_out[out], &fin.flags);
                Some(r0)
            }
            _ => None,
        };
        for j in 0..m {
            let i = I::id(&idx, base, j);
            if let Some(r0) = lane_radius {
                centre[i] = [lout.centre[0][j], lout.centre[1][j], lout.centre[2][j]];
                if !fin.redo[j] {
                    let fl = fin.flags[j];
                    poke.push(j, fin.mask[j], [r0; 4]);
                    rep.inverted_cells += u32::from(fl & CELL_INVERTED != 0);
                    rep.clamped_cells += u32::from(fl & CELL_CLAMPED != 0);
                    rep.overlap_cells += u32::from(fl & CELL_OVERLAP != 0);
                    continue;
                }
            }
            let w = cells[i];
            // Stored cells are positive in robust's sense, i.e. det < 0 in the right-handed one.
            let v6 = -lout.det[j];
            let cr = lout.circumradius[j];
            centre[i] = [lout.centre[0][j], lout.centre[1][j], lout.centre[2][j]];
            circumradius[i] = cr;
            let r = w.map(&rad);
            pore_radius[i] = cr - formulas::max_radius(r);
            let l = [0, 1, 2, 3, 4, 5].map(|k| lin.l[k][j]);
            let lmax = lout.lmax[j];
            let n = v6.abs();
            let equal = r[0] == r[1] && r[1] == r[2] && r[2] == r[3];
            let mut fl = formulas::inverted_flag(v6, lmax, || gather(w))
                | formulas::overlap_flag(l, r, equal);
            let face2 = [0, 1, 2, 3].map(|k| lout.face2[k][j]);
            // Candidates are tested below, for the whole chunk at once.
            poke.push(j, formulas::poke_candidates(n, r, face2), r);
            let gv = if equal {
                let arg = fdlibm_atan2::or_library(lout.arg[j], lout.im[j], lout.re[j]);
                formulas::equal_sector_volume_from_arg(arg, r[0])
            } else if unequal {
                formulas::unequal_sector_volume_from_halves(lanes::lane4(&half, j), l, n, r)
            } else {
                // As in the face pass: not reached from `refresh_radii`.
                formulas::unequal_sector_volume(l, n, r)
            };
            let (v, pv, clamped) = formulas::cell_volumes(n, gv);
            fl |= clamped;
            (volume[i], grain_volume[i], pore_volume[i], flags_out[i]) = (v, gv, pv, fl);
            rep.inverted_cells += u32::from(fl & CELL_INVERTED != 0);
            rep.clamped_cells += u32::from(fl & CELL_CLAMPED != 0);
            rep.overlap_cells += u32::from(fl & CELL_OVERLAP != 0);
        }
        // Same decision as `formulas::poke_exact` (any candidate vertex closer than its
        // radius to its opposite triangle), one lane per candidate.
        lanes::poke_lanes(&lin, &mut poke);
        for k in 0..poke.len {
            let i = I::id(&idx, base, poke.cell(k));
            let was = flags_out[i];
            let now = was | if poke.hit[k] { CELL_POKE_THROUGH } else { 0 };
            flags_out[i] = now;
            rep.poke_through_cells += u32::from(now != was);
        }
        poke.len = 0;
    }
}

/// Interior faces whose far vertex lies strictly inside the circumsphere of the face's lower
/// cell: counted, and flagged `FACE_NON_DELAUNAY` in `face_flags` (whose other bits the face
/// pass has just set).
#[inline(always)]
pub(super) fn count_non_delaunay<P: Point3>(
    t: &Triangulation,
    face_far: &[u32],
    pos: &[P],
    c: &CellArrays,
    face_flags: &mut [u8],
    ids: impl Ids,
) -> u32 {
    let face_flags = &mut face_flags[..face_far.len()];
    let face_cells = &t.face_cells[..face_far.len()];
    let mut count = 0;
    // All cell arrays re-sliced to one length, so one bounds check on c0 covers every read.
    let nc = c.volume.len();
    let (centre, radius) = (&c.circumcentre[..nc], &c.circumradius[..nc]);
    let (flags, volume) = (&c.flags[..nc], &c.volume[..nc]);
    let mut queue = SphereQueue::new();
    for f in ids.iter() {
        // The lower cell of a face is scattered over the cell arrays: its circumsphere,
        // volume and flags are fetched for the face 16 ahead (0.92–0.94 of the refresh time
        // in paired medians on the EPYC VM; the minima, in quiet moments, do not change).
        if let Some(&[a, _]) = face_cells.get(f + PREFETCH_AHEAD) {
            let a = a as usize;
            prefetch(centre.get(a));
            prefetch(radius.get(a));
            prefetch(volume.get(a));
            prefetch(flags.get(a));
        }
        let (far, fc) = (face_far[f], face_cells[f]);
        if far == NONE {
            continue;
        }
        // Float filter on the stored circumsphere. The computed circumcentre's relative error
        // grows like ε·R³/V; with V ≥ 1e-9·R³ it stays far below the 1e-6 margin, so the
        // float answer is certain outside that margin. Near ties, inverted and sliver cells
        // go to the exact predicate: queued for the lanes, inverted ones (which need their
        // orientation too) one by one.
        let c0 = fc[0] as usize;
        let cc = Vec3::from(centre[c0]);
        let rc = radius[c0];
        let r2 = rc * rc;
        let fp = pos[far as usize].vec3();
        let d2 = (fp - cc).norm_squared();
        let inverted = flags[c0] & CELL_INVERTED != 0;
        let well_shaped = !inverted && r2.is_finite() && volume[c0] > 1e-9 * r2 * rc;
        if well_shaped && (d2 - r2).abs() > 1e-6 * r2 {
            // A branch: violations are rare (a few % of faces), so it is well predicted and
            // the flag store is skipped for most faces.
            if d2 < r2 {
                count += 1;
                face_flags[f] |= FACE_NON_DELAUNAY;
            }
        } else if inverted {
            let v = exact_inverted_violation(t, pos, c0, far);
            count += u32::from(v);
            face_flags[f] |= u8::from(v) * FACE_NON_DELAUNAY;
        } else {
            queue.push(f as u32, t.cells[c0].map(|v| pos[v as usize].vec3()), fp);
            if queue.len == CH {
                count += resolve(&mut queue, face_flags);
            }
        }
    }
    count + resolve(&mut queue, face_flags)
}

/// Decides the queued tests, then empties the queue: a cell that is not inverted is positive
/// in robust's sense ([`formulas::inverted_flag`] is exact), so its far vertex violates
/// exactly when the insphere determinant is positive; the float stage's sign where it is
/// certified, the adaptive predicate's elsewhere (the sign of
/// [`predicates::insphere_filtered`] either way).
#[inline(always)]
fn resolve(q: &mut SphereQueue, face_flags: &mut [u8]) -> u32 {
    lanes::sphere_lanes(q);
    let mut count = 0;
    for k in 0..q.len {
        let s = if q.certified[k] {
            q.det[k]
        } else {
            exact_insphere(q, k)
        };
        let v = s > 0.0;
        count += u32::from(v);
        face_flags[q.face[k] as usize] |= u8::from(v) * FACE_NON_DELAUNAY;
    }
    q.len = 0;
    count
}

/// The adaptive insphere of queued lane `k` (near-cospherical points).
#[cold]
#[inline(never)]
fn exact_insphere(q: &SphereQueue, k: usize) -> f64 {
    let p = |s: usize| predicates::c3(q.point(s, k));
    robust::insphere(p(0), p(1), p(2), p(3), p(4))
}

/// Exact local Delaunay test of the inverted cell `c` against vertex `far`: orient3d tells a
/// flat cell (never violated) from a negative one, whose far vertex violates when the
/// insphere determinant is negative.
#[cold]
#[inline(never)]
fn exact_inverted_violation<P: Point3>(t: &Triangulation, pos: &[P], c: usize, far: u32) -> bool {
    let q = |i: u32| {
        let v = pos[i as usize].vec3();
        [v.x, v.y, v.z]
    };
    let w = t.cells[c];
    let p = [q(w[0]), q(w[1]), q(w[2]), q(w[3])];
    let o = predicates::orient3d_inline(p[0], p[1], p[2], p[3]);
    let s = predicates::insphere_filtered(p[0], p[1], p[2], p[3], q(far));
    o < 0.0 && s < 0.0
}
