//! Stage 6, cluster pressures: each cluster's Laplace pressure from its stored volume, by
//! solving V_c(ΔP) = V_stored (liquid_model.md §4), with the volume–pressure relation of the
//! seed (paper §2.2.2):
//!
//! ```text
//! V_c(ΔP) = Σ_{filled cells} V_pore + Σ_{menisci (t, c)} [ V_cyl,t(R_men) + (0.5 + ε) Σ_{bridges b of t} V_b(ΔP, S_b) ]
//! R_men = c_men γ / |ΔP|,   V_cyl,t = π R_cyl,t² H_men,t
//! ```
//!
//! A meniscus is a filled face seen from a side cell that is not filled: a throat with gas on
//! both sides (trimer-type) has two, by the mirror symmetry of the construction with the same
//! apex height; a face bounding a filled cell has one; a face between two filled cells none.
//! The bridge volumes are the exact Young–Laplace bridges at the cluster's pressure and each
//! edge's own gap, on the stable branch (none, i.e. 0, where no stable bridge exists at that
//! suction: brief §3.1). A bridge on two filled throats is counted by each of their menisci, as
//! the seed's sum is written.
//!
//! **Apex heights.** A trimer-type meniscus's H_men is clipped at 0, so the relation stays
//! continuous where it passes its throat plane; d1 drains such a throat long before
//! (H_men < κR). A meniscus bounding a filled cell may bulge back through its throat
//! (H_men < 0, brief §3.2 \[PROPOSED\]) down to −R_men where its centre reaches the throat
//! plane (h_O = 0, the d2 limit); below that radius no meniscus exists and the relation goes
//! on as −R_men, so V_c stays continuous and monotone while d2 drains the cell.
//!
//! **Monotonicity and the solve.** For fixed geometry every term grows with R_men (H_men grows,
//! stable bridges fill as the suction falls), so V_c is non-decreasing in R_men and the solve
//! is a bracketed Brent root in ln R_men on [R_lo, R_hi]: R_hi = 5 R_max (the brief's bracket
//! end, where unequal radii still keep the relation monotone), R_lo = R_min/100 (every throat
//! far below its drainage level). Above R_hi the cluster is over-full ([`Clamp::OverFull`]: the
//! pressure is held at R_hi and imbibition decides); below R_lo under-full (drainage decides).
//!
//! Units are the scenario's (lengths, γ); the bridge table is read in its own (R1 = 1, γ = 1).

use super::body::Prepared;
use super::laws::bridge_table::BridgeTable;
use super::laws::gladkikh2005::{self, Meniscus, Throat};
use super::laws::BridgeError;
use crate::geometry::pore::PoreNetwork;
use crate::math::{ln, Vec3};
use crate::params::{ClusterParams, CylinderRadius, LiquidParams};
use crate::world::{Clamp, World};

/// The bridge of one edge at a given pressure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EdgeBridge {
    /// Volume (0 where no stable bridge exists at this suction and gap).
    pub volume: f64,
    /// Filling half-angle on the edge's first and second grain (rad).
    pub delta: [f64; 2],
}

/// One side of a filled throat at a given pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    /// Meniscus apex height above the throat plane (may be negative; NaN without a meniscus).
    pub h_men: f64,
}

/// The liquid body of a cluster: its filled faces and filled cells (both sorted).
#[derive(Clone, Copy, Debug)]
pub struct Body<'a> {
    pub faces: &'a [u32],
    pub cells: &'a [u32],
}

