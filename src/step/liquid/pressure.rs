//! Stage 6, cluster pressures: each cluster's Laplace pressure from its stored volume, by
//! solving V_c(ΔP) = V_stored (liquid_model.md §4), with the volume–pressure relation of the
//! seed (paper §2.2.2):
//!
//! ```text
//! V_c(ΔP) = Σ_{filled throats t} Σ_{menisci of t} [ V_cyl,t(R_men) + (0.5 + ε) Σ_{bridges b of t} V_b(ΔP, S_b) ]
//! R_men = c_men γ / |ΔP|,   V_cyl,t = π R_cyl,t² max(H_men,t, 0)
//! ```
//!
//! A throat with gas on both sides (every filled throat until filled pores exist) has two
//! menisci; by the mirror symmetry of the construction both have the same apex height. The
//! bridge volumes are the exact Young–Laplace bridges at the cluster's pressure and each edge's
//! own gap, on the stable branch (none, i.e. 0, where no stable bridge exists at that suction:
//! brief §3.1). A bridge on two filled throats is counted by each of their menisci, as the
//! seed's sum is written.
//!
//! **Monotonicity and the solve.** For fixed geometry every term grows with R_men (H_men grows,
//! stable bridges fill as the suction falls), so V_c is non-decreasing in R_men and the solve
//! is a bracketed Brent root in ln R_men on [R_lo, R_hi]: R_hi = 5 R_max (the brief's bracket
//! end, where unequal radii still keep the relation monotone), R_lo = R_min/100 (every throat
//! far below its drainage level). Above R_hi the cluster is over-full ([`Clamp::OverFull`]: the
//! pressure is held at R_hi and imbibition decides); below R_lo under-full (drainage decides).
//! H_men is clipped at 0 so the relation stays continuous where a meniscus passes its throat
//! plane; d1 drains such a throat long before (H_men < κR).
//!
//! Units are the scenario's (lengths, γ); the bridge table is read in its own (R1 = 1, γ = 1).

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
    /// Cylinder volume π R_cyl² max(H_men, 0).
    pub v_cyl: f64,
}

