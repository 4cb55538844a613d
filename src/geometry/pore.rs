//! Pore-body and throat geometry of the Delaunay network (liquid_model.md §2.2–2.3).
//!
//! A [`PoreNetwork`] holds a topology (a [`Triangulation`], shared with the world state, which
//! saves it: it is kept across steps while grains move, as the paper does up to 4–5 % strain)
//! and per-element geometry arrays that [`PoreNetwork::refresh`] recomputes in place from new
//! positions. The geometry is never saved: it is a function of the positions. The
//! refresh also counts cells that became inverted and faces that stopped being locally Delaunay,
//! so the caller can decide when to re-triangulate.
//!
//! Stored every refresh (structure of arrays, indexed by cell / face / edge id):
//! cells: tet volume, grain volume inside (Σ Ω R³/3), pore-body volume, circumcentre,
//! circumradius, inscribed pore radius, flags; faces: area, throat void area, throat radius,
//! flags; edges: gap |P_i − P_j| − R_i − R_j. Angles (solid, dihedral, face–edge, throat) are
//! computed on demand by [`PoreNetwork::cell_detail`] / [`PoreNetwork::face_detail`]: the liquid
//! model needs them only for the few elements an event touches, and computing all of them every
//! step would cost about 20 transcendental calls per cell.
//!
//! Liquid eligibility (paper §2.3: no liquid within d ≈ 2R of a wall): a vertex is eligible when
//! its centre is at least `distance` from every wall plane; an edge, face or cell when all its
//! vertices are.

pub mod formulas;
mod lanes;
mod passes;
mod region;

use crate::geometry::delaunay::{Triangulation, NONE};
use crate::math::Vec3;
use passes::{Every, Ids};
use region::{Eligible, Marked, Region};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

pub use formulas::{
    CellDetail, FaceDetail, CELL_CLAMPED, CELL_DEGENERATE, CELL_INVERTED, CELL_OVERLAP,
    CELL_POKE_THROUGH, FACE_CLAMPED, FACE_NON_DELAUNAY, FACE_POKE_THROUGH,
};

/// Anything that can serve as a position: `[f64; 3]` or [`Vec3`].
pub trait Point3 {
    fn vec3(&self) -> Vec3;
}
impl Point3 for [f64; 3] {
    #[inline(always)]
    fn vec3(&self) -> Vec3 {
        Vec3::new(self[0], self[1], self[2])
    }
}
impl Point3 for Vec3 {
    #[inline(always)]
    fn vec3(&self) -> Vec3 {
        *self
    }
}

/// Invalid input to the pore geometry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoreError {
    #[error("{what}: got {got} entries for a network of {expected} grains")]
    Length {
        what: &'static str,
        expected: u32,
        got: usize,
    },
    #[error("grain {index}: radius {value} is not a positive finite number")]
    BadRadius { index: u32, value: f64 },
    #[error("grain {index}: position {value:?} is not finite")]
    BadPosition { index: u32, value: [f64; 3] },
    #[error("wall plane {index}: normal {normal:?} is not a finite nonzero vector")]
    BadPlane { index: u32, normal: [f64; 3] },
}

/// The instruction-set builds of [`PoreNetwork::refresh`]. They run the same operations, and
/// IEEE operations round the same at any vector width while the compiler neither reassociates
/// nor fuses them, so every build gives the same bits (`tests/network_digest.rs` compares
/// every build the CPU runs). They differ in how many lanes an instruction takes: two
/// (baseline x86-64, SSE2), four (AVX2) or eight (AVX-512). Measured on the AMD EPYC (Zen 4)
/// VM, full refreshes of the CD packing interleaved in one process: the AVX-512 build takes
/// 0.85–0.88 of the AVX2 build's time (`benches/delaunay.md`, 2026-12-21).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Isa {
    Baseline,
    Avx2,
    /// AVX-512 F, VL, DQ and BW.
    Avx512,
}

impl Isa {
    #[cfg(test)]
    const ALL: [Isa; 3] = [Isa::Baseline, Isa::Avx2, Isa::Avx512];

    /// The widest build this CPU runs: what [`PoreNetwork::refresh`] takes.
    fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            // AVX2 too: the AVX-512 build is compiled with it (every AVX-512 CPU has it,
            // but the build must not rely on that for safety).
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512bw")
            {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }

    /// Whether this CPU runs the build. The builds are ordered so that a CPU that runs one
    /// runs every build before it (`detect` asks for AVX2 before it picks AVX-512).
    fn available(self) -> bool {
        self <= Isa::detect()
    }

    /// The builds this CPU runs, baseline first (for tests and benchmarks that compare them).
    #[cfg(test)]
    fn all_available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.available()).collect()
    }

    /// Its name in benchmark reports: `baseline`, `AVX2`, `AVX-512`.
    fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "AVX2",
            Isa::Avx512 => "AVX-512",
        }
    }
}