impl<'a> Body<'a> {
    pub fn of(c: &'a crate::world::Cluster) -> Body<'a> {
        Body {
            faces: &c.faces,
            cells: &c.cells,
        }
    }
    pub fn faces(faces: &'a [u32]) -> Body<'a> {
        Body { faces, cells: &[] }
    }
    pub fn filled(&self, cell: u32) -> bool {
        self.cells.binary_search(&cell).is_ok()
    }
}

/// How many of a face's two sides are filled cells of the body (0: trimer-type, two menisci;
/// 1: one meniscus bounding a filled cell; 2: interior, none). A hull side is never filled.
pub fn filled_sides(topo: &crate::geometry::delaunay::Triangulation, body: &Body, f: u32) -> u32 {
    topo.face_cells[f as usize]
        .iter()
        .filter(|&&c| c != crate::geometry::delaunay::NONE && body.filled(c))
        .count() as u32
}

/// What the cluster model reads besides the world: the liquid parameters, the pore geometry
/// and the exact bridge table at the run's contact angle.
pub struct Laws<'a> {
    pub liquid: &'a LiquidParams,
    pub clusters: ClusterParams,
    pub pores: &'a PoreNetwork,
    pub table: &'a BridgeTable,
    /// Per network edge, the top of its bridge branch at the current gap (NaN: not yet
    /// computed). The geometry is fixed while a `Laws` lives (one stage), so a value once
    /// computed holds; it is a function of the positions only, never of the order of use.
    tops: std::cell::RefCell<Vec<f64>>,
    /// Per face, the radii below which it drains: [d1 (trimer-type), d2 (bounding a filled
    /// cell)] (NaN: not yet computed); cached like `tops`.
    drain: std::cell::RefCell<Vec<[f64; 2]>>,
}

impl<'a> Laws<'a> {
    pub fn new(
        liquid: &'a LiquidParams,
        pores: &'a PoreNetwork,
        table: &'a BridgeTable,
    ) -> Laws<'a> {
        Laws {
            liquid,
            clusters: liquid.clusters,
            pores,
            table,
            tops: std::cell::RefCell::new(Vec::new()),
            drain: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// The radius R_men below which face `f` drains: by d1 (`one_sided` false: H_men < κR̄)
    /// or by d2 (`one_sided`: h_O² ≤ 0, the entry radius; 0 on a poke-through face, which
    /// never drains a cell). ∞ where the construction finds no threshold (it always drains).
    /// Cached per face.
    pub fn drain_radius(&self, world: &World, f: u32, one_sided: bool) -> f64 {
        let k = one_sided as usize;
        {
            let mut d = self.drain.borrow_mut();
            if d.is_empty() {
                d.resize(self.pores.topology().num_faces(), [f64::NAN; 2]);
            }
            let x = d[f as usize][k];
            if !x.is_nan() {
                return x;
            }
        }
        let theta = self.liquid.contact_angle;
        let x = if one_sided
            && self.pores.faces().flags[f as usize] & crate::geometry::pore::FACE_POKE_THROUGH != 0
        {
            0.0
        } else {
            match self.throat(world, f) {
                Ok(t) if one_sided => gladkikh2005::entry_radius(&t, theta).ok().flatten(),
                Ok(t) => {
                    let h = self.clusters.drainage_height * self.mean_radius(world, f);
                    gladkikh2005::radius_at_height(&t, theta, h).ok().flatten()
                }
                Err(_) => None,
            }
            .unwrap_or(f64::INFINITY)
        };
        self.drain.borrow_mut()[f as usize][k] = x;
        x
    }

    /// The largest suction (table units, u = −ΔP R1/γ) with a stable bridge between grains
    /// `a`, `b` at gap `s` and ratio `r` (table units): cached per network edge.
    pub fn branch_top(&self, a: u32, b: u32, s: f64, r: f64) -> Result<f64, BridgeError> {
        let topo = self.pores.topology();
        let Some(e) = topo.find_edge(a.min(b), a.max(b)) else {
            return self.table.max_suction(s, r);
        };
        let mut tops = self.tops.borrow_mut();
        if tops.is_empty() {
            tops.resize(topo.num_edges(), f64::NAN);
        }
        let t = tops[e as usize];
        if !t.is_nan() {
            return Ok(t);
        }
        let t = self.table.max_suction(s, r)?;
        tops[e as usize] = t;
        Ok(t)
    }

    /// π R_cyl² of face `f` (R_cyl by `liquid.cylinder_radius`).
    pub fn cylinder_area(&self, f: u32) -> f64 {
        let fa = self.pores.faces();
        let r_cyl = match self.clusters.cylinder {
            CylinderRadius::InscribedThroat => fa.throat_radius[f as usize],
            CylinderRadius::VoidAreaEquivalent => {
                (fa.void_area[f as usize] / std::f64::consts::PI).sqrt()
            }
        }
        .max(0.0);
        std::f64::consts::PI * r_cyl * r_cyl
    }

    /// R_men of a meniscus at pressure `dp` (< 0).
    pub fn r_men(&self, dp: f64) -> f64 {
        self.clusters.curvature * self.liquid.surface_tension / -dp
    }

    /// ΔP of a meniscus of radius `r_men`.
    pub fn pressure_of(&self, r_men: f64) -> f64 {
        -self.clusters.curvature * self.liquid.surface_tension / r_men
    }

    /// The bridge on grains (a, b) at pressure `dp`, at the gap of the current positions.
    pub fn bridge(
        &self,
        world: &World,
        a: usize,
        b: usize,
        dp: f64,
    ) -> Result<EdgeBridge, BridgeError> {
        let p = &world.particles;
        let (ra, rb) = (p.radius[a], p.radius[b]);
        let r1 = ra.max(rb);
        let s = (super::gap(world, a, b) / r1).max(0.0);
        let u = -dp * r1 / self.liquid.surface_tension;
        match self.table.at_pressure(u, s, ra.min(rb) / r1)? {
            None => Ok(EdgeBridge::default()),
            Some(pb) => {
                let (d1, d2) = (pb.delta1, pb.delta2);
                let (da, db) = if ra >= rb { (d1, d2) } else { (d2, d1) };
                let vol = pb.volume;
                Ok(EdgeBridge {
                    volume: vol * r1 * r1 * r1,
                    delta: [da, db],
                })
            }
        }
    }

    /// The three grains of face `f` (sorted ids).
    pub fn face_grains(&self, f: u32) -> [u32; 3] {
        self.pores.topology().faces[f as usize]
    }

    /// The throat of face `f` (its meniscus facing the face's first cell; by the mirror
    /// symmetry of the construction the other side's meniscus has the same height and forces).
    pub fn throat(&self, world: &World, f: u32) -> Result<Throat, BridgeError> {
        self.throat_toward(world, f, self.pores.topology().face_cells[f as usize][0])
    }

    /// The throat of face `f` with its meniscus facing `cell` (one of the face's cells), and
    /// that cell's fourth grain.
    pub fn throat_toward(&self, world: &World, f: u32, cell: u32) -> Result<Throat, BridgeError> {
        let topo = self.pores.topology();
        let g = topo.faces[f as usize];
        let p = &world.particles;
        let at = |v: u32| {
            let x = p.pos[v as usize];
            [x.x, x.y, x.z]
        };
        let fourth = self.fourth(f, cell);
        Ok(Throat::new(
            g.map(at),
            g.map(|v| p.radius[v as usize]),
            at(fourth),
        )?)
    }

    /// The vertex of `cell` that is not on face `f`.
    pub fn fourth(&self, f: u32, cell: u32) -> u32 {
        let topo = self.pores.topology();
        let g = topo.faces[f as usize];
        let verts = topo.cells[cell as usize];
        verts
            .into_iter()
            .find(|v| !g.contains(v))
            .unwrap_or(verts[0])
    }

    /// The meniscus of face `f` at radius `r_men` (None: no meniscus, h_O² < 0).
    pub fn meniscus(
        &self,
        world: &World,
        f: u32,
        r_men: f64,
    ) -> Result<Option<Meniscus>, BridgeError> {
        let t = self.throat(world, f)?;
        Ok(gladkikh2005::meniscus(
            &t,
            r_men,
            self.liquid.contact_angle,
        )?)
    }

    /// One side of face `f` at radius `r_men`: its apex height (NaN without a meniscus); the
    /// volumes are [`super::body::Prepared`]'s.
    pub fn side(&self, world: &World, f: u32, r_men: f64) -> Side {
        let h_men = match self.meniscus(world, f, r_men) {
            Ok(Some(m)) => m.h_men,
            _ => f64::NAN,
        };
        Side { h_men }
    }

    /// V_c(ΔP) of a cluster's body (liquid_model.md §4).
    pub fn cluster_volume(&self, world: &World, body: Body, dp: f64) -> Result<f64, BridgeError> {
        Prepared::new(self, world, body, &[])?.volume(self, dp)
    }

    /// The largest and smallest radius of the throats' grains.
    fn radius_range(&self, world: &World, faces: &[u32]) -> (f64, f64) {
        let p = &world.particles;
        let mut lo = f64::INFINITY;
        let mut hi: f64 = 0.0;
        for &f in faces {
            for v in self.face_grains(f) {
                let r = p.radius[v as usize];
                lo = lo.min(r);
                hi = hi.max(r);
            }
        }
        (lo, hi)
    }

    /// The pressure at which `body` (plus `extra` bridges freed from it, when splitting)
    /// holds `volume`: ΔP and how the solve ended.
    pub fn solve(
        &self,
        world: &World,
        body: Body,
        extra: &[(usize, usize)],
        volume: f64,
    ) -> Result<(f64, Clamp), BridgeError> {
        self.solve_near(world, body, extra, volume, None)
    }

    /// [`Laws::solve`] starting from the cluster's last pressure `guess`: a bracket of
    /// ±1e-4 in ln R_men around it, widened ×16 up to three times, then the whole range. The
    /// grains move little in a step, so the root is usually inside the first bracket and
    /// Brent needs a few evaluations instead of ≈ 40 over the whole range (the same root to
    /// its tolerance; deterministic, since the guess is saved state).
    pub fn solve_near(
        &self,
        world: &World,
        body: Body,
        extra: &[(usize, usize)],
        volume: f64,
        guess: Option<f64>,
    ) -> Result<(f64, Clamp), BridgeError> {
        let (rmin, rmax) = if body.faces.is_empty() {
            let p = &world.particles;
            extra
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), &(a, b)| {
                    let (ra, rb) = (p.radius[a], p.radius[b]);
                    (lo.min(ra).min(rb), hi.max(ra).max(rb))
                })
        } else {
            self.radius_range(world, body.faces)
        };
        let prepared = std::cell::RefCell::new(Prepared::new(self, world, body, extra)?);
        let total =
            |dp: f64| -> Result<f64, BridgeError> { prepared.borrow_mut().volume(self, dp) };
        let (x_lo, x_hi) = (ln(rmin / 100.0), ln(5.0 * rmax));
        let at = |x: f64| self.pressure_of(crate::math::exp(x));
        if let Some(g) = guess.filter(|g| g.is_finite() && *g < 0.0) {
            let x0 = ln(self.r_men(g));
            let mut h = 1e-4;
            for _ in 0..4 {
                let (a, b) = ((x0 - h).max(x_lo), (x0 + h).min(x_hi));
                if a < b {
                    let (fa, fb) = (total(at(a))? - volume, total(at(b))? - volume);
                    if fa < 0.0 && fb > 0.0 {
                        let x = crate::math::roots::brent_root(
                            |x| total(at(x)).map(|v| v - volume),
                            a,
                            b,
                            fa,
                            fb,
                            1e-15,
                            200,
                        )?;
                        return Ok((at(x), Clamp::Solved));
                    }
                }
                h *= 16.0;
            }
        }
        let f_hi = total(at(x_hi))? - volume;
        if f_hi <= 0.0 {
            return Ok((at(x_hi), Clamp::OverFull));
        }
        let f_lo = total(at(x_lo))? - volume;
        if f_lo >= 0.0 {
            return Ok((at(x_lo), Clamp::UnderFull));
        }
        let x = crate::math::roots::brent_root(
            |x| total(at(x)).map(|v| v - volume),
            x_lo,
            x_hi,
            f_lo,
            f_hi,
            1e-15,
            200,
        )?;
        Ok((at(x), Clamp::Solved))
    }

