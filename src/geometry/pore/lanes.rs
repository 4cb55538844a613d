//! Structure-of-arrays chunks for the cell and face passes of the refresh, and queues that run
//! a chunk's exact tests (poke-through distance, insphere float stage) together.
//!
//! Why: the arithmetic, ≈ 250 scalar floating-point operations and one `atan2` per cell, was the
//! largest part of the cell pass. Gathering a chunk of cells into lane arrays first lets the
//! compiler run it for several cells per SIMD instruction (2 lanes in the baseline x86-64 build,
//! 4 in the AVX2 build, 8 in the AVX-512 build; measured: 2.29 → 2.00 ms per refresh of 29 856
//! cells with AVX2, about the same without, and 33.5 → 23.1 M instructions; the AVX-512 build
//! then takes 0.85–0.88 of the AVX2 build's time on a Zen 4 CPU). The lane loop calls the
//! very functions the scalar formulas use ([`formulas::circumcentre`],
//! [`formulas::solid_angle_product`], …) and fdlibm's `atan2` in branch-free form
//! ([`fdlibm_atan2`], bitwise `libm::atan2`); vector lanes round like scalar operations and the
//! compiler does not reassociate floating-point code, so every result keeps its bits
//! (`tests/network_digest.rs` guards that).
//!
//! Unequal radii (a polydisperse packing) need four `atan2` per cell (one solid angle per
//! vertex), and two `atan2` and an Apollonius root per face; called one by one they made that
//! refresh five times the equal-radii one. [`half_angle_lanes`] and [`face_unequal_lanes`] run
//! them in lanes too, and the per-element finish stays scalar (2026-12-22, commit ca17c1e, the
//! CD packing with radii drawn from [0.9, 1] R, AVX2 build on an AMD EPYC Zen 3 VM: 13.4 →
//! 5.6 ms per refresh; the baseline build 14.1 → 8.5 ms).

use super::{formulas, CELL_INVERTED};
use crate::geometry::delaunay::predicates;
use crate::math::{fdlibm_atan2, Vec3};

/// Cells per chunk: the cell lane arrays (≈ 9 kB) stay in L1 (the poke queue adds ≈ 14 kB,
/// the sphere queue ≈ 4 kB).
pub(super) const CH: usize = 32;

/// Gathered inputs of a chunk, one lane per cell.
pub(super) struct CellIn {
    /// `p[v][axis][lane]`: vertex positions in stored slot order.
    pub p: [[[f64; CH]; 3]; 4],
    /// Edge lengths in `LOCAL_EDGES` order.
    pub l: [[f64; CH]; 6],
    /// Area of the face opposite each slot.
    pub area: [[f64; CH]; 4],
}

/// Lane results of a chunk.
pub(super) struct CellOut {
    pub centre: [[f64; CH]; 3],
    pub circumradius: [f64; CH],
    /// 6V in the right-handed sense (negative for a stored, positively oriented cell).
    pub det: [f64; CH],
    pub lmax: [f64; CH],
    /// [`formulas::solid_angle_product`] of the cell (used for equal radii).
    pub re: [f64; CH],
    pub im: [f64; CH],
    /// Its argument, Σ Ω_v / 2, by [`fdlibm_atan2::atan2_lane`]: NaN where that needs the
    /// library.
    pub arg: [f64; CH],
    /// (2 × face area)² per slot.
    pub face2: [[f64; CH]; 4],
}

impl CellIn {
    pub fn new() -> Self {
        CellIn {
            p: [[[0.0; CH]; 3]; 4],
            l: [[0.0; CH]; 6],
            area: [[0.0; CH]; 4],
        }
    }
}

impl CellOut {
    pub fn new() -> Self {
        CellOut {
            centre: [[0.0; CH]; 3],
            circumradius: [0.0; CH],
            det: [0.0; CH],
            lmax: [0.0; CH],
            re: [0.0; CH],
            im: [0.0; CH],
            arg: [0.0; CH],
            face2: [[0.0; CH]; 4],
        }
    }
}

