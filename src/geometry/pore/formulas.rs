//! Per-element geometry formulas (liquid_model.md §2.2–2.3), as pure functions of positions and
//! radii. Two families:
//! * `*_hot`: what `PoreNetwork::refresh` stores every step, arranged to use as few
//!   transcendental calls as possible (one `atan2` per cell when the four radii are equal, none
//!   per face when the three radii are equal);
//! * `*_detail`: every angle of one element, straightforward formulas, for on-demand use and as an
//!   independent check of the hot path.

use crate::math::{self, fdlibm_atan2, Vec3};
use std::f64::consts::PI;

/// Cell flag: the cell is inverted or flat for the current positions (`orient3d ≤ 0`).
pub const CELL_INVERTED: u8 = 1;
/// Cell flag: a grain reaches through the face opposite to it (its distance to that triangle is
/// below its radius), so the sector formula over-counts the grain volume in the cell.
pub const CELL_POKE_THROUGH: u8 = 2;
/// Cell flag: tet volume minus sectors was negative and the pore volume was clamped to 0.
pub const CELL_CLAMPED: u8 = 4;
/// Cell flag: two grains of the cell overlap by more than [`OVERLAP_TOLERANCE`] of their radius
/// sum (their lens is then counted twice by the sectors; touching within round-off is not).
pub const CELL_OVERLAP: u8 = 8;
/// Relative overlap below which two grains count as touching, not overlapping.
pub const OVERLAP_TOLERANCE: f64 = 1e-9;
/// Flags after which the cell's pore-body numbers are not trusted: no liquid events in it.
pub const CELL_DEGENERATE: u8 = CELL_INVERTED | CELL_POKE_THROUGH | CELL_CLAMPED;

/// Face flag: a grain's circle crosses the opposite side of the throat triangle.
pub const FACE_POKE_THROUGH: u8 = 1;
/// Face flag: the throat void area was negative and clamped to 0.
pub const FACE_CLAMPED: u8 = 2;
/// Face flag: the face is no longer locally Delaunay (the far vertex lies strictly inside the
/// circumsphere of its lower cell); set by the refresh's local Delaunay test.
pub const FACE_NON_DELAUNAY: u8 = 4;

/// Hot per-cell numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellHot {
    /// |V_tet|.
    pub volume: f64,
    /// Σ_v Ω_v R_v³/3: grain volume inside the cell by the sector formula.
    pub grain_volume: f64,
    /// max(V_tet − grain_volume, 0).
    pub pore_volume: f64,
    pub circumcentre: Vec3,
    pub circumradius: f64,
    /// Clearance at the circumcentre, min_v(|C − P_v| − R_v): the inscribed pore radius for equal
    /// radii (R_circ − R), a lower bound on it otherwise.
    pub pore_radius: f64,
    pub flags: u8,
}

/// Hot per-face numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceHot {
    pub area: f64,
    /// max(A_tri − Σ_v α_v R_v²/2, 0).
    pub void_area: f64,
    /// Radius of the circle in the face plane tangent to the three grain circles (equal radii:
    /// r_cc − R).
    pub throat_radius: f64,
    pub flags: u8,
}

/// Distance from `p` to the closed triangle (a, b, c) (Ericson, Real-Time Collision Detection
/// §5.1.5, region tests on barycentric coordinates).
pub fn point_triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm();
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (p - (a + ab * v + ac * w)).norm()
}

/// [`point_triangle_distance`] without branches, the same bits: every region's closest point
/// is computed with that function's operations, the first region (in its order) that holds
/// selects one, and the single `(p − q).norm()` at the end is the very expression each region
/// returns (`ap.norm()` is `(p − a).norm()`, …). Straight-line code, so a loop over lanes of
/// queued tests vectorizes ([`super::lanes::poke_lanes`]); the divisions of regions not taken
/// may give ±∞ or NaN, which no selected value reads.
#[inline(always)]
pub(crate) fn point_triangle_distance_select(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    let vc = d1 * d4 - d3 * d2;
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    let vb = d5 * d2 - d1 * d6;
    let va = d3 * d6 - d5 * d4;
    let q3 = a + ab * (d1 / (d1 - d3));
    let q5 = a + ac * (d2 / (d2 - d6));
    let q6 = b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    let denom = 1.0 / (va + vb + vc);
    let q7 = a + ab * (vb * denom) + ac * (vc * denom);
    let r1 = d1 <= 0.0 && d2 <= 0.0;
    let r2 = d3 >= 0.0 && d4 <= d3;
    let r3 = vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0;
    let r4 = d6 >= 0.0 && d5 <= d6;
    let r5 = vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0;
    let r6 = va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0;
    // Innermost first, so that the earliest region that holds wins, as in the branchy order.
    let sel = |t: bool, x: Vec3, y: Vec3| {
        Vec3::new(pick(t, x.x, y.x), pick(t, x.y, y.y), pick(t, x.z, y.z))
    };
    let q = sel(r6, q6, q7);
    let q = sel(r5, q5, q);
    let q = sel(r4, c, q);
    let q = sel(r3, q3, q);
    let q = sel(r2, b, q);
    let q = sel(r1, a, q);
    (p - q).norm()
}

