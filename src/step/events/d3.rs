//! Criterion d3 (paper §2.2.1; liquid_model.md §6 d3): a bridge ruptures when the gap of its
//! grains reaches the rupture distance S_c of its law. Its volume returns half to each grain,
//! shared equally over that grain's other bridges, or kept as film when it has none
//! (the brief's \[PROPOSED\] redistribution).
//!
//! Candidates: every bridge, in key order; each is tested with the volume the earlier
//! ruptures of the step left it.

use super::record::{bridge_after, bridge_before};
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::gap;
use crate::step::liquid::laws::BridgeError;
use crate::world::split_key;

#[derive(Default, Debug)]
pub struct Scratch {
    /// The bridges at the stage start (indices into the liquid's list).
    count: usize,
}

impl Rule for Scratch {
    /// Index of the bridge.
    type Candidate = usize;
    /// The gap and S_c it was found with.
    type Plan = [f64; 2];
    const CRITERION: Criterion = Criterion::D3;

    fn candidates(&mut self, _: &Context, st: &State) {
        self.count = st.liq.bridges.len();
    }

    fn candidate(&self, k: usize) -> Option<usize> {
        (k < self.count).then_some(k)
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        m: usize,
    ) -> Result<Option<[f64; 2]>, BridgeError> {
        if !st.adj.is_alive(m) {
            return Ok(None);
        }
        let b = &st.liq.bridges[m];
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        let p = &cx.world.particles;
        let th = cx.liquid.contact_angle;
        let sc = cx
            .law
            .rupture_gap_between(b.volume, p.radius[i], p.radius[j], th)?;
        let g = gap(cx.world, i, j);
        Ok((g >= sc).then_some([g, sc]))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        m: usize,
        plan: [f64; 2],
        mut rec: Option<&mut Event>,
    ) {
        let b = st.liq.bridges[m];
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        if let Some(e) = rec.as_deref_mut() {
            bridge_before(e, cx, st, (i, j, b.key), Some(m), true, &plan);
        }
        st.adj.kill(m, i, j);
        for g in [i, j] {
            let half = 0.5 * b.volume;
            let others = st.adj.alive_on(g);
            if others > 0 {
                let share = half / others as f64;
                for m2 in st.adj.alive_bridges(g) {
                    st.liq.bridges[m2].volume += share;
                }
            } else {
                st.liq.film[g] += half;
            }
        }
        if let Some(e) = rec {
            bridge_after(e, cx, st, (i, j), None, true, (b.id, 0));
        }
        st.stats.ruptured += 1;
    }
}