/// What [`PoreNetwork::refresh`] recomputes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefreshScope {
    /// Every cell, face and edge.
    All,
    /// The liquid region only: the cells with at least three liquid-eligible vertices (as of
    /// the last [`PoreNetwork::update_eligibility`]), their faces and edges, and the eligible
    /// edges, which is everything the liquid model reads; then the local Delaunay test of the
    /// faces between two such cells.
    ///
    /// Every recomputed value has the bits a full refresh gives it, except the
    /// `FACE_NON_DELAUNAY` bit of a face between a region cell and a cell outside (never an
    /// eligible face), which is left clear. The other elements keep the values of their last
    /// refresh. The report counts the region's elements, and [`PoreNetwork::eligible_defects`]
    /// is the same as after a full refresh.
    ///
    /// This is the per-step refresh of a sample between walls. The wall layers, which the
    /// liquid never reaches, hold the flat and poke-through cells that make a full refresh
    /// costly (on the CD packing of `tests/data`: all 3 129 poke-through cells). Before any
    /// wall is set every element is eligible, and this is the full refresh.
    Region,
}

/// A wall plane n·x = c. [`WallPlane::new`] normalizes n so distances come out in length units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallPlane {
    pub normal: [f64; 3],
    pub offset: f64,
}

impl WallPlane {
    /// Plane `normal · x = offset`; `normal` need not be unit length (both sides are scaled).
    pub fn new(normal: [f64; 3], offset: f64) -> Option<Self> {
        let n = normal.vec3();
        let len = n.norm();
        if !(len.is_finite() && len > 0.0 && offset.is_finite()) {
            return None;
        }
        Some(WallPlane {
            normal: [n.x / len, n.y / len, n.z / len],
            offset: offset / len,
        })
    }

    /// The six axis-aligned planes `margin` beyond the extreme centres of `pts`, in the order
    /// −x, +x, −y, +y, −z, +z side (each normal pointing into the box). With `margin` = R
    /// they stand where the walls of a packing compacted between six walls were. `None` for
    /// an empty set or non-finite input.
    pub fn box_around<P: Point3>(pts: &[P], margin: f64) -> Option<[WallPlane; 6]> {
        let first = pts.first()?.vec3();
        let (mut lo, mut hi) = (first, first);
        for p in pts {
            let v = p.vec3();
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return None;
            }
            lo = lo.inf(&v);
            hi = hi.sup(&v);
        }
        let mut out = [WallPlane {
            normal: [0.0; 3],
            offset: 0.0,
        }; 6];
        for k in 0..3 {
            let mut n = [0.0; 3];
            n[k] = 1.0;
            out[2 * k] = WallPlane::new(n, lo[k] - margin)?;
            out[2 * k + 1] = WallPlane::new(n.map(|x| -x), -(hi[k] + margin))?;
        }
        Some(out)
    }

    /// Unsigned distance from `p` to the plane (exact for a unit normal).
    #[inline]
    pub fn distance(&self, p: Vec3) -> f64 {
        (self.normal.vec3().dot(&p) - self.offset).abs()
    }
}

/// Wall exclusion for liquid structures (paper §2.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallExclusion {
    /// Minimum distance of every vertex centre from every wall plane.
    pub distance: f64,
}

impl WallExclusion {
    /// The paper's d ≈ 2R, in units of the grain radius.
    pub const DEFAULT_RADII: f64 = 2.0;

    /// Default exclusion for grains of radius `radius`: 2R.
    pub fn for_radius(radius: f64) -> Self {
        WallExclusion {
            distance: Self::DEFAULT_RADII * radius,
        }
    }
}

/// Per-cell arrays (indexed by cell id). Equality is bitwise (see [`same_bits`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CellArrays {
    /// Tet volume |V_tet|.
    pub volume: Vec<f64>,
    /// Grain volume in the cell by the sector formula, Σ_v Ω_v R_v³/3.
    pub grain_volume: Vec<f64>,
    /// Pore-body volume max(V_tet − grain_volume, 0); cells where it was negative carry
    /// `CELL_CLAMPED` (always poke-through cells).
    pub pore_volume: Vec<f64>,
    pub circumcentre: Vec<[f64; 3]>,
    pub circumradius: Vec<f64>,
    /// Clearance at the circumcentre, R_circ − max R_v (inscribed pore radius for equal radii).
    pub pore_radius: Vec<f64>,
    /// `CELL_*` bit flags.
    pub flags: Vec<u8>,
    pub eligible: Vec<bool>,
}

