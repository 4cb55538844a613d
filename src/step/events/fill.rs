//! The pore-filling criteria (paper §2.2.2; liquid_model.md §6 i2, i3, i4): a cluster's
//! meniscus facing an empty pore body c advances into it.
//!
//! **Tests** (each at the meniscus's own cluster pressure, the throat built towards c):
//! * i2 — the meniscus contact circle on a face grain v reaches a foreign bridge (v, l) to the
//!   cell's fourth grain l (an isolated bridge, or a member bridge of another cluster at that
//!   cluster's pressure), in the exact 3-D form angle(û_C,v, û_vl) ≤ δ_vl + ω_v;
//! * i3 — the centres of two menisci facing c (of any clusters) meet
//!   ([`gladkikh2005::i3_touches`]; tolerance `liquid.i3_tolerance_deg`, 0.5°);
//! * i4 — the meniscus sphere reaches the fourth grain: |O − P_l|² ≤ R_l² + R_men² + 2R_lR_men cos θ.
//!
//! **Action.** Cell c fills: it joins the meniscus's cluster with its four faces and six edges,
//! absorbing the isolated bridges on them and merging every cluster holding one of its faces
//! or edges; the merged volume is kept and the pressure re-solved. A single merged cluster
//! keeps its id; a merger of several gets a new one, linked to every parent. When all four
//! faces of c already carry menisci, the gas in c is enclosed and cannot leave: c is
//! **trapped** instead (brief §3.3, the seed's action for i3; applied to i2 and i4 as well,
//! since the enclosed gas is the same whichever meniscus touches first) and excluded from
//! filling while it stays enclosed.
//!
//! **Validity.** Only a cell where liquid may live (wall-eligible, not inverted, flat,
//! poke-through or clamped: `PoreNetwork::cell_liquid_ok`) and off the hull fills; a criterion
//! that holds at any other cell leaves the meniscus pinned and is counted
//! (`BridgeStats::refused_fills`).
//!
//! **Anti-oscillation** (brief §6, `liquid.anti_oscillation`, default on): the fill is applied
//! only if the new cluster holds the merged liquid at a pressure where no drainage criterion
//! (d1 on its trimer-type throats, d2 on the menisci of its filled cells) fires; otherwise the
//! meniscus stays pinned.

use super::owners::NONE;
use super::{Context, Criterion, Event, Rule, State};
use crate::geometry::delaunay::NONE as NO_CELL;
use crate::geometry::pore::FACE_POKE_THROUGH;
use crate::step::liquid::laws::gladkikh2005::{self, Meniscus};
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::pressure::{filled_sides, Body, Laws};
use crate::world::{Clamp, Cluster, World};
use std::marker::PhantomData;

/// A meniscus of cluster `k`'s face `f` facing cell `c`, whose fourth grain is `l`.
#[derive(Clone, Copy, Debug)]
pub struct Facing {
    pub k: u32,
    pub f: u32,
    pub c: u32,
    pub l: u32,
}

/// One of the three tests.
pub trait Test {
    const CRITERION: Criterion;
    /// Whether the meniscus `m` at `at` fires; the numbers it read go to `read`.
    fn fires(
        cx: &Context,
        laws: &Laws,
        st: &State,
        at: Facing,
        m: &Meniscus,
        read: &mut [f64; 3],
    ) -> Result<bool, BridgeError>;
}

/// The filling angle on grain `v` of the liquid on edge (v, l) when it is foreign to cluster
/// `k`: an isolated bridge's (from its volume), another cluster's member bridge's (at that
/// cluster's pressure); None when the edge carries none or belongs to `k`.
pub fn foreign_delta(
    cx: &Context,
    laws: &Laws,
    st: &State,
    k: u32,
    v: u32,
    l: u32,
) -> Result<Option<f64>, BridgeError> {
    let Some(e) = laws.pores.topology().find_edge(v.min(l), v.max(l)) else {
        return Ok(None);
    };
    let owner = st.owners.edge_cluster[e as usize];
    Ok(if owner != NONE && owner != k {
        let dp = st.liq.clusters[owner as usize].pressure;
        Some(laws.bridge(cx.world, v as usize, l as usize, dp)?.delta[0])
    } else if owner == NONE && st.owners.edge_bridge[e as usize] != NONE {
        let b = &st.liq.bridges[st.owners.edge_bridge[e as usize] as usize];
        Some(crate::step::liquid::bridge_delta(
            cx.world, laws.table, v as usize, l as usize, b.volume,
        )?)
    } else {
        None
    })
}

pub struct I2;
pub struct I3;
pub struct I4;

