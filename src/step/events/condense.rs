//! Condensing a liquid content into the seeded bridges (paper §2.3: "liquid is condensed into
//! already existing bridges"; liquid_model.md §7, the condensation algorithm \[PROPOSED\],
//! without the transport relaxation, which comes with film transport).
//!
//! Rounds, with the grains at rest where the step left them: every isolated bridge gains ΔV
//! (`liquid.condense_increment` R̄³) and every cluster ΔV per member bridge; the clusters'
//! pressures are re-solved; the instability loop runs (i1 forms trimers and merges clusters,
//! d1 drains throats, d3 ruptures). The last round is scaled to put in exactly what is left.
//! The loop fills pore bodies (i2–i4) and drains them (d2) as in any step; with
//! `liquid.pore_filling = "stop"` (pores kept empty) condensation instead stops where a
//! pore-filling criterion holds, reporting the liquid content reached. Its events are recorded
//! like any other, after the wetting record (which shows the seeds): between two of them the
//! structures grow by the rounds' increments, so a reader of the log sees a structure's volume
//! rise without a record only within the step the liquid went in.

use super::{imbibition, sweeps, Context, Resolver, Rules, State};
use crate::step::liquid::laws::BridgeError;

/// Runs the rounds until `st.liq.pending` is condensed or a pore-filling criterion holds
/// (then `st.stats.imbibition` is set). Returns whether it stopped before an event (replay).
pub fn condense(
    cx: &Context,
    st: &mut State,
    rules: &mut Rules,
    res: &mut Resolver,
) -> Result<bool, BridgeError> {
    let Some(laws) = &cx.laws else {
        return Ok(false);
    };
    let p = &cx.world.particles;
    let r = p.radius.iter().sum::<f64>() / p.len() as f64;
    let inc = cx.liquid.clusters.condense_increment * r * r * r;
    let v_void = {
        let ext = cx.world.box_extents();
        ext.iter().map(|e| e.unwrap_or(0.0)).product::<f64>() - p.volume()
    };
    let topo = laws.pores.topology();
    while st.liq.pending > 0.0 {
        // Receivers: each isolated bridge, each member bridge of a cluster.
        let members: Vec<usize> = st
            .liq
            .clusters
            .iter()
            .map(|c| c.member_bridges(topo))
            .collect();
        let n = st.liq.bridges.len() + members.iter().sum::<usize>();
        if n == 0 {
            // Nothing holds liquid any more: the rest stays on the grains as film.
            let share = st.liq.pending / p.len() as f64;
            for f in &mut st.liq.film {
                *f += share;
            }
            st.liq.pending = 0.0;
            break;
        }
        let last = inc * n as f64 >= st.liq.pending;
        let d = if last { st.liq.pending / n as f64 } else { inc };
        let mut added = 0.0;
        for b in &mut st.liq.bridges {
            b.volume += d;
            added += d;
        }
        for (c, &m) in st.liq.clusters.iter_mut().zip(&members) {
            c.volume += d * m as f64;
            added += d * m as f64;
        }
        st.liq.pending = if last { 0.0 } else { st.liq.pending - added };
        for c in &mut st.liq.clusters {
            let guess = (c.clamp == crate::world::Clamp::Solved).then_some(c.pressure);
            let body = crate::step::liquid::pressure::Body::of(c);
            let (dp, clamp) = laws.solve_near(cx.world, body, &[], c.volume, guess)?;
            c.pressure = dp;
            c.clamp = clamp;
        }
        if sweeps(cx, st, rules, res)? {
            return Ok(true);
        }
        st.owners.build(laws.pores.shared_topology(), st.liq, &[]);
        let stop = cx.liquid.clusters.pore_filling == crate::params::PoreFilling::Stop;
        if let Some(mut hit) = imbibition::first(cx, st)?.filter(|_| stop) {
            let put_in = st.liq.volume();
            hit.liquid_content = (v_void > 0.0).then_some(put_in / v_void);
            st.stats.imbibition = Some(hit);
            return Ok(false);
        }
        st.stats.condense_rounds += 1;
    }
    // What is in the structures now is what was put in (the last round's shares differ from
    // W_c·V_void by round-off only).
    st.liq.total = st.liq.volume();
    Ok(false)
}