/// Per-face arrays (indexed by face id). Equality is bitwise (see [`same_bits`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaceArrays {
    pub area: Vec<f64>,
    pub void_area: Vec<f64>,
    pub throat_radius: Vec<f64>,
    /// `FACE_*` bit flags.
    pub flags: Vec<u8>,
    pub eligible: Vec<bool>,
}

/// Per-edge arrays (indexed by edge id). Equality is bitwise (see [`same_bits`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EdgeArrays {
    /// Centre distance |P_i − P_j|.
    pub length: Vec<f64>,
    /// Surface gap |P_i − P_j| − R_i − R_j (negative: overlap).
    pub gap: Vec<f64>,
    pub eligible: Vec<bool>,
}

/// Whether two value arrays hold the same bits: the equality of the geometry arrays, so that a
/// network equals its copy (and a saved and reloaded one) also where a flat cell's
/// circumcentre is NaN, which `==` on `f64` never equals. It also tells 0.0 from −0.0: state
/// identity in the sense of the determinism contract, not numerical equality.
pub fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl PartialEq for CellArrays {
    fn eq(&self, o: &Self) -> bool {
        // Destructured so that a new field cannot be left out of the comparison.
        let CellArrays {
            volume,
            grain_volume,
            pore_volume,
            circumcentre,
            circumradius,
            pore_radius,
            flags,
            eligible,
        } = self;
        same_bits(volume, &o.volume)
            && same_bits(grain_volume, &o.grain_volume)
            && same_bits(pore_volume, &o.pore_volume)
            && same_bits(circumcentre.as_flattened(), o.circumcentre.as_flattened())
            && same_bits(circumradius, &o.circumradius)
            && same_bits(pore_radius, &o.pore_radius)
            && *flags == o.flags
            && *eligible == o.eligible
    }
}

impl PartialEq for FaceArrays {
    fn eq(&self, o: &Self) -> bool {
        let FaceArrays {
            area,
            void_area,
            throat_radius,
            flags,
            eligible,
        } = self;
        same_bits(area, &o.area)
            && same_bits(void_area, &o.void_area)
            && same_bits(throat_radius, &o.throat_radius)
            && *flags == o.flags
            && *eligible == o.eligible
    }
}

impl PartialEq for EdgeArrays {
    fn eq(&self, o: &Self) -> bool {
        let EdgeArrays {
            length,
            gap,
            eligible,
        } = self;
        same_bits(length, &o.length) && same_bits(gap, &o.gap) && *eligible == o.eligible
    }
}

/// Counters of the last refresh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RefreshReport {
    /// Cells with orient3d ≤ 0 for the current positions (exact sign near zero).
    pub inverted_cells: u32,
    /// Interior faces where a neighbour's far vertex is strictly inside the circumsphere.
    pub non_delaunay_faces: u32,
    pub poke_through_cells: u32,
    pub clamped_cells: u32,
    pub overlap_cells: u32,
    pub poke_through_faces: u32,
}

impl RefreshReport {
    /// Whether the topology no longer is a valid Delaunay triangulation of the positions,
    /// anywhere. In a sample between walls this holds from the first steps of a run: the
    /// centres of a wall layer are coplanar to the solver's tolerance, and the flat cells they
    /// form flip with the smallest motion. Measured on the n5000 dry shear
    /// (`tools/network_strain.rs`): 1 726 inverted cells and 2 860 non-Delaunay faces at
    /// ε_A = 0.07 %; no liquid-eligible cell inverted below ε_A ≈ 1.2 %, while 71 eligible
    /// faces are already non-Delaunay at 0.07 %. [`PoreNetwork::eligible_defects`] counts only
    /// the liquid region.
    pub fn needs_retriangulation(&self) -> bool {
        self.inverted_cells > 0 || self.non_delaunay_faces > 0
    }
}

/// Defects of the last refresh inside the liquid-eligible region (cells and faces whose
/// vertices are all eligible, see [`PoreNetwork::update_eligibility`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EligibleDefects {
    pub inverted_cells: u32,
    pub non_delaunay_faces: u32,
}

impl EligibleDefects {
    /// Whether the topology is no longer Delaunay where liquid may live.
    pub fn needs_retriangulation(&self) -> bool {
        self.inverted_cells > 0 || self.non_delaunay_faces > 0
    }
}

/// Element counts of the liquid region that [`RefreshScope::Region`] recomputes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RegionSize {
    pub cells: u32,
    pub faces: u32,
    pub edges: u32,
    /// Faces given the local Delaunay test (both cells in the region).
    pub delaunay_faces: u32,
}

