//! A cluster's liquid body (filled faces and cells) prepared for many evaluations of its
//! volume–pressure relation V_c(ΔP) at one geometry, as a pressure solve needs (≈ 10–40
//! evaluations): the throats are built once, each distinct member edge is read once per
//! evaluation (not once per face that holds it), and an edge whose gap admits no stable bridge
//! at the evaluated suction (u above the top of its branch, [`BridgeTable::max_suction`],
//! cached per edge for the life of the [`Laws`]) costs a comparison instead of a branch search.
//! The sums are the ones of [`Laws::cluster_volume`]'s formula in the same order, so the
//! values are the same bits as one face at a time.

use super::laws::gladkikh2005::{self, Throat};
use super::laws::BridgeError;
use super::pressure::{filled_sides, Body, Laws};
use crate::world::World;

/// One member edge: gap and ratio in table units, and its branch top.
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// Larger radius R1, gap S/R1 ≥ 0, ratio r = R2/R1.
    r1: f64,
    s: f64,
    r: f64,
    /// Largest suction (table units) with a stable bridge at this gap.
    top: f64,
}

#[derive(Clone, Debug)]
struct Face {
    throat: Option<Throat>,
    /// π R_cyl².
    area: f64,
    menisci: u32,
    edges: [u32; 3],
}

/// A body ready for [`Prepared::volume`] (plus `extra` freed edges counted as bridges).
#[derive(Clone, Debug)]
pub struct Prepared {
    pore: f64,
    faces: Vec<Face>,
    edges: Vec<Edge>,
    /// Indices into `edges` of the extra bridges.
    extra: Vec<u32>,
    /// Scratch: each edge's volume at the evaluated pressure.
    vb: Vec<f64>,
}

impl Prepared {
    pub fn new(
        laws: &Laws,
        world: &World,
        body: Body,
        extra: &[(usize, usize)],
    ) -> Result<Prepared, BridgeError> {
        let topo = laws.pores.topology();
        let pore_volume = &laws.pores.cells().pore_volume;
        let mut pore = 0.0;
        for &c in body.cells {
            pore += pore_volume[c as usize];
        }
        let mut keys: Vec<(u32, u32)> = Vec::with_capacity(3 * body.faces.len() + extra.len());
        let mut faces = Vec::with_capacity(body.faces.len());
        for &f in body.faces {
            let menisci = 2 - filled_sides(topo, &body, f);
            if menisci == 0 {
                continue;
            }
            let [a, b, c] = topo.faces[f as usize];
            faces.push(Face {
                throat: laws.throat(world, f).ok(),
                area: laws.cylinder_area(f),
                menisci,
                edges: [0; 3],
            });
            for (x, y) in [(a, b), (a, c), (b, c)] {
                keys.push((x, y));
            }
        }
        for &(a, b) in extra {
            keys.push((a.min(b) as u32, a.max(b) as u32));
        }
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        sorted.dedup();
        let mut edges = Vec::with_capacity(sorted.len());
        let p = &world.particles;
        for &(a, b) in &sorted {
            let (a, b) = (a as usize, b as usize);
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let r1 = ra.max(rb);
            let s = (super::gap(world, a, b) / r1).max(0.0);
            let r = ra.min(rb) / r1;
            let top = laws.branch_top(a as u32, b as u32, s, r)?;
            edges.push(Edge { r1, s, r, top });
        }
        let index = |k: (u32, u32)| sorted.binary_search(&k).unwrap_or(0) as u32;
        let nf = faces.len();
        for (i, face) in faces.iter_mut().enumerate() {
            for j in 0..3 {
                face.edges[j] = index(keys[3 * i + j]);
            }
        }
        let extra = keys[3 * nf..].iter().map(|&k| index(k)).collect();
        let vb = vec![0.0; edges.len()];
        Ok(Prepared {
            pore,
            faces,
            edges,
            extra,
            vb,
        })
    }

    /// V_c(ΔP) of the body plus its extra bridges.
    pub fn volume(&mut self, laws: &Laws, dp: f64) -> Result<f64, BridgeError> {
        let gamma = laws.liquid.surface_tension;
        for (e, v) in self.edges.iter().zip(self.vb.iter_mut()) {
            let u = -dp * e.r1 / gamma;
            *v = if u > e.top {
                0.0
            } else {
                match laws.table.at_pressure(u, e.s, e.r)? {
                    Some(pb) => pb.volume * e.r1 * e.r1 * e.r1,
                    None => 0.0,
                }
            };
        }
        let r_men = laws.r_men(dp);
        let theta = laws.liquid.contact_angle;
        let excess = 0.5 + laws.clusters.excess;
        let mut v = self.pore;
        for f in &self.faces {
            let h = match &f.throat {
                Some(t) => match gladkikh2005::meniscus(t, r_men, theta) {
                    Ok(Some(m)) => m.h_men,
                    _ => f64::NAN,
                },
                None => f64::NAN,
            };
            let vb = f.edges.map(|k| self.vb[k as usize]);
            let b = excess * (vb[0] + vb[1] + vb[2]);
            v += if f.menisci == 2 {
                let v_cyl = if h > 0.0 { f.area * h } else { 0.0 };
                2.0 * (v_cyl + b)
            } else {
                let v_open = if h.is_nan() {
                    -f.area * r_men
                } else {
                    f.area * h.max(-r_men)
                };
                v_open + b
            };
        }
        for &k in &self.extra {
            v += self.vb[k as usize];
        }
        Ok(v)
    }
}