fn pos(world: &World, v: u32) -> [f64; 3] {
    let x = world.particles.pos[v as usize];
    [x.x, x.y, x.z]
}

impl Test for I4 {
    const CRITERION: Criterion = Criterion::I4;
    fn fires(
        cx: &Context,
        _: &Laws,
        _: &State,
        Facing { l, .. }: Facing,
        m: &Meniscus,
        read: &mut [f64; 3],
    ) -> Result<bool, BridgeError> {
        let p_l = pos(cx.world, l);
        let d = [
            m.centre[0] - p_l[0],
            m.centre[1] - p_l[1],
            m.centre[2] - p_l[2],
        ];
        read[0] = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        read[1] = m.r_men;
        Ok(gladkikh2005::i4_touches(
            m,
            p_l,
            cx.world.particles.radius[l as usize],
        )?)
    }
}

impl Test for I2 {
    const CRITERION: Criterion = Criterion::I2;
    fn fires(
        cx: &Context,
        laws: &Laws,
        st: &State,
        Facing { k, f, l, .. }: Facing,
        m: &Meniscus,
        read: &mut [f64; 3],
    ) -> Result<bool, BridgeError> {
        let topo = laws.pores.topology();
        let g = topo.faces[f as usize];
        for (vi, &v) in g.iter().enumerate() {
            let Some(delta) = foreign_delta(cx, laws, st, k, v, l)? else {
                continue;
            };
            let u = crate::step::liquid::pressure::direction(cx.world, v as usize, l as usize);
            if gladkikh2005::i2_touches(m, vi, [u.x, u.y, u.z], delta)? {
                *read = [
                    vi as f64,
                    delta,
                    gladkikh2005::i2_min_delta(m, vi, [u.x, u.y, u.z])?,
                ];
                return Ok(true);
            }
        }
        Ok(false)
    }
}

impl Test for I3 {
    const CRITERION: Criterion = Criterion::I3;
    fn fires(
        cx: &Context,
        laws: &Laws,
        st: &State,
        Facing { f, c, .. }: Facing,
        m: &Meniscus,
        read: &mut [f64; 3],
    ) -> Result<bool, BridgeError> {
        let topo = laws.pores.topology();
        let g = topo.faces[f as usize];
        let tau = cx.liquid.clusters.i3_tolerance;
        for f2 in topo.cell_faces[c as usize] {
            let k2 = st.owners.face_cluster[f2 as usize];
            if f2 == f || k2 == NONE {
                continue;
            }
            let r2 = laws.r_men(st.liq.clusters[k2 as usize].pressure);
            let t2 = laws.throat_toward(cx.world, f2, c)?;
            let Some(m2) = gladkikh2005::meniscus(&t2, r2, cx.liquid.contact_angle)? else {
                continue;
            };
            let g2 = topo.faces[f2 as usize];
            for (v1, v) in g.iter().enumerate() {
                let Some(v2) = g2.iter().position(|x| x == v) else {
                    continue;
                };
                if gladkikh2005::i3_touches(m, v1, &m2, v2, tau)? {
                    *read = [f2 as f64, *v as f64, m2.r_men];
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }
}

/// One pore-filling rule: the candidates are the menisci facing empty, untrapped cells.
pub struct Fill<T> {
    /// (cluster index, face, faced cell).
    found: Vec<(u32, u32, u32)>,
    merge: Vec<u32>,
    absorb: Vec<u32>,
    faces: Vec<u32>,
    cells: Vec<u32>,
    /// Fires at cells where liquid may not live, in the last sweep (counted, not applied).
    pub refused: u32,
    /// Fills skipped by the anti-oscillation rule in the last sweep.
    pub pinned: u32,
    test: PhantomData<T>,
}

impl<T> Default for Fill<T> {
    fn default() -> Self {
        Fill {
            found: Vec::new(),
            merge: Vec::new(),
            absorb: Vec::new(),
            faces: Vec::new(),
            cells: Vec::new(),
            refused: 0,
            pinned: 0,
            test: PhantomData,
        }
    }
}

impl<T> std::fmt::Debug for Fill<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fill")
            .field("found", &self.found.len())
            .finish()
    }
}

#[derive(Clone, Copy, Debug)]
pub enum Plan {
    Fill {
        volume: f64,
        pressure: f64,
        clamp: Clamp,
        read: [f64; 3],
    },
    Trap {
        read: [f64; 3],
    },
}

/// Whether liquid may fill `c`: a cell of the liquid region, not degenerate, off the hull.
pub fn fillable(laws: &Laws, c: u32) -> bool {
    laws.pores.cell_liquid_ok(c)
        && laws.pores.topology().cell_neighbors[c as usize]
            .iter()
            .all(|&n| n != NO_CELL)
}

/// Whether cluster body `body` drains somewhere at pressure `dp`: d1 on a trimer-type throat,
/// d2 on a meniscus of a filled cell (poke-through faces excepted, as in d2).
pub fn drains_somewhere(world: &World, laws: &Laws, body: Body, dp: f64) -> bool {
    let topo = laws.pores.topology();
    let flags = &laws.pores.faces().flags;
    let r_men = laws.r_men(dp);
    body.faces
        .iter()
        .any(|&t| match filled_sides(topo, &body, t) {
            0 => laws.drains(world, t, r_men),
            1 => flags[t as usize] & FACE_POKE_THROUGH == 0 && laws.haines(world, t, r_men),
            _ => false,
        })
}

/// The pressure at which `body` holds `volume` with no drainage criterion firing, or None
/// where it would drain (the anti-oscillation rule then pins the imbibition). V_c is monotone
/// in R_men, so the body drains exactly when `volume` falls below V_c at R*, the largest
/// radius below which one of its throats drains: that one evaluation settles most refusals
/// without a solve; the solve (from `guess`, see [`Laws::solve_near`]) is then checked
/// directly.
pub fn holding_pressure(
    world: &World,
    laws: &Laws,
    body: Body,
    volume: f64,
    guess: Option<f64>,
) -> Result<Option<(f64, Clamp)>, BridgeError> {
    let topo = laws.pores.topology();
    let mut r_star: f64 = 0.0;
    for &t in body.faces {
        match filled_sides(topo, &body, t) {
            0 => r_star = r_star.max(laws.drain_radius(world, t, false)),
            1 => r_star = r_star.max(laws.drain_radius(world, t, true)),
            _ => {}
        }
    }
    if !r_star.is_finite() {
        return Ok(None);
    }
    if r_star > 0.0 {
        let mut prep = crate::step::liquid::body::Prepared::new(laws, world, body, &[])?;
        if volume < prep.volume(laws, laws.pressure_of(r_star))? {
            return Ok(None);
        }
    }
    let (pressure, clamp) = laws.solve_near(world, body, &[], volume, guess)?;
    if drains_somewhere(world, laws, body, pressure) {
        return Ok(None);
    }
    Ok(Some((pressure, clamp)))
}

impl<T: Test> Rule for Fill<T> {
    type Candidate = (u32, u32, u32);
    type Plan = Plan;
    const CRITERION: Criterion = T::CRITERION;