/// Topology plus per-element geometry. The world saves the topology and the vertex
/// eligibility (`world::Network`); this is the step's derived copy of the rest.
#[derive(Debug, Clone, PartialEq)]
pub struct PoreNetwork {
    topo: Arc<Triangulation>,
    /// Far vertex of each face seen from `face_cells[f][0]` (the vertex of `face_cells[f][1]` not
    /// on the face), or [`NONE`] on the hull: the local Delaunay test needs it every refresh.
    face_far: Vec<u32>,
    cells: CellArrays,
    faces: FaceArrays,
    edges: EdgeArrays,
    vertex_eligible: Vec<bool>,
    last: RefreshReport,
    /// Derived from `topo` and `vertex_eligible` (kept in step by `update_eligibility`).
    region: Region,
}

impl PoreNetwork {
    /// Network on `topo` with geometry computed for `pos` / `radius` (every element eligible
    /// until [`PoreNetwork::update_eligibility`] is called).
    pub fn new<P: Point3>(
        topo: Triangulation,
        pos: &[P],
        radius: &[f64],
    ) -> Result<Self, PoreError> {
        Self::on_shared(Arc::new(topo), None, pos, radius)
    }

    /// Network on a shared topology (the world's) with the given vertex eligibility (None:
    /// every vertex), geometry computed for `pos` / `radius`: the geometry of a saved network.
    pub fn on_shared<P: Point3>(
        topo: Arc<Triangulation>,
        vertex_eligible: Option<&[bool]>,
        pos: &[P],
        radius: &[f64],
    ) -> Result<Self, PoreError> {
        let nv = topo.num_vertices;
        if let Some(ve) = vertex_eligible {
            check_len("vertex eligibility", nv, ve.len())?;
        }
        check_len("positions", nv, pos.len())?;
        check_len("radii", nv, radius.len())?;
        for (i, &r) in radius.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(PoreError::BadRadius {
                    index: i as u32,
                    value: r,
                });
            }
        }
        for (i, p) in pos.iter().enumerate() {
            let v = p.vec3();
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return Err(PoreError::BadPosition {
                    index: i as u32,
                    value: [v.x, v.y, v.z],
                });
            }
        }
        let (nc, nf, ne) = (topo.num_cells(), topo.num_faces(), topo.num_edges());
        let face_far = (0..nf)
            .map(|f| {
                let [_, u] = topo.face_cells[f];
                if u == NONE {
                    NONE
                } else {
                    let tri = topo.faces[f];
                    topo.cells[u as usize]
                        .iter()
                        .copied()
                        .find(|v| !tri.contains(v))
                        .unwrap_or(NONE)
                }
            })
            .collect();
        let mut net = PoreNetwork {
            face_far,
            cells: CellArrays {
                volume: vec![0.0; nc],
                grain_volume: vec![0.0; nc],
                pore_volume: vec![0.0; nc],
                circumcentre: vec![[0.0; 3]; nc],
                circumradius: vec![0.0; nc],
                pore_radius: vec![0.0; nc],
                flags: vec![0; nc],
                eligible: vec![true; nc],
            },
            faces: FaceArrays {
                area: vec![0.0; nf],
                void_area: vec![0.0; nf],
                throat_radius: vec![0.0; nf],
                flags: vec![0; nf],
                eligible: vec![true; nf],
            },
            edges: EdgeArrays {
                length: vec![0.0; ne],
                gap: vec![0.0; ne],
                eligible: vec![true; ne],
            },
            vertex_eligible: vertex_eligible
                .map_or_else(|| vec![true; nv as usize], <[bool]>::to_vec),
            topo,
            last: RefreshReport::default(),
            region: Region::default(),
        };
        net.rebuild_region();
        net.refresh(pos, radius, RefreshScope::All)?;
        Ok(net)
    }

    /// The region and the element eligibility flags, recomputed from the vertex eligibility.
    fn rebuild_region(&mut self) {
        let (region, t, ve, el) = self.region_parts();
        region.rebuild(t, ve, el);
    }

    /// The region and what its walks read and write, borrowed apart.
    fn region_parts(&mut self) -> (&mut Region, &Triangulation, &[bool], Eligible<'_>) {
        let el = Eligible {
            cells: &mut self.cells.eligible,
            faces: &mut self.faces.eligible,
            edges: &mut self.edges.eligible,
        };
        (&mut self.region, &self.topo, &self.vertex_eligible, el)
    }

    /// Triangulates `pos` and builds the network: the usual entry point.
    pub fn build<P: Point3>(pos: &[P], radius: &[f64]) -> Result<Self, NetworkError> {
        let pts: Vec<[f64; 3]> = pos
            .iter()
            .map(|p| {
                let v = p.vec3();
                [v.x, v.y, v.z]
            })
            .collect();
        let topo = Triangulation::build(&pts)?;
        Ok(Self::new(topo, pos, radius)?)
    }

    pub fn topology(&self) -> &Triangulation {
        &self.topo
    }
    /// The topology as shared with the world state.
    pub fn shared_topology(&self) -> &Arc<Triangulation> {
        &self.topo
    }
    pub fn cells(&self) -> &CellArrays {
        &self.cells
    }
    pub fn faces(&self) -> &FaceArrays {
        &self.faces
    }
    pub fn edges(&self) -> &EdgeArrays {
        &self.edges
    }
    pub fn vertex_eligible(&self) -> &[bool] {
        &self.vertex_eligible
    }
    /// Counters of the last [`PoreNetwork::refresh`].
    pub fn last_refresh(&self) -> RefreshReport {
        self.last
    }

    /// Recomputes the stored geometry of `scope` for new positions, keeping the topology.
    /// Allocation-free. Radii must be positive and finite (checked by [`PoreNetwork::new`];
    /// here only lengths are checked, to keep the hot path lean). Runs the widest
    /// instruction-set build of the kernel this CPU has; every build gives the bits of the
    /// scalar reference ([`PoreNetwork::refresh_reference`]).
    pub fn refresh<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        scope: RefreshScope,
    ) -> Result<RefreshReport, PoreError> {
        self.refresh_with(pos, radius, Isa::detect(), scope == RefreshScope::Region)
    }

    /// [`PoreNetwork::refresh`] by the scalar reference build (two-lane baseline code, no
    /// lane finish), which the fast builds are tested against.
    #[doc(hidden)]
    pub fn refresh_reference<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        scope: RefreshScope,
    ) -> Result<RefreshReport, PoreError> {
        self.refresh_with(pos, radius, Isa::Baseline, scope == RefreshScope::Region)
    }

    /// The name of the build [`PoreNetwork::refresh`] runs on this CPU (`baseline`, `AVX2`,
    /// `AVX-512`), so that a benchmark's timings name what they time.
    #[doc(hidden)]
    pub fn refresh_build() -> &'static str {
        Isa::detect().name()
    }

    fn refresh_with<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        isa: Isa,
        region: bool,
    ) -> Result<RefreshReport, PoreError> {
        let nv = self.topo.num_vertices;
        check_len("positions", nv, pos.len())?;
        check_len("radii", nv, radius.len())?;
        if !isa.available() {
            // Not reached: `refresh` takes the detected build, the reference the baseline.
            return self.refresh_with(pos, radius, Isa::Baseline, region);
        }
        let rep = match isa {
            // SAFETY: the CPU has the build's instructions (`Isa::available`).
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.refresh_avx2(pos, radius, region) },
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.refresh_avx512(pos, radius, region) },
            // Off x86-64 only the baseline build is available (`Isa::detect`).
            _ => self.refresh_baseline(pos, radius, region),
        };
        self.last = rep;
        Ok(rep)
    }

    /// The refresh compiled for the baseline instruction set (SSE2 on x86-64: two lanes).
    #[inline(never)]
    fn refresh_baseline<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        region: bool,
    ) -> RefreshReport {
        self.refresh_radii(pos, radius, region, false)
    }

    /// The refresh compiled with AVX2: the lane loops of the cell and face passes run four
    /// cells per instruction instead of two. IEEE operations round the same at any vector
    /// width and the compiler neither reassociates nor fuses, so the results are bitwise those
    /// of `refresh_baseline` (`tests/network_digest.rs`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    fn refresh_avx2<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        region: bool,
    ) -> RefreshReport {
        self.refresh_radii(pos, radius, region, true)
    }

    /// The refresh compiled with AVX-512 (F, VL, DQ, BW): eight lanes per instruction, and byte
    /// lanes for the flags. The same code as `refresh_avx2`, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
    #[inline(never)]
    fn refresh_avx512<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        region: bool,
    ) -> RefreshReport {
        self.refresh_radii(pos, radius, region, true)
    }

    /// One radius for every grain (the common monodisperse case): the passes read it as a
    /// constant instead of gathering it per vertex, and with `wide` (the AVX2 and AVX-512
    /// builds) the full refresh also finishes its faces and cells lane-wise for that radius
    /// ([`lanes::face_finish_lanes`], [`lanes::cell_finish_lanes`]). Same values, so the same
    /// bits. Unequal radii gather a radius per vertex, and their transcendental parts run in
    /// lanes in every build (`unequal` in the passes).
    #[inline(always)]
    fn refresh_radii<P: Point3>(
        &mut self,
        pos: &[P],
        radius: &[f64],
        region: bool,
        wide: bool,
    ) -> RefreshReport {
        match radius.first() {
            Some(&r0) if radius.iter().all(|&r| r == r0) => {
                let lane_finish = if wide { Some(r0) } else { None };
                self.refresh_scope(pos, move |_| r0, lane_finish, false, region)
            }
            _ => self.refresh_scope(pos, |v| radius[v as usize], None, true, region),
        }
    }

    /// The whole network or the liquid region.
    #[inline(always)]
    fn refresh_scope<P: Point3>(
        &mut self,
        pos: &[P],
        rad: impl Fn(u32) -> f64 + Copy,
        lane_finish: Option<f64>,
        unequal: bool,
        region: bool,
    ) -> RefreshReport {
        let t = &self.topo;
        let (nc, nf, ne) = (t.num_cells(), t.num_faces(), t.num_edges());
        if region {
            let r = std::mem::take(&mut self.region);
            let rep = self.refresh_passes(
                pos,
                rad,
                lane_finish,
                unequal,
                [
                    Marked(&r.cells),
                    Marked(&r.faces),
                    Marked(&r.edges),
                    Marked(&r.delaunay),
                ],
            );
            self.region = r;
            rep
        } else {
            self.refresh_passes(
                pos,
                rad,
                lane_finish,
                unequal,
                [Every(nc), Every(nf), Every(ne), Every(nf)],
            )
        }
    }

    /// The refresh passes, with `rad(v)` the radius of grain v. Edges first, then faces, then
    /// cells: each length and face area is computed once and read by the (five or so) cells
    /// sharing it. The passes write through zipped iterators or re-sliced outputs so they need
    /// no bounds checks; they are inlined into the two instruction-set builds above, so a
    /// profile attributes their cost to `refresh_avx2` / `refresh_baseline`.
    #[inline(always)]
    fn refresh_passes<P: Point3, I: Ids>(
        &mut self,
        pos: &[P],
        rad: impl Fn(u32) -> f64 + Copy,
        lane_finish: Option<f64>,
        unequal: bool,
        [cells, faces, edges, delaunay]: [I; 4],
    ) -> RefreshReport {
        let t = &self.topo;
        passes::refresh_edges(t, pos, rad, &mut self.edges, edges);
        let mut rep = RefreshReport {
            poke_through_faces: passes::refresh_faces(
                t,
                pos,
                rad,
                &mut self.faces,
                faces,
                lane_finish,
                unequal,
            ),
            ..RefreshReport::default()
        };
        passes::refresh_cells(
            t,
            pos,
            rad,
            &self.edges,
            &self.faces,
            &mut self.cells,
            &mut rep,
            cells,
            lane_finish,
            unequal,
        );
        rep.non_delaunay_faces = passes::count_non_delaunay(
            t,
            &self.face_far,
            pos,
            &self.cells,
            &mut self.faces.flags,
            delaunay,
        );
        rep
    }

    /// Recomputes liquid eligibility for the wall planes: a vertex is eligible when its centre
    /// is at least `excl.distance` from every plane; an element when all its vertices are.
    /// Also the liquid region of [`RefreshScope::Region`]. Allocation-free after the
    /// first call; where no vertex changes, only the vertex test runs, and where a few do, only
    /// the elements around them are updated.
    pub fn update_eligibility<P: Point3>(
        &mut self,
        pos: &[P],
        planes: &[WallPlane],
        excl: WallExclusion,
    ) -> Result<(), PoreError> {
        check_len("positions", self.topo.num_vertices, pos.len())?;
        for (i, pl) in planes.iter().enumerate() {
            let n = pl.normal.vec3();
            if !(n.norm() > 0.0 && n.norm().is_finite() && pl.offset.is_finite()) {
                return Err(PoreError::BadPlane {
                    index: i as u32,
                    normal: pl.normal,
                });
            }
        }
        let mut changed = std::mem::take(&mut self.region.changed);
        // Room for every vertex: one allocation per network, then none.
        changed.reserve(self.vertex_eligible.len());
        for (v, el) in self.vertex_eligible.iter_mut().enumerate() {
            let x = pos[v].vec3();
            let now = planes.iter().all(|pl| pl.distance(x) >= excl.distance);
            if now != *el {
                changed.push(v as u32);
            }
            *el = now;
        }
        // Element eligibility and the region are functions of the vertex eligibility. In most
        // steps of a run no grain crosses the exclusion distance and nothing else is redone;
        // when a few do, only the elements around them; when many do (the first walls),
        // everything.
        let (region, t, ve, el) = self.region_parts();
        if changed.len() * 16 > ve.len() {
            region.rebuild(t, ve, el);
        } else if !changed.is_empty() {
            region.update(t, ve, el, &changed);
        }
        changed.clear();
        self.region.changed = changed;
        Ok(())
    }

    /// Size of the liquid region (as of the last [`PoreNetwork::update_eligibility`]).
    pub fn region_size(&self) -> RegionSize {
        let r = &self.region;
        RegionSize {
            cells: Region::count(&r.cells),
            faces: Region::count(&r.faces),
            edges: Region::count(&r.edges),
            delaunay_faces: Region::count(&r.delaunay),
        }
    }

    /// Inverted cells and non-Delaunay faces of the last refresh among the liquid-eligible
    /// ones: the re-triangulation criterion for a sample between walls, whose wall layers make
    /// the global counts of [`RefreshReport`] non-zero almost at once. One pass over the cell
    /// and face flags (no allocation); eligibility as of the last
    /// [`PoreNetwork::update_eligibility`].
    pub fn eligible_defects(&self) -> EligibleDefects {
        let count = |flags: &[u8], eligible: &[bool], bit: u8| {
            flags
                .iter()
                .zip(eligible)
                .map(|(&f, &e)| u32::from(e & (f & bit != 0)))
                .sum()
        };
        EligibleDefects {
            inverted_cells: count(&self.cells.flags, &self.cells.eligible, CELL_INVERTED),
            non_delaunay_faces: count(&self.faces.flags, &self.faces.eligible, FACE_NON_DELAUNAY),
        }
    }

    /// Cells with at least one locally non-Delaunay face at the last refresh (its neighbour's
    /// far vertex strictly inside its circumsphere, or its far vertex inside the neighbour's:
    /// the same test seen from either side), i.e. the cells a re-triangulation would change
    /// around those faces. Computed on demand from the face flags (one pass over the cells'
    /// faces), since [`RefreshReport::non_delaunay_faces`] already tells whether there are any.
    pub fn non_delaunay_cells(&self) -> u32 {
        let flags = &self.faces.flags;
        self.topo
            .cell_faces
            .iter()
            .map(|cf| {
                u32::from(
                    cf.iter()
                        .any(|&f| flags[f as usize] & FACE_NON_DELAUNAY != 0),
                )
            })
            .sum()
    }

    /// Whether liquid structures may live in cell `c`: wall-eligible and not degenerate.
    pub fn cell_liquid_ok(&self, c: u32) -> bool {
        let c = c as usize;
        self.cells.eligible[c] && self.cells.flags[c] & CELL_DEGENERATE == 0
    }

    /// All angles of cell `c` for positions `pos` (on demand; not stored).
    pub fn cell_detail<P: Point3>(&self, c: u32, pos: &[P], radius: &[f64]) -> CellDetail {
        let w = self.topo.cells[c as usize];
        formulas::cell_detail(
            w.map(|v| pos[v as usize].vec3()),
            w.map(|v| radius[v as usize]),
        )
    }

    /// All angles of face `f` for positions `pos` (on demand; not stored).
    pub fn face_detail<P: Point3>(&self, f: u32, pos: &[P], radius: &[f64]) -> FaceDetail {
        let w = self.topo.faces[f as usize];
        formulas::face_detail(
            w.map(|v| pos[v as usize].vec3()),
            w.map(|v| radius[v as usize]),
        )
    }

    /// Volume of the convex hull from its boundary faces alone (divergence theorem: signed cones
    /// from one apex), independent of how the interior is cut into cells.
    ///
    /// Conditioning: a cone's determinant is computed as (apex edge) · (face edge × face edge),
    /// the two face edges from the face vertex opposite its longest edge, so a long thin hull
    /// face (towards a far outlier) still has an accurate normal; and the apex is the hull
    /// vertex farthest from the hull's vertex centroid, so the cones of the faces around a far
    /// outlier vanish instead of cancelling. For 50 random points in a box of side 10 and one
    /// at (1e12, 1e12, 1e12), cones from the centroid gave 5.0e16 against the exact 5.8e13.
    /// `tests/pore_geometry.rs` checks 1e-14 against the exact volume of integer points with
    /// one or two such outliers: it fails with cones from the centroid (the old code at 1e6,
    /// this formula at 1e9) and with the base at the face's first vertex; an apex at the first
    /// hull vertex instead of the farthest one passes it.
    pub fn hull_volume<P: Point3>(&self, pos: &[P]) -> f64 {
        /// Even permutations bringing slot b to the front: the determinant keeps its sign.
        const TO_FRONT: [[usize; 4]; 4] = [[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]];
        let t = &self.topo;
        let p = |v: u32| pos[v as usize].vec3();
        let hull: Vec<u32> = (0..t.num_faces() as u32)
            .filter(|&f| t.face_on_hull(f))
            .collect();
        let mut centroid = Vec3::zeros();
        let mut m = 0usize;
        for &f in &hull {
            for &v in &t.faces[f as usize] {
                centroid += p(v);
                m += 1;
            }
        }
        let centroid = centroid / m.max(1) as f64;
        // Farthest hull vertex, the first in face order on ties.
        let mut apex = (NONE, -1.0);
        for &f in &hull {
            for &v in &t.faces[f as usize] {
                let d = (p(v) - centroid).norm_squared();
                if d > apex.1 {
                    apex = (v, d);
                }
            }
        }
        let apex = apex.0;
        if apex == NONE {
            return f64::NAN; // non-finite positions
        }
        let mut vol = 0.0;
        for &f in &hull {
            if t.faces[f as usize].contains(&apex) {
                continue; // a flat cone
            }
            let c = t.face_cells[f as usize][0] as usize;
            let k = t.cell_faces[c].iter().position(|&x| x == f).unwrap_or(0);
            // The cone is the cell with its inner vertex (slot k) replaced by the apex: it keeps
            // the cell's orientation (positive = right-handed det < 0).
            let w = t.cells[c];
            let mut q = w.map(p);
            q[k] = p(apex);
            // Base: the face vertex opposite the face's longest edge.
            let face = formulas::OPP[k];
            let opposite_edge =
                |i: usize| (q[face[(i + 1) % 3]] - q[face[(i + 2) % 3]]).norm_squared();
            let mut base = 0;
            for i in 1..3 {
                if opposite_edge(i) > opposite_edge(base) {
                    base = i;
                }
            }
            let perm = TO_FRONT[face[base]];
            let e = [1, 2, 3].map(|i| q[perm[i]] - q[perm[0]]);
            // det[e0, e1, e2] with the apex edge dotted (cyclic order keeps the value).
            let j = (1..4).position(|i| perm[i] == k).unwrap_or(0);
            let (a, f1, f2) = (e[j], e[(j + 1) % 3], e[(j + 2) % 3]);
            let det = a.dot(&f1.cross(&f2));
            vol += -det / 6.0;
        }
        vol
    }

    /// Σ of the stored pore-body volumes.
    pub fn total_pore_volume(&self) -> f64 {
        self.cells.pore_volume.iter().sum()
    }
    /// Σ of the stored tet volumes.
    pub fn total_cell_volume(&self) -> f64 {
        self.cells.volume.iter().sum()
    }
    /// Σ of the grain volume inside each cell (sectors). Each grain contributes R³/3 times its
    /// total solid angle, so an interior grain counts exactly 4πR³/3 even where single cells
    /// are degenerate (a poke-through moves grain volume between neighbouring cells; only the
    /// clamping in [`CellArrays::pore_volume`] changes totals).
    pub fn total_grain_volume(&self) -> f64 {
        self.cells.grain_volume.iter().sum()
    }
}