/// The arithmetic of every lane of a chunk, branch-free. Lanes past the chunk's fill hold stale
/// inputs; their results are never read.
#[inline(always)]
pub(super) fn cell_lanes(i: &CellIn, o: &mut CellOut) {
    for j in 0..CH {
        let p = [0, 1, 2, 3].map(|v| Vec3::new(i.p[v][0][j], i.p[v][1][j], i.p[v][2][j]));
        let (cc, det) = formulas::circumcentre(p[0], p[1], p[2], p[3]);
        o.circumradius[j] = (cc - p[0]).norm();
        o.centre[0][j] = cc.x;
        o.centre[1][j] = cc.y;
        o.centre[2][j] = cc.z;
        o.det[j] = det;
        let l = [0, 1, 2, 3, 4, 5].map(|k| i.l[k][j]);
        let lmax = formulas::max_length(l);
        o.lmax[j] = lmax;
        // As in the scalar pass: v6 = −det, N = |v6|.
        let (re, im) = formulas::solid_angle_product(l, (-det).abs(), lmax);
        o.re[j] = re;
        o.im[j] = im;
        o.arg[j] = fdlibm_atan2::atan2_lane(im, re);
        for k in 0..4 {
            let a2 = 2.0 * i.area[k][j];
            o.face2[k][j] = a2 * a2;
        }
    }
}

/// Ω_v / 2 at each vertex of every lane of a chunk, for cells with unequal radii
/// ([`formulas::unequal_sector_volume`]: four `atan2` per cell, which called one by one took
/// most of a polydisperse refresh). NaN where the lane `atan2` needs the library
/// ([`formulas::unequal_sector_volume_from_halves`] completes those). Branch-free.
#[inline(always)]
pub(super) fn half_angle_lanes(i: &CellIn, o: &CellOut, half: &mut [[f64; CH]; 4]) {
    for j in 0..CH {
        let l = [0, 1, 2, 3, 4, 5].map(|k| i.l[k][j]);
        // As in the scalar pass: N = |v6| = |−det|.
        let n = (-o.det[j]).abs();
        // A loop, not `array::map`: maps in lane code were not always inlined (this module's
        // notes).
        let dv = formulas::vos_denominators(l);
        for (hv, d) in half.iter_mut().zip(dv) {
            hv[j] = fdlibm_atan2::atan2_lane(n, d);
        }
    }
}

/// Lane `j` of four lane arrays.
#[inline(always)]
pub(super) fn lane4(a: &[[f64; CH]; 4], j: usize) -> [f64; 4] {
    [a[0][j], a[1][j], a[2][j], a[3][j]]
}

/// Lane results of a face chunk with unequal radii ([`face_unequal_lanes`]).
pub(super) struct FaceUnequal {
    /// Radii of the three vertices, gathered by the caller.
    pub r: [[f64; CH]; 3],
    /// The face's angles at its vertices 0 and 1 (NaN: the library decides).
    pub a: [[f64; CH]; 2],
    /// [`formulas::apollonius_root`]: the root and whether it is the throat radius.
    pub rho: [f64; CH],
    pub ok: [bool; CH],
}

impl FaceUnequal {
    pub fn new() -> Self {
        FaceUnequal {
            r: [[0.0; CH]; 3],
            a: [[0.0; CH]; 2],
            rho: [0.0; CH],
            ok: [false; CH],
        }
    }
}

/// The transcendental and root-finding part of [`formulas::face_hot`] for unequal radii (two
/// `atan2` and the Apollonius root per face), for every lane of a chunk; the caller finishes
/// each face with [`formulas::face_finish_unequal`]. Branch-free.
#[inline(always)]
pub(super) fn face_unequal_lanes(i: &FaceIn, o: &FaceOut, u: &mut FaceUnequal) {
    for j in 0..CH {
        let p = [0, 1, 2].map(|v| Vec3::new(i.p[v][0][j], i.p[v][1][j], i.p[v][2][j]));
        let (x0, x1) = formulas::face_angle_abscissae(p);
        u.a[0][j] = fdlibm_atan2::atan2_lane(o.nn[j], x0);
        u.a[1][j] = fdlibm_atan2::atan2_lane(o.nn[j], x1);
        let (rho, ok) = formulas::apollonius_root(p, [u.r[0][j], u.r[1][j], u.r[2][j]]);
        u.rho[j] = rho;
        u.ok[j] = ok;
    }
}