/// What the cluster model reads besides the world: the liquid parameters, the pore geometry
/// and the exact bridge table at the run's contact angle.
pub struct Laws<'a> {
    pub liquid: &'a LiquidParams,
    pub clusters: ClusterParams,
    pub pores: &'a PoreNetwork,
    pub table: &'a BridgeTable,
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
        }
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
        let topo = self.pores.topology();
        let g = topo.faces[f as usize];
        let p = &world.particles;
        let at = |v: u32| {
            let x = p.pos[v as usize];
            [x.x, x.y, x.z]
        };
        let cell = topo.cells[topo.face_cells[f as usize][0] as usize];
        let fourth = cell.into_iter().find(|v| !g.contains(v)).unwrap_or(cell[0]);
        Ok(Throat::new(
            g.map(at),
            g.map(|v| p.radius[v as usize]),
            at(fourth),
        )?)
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

    /// One side of face `f` at radius `r_men`: apex height (NaN without a meniscus) and the
    /// cylinder volume.
    pub fn side(&self, world: &World, f: u32, r_men: f64) -> Side {
        let h = match self.meniscus(world, f, r_men) {
            Ok(Some(m)) => m.h_men,
            _ => f64::NAN,
        };
        let fa = self.pores.faces();
        let r_cyl = match self.clusters.cylinder {
            CylinderRadius::InscribedThroat => fa.throat_radius[f as usize],
            CylinderRadius::VoidAreaEquivalent => {
                (fa.void_area[f as usize] / std::f64::consts::PI).sqrt()
            }
        }
        .max(0.0);
        let v_cyl = if h > 0.0 {
            std::f64::consts::PI * r_cyl * r_cyl * h
        } else {
            0.0
        };
        Side { h_men: h, v_cyl }
    }

    /// The volume of a throat's two menisci at pressure `dp` with its bridges' volumes `vb`.
    fn throat_volume(&self, side: Side, vb: [f64; 3]) -> f64 {
        let e = 0.5 + self.clusters.excess;
        2.0 * (side.v_cyl + e * (vb[0] + vb[1] + vb[2]))
    }

    /// V_c(ΔP) of the throats `faces` (liquid_model.md §4).
    pub fn cluster_volume(
        &self,
        world: &World,
        faces: &[u32],
        dp: f64,
    ) -> Result<f64, BridgeError> {
        let r_men = self.r_men(dp);
        let mut v = 0.0;
        for &f in faces {
            let g = self.face_grains(f).map(|x| x as usize);
            let side = self.side(world, f, r_men);
            let mut vb = [0.0; 3];
            for (k, (a, b)) in [(g[0], g[1]), (g[0], g[2]), (g[1], g[2])]
                .into_iter()
                .enumerate()
            {
                vb[k] = self.bridge(world, a, b, dp)?.volume;
            }
            v += self.throat_volume(side, vb);
        }
        Ok(v)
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

    /// The pressure at which `faces` (plus `extra` bridges freed from them, when splitting)
    /// hold `volume`: ΔP and how the solve ended.
    pub fn solve(
        &self,
        world: &World,
        faces: &[u32],
        extra: &[(usize, usize)],
        volume: f64,
    ) -> Result<(f64, Clamp), BridgeError> {
        self.solve_near(world, faces, extra, volume, None)
    }

    /// [`Laws::solve`] starting from the cluster's last pressure `guess`: a bracket of
    /// ±1e-4 in ln R_men around it, widened ×16 up to three times, then the whole range. The
    /// grains move little in a step, so the root is usually inside the first bracket and
    /// Brent needs a few evaluations instead of ≈ 40 over the whole range (the same root to
    /// its tolerance; deterministic, since the guess is saved state).
    pub fn solve_near(
        &self,
        world: &World,
        faces: &[u32],
        extra: &[(usize, usize)],
        volume: f64,
        guess: Option<f64>,
    ) -> Result<(f64, Clamp), BridgeError> {
        let (rmin, rmax) = if faces.is_empty() {
            let p = &world.particles;
            extra
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), &(a, b)| {
                    let (ra, rb) = (p.radius[a], p.radius[b]);
                    (lo.min(ra).min(rb), hi.max(ra).max(rb))
                })
        } else {
            self.radius_range(world, faces)
        };
        let total = |dp: f64| -> Result<f64, BridgeError> {
            let mut v = self.cluster_volume(world, faces, dp)?;
            for &(a, b) in extra {
                v += self.bridge(world, a, b, dp)?.volume;
            }
            Ok(v)
        };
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

    /// The forces of face `f`'s two menisci on its three grains at pressure `dp`: each pulls
    /// grain v towards the throat's power point with |ΔP|·A_eff,v (liquid_model.md §3.2); the
    /// two sides' forces are equal (mirror images in the face plane). None without a meniscus.
    pub fn meniscus_forces(
        &self,
        world: &World,
        f: u32,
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
        for v in 0..3 {
            let x = mf.force[v];
            out[v] = (g[v], Vec3::new(2.0 * x[0], 2.0 * x[1], 2.0 * x[2]));
        }
        Ok(Some(out))
    }

    /// Whether a face's meniscus drains at radius `r_men` (d1: H_men < κ R̄, R̄ the mean radius
    /// of the throat's grains; no meniscus at all drains too).
    pub fn drains(&self, world: &World, f: u32, r_men: f64) -> bool {
        let side = self.side(world, f, r_men);
        let p = &world.particles;
        let rbar = self
            .face_grains(f)
            .iter()
            .map(|&v| p.radius[v as usize])
            .sum::<f64>()
            / 3.0;
        // NaN (no meniscus) drains.
        side.h_men.is_nan() || side.h_men < self.clusters.drainage_height * rbar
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
        match laws.solve_near(world, &c.faces, &[], c.volume, guess) {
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