    /// The forces of face `f`'s `menisci` (2: trimer-type, 1: bounding a filled cell) on its
    /// three grains at pressure `dp`: each pulls grain v towards the throat's power point with
    /// |ΔP|·A_eff,v (liquid_model.md §3.2); two sides' forces are equal (mirror images in the
    /// face plane). None without a meniscus.
    pub fn meniscus_forces(
        &self,
        world: &World,
        f: u32,
        menisci: u32,
        dp: f64,
    ) -> Result<Option<[(u32, Vec3); 3]>, BridgeError> {
        let t = self.throat(world, f)?;
        let Some(m) = gladkikh2005::meniscus(&t, self.r_men(dp), self.liquid.contact_angle)? else {
            return Ok(None);
        };
        let g = self.face_grains(f);
        let mut delta = [[0.0; 3]; 3];
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            let e = self.bridge(world, g[a] as usize, g[b] as usize, dp)?;
            delta[a][b] = e.delta[0];
            delta[b][a] = e.delta[1];
        }
        let mf = gladkikh2005::meniscus_forces(&t, &m, &delta, -dp)?;
        let mut out = [(0, Vec3::zeros()); 3];
        let k = menisci as f64;
        for v in 0..3 {
            let x = mf.force[v];
            out[v] = (g[v], Vec3::new(k * x[0], k * x[1], k * x[2]));
        }
        Ok(Some(out))
    }

    /// Whether the meniscus of face `f` bounding a filled cell has passed its entry radius at
    /// `r_men` (d2, the Haines jump: its centre reached the throat plane, h_O² ≤ 0, so no
    /// meniscus holds the pore's liquid any more).
    pub fn haines(&self, world: &World, f: u32, r_men: f64) -> bool {
        !matches!(self.meniscus(world, f, r_men), Ok(Some(m)) if m.h_o > 0.0)
    }

    /// Whether a face's meniscus drains at radius `r_men` (d1: H_men < κ R̄, R̄ the mean radius
    /// of the throat's grains; no meniscus at all drains too).
    pub fn drains(&self, world: &World, f: u32, r_men: f64) -> bool {
        let side = self.side(world, f, r_men);
        let rbar = self.mean_radius(world, f);
        // NaN (no meniscus) drains.
        side.h_men.is_nan() || side.h_men < self.clusters.drainage_height * rbar
    }

    /// R̄: the mean radius of face `f`'s grains.
    fn mean_radius(&self, world: &World, f: u32) -> f64 {
        let p = &world.particles;
        self.face_grains(f)
            .iter()
            .map(|&v| p.radius[v as usize])
            .sum::<f64>()
            / 3.0
    }
}

/// Unit vector from grain a to grain b.
pub fn direction(world: &World, a: usize, b: usize) -> Vec3 {
    let d = world.particles.pos[b] - world.particles.pos[a];
    d / d.norm()
}

/// Stage 6: every cluster's pressure re-solved at its stored volume on the new positions
/// (liquid_model.md §4 "when to re-solve" (a)). Returns how many solves clamped.
pub fn resolve_all(world: &mut World, laws: &Laws) -> Result<u32, BridgeError> {
    let Some(mut liq) = world.liquid.take() else {
        return Ok(0);
    };
    let mut clamped = 0;
    let mut r = Ok(());
    for c in &mut liq.clusters {
        let guess = (c.clamp == Clamp::Solved).then_some(c.pressure);
        match laws.solve_near(world, Body::of(c), &[], c.volume, guess) {
            Ok((p, clamp)) => {
                c.pressure = p;
                c.clamp = clamp;
                clamped += (clamp != Clamp::Solved) as u32;
            }
            Err(e) => {
                r = Err(e);
                break;
            }
        }
    }
    world.liquid = Some(liq);
    r.map(|_| clamped)
}