/// Lane results of the cell finish for one radius ([`cell_finish_lanes`]).
pub(super) struct CellFinish {
    pub pore_radius: [f64; CH],
    pub volume: [f64; CH],
    pub grain_volume: [f64; CH],
    pub pore_volume: [f64; CH],
    /// Flags without `CELL_POKE_THROUGH` (the poke queue decides it).
    pub flags: [u8; CH],
    /// Poke-through candidates ([`formulas::poke_candidates`]).
    pub mask: [u8; CH],
    /// Lanes the scalar finish must redo: a near-flat cell (its orientation needs the exact
    /// predicate) or an `atan2` outside the lane domain (it needs the library).
    pub redo: [bool; CH],
}

impl CellFinish {
    pub fn new() -> Self {
        CellFinish {
            pore_radius: [0.0; CH],
            volume: [0.0; CH],
            grain_volume: [0.0; CH],
            pore_volume: [0.0; CH],
            flags: [0; CH],
            mask: [0; CH],
            redo: [false; CH],
        }
    }
}

/// The scalar cell finish of the refresh's cell pass for cells of one radius `r0`, lane-wise
/// and branch-free: the same operations (so the same bits) wherever `redo` is false.
#[inline(always)]
pub(super) fn cell_finish_lanes(i: &CellIn, o: &CellOut, r0: f64, f: &mut CellFinish) {
    for j in 0..CH {
        let r = [r0; 4];
        let v6 = -o.det[j];
        let n = v6.abs();
        f.pore_radius[j] = o.circumradius[j] - formulas::max_radius(r);
        let lmax = o.lmax[j];
        let l = [0, 1, 2, 3, 4, 5].map(|k| i.l[k][j]);
        let face2 = [0, 1, 2, 3].map(|k| o.face2[k][j]);
        let (near_flat, inverted) = formulas::inverted_float(v6, lmax);
        let arg = o.arg[j];
        let gv = formulas::equal_sector_volume_from_arg(arg, r0);
        let (v, pv, clamped) = formulas::cell_volumes(n, gv);
        f.volume[j] = v;
        f.grain_volume[j] = gv;
        f.pore_volume[j] = pv;
        f.flags[j] =
            (u8::from(inverted) * CELL_INVERTED) | formulas::overlap_flag(l, r, true) | clamped;
        f.mask[j] = formulas::poke_candidates(n, r, face2);
        f.redo[j] = near_flat | arg.is_nan();
    }
}

/// Gathered vertex positions of a chunk of faces, `p[v][axis][lane]`.
pub(super) struct FaceIn {
    pub p: [[[f64; CH]; 3]; 3],
}

/// Lane results of a chunk of faces: the scalars of [`formulas::FaceBase`] and the
/// circumradius (used for equal radii).
pub(super) struct FaceOut {
    pub n2: [f64; CH],
    pub nn: [f64; CH],
    pub lu2: [f64; CH],
    pub lv2: [f64; CH],
    pub lw2: [f64; CH],
    pub rcc: [f64; CH],
    /// [`face_finish_lanes`]' results: area, void area, throat radius, flags without the
    /// poke-through bit, and the poke-through candidate mask.
    pub area: [f64; CH],
    pub void_area: [f64; CH],
    pub throat: [f64; CH],
    pub flags: [u8; CH],
    pub mask: [u8; CH],
}

impl FaceIn {
    pub fn new() -> Self {
        FaceIn {
            p: [[[0.0; CH]; 3]; 3],
        }
    }
}

impl FaceOut {
    pub fn new() -> Self {
        FaceOut {
            n2: [0.0; CH],
            nn: [0.0; CH],
            lu2: [0.0; CH],
            lv2: [0.0; CH],
            lw2: [0.0; CH],
            rcc: [0.0; CH],
            area: [0.0; CH],
            void_area: [0.0; CH],
            throat: [0.0; CH],
            flags: [0; CH],
            mask: [0; CH],
        }
    }

    /// Lane `j` as a [`formulas::FaceBase`].
    #[inline(always)]
    pub fn base(&self, j: usize) -> formulas::FaceBase {
        formulas::FaceBase {
            n2: self.n2[j],
            nn: self.nn[j],
            lu2: self.lu2[j],
            lv2: self.lv2[j],
            lw2: self.lw2[j],
        }
    }
}