/// `if t { x } else { y }`, written as a select.
#[inline(always)]
fn pick(t: bool, x: f64, y: f64) -> f64 {
    if t {
        x
    } else {
        y
    }
}

/// Distance from `p` to the segment [a, b].
pub fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let ab = b - a;
    let l2 = ab.dot(&ab);
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// [`point_segment_distance`] without a branch (the same operations, so the same bits): for a
/// loop over lanes of queued tests ([`super::lanes::face_poke_lanes`]). A zero-length segment's
/// division gives ∞ or NaN, which the select does not read.
#[inline(always)]
pub(crate) fn point_segment_distance_select(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let ab = b - a;
    let l2 = ab.dot(&ab);
    let t = ((p - a).dot(&ab) / l2).clamp(0.0, 1.0);
    let t = if l2 > 0.0 { t } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// Circumcentre of the tet (a, b, c, d) and 6 × its signed volume in the right-handed sense,
/// (b−a)·((c−a)×(d−a)). A flat tet gives a non-finite centre.
#[inline]
pub fn circumcentre(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> (Vec3, f64) {
    let x = b - a;
    let y = c - a;
    let z = d - a;
    let yz = y.cross(&z);
    let zx = z.cross(&x);
    let xy = x.cross(&y);
    let det = x.dot(&yz);
    let num = yz * x.norm_squared() + zx * y.norm_squared() + xy * z.norm_squared();
    (a + num * (0.5 / det), det)
}

/// Local vertex slots of the face opposite each slot.
pub(crate) const OPP: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];

/// Hot cell geometry. `p` are the cell's vertex positions in stored (positive) order, `r` radii.
pub fn cell_hot(p: [Vec3; 4], r: [f64; 4]) -> CellHot {
    let l = crate::geometry::delaunay::LOCAL_EDGES.map(|[i, j]| (p[j] - p[i]).norm());
    let face2 = OPP.map(|o| {
        (p[o[1]] - p[o[0]])
            .cross(&(p[o[2]] - p[o[0]]))
            .norm_squared()
    });
    cell_hot_with(p, r, l, face2)
}

/// [`cell_hot`] with the edge lengths `l` (in `LOCAL_EDGES` order) and `face2[k]` = (2 × area of
/// the face opposite slot k)² supplied by the caller, who computes each edge and face once per
/// refresh instead of once per incident cell.
///
/// Built from the same pieces as the refresh loop (`PoreNetwork::refresh`), which runs them on
/// chunks of cells in SIMD lanes (`atan2` in fdlibm's branch-free form, bitwise the library's)
/// but with the same operations, hence the same bits.
#[inline]
pub fn cell_hot_with(p: [Vec3; 4], r: [f64; 4], l: [f64; 6], face2: [f64; 4]) -> CellHot {
    let (cc, det) = circumcentre(p[0], p[1], p[2], p[3]);
    // Stored cells are positive in robust's sense, i.e. det < 0 in the right-handed one.
    let v6 = -det;
    let lmax = max_length(l);
    let n = v6.abs();
    let equal = r[0] == r[1] && r[1] == r[2] && r[2] == r[3];
    let mut flags = inverted_flag(v6, lmax, || p) | overlap_flag(l, r, equal);
    let grain_volume = sector_volume(l, n, r, lmax, equal);
    let (volume, pore_volume, clamped) = cell_volumes(n, grain_volume);
    flags |= clamped;
    let mask = poke_candidates(n, r, face2);
    if mask != 0 && poke_exact(p, r, mask) {
        flags |= CELL_POKE_THROUGH;
    }
    // The circumcentre is equidistant from the four centres, so the clearance there is
    // R_circ − max R_v.
    let circumradius = (cc - p[0]).norm();
    CellHot {
        volume,
        grain_volume,
        pore_volume,
        circumcentre: cc,
        circumradius,
        pore_radius: circumradius - max_radius(r),
        flags,
    }
}

/// Longest of the six edges. Compare-and-select max: the same value as `f64::max` here
/// (lengths are never -0.0, and a NaN length is skipped by both), without its NaN bookkeeping.
#[inline(always)]
pub(crate) fn max_length(l: [f64; 6]) -> f64 {
    l.iter().fold(0.0f64, |m, &x| if x > m { x } else { m })
}

#[inline(always)]
pub(crate) fn max_radius(r: [f64; 4]) -> f64 {
    r[0].max(r[1]).max(r[2]).max(r[3])
}

/// `CELL_INVERTED` when 6V ≤ 0; near-flat cells go to the exact predicate (the float det may
/// round either way), which needs the positions `p()` (read only then).
#[inline(always)]
pub(crate) fn inverted_flag(v6: f64, lmax: f64, p: impl FnOnce() -> [Vec3; 4]) -> u8 {
    let inverted = match inverted_float(v6, lmax) {
        (true, _) => orient_exact(p()) <= 0.0,
        (false, inv) => inv,
    };
    if inverted {
        CELL_INVERTED
    } else {
        0
    }
}

/// The float part of [`inverted_flag`]: (near-flat, so the exact predicate decides; 6V ≤ 0).
#[inline(always)]
pub(crate) fn inverted_float(v6: f64, lmax: f64) -> (bool, bool) {
    (v6.abs() <= 1e-12 * lmax * lmax * lmax, v6 <= 0.0)
}

/// `CELL_OVERLAP` when two grains overlap by more than the tolerance.
#[inline(always)]
pub(crate) fn overlap_flag(l: [f64; 6], r: [f64; 4], equal: bool) -> u8 {
    // Without branches: in a real packing most cells hold a contact pair (CD contacts
    // interpenetrate slightly), so a test per pair that stops at the first hit mispredicts.
    let hit = if equal {
        // Every pair has the same threshold, computed by the same expression. `min` skips
        // NaN, as `x < touch` is false for it; an all-NaN cell gives ∞, not an overlap.
        let touch = (r[0] + r[0]) * (1.0 - OVERLAP_TOLERANCE);
        l.iter().fold(f64::INFINITY, |m, &x| m.min(x)) < touch
    } else {
        let mut hit = false;
        for (k, pair) in crate::geometry::delaunay::LOCAL_EDGES.iter().enumerate() {
            hit |= l[k] < (r[pair[0]] + r[pair[1]]) * (1.0 - OVERLAP_TOLERANCE);
        }
        hit
    };
    u8::from(hit) * CELL_OVERLAP
}

/// Σ_v Ω_v R_v³/3 from the edge lengths `l`, N = |6V| and the longest edge.
#[inline(always)]
pub(crate) fn sector_volume(l: [f64; 6], n: f64, r: [f64; 4], lmax: f64, equal: bool) -> f64 {
    if equal {
        let (re, im) = solid_angle_product(l, n, lmax);
        equal_sector_volume(re, im, r[0])
    } else {
        unequal_sector_volume(l, n, r)
    }
}

/// Van Oosterom–Strackee per vertex: tan(Ω/2) = N / D with N = |6V| for every vertex and
/// D = |x||y||z| + (x·y)|z| + (x·z)|y| + (y·z)|x|, dot products from the law of cosines.
#[inline(always)]
pub(crate) fn vos_denominators(l: [f64; 6]) -> [f64; 4] {
    let l2 = l.map(|x| x * x);
    // Edge index of the pair (i, j), i < j, in LOCAL_EDGES order.
    const EI: [[usize; 4]; 4] = [[9, 0, 1, 2], [0, 9, 3, 4], [1, 3, 9, 5], [2, 4, 5, 9]];
    let mut dv = [0.0f64; 4];
    for (v, d) in dv.iter_mut().enumerate() {
        let o = OPP[v];
        let (ex, ey, ez) = (EI[v][o[0]], EI[v][o[1]], EI[v][o[2]]);
        let xy = 0.5 * (l2[ex] + l2[ey] - l2[EI[o[0]][o[1]]]);
        let xz = 0.5 * (l2[ex] + l2[ez] - l2[EI[o[0]][o[2]]]);
        let yz = 0.5 * (l2[ey] + l2[ez] - l2[EI[o[1]][o[2]]]);
        *d = l[ex] * l[ey] * l[ez] + xy * l[ez] + xz * l[ey] + yz * l[ex];
    }
    dv
}

/// Π_v (D_v + iN) as (re, im): Σ Ω_v / 2 is its argument, in [0, π) because the solid angles of
/// a tet sum to less than 2π, so one atan2 gives all four angles. Every factor is scaled by
/// 1/lmax³ (a positive scale does not change the argument) to keep the product of four cubes in
/// range.
#[inline(always)]
pub(crate) fn solid_angle_product(l: [f64; 6], n: f64, lmax: f64) -> (f64, f64) {
    let dv = vos_denominators(l);
    let s = if lmax > 0.0 {
        1.0 / (lmax * lmax * lmax)
    } else {
        1.0
    };
    let (mut re, mut im) = (1.0f64, 0.0f64);
    let fi = n * s;
    for &d in &dv {
        let fr = d * s;
        let nr = re * fr - im * fi;
        let ni = re * fi + im * fr;
        re = nr;
        im = ni;
    }
    (re, im)
}

/// Grain volume of an equal-radii cell from [`solid_angle_product`].
#[inline(always)]
pub(crate) fn equal_sector_volume(re: f64, im: f64, r: f64) -> f64 {
    equal_sector_volume_from_arg(math::atan2(im, re), r)
}

/// [`equal_sector_volume`] from the argument of the product, Σ Ω_v / 2.
#[inline(always)]
pub(crate) fn equal_sector_volume_from_arg(half_sum: f64, r: f64) -> f64 {
    let omega_sum = 2.0 * half_sum;
    omega_sum * r * r * r / 3.0
}

/// Grain volume with one solid angle per vertex (unequal radii).
#[inline(never)]
pub(crate) fn unequal_sector_volume(l: [f64; 6], n: f64, r: [f64; 4]) -> f64 {
    let dv = vos_denominators(l);
    sector_sum([0, 1, 2, 3].map(|v| math::atan2(n, dv[v])), r)
}

/// Σ_v Ω_v R_v³/3 from the half solid angles Ω_v / 2, in one fixed order (every caller's bits).
#[inline(always)]
fn sector_sum(half: [f64; 4], r: [f64; 4]) -> f64 {
    let mut g = 0.0;
    for v in 0..4 {
        let omega = 2.0 * half[v];
        g += omega * r[v] * r[v] * r[v] / 3.0;
    }
    g
}

/// [`unequal_sector_volume`] from the half solid angles `half[v]` = Ω_v / 2 computed in lanes
/// ([`super::lanes::half_angle_lanes`], NaN where the lane `atan2` needs the library, which
/// this then calls): the same operations, so the same bits.
#[inline(always)]
pub(crate) fn unequal_sector_volume_from_halves(
    half: [f64; 4],
    l: [f64; 6],
    n: f64,
    r: [f64; 4],
) -> f64 {
    let mut h = half;
    for (v, x) in h.iter_mut().enumerate() {
        if x.is_nan() {
            *x = library_half_angle(l, n, v);
        }
    }
    sector_sum(h, r)
}

/// Ω_v / 2 by the library, for a lane outside [`crate::math::fdlibm_atan2::atan2_lane`]'s
/// domain (a flat cell, an extreme ratio, NaN input).
#[cold]
#[inline(never)]
fn library_half_angle(l: [f64; 6], n: f64, v: usize) -> f64 {
    math::atan2(n, vos_denominators(l)[v])
}

/// (|V_tet|, max(V_tet − grain, 0), `CELL_CLAMPED` if it was negative) from N = |6V|.
#[inline(always)]
pub(crate) fn cell_volumes(n: f64, grain_volume: f64) -> (f64, f64, u8) {
    let volume = n / 6.0;
    let raw = volume - grain_volume;
    if raw < 0.0 {
        (volume, 0.0, CELL_CLAMPED)
    } else {
        (volume, raw, 0)
    }
}

/// Poke-through candidates, a bit per vertex: the distance from vertex v to the opposite triangle
/// is at least the height h_v = 6V / (2 A_opp); only when h_v < R_v is the exact triangle
/// distance ([`poke_exact`]) needed.
#[inline(always)]
pub(crate) fn poke_candidates(n: f64, r: [f64; 4], face2: [f64; 4]) -> u8 {
    let mut mask = 0;
    for v in 0..4 {
        if n * n < r[v] * r[v] * face2[v] {
            mask |= 1 << v;
        }
    }
    mask
}

/// Whether a candidate vertex (bit of `mask`) reaches through its opposite triangle.
#[cold]
#[inline(never)]
pub(crate) fn poke_exact(p: [Vec3; 4], r: [f64; 4], mask: u8) -> bool {
    (0..4).any(|v| {
        let o = OPP[v];
        mask & (1 << v) != 0 && point_triangle_distance(p[v], p[o[0]], p[o[1]], p[o[2]]) < r[v]
    })
}

#[cold]
#[inline(never)]
fn orient_exact(p: [Vec3; 4]) -> f64 {
    let c = |v: Vec3| robust::Coord3D {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    robust::orient3d(c(p[0]), c(p[1]), c(p[2]), c(p[3]))
}

/// Hot face geometry for the throat triangle `p` with grain radii `r`: the equal-radii case
/// inline (no call but in rare poke-through candidates), the general one out of line.
#[inline(always)]
pub fn face_hot(p: [Vec3; 3], r: [f64; 3]) -> FaceHot {
    if r[0] == r[1] && r[1] == r[2] {
        let b = FaceBase::new(p);
        face_finish_equal(|| p, r[0], &b, equal_circumradius(&b))
    } else {
        face_hot_unequal(p, r)
    }
}

/// Circumradius of the throat triangle, |u||v||w| / (2|u × v|).
#[inline(always)]
pub(crate) fn equal_circumradius(b: &FaceBase) -> f64 {
    (b.lu2 * b.lv2 * b.lw2).sqrt() / (2.0 * b.nn)
}

/// [`face_finish`] for three equal radii `r`, from the circumradius `rcc`; `p()` is read only
/// for the rare exact poke-through test.
#[inline(always)]
pub(crate) fn face_finish_equal(
    p: impl FnOnce() -> [Vec3; 3],
    r: f64,
    b: &FaceBase,
    rcc: f64,
) -> FaceHot {
    face_finish(p, [r; 3], b, equal_sectors(r), rcc - r)
}

/// Grain area in a throat triangle of three equal radii r: the angles sum to π.
#[inline(always)]
pub(crate) fn equal_sectors(r: f64) -> f64 {
    0.5 * PI * r * r
}

/// [`face_finish`] but the exact poke-through test: its result without `FACE_POKE_THROUGH`,
/// and the candidate mask that test needs.
pub(crate) struct FaceParts {
    pub area: f64,
    pub void_area: f64,
    pub throat_radius: f64,
    pub flags: u8,
    pub mask: u8,
}

/// The branch-free part of [`face_finish`] (the same operations).
#[inline(always)]
pub(crate) fn face_finish_parts(b: &FaceBase, r: [f64; 3], sectors: f64, throat: f64) -> FaceParts {
    let area = 0.5 * b.nn;
    let raw = area - sectors;
    let clamped = raw < 0.0;
    let void_area = if clamped { 0.0 } else { raw };
    // Circle of vertex i crosses the opposite side: height |n|/l_opp below R_i, then exact.
    let l2 = [b.lw2, b.lv2, b.lu2];
    let mut mask = 0u8;
    for i in 0..3 {
        mask |= u8::from(b.n2 < r[i] * r[i] * l2[i]) << i;
    }
    FaceParts {
        area,
        void_area,
        throat_radius: throat,
        flags: u8::from(clamped) * FACE_CLAMPED,
        mask,
    }
}

#[inline(never)]
fn face_hot_unequal(p: [Vec3; 3], r: [f64; 3]) -> FaceHot {
    let b = FaceBase::new(p);
    let (x0, x1) = face_angle_abscissae(p);
    let (a0, a1) = (math::atan2(b.nn, x0), math::atan2(b.nn, x1));
    face_finish(
        || p,
        r,
        &b,
        unequal_sectors(a0, a1, r),
        apollonius_inner(p, r),
    )
}

/// Grain area in a throat triangle with radii `r` from its angles at vertices 0 and 1 (the
/// third is π minus both, at least 0).
#[inline(always)]
fn unequal_sectors(a0: f64, a1: f64, r: [f64; 3]) -> f64 {
    let a2 = PI - a0 - a1;
    0.5 * (a0 * r[0] * r[0] + a1 * r[1] * r[1] + a2.max(0.0) * r[2] * r[2])
}

/// The `atan2` abscissae of the face angles at vertices 0 and 1, `(u·v, −u·w)` with
/// [`FaceBase`]'s side vectors (the ordinate is its `nn`), for the lane pass.
#[inline(always)]
pub(crate) fn face_angle_abscissae(p: [Vec3; 3]) -> (f64, f64) {
    // FaceBase's side vectors.
    let (u, v, w) = (p[1] - p[0], p[2] - p[0], p[2] - p[1]);
    (u.dot(&v), -u.dot(&w))
}

/// [`face_hot_unequal`] from lane results ([`super::lanes::face_unequal_lanes`]): the angles
/// `a0`, `a1` (NaN where the lane `atan2` needs the library) and the Apollonius root with its
/// validity; `p()` is read only where a lane
/// left something to the scalar code or for the rare exact poke-through test. The same
/// operations, so the same bits.
#[inline(always)]
pub(crate) fn face_finish_unequal(
    p: impl Fn() -> [Vec3; 3],
    r: [f64; 3],
    b: &FaceBase,
    a: [f64; 2],
    root: (f64, bool),
) -> FaceHot {
    let (a0, a1) = if a[0].is_nan() || a[1].is_nan() {
        library_face_angles(p(), b.nn, a)
    } else {
        (a[0], a[1])
    };
    let throat = if root.1 {
        root.0
    } else {
        apollonius_inner(p(), r)
    };
    face_finish(p, r, b, unequal_sectors(a0, a1, r), throat)
}

/// The face angles a lane left NaN, by the library.
#[cold]
#[inline(never)]
fn library_face_angles(p: [Vec3; 3], nn: f64, a: [f64; 2]) -> (f64, f64) {
    let (x0, x1) = face_angle_abscissae(p);
    (
        fdlibm_atan2::or_library(a[0], nn, x0),
        fdlibm_atan2::or_library(a[1], nn, x1),
    )
}

/// Normal and squared side lengths of a throat triangle, from its side vectors u = p1 − p0,
/// v = p2 − p0, w = p2 − p1 (which [`face_angle_abscissae`] forms the same way).
#[derive(Clone, Copy)]
pub(crate) struct FaceBase {
    pub n2: f64,
    pub nn: f64,
    pub lu2: f64,
    pub lv2: f64,
    pub lw2: f64,
}

impl FaceBase {
    #[inline(always)]
    pub(crate) fn new(p: [Vec3; 3]) -> Self {
        let u = p[1] - p[0];
        let v = p[2] - p[0];
        let w = p[2] - p[1];
        let n2 = u.cross(&v).norm_squared();
        FaceBase {
            n2,
            nn: n2.sqrt(),
            lu2: u.norm_squared(),
            lv2: v.norm_squared(),
            lw2: w.norm_squared(),
        }
    }
}

/// Area, clamped void area and poke-through flag, given the grain sectors and throat radius.
/// Reads `p()` only for the rare exact test.
#[inline(always)]
fn face_finish(
    p: impl FnOnce() -> [Vec3; 3],
    r: [f64; 3],
    b: &FaceBase,
    sectors: f64,
    throat: f64,
) -> FaceHot {
    let f = face_finish_parts(b, r, sectors, throat);
    let poke = f.mask != 0 && face_poke_exact(p(), r, f.mask);
    FaceHot {
        area: f.area,
        void_area: f.void_area,
        throat_radius: f.throat_radius,
        flags: f.flags | (u8::from(poke) * FACE_POKE_THROUGH),
    }
}

/// Whether a candidate vertex (bit of `mask`) has its circle crossing the opposite side.
#[cold]
#[inline(never)]
pub(crate) fn face_poke_exact(p: [Vec3; 3], r: [f64; 3], mask: u8) -> bool {
    const OPP3: [(usize, usize); 3] = [(1, 2), (0, 2), (0, 1)];
    (0..3).any(|i| {
        let (a, b) = OPP3[i];
        mask & (1 << i) != 0 && point_segment_distance(p[i], p[a], p[b]) < r[i]
    })
}

/// Radius of the circle in the plane of `p` externally tangent to the three circles (p_i, r_i):
/// |Q − p_i| = ρ + r_i. Subtracting the first equation from the others makes Q linear in ρ,
/// Q = A0 + ρ A1; then |Q − p_0| = ρ + r_0 is a quadratic in ρ whose larger root is the inner
/// tangent circle (for equal radii it reduces to r_cc − r). If the quadratic degenerates (radii
/// very unequal compared with the spacing), falls back to the clearance at the circumcentre.
pub fn apollonius_inner(p: [Vec3; 3], r: [f64; 3]) -> f64 {
    let (rho, ok) = apollonius_root(p, r);
    if ok {
        return rho;
    }
    let u = p[1] - p[0];
    let v = p[2] - p[0];
    let lu2 = u.norm_squared();
    let lv2 = v.norm_squared();
    let n = u.cross(&v);
    let cc = p[0] + (v.cross(&n) * lu2 + n.cross(&u) * lv2) / (2.0 * n.norm_squared());
    (0..3)
        .map(|i| (cc - p[i]).norm() - r[i])
        .fold(f64::INFINITY, f64::min)
}

/// The closed-form part of [`apollonius_inner`], branch-free (for lanes): the larger root ρ
/// and whether it is the answer (a real root with every ρ + r_i ≥ 0); where it is not,
/// [`apollonius_inner`] takes the clearance at the circumcentre.
#[inline(always)]
pub(crate) fn apollonius_root(p: [Vec3; 3], r: [f64; 3]) -> (f64, bool) {
    let u = p[1] - p[0];
    let v = p[2] - p[0];
    let lu = u.norm();
    let e1 = u / lu;
    let x2 = v.dot(&e1);
    let y2 = (v - e1 * x2).norm();
    // Local 2D coordinates: p0 = (0,0), p1 = (lu, 0), p2 = (x2, y2).
    // Q·p_i = (|p_i|² − r_i² + r_0²)/2 − ρ (r_i − r_0) =: α_i + β_i ρ.
    let a1 = 0.5 * (lu * lu - r[1] * r[1] + r[0] * r[0]);
    let b1 = -(r[1] - r[0]);
    let a2 = 0.5 * (x2 * x2 + y2 * y2 - r[2] * r[2] + r[0] * r[0]);
    let b2 = -(r[2] - r[0]);
    // Solve [lu 0; x2 y2] Q = rhs.
    let q0 = [a1 / lu, (a2 - x2 * (a1 / lu)) / y2];
    let q1 = [b1 / lu, (b2 - x2 * (b1 / lu)) / y2];
    let qa = q1[0] * q1[0] + q1[1] * q1[1] - 1.0;
    let qb = 2.0 * (q0[0] * q1[0] + q0[1] * q1[1] - r[0]);
    let qc = q0[0] * q0[0] + q0[1] * q0[1] - r[0] * r[0];
    let disc = qb * qb - 4.0 * qa * qc;
    // a < 0: the larger root is (−b − √disc)/(2a) (NaN where disc < 0, and then not taken).
    let rho = (-qb - disc.sqrt()) / (2.0 * qa);
    let ok = (qa < 0.0)
        & (disc >= 0.0)
        & (rho + r[0] >= 0.0)
        & (rho + r[1] >= 0.0)
        & (rho + r[2] >= 0.0);
    (rho, ok)
}

/// Every angle of one cell. Slot order follows the stored cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellDetail {
    pub volume: f64,
    /// Ω_v at each vertex (Van Oosterom–Strackee, atan2 form).
    pub solid_angles: [f64; 4],
    /// Dihedral angle at each local edge, in `LOCAL_EDGES` order.
    pub dihedral_angles: [f64; 6],
    /// `face_edge_angles[k][m]`: for the face opposite slot k, the angle between the face plane
    /// and the edge from its m-th vertex (in slot order, skipping k) to vertex k (seed's φ in i2).
    pub face_edge_angles: [[f64; 3]; 4],
    pub pore_volume: f64,
    pub grain_volume: f64,
    pub circumcentre: Vec3,
    pub circumradius: f64,
    pub pore_radius: f64,
    pub flags: u8,
}

/// Detailed cell geometry (all angles), independent formulas per vertex and edge.
pub fn cell_detail(p: [Vec3; 4], r: [f64; 4]) -> CellDetail {
    let hot = cell_hot(p, r);
    let mut solid_angles = [0.0; 4];
    let mut grain = 0.0;
    for v in 0..4 {
        let o: Vec<usize> = (0..4).filter(|&i| i != v).collect();
        let x = p[o[0]] - p[v];
        let y = p[o[1]] - p[v];
        let z = p[o[2]] - p[v];
        let (lx, ly, lz) = (x.norm(), y.norm(), z.norm());
        let num = x.dot(&y.cross(&z)).abs();
        let den = lx * ly * lz + x.dot(&y) * lz + x.dot(&z) * ly + y.dot(&z) * lx;
        let mut om = 2.0 * math::atan2(num, den);
        if om < 0.0 {
            om += 2.0 * PI;
        }
        solid_angles[v] = om;
        grain += om * r[v] * r[v] * r[v] / 3.0;
    }
    let mut dihedral_angles = [0.0; 6];
    for (k, &[v, w]) in crate::geometry::delaunay::LOCAL_EDGES.iter().enumerate() {
        let o: Vec<usize> = (0..4).filter(|&i| i != v && i != w).collect();
        let e = (p[w] - p[v]).normalize();
        let a = p[o[0]] - p[v];
        let b = p[o[1]] - p[v];
        let ap = a - e * a.dot(&e);
        let bp = b - e * b.dot(&e);
        // atan2(|a⊥×b⊥|, a⊥·b⊥) is acos(â⊥·b̂⊥) without its loss of accuracy near 0 and π.
        dihedral_angles[k] = math::atan2(ap.cross(&bp).norm(), ap.dot(&bp));
    }
    let mut face_edge_angles = [[0.0; 3]; 4];
    for (k, fe) in face_edge_angles.iter_mut().enumerate() {
        let o: Vec<usize> = (0..4).filter(|&i| i != k).collect();
        let mut nt = (p[o[1]] - p[o[0]]).cross(&(p[o[2]] - p[o[0]])).normalize();
        if nt.dot(&(p[k] - p[o[0]])) < 0.0 {
            nt = -nt;
        }
        for (m, &v) in o.iter().enumerate() {
            let d = p[k] - p[v];
            fe[m] = math::asin((nt.dot(&d) / d.norm()).clamp(-1.0, 1.0));
        }
    }
    let raw = hot.volume - grain;
    CellDetail {
        volume: hot.volume,
        solid_angles,
        dihedral_angles,
        face_edge_angles,
        pore_volume: raw.max(0.0),
        grain_volume: grain,
        circumcentre: hot.circumcentre,
        circumradius: hot.circumradius,
        pore_radius: hot.pore_radius,
        flags: hot.flags,
    }
}

/// Every angle of one throat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceDetail {
    pub area: f64,
    /// Interior angle α_v at each vertex.
    pub angles: [f64; 3],
    /// Unit normal (p1−p0)×(p2−p0), normalized.
    pub normal: Vec3,
    pub circumcentre: Vec3,
    pub circumradius: f64,
    pub void_area: f64,
    pub throat_radius: f64,
    pub flags: u8,
}

