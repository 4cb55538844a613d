//! Criterion d2 (paper §2.2.2, after Haines; liquid_model.md §6 d2): a filled pore body drains
//! when the meniscus on one of its faces has its centre at the throat plane (h_O² ≤ 0, i.e.
//! R_men ≤ R_entry of that throat): the gas enters the pore.
//!
//! **Candidate.** A meniscus (t, c) of cluster K whose face t bounds a filled cell A of K on
//! its other side. A face flagged poke-through (a grain's circle crosses the throat triangle:
//! no throat opening, the construction is outside its validity) never drains a cell; such
//! candidates are counted (`BridgeStats::closed_throats`).
//!
//! **Action** \[PROPOSED in the brief\]: cell A empties and face t leaves the cluster. A's
//! faces towards filled cells now bound it with menisci on A's side, its faces towards empty
//! cells become trimer-type (d1 decides them at the new pressure); the cluster keeps its
//! volume and splits at one common pressure ([`super::split`]), so its suction falls as the
//! cell's liquid moves into the other menisci ("jumps to a new stable position").

use super::owners::face_edges;
use super::split::Split;
use super::{Context, Criterion, Event, Rule, State};
use crate::geometry::delaunay::NONE as NO_CELL;
use crate::geometry::pore::FACE_POKE_THROUGH;
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::pressure::Body;
use crate::world::{contact_key, Clamp, Cluster};

#[derive(Default, Debug)]
pub struct Scratch {
    /// (cluster index, face, the filled cell it bounds).
    found: Vec<(u32, u32, u32)>,
    split: Split,
    /// Candidates skipped on poke-through faces in the last sweep.
    pub closed: u32,
}

#[derive(Clone, Copy, Debug)]
pub struct Plan {
    pressure: f64,
    clamp: Clamp,
}

/// The filled cell of `c` that face `f` bounds while its other side is not filled (None: the
/// face is trimer-type or interior).
fn bounded_cell(
    topo: &crate::geometry::delaunay::Triangulation,
    c: &Cluster,
    f: u32,
) -> Option<u32> {
    let body = Body::of(c);
    let [a, b] = topo.face_cells[f as usize];
    let fa = a != NO_CELL && body.filled(a);
    let fb = b != NO_CELL && body.filled(b);
    match (fa, fb) {
        (true, false) => Some(a),
        (false, true) => Some(b),
        _ => None,
    }
}

impl Rule for Scratch {
    type Candidate = (u32, u32, u32);
    type Plan = Plan;
    const CRITERION: Criterion = Criterion::D2;

    fn candidates(&mut self, cx: &Context, st: &State) {
        self.found.clear();
        self.closed = 0;
        let Some(laws) = &cx.laws else {
            return;
        };
        let topo = laws.pores.topology();
        let flags = &laws.pores.faces().flags;
        for (k, c) in st.liq.clusters.iter().enumerate() {
            if c.cells.is_empty() {
                continue;
            }
            let r_men = laws.r_men(c.pressure);
            for &f in &c.faces {
                let Some(cell) = bounded_cell(topo, c, f) else {
                    continue;
                };
                if !laws.haines(cx.world, f, r_men) {
                    continue;
                }
                if flags[f as usize] & FACE_POKE_THROUGH != 0 {
                    self.closed += 1;
                    continue;
                }
                self.found.push((k as u32, f, cell));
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
        (k, f, cell): (u32, u32, u32),
    ) -> Result<Option<Plan>, BridgeError> {
        let laws = cx.laws.as_ref().expect("d2 runs with the cluster model");
        let topo = laws.pores.topology();
        let c = &st.liq.clusters[k as usize];
        if c.faces.binary_search(&f).is_err() || bounded_cell(topo, c, f) != Some(cell) {
            return Ok(None);
        }
        if !laws.haines(cx.world, f, laws.r_men(c.pressure)) {
            return Ok(None);
        }
        self.split.prepare(topo, c, f, Some(cell));
        let (pressure, clamp) = self.split.solve(cx, laws, c.volume)?;
        Ok(Some(Plan { pressure, clamp }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        (k, f, cell): (u32, u32, u32),
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let laws = cx.laws.as_ref().expect("d2 runs with the cluster model");
        let topo = laws.pores.topology();
        if let Some(e) = rec.as_deref_mut() {
            let parent = &st.liq.clusters[k as usize];
            let g = topo.cells[cell as usize];
            e.grains.extend(g);
            for &ed in &face_edges(topo, f) {
                let [a, b] = topo.edges[ed as usize];
                e.edges.push(contact_key(a, b));
            }
            e.faces.push(f);
            e.cells.push(cell);
            for &gr in &g {
                e.film_before.push(st.liq.film[gr as usize]);
                e.film_after.push(st.liq.film[gr as usize]);
            }
            e.before
                .push(super::record::cluster_structure(parent, topo));
            let h = super::record::reads(
                cx,
                &g.map(|x| x as usize),
                &[parent.pressure, plan.pressure],
            );
            e.seal_digest(h);
        }
        self.split
            .apply(cx, laws, st, k, plan.pressure, plan.clamp, rec);
        st.stats.cells_drained += 1;
    }
}