    fn candidates(&mut self, cx: &Context, st: &State) {
        self.found.clear();
        self.refused = 0;
        self.pinned = 0;
        let Some(laws) = &cx.laws else {
            return;
        };
        let topo = laws.pores.topology();
        for (k, cl) in st.liq.clusters.iter().enumerate() {
            for &f in &cl.faces {
                for c in topo.face_cells[f as usize] {
                    if c != NO_CELL
                        && st.owners.cell_cluster[c as usize] == NONE
                        && !st.owners.trapped[c as usize]
                    {
                        self.found.push((k as u32, f, c));
                    }
                }
            }
        }
    }

    fn candidate(&self, k: usize) -> Option<(u32, u32, u32)> {
        self.found.get(k).copied()
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        (k, f, c): (u32, u32, u32),
    ) -> Result<Option<Plan>, BridgeError> {
        let laws = cx
            .laws
            .as_ref()
            .expect("pore filling runs with the cluster model");
        let topo = laws.pores.topology();
        let cl = &st.liq.clusters[k as usize];
        if cl.faces.binary_search(&f).is_err()
            || st.owners.cell_cluster[c as usize] != NONE
            || st.owners.trapped[c as usize]
        {
            return Ok(None);
        }
        let t = laws.throat_toward(cx.world, f, c)?;
        let Some(m) = gladkikh2005::meniscus(&t, laws.r_men(cl.pressure), cx.liquid.contact_angle)?
        else {
            return Ok(None);
        };
        let l = laws.fourth(f, c);
        let mut read = [0.0; 3];
        if !T::fires(cx, laws, st, Facing { k, f, c, l }, &m, &mut read)? {
            return Ok(None);
        }
        if !fillable(laws, c) {
            self.refused += 1;
            return Ok(None);
        }
        let cf = topo.cell_faces[c as usize];
        if cf
            .iter()
            .all(|&x| st.owners.face_cluster[x as usize] != NONE)
        {
            return Ok(Some(Plan::Trap { read }));
        }
        // The merged liquid: every cluster on c's faces or edges, the bridges on its edges.
        self.merge.clear();
        self.absorb.clear();
        self.merge.push(k);
        for &x in &cf {
            let o = st.owners.face_cluster[x as usize];
            if o != NONE {
                self.merge.push(o);
            }
        }
        for e in topo.cell_edges[c as usize] {
            let o = st.owners.edge_cluster[e as usize];
            if o != NONE {
                self.merge.push(o);
            } else if st.owners.edge_bridge[e as usize] != NONE {
                self.absorb.push(st.owners.edge_bridge[e as usize]);
            }
        }
        self.merge.sort_unstable();
        self.merge.dedup();
        self.absorb.sort_unstable();
        self.absorb.dedup();
        let mut volume = 0.0;
        self.faces.clear();
        self.cells.clear();
        self.faces.extend_from_slice(&cf);
        self.cells.push(c);
        for &o in &self.merge {
            let x = &st.liq.clusters[o as usize];
            volume += x.volume;
            self.faces.extend_from_slice(&x.faces);
            self.cells.extend_from_slice(&x.cells);
        }
        for &m in &self.absorb {
            volume += st.liq.bridges[m as usize].volume;
        }
        self.faces.sort_unstable();
        self.faces.dedup();
        self.cells.sort_unstable();
        let body = Body {
            faces: &self.faces,
            cells: &self.cells,
        };
        let (pressure, clamp) = if cx.liquid.clusters.anti_oscillation {
            // A pore added to a cluster moves its pressure little: warm start from it.
            let guess = (cl.clamp == Clamp::Solved).then_some(cl.pressure);
            match holding_pressure(cx.world, laws, body, volume, guess)? {
                Some(x) => x,
                None => {
                    self.pinned += 1;
                    return Ok(None);
                }
            }
        } else {
            let guess = (cl.clamp == Clamp::Solved).then_some(cl.pressure);
            laws.solve_near(cx.world, body, &[], volume, guess)?
        };
        Ok(Some(Plan::Fill {
            volume,
            pressure,
            clamp,
            read,
        }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        (k, f, c): (u32, u32, u32),
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let laws = cx
            .laws
            .as_ref()
            .expect("pore filling runs with the cluster model");
        let topo = laws.pores.topology();
        let g = topo.cells[c as usize];
        let read = match plan {
            Plan::Fill { read, .. } | Plan::Trap { read } => read,
        };
        if let Some(e) = rec.as_deref_mut() {
            e.grains.extend(g);
            for ed in topo.cell_edges[c as usize] {
                let [a, b] = topo.edges[ed as usize];
                e.edges.push(crate::world::contact_key(a, b));
            }
            e.faces.push(f);
            e.cells.push(c);
            for &gr in &g {
                e.film_before.push(st.liq.film[gr as usize]);
                e.film_after.push(st.liq.film[gr as usize]);
            }
        }
        let Plan::Fill {
            volume,
            pressure,
            clamp,
            ..
        } = plan
        else {
            // Trapped: the gas stays; the structures are unchanged.
            if let Some(e) = rec {
                let cl = &st.liq.clusters[k as usize];
                e.before.push(super::record::cluster_structure(cl, topo));
                e.after.push(super::record::cluster_structure(cl, topo));
                let h = super::record::reads(cx, &g.map(|x| x as usize), &read);
                e.seal_digest(h);
            }
            if let Err(at) = st.liq.trapped.binary_search(&c) {
                st.liq.trapped.insert(at, c);
            }
            st.owners.trapped[c as usize] = true;
            st.stats.cells_trapped += 1;
            return;
        };
        if let Some(e) = rec.as_deref_mut() {
            for &o in &self.merge {
                e.before.push(super::record::cluster_structure(
                    &st.liq.clusters[o as usize],
                    topo,
                ));
            }
            for &m in &self.absorb {
                e.before.push(super::record::bridge_structure(
                    cx,
                    &st.liq.bridges[m as usize],
                ));
            }
            let h = super::record::reads(cx, &g.map(|x| x as usize), &read);
            e.seal_digest(h);
        }
        let grown = Cluster {
            id: 0,
            volume,
            faces: self.faces.clone(),
            cells: self.cells.clone(),
            pressure,
            clamp,
        };
        let edges = topo.cell_edges[c as usize];
        let (slot, parents) = super::merge::merge(st, &self.merge, &self.absorb, &edges, grown);
        let cl = &st.liq.clusters[slot];
        st.stats.cells_filled += 1;
        if let Some(e) = rec {
            e.after.push(super::record::cluster_structure(cl, topo));
            for p in parents {
                e.links.push((p, cl.id));
            }
        }
    }
}
