//! Bridge formation at contact (paper §2.2.1; liquid_model.md §7): a pair that carried a
//! contact impulse this step, or whose gap is at most the formation gap, gets a bridge from
//! the grains' films, when both grains are far enough from the walls.
//!
//! Choices (brief \[PROPOSED\], named here): a new bridge takes V = V_f,i/n_i + V_f,j/n_j with
//! n the number of bridges still to form on that grain in this step (the last takes what is
//! left, so a film empties exactly); with both films empty it is seeded with
//! [`SEED_VOLUME`] R³ taken equally from the two grains' other bridges, and does not form if
//! they have none or any of them holds no more than its share.
//!
//! Candidates: this step's contact pairs without a bridge (isolated, or a cluster's member),
//! in key order, counted per grain first (the n above).

use super::record::{bridge_after, bridge_before};
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::{gap, grain_eligible};
use crate::world::{split_key, Bridge};

/// Seed volume of a bridge formed between two grains without film (in R³ of the smaller grain).
pub const SEED_VOLUME: f64 = 1e-5;

#[derive(Default, Debug)]
pub struct Scratch {
    /// Bridges still to form on each grain in this step.
    forming: Vec<u32>,
    keys: Vec<u64>,
}

/// How a candidate forms.
pub enum Plan {
    /// From the films: the shares taken from grain i and grain j.
    Films(f64, f64),
    /// Seeded: `share` from each of `donors` bridges of the two grains.
    Seeded { share: f64, donors: u32 },
}

impl Rule for Scratch {
    type Candidate = u64;
    type Plan = Plan;
    const CRITERION: Criterion = Criterion::Formation;

    fn candidates(&mut self, cx: &Context, st: &State) {
        let (world, l) = (cx.world, cx.liquid);
        let n = world.particles.len();
        self.forming.clear();
        self.forming.resize(n, 0);
        self.keys.clear();
        for &key in cx.candidates {
            let (i, j) = split_key(key);
            let (i, j) = (i as usize, j as usize);
            if j >= n || st.adj.has_alive(&st.liq.bridges, key) {
                continue;
            }
            // A member bridge of a cluster is already liquid (its volume is the cluster's).
            if let Some(laws) = &cx.laws {
                let e = laws.pores.topology().find_edge(i as u32, j as u32);
                if e.is_some_and(|e| st.owners.edge_cluster[e as usize] != super::owners::NONE) {
                    continue;
                }
            }
            // "At contact": the pair carried a contact impulse in this step (CD closes
            // contacts to first order only, so the geometric gap of a moving contact can be
            // slightly positive), or its gap is at most the formation gap.
            let rmin = world.particles.radius[i].min(world.particles.radius[j]);
            let touching = world.contacts.keys.binary_search(&key).is_ok()
                || gap(world, i, j) <= l.formation_gap * rmin;
            if touching && grain_eligible(world, l, i) && grain_eligible(world, l, j) {
                self.forming[i] += 1;
                self.forming[j] += 1;
                self.keys.push(key);
            }
        }
    }

    fn candidate(&self, k: usize) -> Option<u64> {
        self.keys.get(k).copied()
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        key: u64,
    ) -> Result<Option<Plan>, BridgeError> {
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        let liq = &st.liq;
        // Each grain's film is shared over the bridges still to form on it; the last takes
        // what is left, so the film empties exactly.
        let take = |film: f64, left: u32| if left > 1 { film / left as f64 } else { film };
        let (vi, vj) = (
            take(liq.film[i], self.forming[i]),
            take(liq.film[j], self.forming[j]),
        );
        self.forming[i] -= 1;
        self.forming[j] -= 1;
        if vi + vj > 0.0 {
            return Ok(Some(Plan::Films(vi, vj)));
        }
        // Seed from the other bridges of both grains, equally.
        let p = &cx.world.particles;
        let rmin = p.radius[i].min(p.radius[j]);
        let seed = SEED_VOLUME * rmin * rmin * rmin;
        let donors = st.adj.alive_on(i) + st.adj.alive_on(j);
        if donors == 0 {
            return Ok(None);
        }
        let share = seed / donors as f64;
        let mut all = st.adj.alive_bridges(i).chain(st.adj.alive_bridges(j));
        if all.any(|m| liq.bridges[m].volume <= share) {
            return Ok(None);
        }
        Ok(Some(Plan::Seeded { share, donors }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        key: u64,
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        let seeded = matches!(plan, Plan::Seeded { .. });
        if let Some(e) = rec.as_deref_mut() {
            let g = gap(cx.world, i, j);
            let contact = cx.world.contacts.keys.binary_search(&key).is_ok() as u8 as f64;
            bridge_before(e, cx, st, (i, j, key), None, seeded, &[g, contact]);
        }
        let v = match plan {
            Plan::Seeded { share, donors } => {
                for m in st.adj.alive_bridges(i).chain(st.adj.alive_bridges(j)) {
                    st.liq.bridges[m].volume -= share;
                }
                share * donors as f64
            }
            Plan::Films(vi, vj) => {
                st.liq.film[i] -= vi;
                st.liq.film[j] -= vj;
                vi + vj
            }
        };
        let id = st.liq.new_structure_id();
        let nb = Bridge { key, volume: v, id };
        st.new.push(nb);
        if let Some(e) = rec {
            bridge_after(e, cx, st, (i, j), Some(&nb), seeded, (0, id));
        }
        st.stats.formed += 1;
    }
}