/// The arithmetic of every lane of a face chunk, branch-free ([`formulas::FaceBase::new`] and
/// [`formulas::equal_circumradius`], as in `formulas::face_hot`).
#[inline(always)]
pub(super) fn face_lanes(i: &FaceIn, o: &mut FaceOut) {
    for j in 0..CH {
        let p = [0, 1, 2].map(|v| Vec3::new(i.p[v][0][j], i.p[v][1][j], i.p[v][2][j]));
        let b = formulas::FaceBase::new(p);
        o.n2[j] = b.n2;
        o.nn[j] = b.nn;
        o.lu2[j] = b.lu2;
        o.lv2[j] = b.lv2;
        o.lw2[j] = b.lw2;
        o.rcc[j] = formulas::equal_circumradius(&b);
    }
}

/// [`formulas::face_finish_equal`] for every lane of a face chunk with one radius `r`, but the
/// exact poke-through test, which the caller runs where `mask` is nonzero. Branch-free.
#[inline(always)]
pub(super) fn face_finish_lanes(o: &mut FaceOut, r: f64) {
    for j in 0..CH {
        let b = o.base(j);
        let f = formulas::face_finish_parts(&b, [r; 3], formulas::equal_sectors(r), o.rcc[j] - r);
        o.area[j] = f.area;
        o.void_area[j] = f.void_area;
        o.throat[j] = f.throat_radius;
        o.flags[j] = f.flags;
        o.mask[j] = f.mask;
    }
}

/// Queued poke-through tests of a cell chunk: at most one per vertex of each cell.
pub(super) const PQ: usize = 4 * CH;

/// Poke-through candidates of a cell chunk (vertex v of cell j with its height below R_v),
/// tested together: the exact point–triangle distance is branchy (seven regions) and a third
/// of the candidate tests land in each of several regions, so done one by one it was about
/// 14 % of a refresh of a real packing, most of it mispredicted branches. In lanes it is the
/// branch-free form [`formulas::point_triangle_distance_select`], same bits.
pub(super) struct PokeQueue {
    /// Per queued test, the chunk lane of its cell and its vertex slot, packed as
    /// `lane << 2 | slot`; 4 spare entries so a push can store four at once.
    entry: [u8; PQ + 4],
    /// The radii of each chunk lane's four vertices.
    radii: [[f64; 4]; CH],
    pub len: usize,
    /// Gathered positions: `p[0]` the vertex, `p[1..4]` its opposite triangle.
    p: [[[f64; PQ]; 3]; 4],
    /// The vertex's radius.
    r: [f64; PQ],
    /// Whether the distance is below the radius.
    pub hit: [bool; PQ],
}

// An entry holds `lane << 2 | slot` in a u8.
const _: () = assert!(4 * CH <= 256);

impl PokeQueue {
    pub fn new() -> Self {
        PokeQueue {
            entry: [0; PQ + 4],
            radii: [[0.0; 4]; CH],
            len: 0,
            p: [[[0.0; PQ]; 3]; 4],
            r: [0.0; PQ],
            hit: [false; PQ],
        }
    }

    /// Queues the candidate vertices (bits of `mask`) of chunk lane `j` with radii `r`: one
    /// 4-byte store of the compacted entries and one add to `len`, with no branch and no
    /// store per bit (a store per slot with `len` updated between them was ≈ 2 % of the
    /// refresh: paired medians 0.979–0.982 on the EPYC VM).
    #[inline(always)]
    pub fn push(&mut self, j: usize, mask: u8, r: [f64; 4]) {
        self.radii[j] = r;
        self.push_slots(j, mask);
    }

    /// [`PokeQueue::push`] without the radii (the caller's lanes know them).
    #[inline(always)]
    pub fn push_slots(&mut self, j: usize, mask: u8) {
        let m = usize::from(mask & 15);
        // `len` ≤ 4 j ≤ PQ − 4 here (at most 4 entries per lane), so `min` never binds; it
        // only spares the bounds check.
        let k = self.len.min(PQ);
        let lane = ((j as u32) << 2) * 0x0101_0101;
        let e = u32::from_le_bytes(CANDIDATE_SLOTS[m]) | lane;
        self.entry[k..k + 4].copy_from_slice(&e.to_le_bytes());
        self.len += usize::from(CANDIDATE_COUNT[m]);
    }

    /// The chunk lane of queued test `k`.
    #[inline(always)]
    pub fn cell(&self, k: usize) -> usize {
        usize::from(self.entry[k] >> 2)
    }
}

