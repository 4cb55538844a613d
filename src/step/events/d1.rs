//! Criterion d1 (paper §2.2.2; liquid_model.md §6 d1): a filled throat with gas on both sides
//! (trimer-type) drains (snap-off) when its meniscus apex height falls below κR at the
//! cluster's pressure. A throat bounding a filled cell is d2's.
//!
//! **Action** \[PROPOSED in the brief\]: the face leaves its cluster, which splits at one
//! common pressure ([`super::split`]). An isolated trimer thus becomes three bridges at equal
//! pressure.

use super::owners::face_edges;
use super::split::Split;
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::pressure::{filled_sides, Body};
use crate::world::{contact_key, Clamp};

#[derive(Default, Debug)]
pub struct Scratch {
    found: Vec<(u32, u32)>,
    split: Split,
}

#[derive(Clone, Copy, Debug)]
pub struct Plan {
    pressure: f64,
    clamp: Clamp,
    h_men: f64,
}

impl Rule for Scratch {
    /// (cluster index, face).
    type Candidate = (u32, u32);
    type Plan = Plan;
    const CRITERION: Criterion = Criterion::D1;

    fn candidates(&mut self, cx: &Context, st: &State) {
        self.found.clear();
        let Some(laws) = &cx.laws else {
            return;
        };
        let topo = laws.pores.topology();
        for (k, c) in st.liq.clusters.iter().enumerate() {
            if c.faces.is_empty() {
                continue;
            }
            let r_men = laws.r_men(c.pressure);
            let body = Body::of(c);
            for &f in &c.faces {
                if filled_sides(topo, &body, f) == 0 && laws.drains(cx.world, f, r_men) {
                    self.found.push((k as u32, f));
                }
            }
        }
    }

    fn candidate(&self, k: usize) -> Option<(u32, u32)> {
        self.found.get(k).copied()
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        (k, f): (u32, u32),
    ) -> Result<Option<Plan>, BridgeError> {
        let laws = cx.laws.as_ref().expect("d1 runs with the cluster model");
        let topo = laws.pores.topology();
        let c = &st.liq.clusters[k as usize];
        if c.faces.binary_search(&f).is_err() || filled_sides(topo, &Body::of(c), f) != 0 {
            return Ok(None);
        }
        let r_men = laws.r_men(c.pressure);
        if !laws.drains(cx.world, f, r_men) {
            return Ok(None);
        }
        let h_men = laws.side(cx.world, f, r_men).h_men;
        self.split.prepare(topo, c, f, None);
        let (pressure, clamp) = self.split.solve(cx, laws, c.volume)?;
        Ok(Some(Plan {
            pressure,
            clamp,
            h_men,
        }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        (k, f): (u32, u32),
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let laws = cx.laws.as_ref().expect("d1 runs with the cluster model");
        let topo = laws.pores.topology();
        let g = topo.faces[f as usize];
        if let Some(e) = rec.as_deref_mut() {
            let parent = &st.liq.clusters[k as usize];
            e.grains.extend(g);
            for &ed in &face_edges(topo, f) {
                let [a, b] = topo.edges[ed as usize];
                e.edges.push(contact_key(a, b));
            }
            e.faces.push(f);
            for &gr in &g {
                e.film_before.push(st.liq.film[gr as usize]);
            }
            e.before
                .push(super::record::cluster_structure(parent, topo));
            let h = super::record::reads(
                cx,
                &g.map(|x| x as usize),
                &[parent.pressure, plan.h_men, plan.pressure],
            );
            e.seal_digest(h);
        }
        if let Some(e) = rec.as_deref_mut() {
            for &gr in &g {
                e.film_after.push(st.liq.film[gr as usize]);
            }
        }
        self.split
            .apply(cx, laws, st, k, plan.pressure, plan.clamp, rec);
        st.stats.throats_drained += 1;
    }
}