/// Detailed face geometry, angles computed one by one.
pub fn face_detail(p: [Vec3; 3], r: [f64; 3]) -> FaceDetail {
    let hot = face_hot(p, r);
    let mut angles = [0.0; 3];
    for (i, a) in angles.iter_mut().enumerate() {
        let x = p[(i + 1) % 3] - p[i];
        let y = p[(i + 2) % 3] - p[i];
        *a = math::atan2(x.cross(&y).norm(), x.dot(&y));
    }
    let u = p[1] - p[0];
    let v = p[2] - p[0];
    let n = u.cross(&v);
    let cc = p[0]
        + (v.cross(&n) * u.norm_squared() + n.cross(&u) * v.norm_squared())
            / (2.0 * n.norm_squared());
    let sectors: f64 = (0..3).map(|i| 0.5 * angles[i] * r[i] * r[i]).sum();
    FaceDetail {
        area: hot.area,
        angles,
        normal: n.normalize(),
        circumcentre: cc,
        circumradius: (cc - p[0]).norm(),
        void_area: (hot.area - sectors).max(0.0),
        throat_radius: hot.throat_radius,
        flags: hot.flags,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free overlap flag: a pair closer than the radius sum (beyond the tolerance)
    /// flags the cell, touching within the tolerance does not, NaN lengths never flag.
    #[test]
    fn overlap_flag_cases() {
        let far = [3.0; 6];
        let r = [1.0; 4];
        assert_eq!(overlap_flag(far, r, true), 0);
        for k in 0..6 {
            let mut l = far;
            l[k] = 2.0 * (1.0 - 2.0 * OVERLAP_TOLERANCE);
            assert_eq!(overlap_flag(l, r, true), CELL_OVERLAP, "edge {k}");
            assert_eq!(
                overlap_flag(l, r, false),
                CELL_OVERLAP,
                "edge {k}, general path"
            );
            l[k] = 2.0 * (1.0 - 0.5 * OVERLAP_TOLERANCE);
            assert_eq!(overlap_flag(l, r, true), 0, "touching, edge {k}");
            l[k] = f64::NAN;
            assert_eq!(overlap_flag(l, r, true), 0, "NaN, edge {k}");
            assert_eq!(overlap_flag(l, r, false), 0, "NaN, edge {k}, general path");
        }
        assert_eq!(overlap_flag([f64::NAN; 6], r, true), 0);
        // Unequal radii: edge 0 joins slots 0 and 1 (LOCAL_EDGES), radius sum 1.5.
        let mut l = far;
        l[0] = 1.4;
        assert_eq!(overlap_flag(l, [1.0, 0.5, 1.0, 1.0], false), CELL_OVERLAP);
        assert_eq!(overlap_flag(l, [0.7, 0.5, 1.0, 1.0], false), 0);
    }
}