/// The set bits of each 4-bit candidate mask, low to high, padded with slot 0.
const CANDIDATE_SLOTS: [[u8; 4]; 16] = candidate_slots();
/// The number of set bits of each 4-bit mask.
const CANDIDATE_COUNT: [u8; 16] = {
    let mut c = [0u8; 16];
    let mut m = 0;
    while m < 16 {
        c[m] = (m as u32).count_ones() as u8;
        m += 1;
    }
    c
};

const fn candidate_slots() -> [[u8; 4]; 16] {
    let mut t = [[0u8; 4]; 16];
    let mut m = 0;
    while m < 16 {
        let (mut v, mut n) = (0, 0);
        while v < 4 {
            if m & (1 << v) != 0 {
                t[m][n] = v as u8;
                n += 1;
            }
            v += 1;
        }
        m += 1;
    }
    t
}

/// Slots of the triangle opposite each slot (as `formulas`' `OPP`).
const OPP: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];

/// Runs the queued tests of `q` on the chunk's gathered positions `cells`, then empties it.
#[inline(always)]
pub(super) fn poke_lanes(cells: &CellIn, q: &mut PokeQueue) {
    let n = q.len;
    for k in 0..n {
        let (j, v) = (q.cell(k), usize::from(q.entry[k] & 3));
        q.r[k] = q.radii[j][v];
        let o = OPP[v];
        for (s, slot) in [v, o[0], o[1], o[2]].into_iter().enumerate() {
            for axis in 0..3 {
                q.p[s][axis][k] = cells.p[slot][axis][j];
            }
        }
    }
    // Whole groups of 8 lanes: the compiler emits the vector body only; lanes past `n` hold
    // stale inputs whose results are never read.
    let end = ((n + 7) & !7).min(PQ);
    for k in 0..end {
        let pt = |s: usize| Vec3::new(q.p[s][0][k], q.p[s][1][k], q.p[s][2][k]);
        let d = formulas::point_triangle_distance_select(pt(0), pt(1), pt(2), pt(3));
        q.hit[k] = d < q.r[k];
    }
}

/// Slots of the side opposite each slot of a face (as `formulas::face_poke_exact`).
const OPP3: [[usize; 2]; 3] = [[1, 2], [0, 2], [0, 1]];

/// Runs the queued face tests of `q` (a vertex slot of a face lane whose circle, of radius `r`,
/// may cross the opposite side; [`PokeQueue::push_slots`]) on the chunk's gathered positions
/// `faces` and leaves the answers in `q.hit`: the decision of [`formulas::face_poke_exact`]
/// per candidate, branch-free ([`formulas::point_segment_distance_select`]).
#[inline(always)]
pub(super) fn face_poke_lanes(faces: &FaceIn, q: &mut PokeQueue, r: f64) {
    let n = q.len;
    for k in 0..n {
        let (j, v) = (q.cell(k), usize::from(q.entry[k] & 3));
        let o = OPP3[v.min(2)];
        for (s, slot) in [v.min(2), o[0], o[1]].into_iter().enumerate() {
            for axis in 0..3 {
                q.p[s][axis][k] = faces.p[slot][axis][j];
            }
        }
    }
    let end = ((n + 7) & !7).min(PQ);
    for k in 0..end {
        let pt = |s: usize| Vec3::new(q.p[s][0][k], q.p[s][1][k], q.p[s][2][k]);
        let d = formulas::point_segment_distance_select(pt(0), pt(1), pt(2));
        q.hit[k] = d < r;
    }
}

/// Faces of non-inverted, badly shaped or near-tie cells queued for the exact local Delaunay
/// test: the float stage of the kernel's insphere ([`predicates::insphere_float`]) in lanes,
/// the adaptive predicate only where that cannot certify the sign. On a real packing (wall
/// layers of coplanar centres, so many flat cells) some 6 600 faces per refresh need it; one
/// call each was ≈ 8 % of the refresh.
pub(super) struct SphereQueue {
    pub len: usize,
    /// The face of each queued test.
    pub face: [u32; CH],
    /// The cell's four vertices in stored order, then the far vertex: `p[s][axis][lane]`.
    pub p: [[[f64; CH]; 3]; 5],
    pub det: [f64; CH],
    pub certified: [bool; CH],
}