/// Error of [`PoreNetwork::build`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetworkError {
    #[error(transparent)]
    Delaunay(#[from] crate::geometry::delaunay::DelaunayError),
    #[error(transparent)]
    Pore(#[from] PoreError),
}

fn check_len(what: &'static str, expected: u32, got: usize) -> Result<(), PoreError> {
    if got == expected as usize {
        Ok(())
    } else {
        Err(PoreError::Length {
            what,
            expected,
            got,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every instruction-set build this CPU runs gives the scalar reference's bits, for both
    /// scopes, equal and unequal radii (tests/network_digest.rs checks the dispatched build on
    /// real packings).
    #[test]
    fn every_build_gives_the_reference_bits() {
        let mut x = 2024u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        // Jittered simple-cubic centres, spacing 2.2, R about 1, moved by up to ±0.05 after
        // the build.
        let m = 6;
        let mut pts = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    let c = [i, j, k].map(|a| 2.2 * a as f64);
                    pts.push([0, 1, 2].map(|a| c[a] + 0.2 * (next() - 0.5)));
                }
            }
        }
        let moved: Vec<[f64; 3]> = pts
            .iter()
            .map(|p| p.map(|c| c + 0.1 * (next() - 0.5)))
            .collect();
        let planes = WallPlane::box_around(&pts, 1.0).unwrap();
        for unequal in [false, true] {
            let radius: Vec<f64> = (0..pts.len())
                .map(|_| if unequal { 0.9 + 0.1 * next() } else { 1.0 })
                .collect();
            let mut base = PoreNetwork::build(&pts, &radius).unwrap();
            base.update_eligibility(&moved, &planes, WallExclusion::for_radius(1.0))
                .unwrap();
            let size = base.region_size();
            assert!(size.cells > 0 && (size.cells as usize) < base.topology().num_cells());
            for scope in [RefreshScope::All, RefreshScope::Region] {
                let mut reference = base.clone();
                reference.refresh_reference(&moved, &radius, scope).unwrap();
                for isa in Isa::all_available() {
                    let mut net = base.clone();
                    net.refresh_with(&moved, &radius, isa, scope == RefreshScope::Region)
                        .unwrap();
                    assert!(
                        net == reference,
                        "{isa:?} {scope:?} unequal radii {unequal}"
                    );
                }
                let mut dispatched = base.clone();
                dispatched.refresh(&moved, &radius, scope).unwrap();
                assert!(dispatched == reference, "{scope:?}");
            }
        }
        assert_eq!(Isa::ALL[0], Isa::Baseline);
        assert!(Isa::Baseline.available());
    }
}