impl SphereQueue {
    pub fn new() -> Self {
        SphereQueue {
            len: 0,
            face: [0; CH],
            p: [[[0.0; CH]; 3]; 5],
            det: [0.0; CH],
            certified: [false; CH],
        }
    }

    /// Queues the test of face `face`: the cell with vertex positions `w` against `far`
    /// (`len` < CH).
    #[inline(always)]
    pub fn push(&mut self, face: u32, w: [Vec3; 4], far: Vec3) {
        let k = self.len;
        self.face[k] = face;
        for (s, q) in [w[0], w[1], w[2], w[3], far].into_iter().enumerate() {
            self.p[s][0][k] = q.x;
            self.p[s][1][k] = q.y;
            self.p[s][2][k] = q.z;
        }
        self.len += 1;
    }

    /// Point `s` of lane `k`.
    #[inline(always)]
    pub fn point(&self, s: usize, k: usize) -> [f64; 3] {
        [self.p[s][0][k], self.p[s][1][k], self.p[s][2][k]]
    }
}

/// The float insphere stage of every queued lane.
#[inline(always)]
pub(super) fn sphere_lanes(q: &mut SphereQueue) {
    let end = ((q.len + 7) & !7).min(CH);
    for k in 0..end {
        let (det, ok) = predicates::insphere_float(
            q.point(0, k),
            q.point(1, k),
            q.point(2, k),
            q.point(3, k),
            q.point(4, k),
        );
        q.det[k] = det;
        q.certified[k] = ok;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(x: f64, y: f64) -> bool {
        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
    }

    /// The branch-free distance has the bits of Ericson's branchy one in every region, on
    /// general triangles and on degenerate ones (collinear, repeated vertices, p in the plane).
    #[test]
    fn select_distance_is_bitwise_ericson() {
        let mut u = crate::math::test_uniform(0x853C_49E6_748F_EA9B);
        let mut v3 = |s: f64| Vec3::new((u() - 0.3) * s, (u() - 0.3) * s, (u() - 0.5) * s);
        // Regions hit on the unit right triangle, told apart by the closest point.
        let mut regions = [0u32; 7];
        for k in 0..200_000 {
            let (p, a, b, c) = match k % 4 {
                0 => (
                    Vec3::new(3.0, 3.0, 2.0).component_mul(&v3(1.0)),
                    Vec3::zeros(),
                    Vec3::x(),
                    Vec3::y(),
                ),
                1 => (v3(4.0), v3(3.0), v3(3.0), v3(3.0)),
                2 => {
                    let (a, b) = (v3(2.0), v3(2.0));
                    (v3(3.0), a, b, a + (b - a) * 0.37) // collinear
                }
                _ => {
                    let (a, b, c) = (v3(2.0), v3(2.0), v3(2.0));
                    let mut p = a + (b - a) * 0.6 + (c - a) * 0.7;
                    if k % 8 == 3 {
                        p = a; // on a vertex
                    }
                    (p, a, b, c)
                }
            };
            let want = formulas::point_triangle_distance(p, a, b, c);
            let got = formulas::point_triangle_distance_select(p, a, b, c);
            assert!(same(want, got), "case {k}: {want:e} vs {got:e}");
            if k % 4 == 0 {
                let (x, y) = (p.x, p.y);
                let r = if x <= 0.0 && y <= 0.0 {
                    0
                } else if x >= 1.0 && y <= x - 1.0 {
                    1
                } else if y <= 0.0 {
                    2
                } else if y >= 1.0 && x <= y - 1.0 {
                    3
                } else if x <= 0.0 {
                    4
                } else if x + y >= 1.0 {
                    5
                } else {
                    6
                };
                regions[r] += 1;
            }
        }
        assert!(regions.iter().all(|&n| n > 500), "{regions:?}");
    }

    /// The branch-free point–segment distance has the bits of the branchy one, also on
    /// zero-length segments and with the foot at either end or inside.
    #[test]
    fn select_segment_distance_is_bitwise() {
        let mut u = crate::math::test_uniform(0x9E37_79B9_7F4A_7C15);
        let mut v3 = |s: f64| Vec3::new((u() - 0.5) * s, (u() - 0.5) * s, (u() - 0.5) * s);
        let (mut inside, mut ends) = (0, 0);
        for k in 0..100_000 {
            let (p, a) = (v3(3.0), v3(2.0));
            let b = if k % 10 == 0 { a } else { v3(2.0) };
            let want = formulas::point_segment_distance(p, a, b);
            let got = formulas::point_segment_distance_select(p, a, b);
            assert!(same(want, got), "case {k}: {want:e} vs {got:e}");
            let t = (p - a).dot(&(b - a)) / (b - a).norm_squared();
            if t > 0.0 && t < 1.0 {
                inside += 1;
            } else {
                ends += 1;
            }
        }
        assert!(inside > 10_000 && ends > 10_000, "{inside} {ends}");
    }

    /// The lane half angles give `formulas::unequal_sector_volume`'s bits for every cell,
    /// flat ones (whose lanes fall back to the library) included.
    #[test]
    fn unequal_cell_lanes_are_bitwise_scalar() {
        use crate::geometry::delaunay::LOCAL_EDGES;
        let mut u = crate::math::test_uniform(0x6A09_E667_F3BC_C909);
        let (mut lin, mut lout) = (CellIn::new(), CellOut::new());
        let mut half = [[0.0; CH]; 4];
        let mut library = 0;
        for round in 0..400 {
            let mut cells = [([Vec3::zeros(); 4], [0.0; 4]); CH];
            for (j, (p, r)) in cells.iter_mut().enumerate() {
                for v in 0..4 {
                    // Every fourth round flat (z = 0 for all four points).
                    let z = if round % 4 == 0 { 0.0 } else { 2.0 * u() };
                    p[v] = Vec3::new(2.0 * u(), 2.0 * u(), z);
                    r[v] = 0.5 + 0.5 * u();
                    let q = p[v];
                    for axis in 0..3 {
                        lin.p[v][axis][j] = q[axis];
                    }
                }
                for (k, [a, b]) in LOCAL_EDGES.iter().enumerate() {
                    lin.l[k][j] = (p[*b] - p[*a]).norm();
                }
            }
            cell_lanes(&lin, &mut lout);
            half_angle_lanes(&lin, &lout, &mut half);
            for (j, (_, r)) in cells.iter().enumerate() {
                let l = [0, 1, 2, 3, 4, 5].map(|k| lin.l[k][j]);
                let n = (-lout.det[j]).abs();
                let h = [0, 1, 2, 3].map(|v| half[v][j]);
                library += h.iter().filter(|x| x.is_nan()).count();
                let want = formulas::unequal_sector_volume(l, n, *r);
                let got = formulas::unequal_sector_volume_from_halves(h, l, n, *r);
                assert!(
                    same(want, got),
                    "round {round}, lane {j}: {want:e} vs {got:e}"
                );
            }
        }
        assert!(library > 100, "{library} lanes left to the library");
    }

    /// The unequal-radii face lanes, finished by `formulas::face_finish_unequal`, give
    /// `formulas::face_hot`'s bits for every face: general triangles, collinear ones (the lane
    /// `atan2` falls back to the library) and radii too large for the Apollonius root (the
    /// circumcentre clearance is taken).
    #[test]
    fn unequal_face_lanes_are_bitwise_face_hot() {
        let mut u = crate::math::test_uniform(0xBB67_AE85_84CA_A73B);
        let (mut lin, mut lout, mut fu) = (FaceIn::new(), FaceOut::new(), FaceUnequal::new());
        let (mut library, mut no_root, mut pokes) = (0, 0, 0);
        for round in 0..400 {
            let mut faces = [([Vec3::zeros(); 3], [0.0; 3]); CH];
            for (j, (p, r)) in faces.iter_mut().enumerate() {
                for v in 0..3 {
                    p[v] = Vec3::new(2.0 * u(), 2.0 * u(), 2.0 * u());
                    // Every third round some radii far above the side lengths.
                    r[v] = if round % 3 == 0 {
                        0.2 + 3.0 * u()
                    } else {
                        0.3 + 0.6 * u()
                    };
                }
                if round % 5 == 0 {
                    p[2] = p[0] + (p[1] - p[0]) * 0.375; // collinear
                }
                for v in 0..3 {
                    let q = p[v];
                    for axis in 0..3 {
                        lin.p[v][axis][j] = q[axis];
                    }
                    fu.r[v][j] = r[v];
                }
            }
            face_lanes(&lin, &mut lout);
            face_unequal_lanes(&lin, &lout, &mut fu);
            for (j, (p, r)) in faces.iter().enumerate() {
                let a = [fu.a[0][j], fu.a[1][j]];
                library += usize::from(a[0].is_nan() || a[1].is_nan());
                no_root += usize::from(!fu.ok[j]);
                let want = formulas::face_hot(*p, *r);
                let got = formulas::face_finish_unequal(
                    || *p,
                    *r,
                    &lout.base(j),
                    a,
                    (fu.rho[j], fu.ok[j]),
                );
                pokes += usize::from(want.flags & super::super::FACE_POKE_THROUGH != 0);
                for (x, y) in [
                    (want.area, got.area),
                    (want.void_area, got.void_area),
                    (want.throat_radius, got.throat_radius),
                ] {
                    assert!(same(x, y), "round {round}, lane {j}: {x:e} vs {y:e}");
                }
                assert_eq!(want.flags, got.flags, "round {round}, lane {j}");
            }
        }
        assert!(
            library > 100 && no_root > 100 && pokes > 100,
            "{library} {no_root} {pokes}"
        );
    }

    /// The queued face test gives `formulas::face_poke_exact`'s decision for every face.
    #[test]
    fn face_poke_lanes_match_face_poke_exact() {
        let mut u = crate::math::test_uniform(0xD1B5_4A32_D192_ED03);
        let mut faces = FaceIn::new();
        let mut q = PokeQueue::new();
        let mut hits = 0;
        for round in 0..300 {
            let r = 0.4 + u();
            let mut pts = [[Vec3::zeros(); 3]; CH];
            let mut masks = [0u8; CH];
            for j in 0..CH {
                for (v, pt) in pts[j].iter_mut().enumerate() {
                    let p = Vec3::new(2.0 * u(), 2.0 * u(), 0.1 * u());
                    *pt = p;
                    for axis in 0..3 {
                        faces.p[v][axis][j] = p[axis];
                    }
                }
                masks[j] = (u() * 8.0) as u8;
                if masks[j] != 0 {
                    q.push_slots(j, masks[j]);
                }
            }
            face_poke_lanes(&faces, &mut q, r);
            let mut lane_hit = [false; CH];
            for k in 0..q.len {
                lane_hit[q.cell(k)] |= q.hit[k];
            }
            for j in 0..CH {
                let want = masks[j] != 0 && formulas::face_poke_exact(pts[j], [r; 3], masks[j]);
                assert_eq!(lane_hit[j], want, "round {round}, lane {j}");
                hits += u32::from(want);
            }
            q.len = 0;
        }
        assert!(hits > 1000 && hits < 300 * CH as u32 - 1000, "{hits}");
    }

    /// The queued lane test gives `formulas::poke_exact`'s decision for every candidate.
    #[test]
    fn poke_lanes_match_poke_exact() {
        let mut u = crate::math::test_uniform(0x2545_F491_4F6C_DD1D);
        let mut cells = CellIn::new();
        let mut q = PokeQueue::new();
        let mut hits = 0;
        for round in 0..300 {
            let mut pts = [[Vec3::zeros(); 4]; CH];
            let mut masks = [0u8; CH];
            let mut radii = [[0.0; 4]; CH];
            for j in 0..CH {
                // Flattish cells of unit-spaced points, radii around the spacing.
                for v in 0..4 {
                    let z = if round % 2 == 0 { 0.2 } else { 1.0 };
                    let p = Vec3::new(2.0 * u(), 2.0 * u(), z * u());
                    pts[j][v] = p;
                    for axis in 0..3 {
                        cells.p[v][axis][j] = p[axis];
                    }
                    radii[j][v] = 0.3 + u();
                }
                masks[j] = (u() * 16.0) as u8;
                q.push(j, masks[j], radii[j]);
            }
            poke_lanes(&cells, &mut q);
            let mut lane_hit = [false; CH];
            for k in 0..q.len {
                lane_hit[q.cell(k)] |= q.hit[k];
            }
            for j in 0..CH {
                let want = masks[j] != 0 && formulas::poke_exact(pts[j], radii[j], masks[j]);
                assert_eq!(lane_hit[j], want, "round {round}, lane {j}");
                hits += u32::from(want);
            }
            q.len = 0;
        }
        assert!(hits > 1000 && hits < 300 * CH as u32 - 1000, "{hits}");
    }
}
