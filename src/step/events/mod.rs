//! Stage 7: instability events. So far the pendular ones: the liquid put in (wetting), bridge
//! rupture d3 (`d3.rs`, with redistribution) and formation at contact (`formation.rs`). A dry
//! world does nothing here.
//!
//! One [`Resolver`] owns what every criterion shares: event ids, the order within the step,
//! the replay stop, the digest and the sink the records go to. Each criterion is one module
//! implementing [`Rule`] — find the step's candidates, re-validate each in the state the
//! earlier events left, apply it and describe it — so adding a criterion is adding a file and
//! a line in [`resolve`].
//!
//! Events are applied one at a time, each reading the state the previous one left (a bridge
//! that gained liquid from a neighbour's rupture is tested with its new volume), so "the state
//! just before event k of a step" exists and replay can stop there.

mod condense;
mod d1;
mod d2;
mod d3;
mod event;
mod fill;
mod formation;
mod i1;
mod imbibition;
mod merge;
mod owners;
mod record;
mod split;

pub use event::{hash_f64, Collect, Criterion, Discard, Event, EventSink, Structure};
pub use record::Adjacency;

use crate::geometry::pore::PoreNetwork;
use crate::params::LiquidParams;
use crate::step::liquid::laws::bridge_table::BridgeTable;
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::laws::BridgeLaw;
use crate::step::liquid::pressure::Laws;
use crate::world::{Bridge, Liquid, World};

/// What the bridge events did in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BridgeStats {
    /// Isolated bridges after the step.
    pub bridges: u32,
    pub formed: u32,
    pub ruptured: u32,
    /// Throats filled (i1) and drained (d1) this step.
    pub clusters_formed: u32,
    pub throats_drained: u32,
    /// Pore bodies filled (i2–i4), trapped and drained (d2) this step.
    pub cells_filled: u32,
    pub cells_trapped: u32,
    pub cells_drained: u32,
    /// After the loop: pore-filling criteria holding at cells where liquid may not live
    /// (degenerate or off the liquid region: the meniscus stays pinned), fills held back by
    /// the anti-oscillation rule, and d2 candidates on poke-through throats (not drained).
    pub refused_fills: u32,
    pub held_fills: u32,
    pub closed_throats: u32,
    /// Sweeps of the instability loop, and whether it stopped at its cap with events left.
    pub sweeps: u32,
    pub sweep_cap_reached: bool,
    /// Rounds of condensation of the liquid put in (its step only).
    pub condense_rounds: u32,
    /// A criterion that would fill a pore body (i2, i4) holds for a cluster after the loop:
    /// the criterion and the face, with the liquid content reached when it happened while the
    /// liquid was being put in. Filled pores are not modelled yet, so the step stops there.
    pub imbibition: Option<Imbibition>,
    /// With `pore_filling = "pin"`: 1 when some meniscus is held pinned where a pore-filling
    /// criterion holds after this step's loop.
    pub pinned: u32,
    /// (Σ film + Σ bridges − total) / total after the step.
    pub volume_error: f64,
    /// The stage stopped before the event it was asked to stop at (replay).
    pub stopped: bool,
}

/// A pore-filling criterion that holds (see [`BridgeStats::imbibition`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Imbibition {
    pub criterion: Criterion,
    pub face: u32,
    /// Liquid put in so far / V_void, when it happened during the condensation.
    pub liquid_content: Option<f64>,
}

/// How one call of the stage is asked to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Resolve {
    /// The liquid was put in at this step's start: its wetting record comes first.
    pub wetted: bool,
    /// Stop before applying the event of this order (replay); None = resolve everything.
    pub stop: Option<u32>,
}

/// Scratch of the event stage; never saved.
#[derive(Default, Debug)]
pub struct EventScratch {
    adj: Adjacency,
    /// Bridges formed this step (appended to the liquid's list when the stage ends, so that
    /// indices stay valid while it runs).
    new: Vec<Bridge>,
    d3: d3::Scratch,
    formation: formation::Scratch,
    i1: i1::Scratch,
    i2: fill::Fill<fill::I2>,
    i3: fill::Fill<fill::I3>,
    i4: fill::Fill<fill::I4>,
    d1: d1::Scratch,
    d2: d2::Scratch,
    owners: owners::Owners,
    /// Ids of the clusters whose volume changed without a solve in the current sweep.
    fed: Vec<u64>,
    /// The record being built (reused).
    event: Event,
}

/// What every rule reads: the world (positions, contacts of this step) and the liquid
/// parameters resolved once for the stage.
pub struct Context<'a> {
    pub world: &'a World,
    pub liquid: &'a LiquidParams,
    pub law: BridgeLaw,
    /// This step's contact candidates (sorted keys).
    pub candidates: &'a [u64],
    /// The cluster model (None: pendular only — no network, or clusters switched off).
    pub laws: Option<Laws<'a>>,
}

/// The liquid state a rule changes, with its scratch.
pub struct State<'a> {
    pub liq: &'a mut Liquid,
    pub adj: &'a mut Adjacency,
    pub new: &'a mut Vec<Bridge>,
    pub stats: &'a mut BridgeStats,
    pub owners: &'a mut owners::Owners,
    /// Clusters whose volume an event changed without re-solving their pressure (d3's share
    /// of a rupture): re-solved when the sweep ends.
    pub fed: &'a mut Vec<u64>,
}

/// One criterion. `candidates` lists the step's candidates in the order they are applied;
/// `validate` decides, in the state the earlier events left, whether one fires (and what
/// applying it needs); `apply` changes the state and, when `record` is given, fills the
/// event's elements, `before` (then seals the digest over what it read) and `after`.
pub trait Rule {
    type Candidate: Copy;
    type Plan;
    const CRITERION: Criterion;
    fn candidates(&mut self, cx: &Context, st: &State);
    fn candidate(&self, k: usize) -> Option<Self::Candidate>;
    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        c: Self::Candidate,
    ) -> Result<Option<Self::Plan>, BridgeError>;
    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        c: Self::Candidate,
        plan: Self::Plan,
        record: Option<&mut Event>,
    );
}

/// Ids, order within the step, the replay stop, and the sink.
pub struct Resolver<'a> {
    sink: &'a mut dyn EventSink,
    recording: bool,
    stop: Option<u32>,
    step: u64,
    order: u32,
    stopped: bool,
    /// Events applied so far.
    applied: u32,
}

impl<'a> Resolver<'a> {
    pub fn new(sink: &'a mut dyn EventSink, step: u64, stop: Option<u32>) -> Resolver<'a> {
        let recording = sink.wants_records();
        Resolver {
            sink,
            recording,
            stop,
            step,
            order: 0,
            stopped: false,
            applied: 0,
        }
    }

    /// Whether the next event may be applied: false (and the stage stops) when replay asked
    /// to stop just before it.
    fn proceed(&mut self) -> bool {
        self.stopped = self.stop == Some(self.order);
        !self.stopped
    }

    /// The record of the next event, reset, when records are wanted.
    fn open<'e>(
        &self,
        event: &'e mut Event,
        liq: &Liquid,
        criterion: Criterion,
    ) -> Option<&'e mut Event> {
        self.recording.then(|| {
            event.reset(liq.next_event, self.step, self.order, criterion);
            event
        })
    }

    /// The event is applied: its record (if any) goes to the sink, its id is used.
    fn close(&mut self, event: &Event, liq: &mut Liquid) {
        self.applied += 1;
        if self.recording {
            self.sink.record(event);
        }
        liq.next_event += 1;
        self.order += 1;
    }

    /// Runs one rule over its candidates. Returns false when the stage stopped.
    fn run<R: Rule>(
        &mut self,
        rule: &mut R,
        cx: &Context,
        st: &mut State,
        event: &mut Event,
    ) -> Result<bool, BridgeError> {
        rule.candidates(cx, st);
        let mut k = 0;
        while let Some(c) = rule.candidate(k) {
            k += 1;
            let Some(plan) = rule.validate(cx, st, c)? else {
                continue;
            };
            if !self.proceed() {
                return Ok(false);
            }
            let record = self.open(event, st.liq, R::CRITERION);
            rule.apply(cx, st, c, plan, record);
            self.close(event, st.liq);
        }
        Ok(true)
    }
}

/// Stage 7: the wetting record (when the liquid was put in at this step's start), ruptures
/// (d3), then formation at this step's contacts (`candidates`, sorted keys), records to
/// `sink`. Returns the bridge statistics (None when dry). With `how.stop` = Some(k) it returns
/// `stopped` set, in the state just before event k of the step (the bridge list is valid; the
/// step is then incomplete).
#[allow(clippy::too_many_arguments)]
pub fn resolve(
    world: &mut World,
    params: &crate::params::Params,
    candidates: &[u64],
    model: Option<(&PoreNetwork, &BridgeTable)>,
    scratch: &mut EventScratch,
    sink: &mut dyn EventSink,
    how: Resolve,
) -> Result<Option<BridgeStats>, BridgeError> {
    let Some(l) = params.liquid.as_ref() else {
        return Ok(None);
    };
    let Some(mut liq) = world.liquid.take() else {
        return Ok(None);
    };
    let mut stats = BridgeStats::default();
    let r = stages(
        world, l, candidates, model, scratch, sink, how, &mut liq, &mut stats,
    );
    scratch.adj.compact(&mut liq.bridges);
    if !scratch.new.is_empty() {
        liq.bridges.append(&mut scratch.new);
        liq.bridges.sort_unstable_by_key(|b| b.key);
    }
    stats.bridges = liq.bridges.len() as u32;
    stats.volume_error = if liq.total > 0.0 {
        (liq.volume() - liq.total) / liq.total
    } else {
        0.0
    };
    // Back in the world before any error leaves: a failed step keeps a valid liquid.
    world.liquid = Some(liq);
    r.map(|stopped| {
        stats.stopped = stopped;
        Some(stats)
    })
}

/// The events, applied to `liq` (taken out of `world`); bridges that ruptured are only marked
/// dead and new ones wait in `s.new`, so indices stay valid until [`resolve`] compacts.
/// Returns whether it stopped (replay).
#[allow(clippy::too_many_arguments)]
fn stages(
    world: &World,
    l: &LiquidParams,
    candidates: &[u64],
    model: Option<(&PoreNetwork, &BridgeTable)>,
    s: &mut EventScratch,
    sink: &mut dyn EventSink,
    how: Resolve,
    liq: &mut Liquid,
    stats: &mut BridgeStats,
) -> Result<bool, BridgeError> {
    let laws = model
        .filter(|_| l.clusters.enabled && liq.network.is_some())
        .map(|(pores, table)| Laws::new(l, pores, table));
    let cx = Context {
        world,
        liquid: l,
        law: crate::step::liquid::law_for(l.law),
        candidates,
        laws,
    };
    let mut res = Resolver::new(sink, world.clock.step, how.stop);
    s.adj.build(&liq.bridges, world.particles.len());
    s.fed.clear();
    let mut st = State {
        liq,
        adj: &mut s.adj,
        new: &mut s.new,
        stats,
        owners: &mut s.owners,
        fed: &mut s.fed,
    };
    let mut rules = Rules {
        i1: &mut s.i1,
        i2: &mut s.i2,
        i3: &mut s.i3,
        i4: &mut s.i4,
        d1: &mut s.d1,
        d2: &mut s.d2,
        d3: &mut s.d3,
        event: &mut s.event,
    };
    if how.wetted {
        // The wetting record: the films and the bridges put in (for a liquid content, the
        // seeds, which then grow by condensation).
        if !res.proceed() {
            return Ok(true);
        }
        if let Some(e) = res.open(rules.event, st.liq, Criterion::Wetting) {
            record::wetting(&cx, st.liq, e);
        }
        res.close(rules.event, st.liq);
        if st.liq.pending > 0.0 {
            // The liquid put in condenses into the seeded bridges in rounds; the events of
            // each round's instability loop are recorded like any other (between them the
            // structures grow by the rounds' increments).
            if condense::condense(&cx, &mut st, &mut rules, &mut res)? {
                return Ok(true);
            }
            if st.stats.imbibition.is_some() {
                return Ok(false);
            }
        }
    }
    if sweeps(&cx, &mut st, &mut rules, &mut res)? {
        return Ok(true);
    }
    if let Some(laws) = &cx.laws {
        st.owners.build(laws.pores.shared_topology(), st.liq, &[]);
        use crate::params::PoreFilling;
        match cx.liquid.clusters.pore_filling {
            PoreFilling::Fill => {}
            PoreFilling::Stop => st.stats.imbibition = imbibition::first(&cx, &st)?,
            PoreFilling::Pin => st.stats.pinned = imbibition::first(&cx, &st)?.is_some() as u32,
        }
    }
    if !res.run(&mut s.formation, &cx, &mut st, rules.event)? {
        return Ok(true);
    }
    Ok(false)
}

/// The rules of the instability loop and the record they fill.
pub struct Rules<'s> {
    pub i1: &'s mut i1::Scratch,
    pub i2: &'s mut fill::Fill<fill::I2>,
    pub i3: &'s mut fill::Fill<fill::I3>,
    pub i4: &'s mut fill::Fill<fill::I4>,
    pub d1: &'s mut d1::Scratch,
    pub d2: &'s mut d2::Scratch,
    pub d3: &'s mut d3::Scratch,
    pub event: &'s mut Event,
}

/// The instability loop: sweeps of i1, i2, i3, i4, d1, d2, d3 in the seed's order until one
/// finds nothing (at most `liquid.event_sweeps`; reaching the cap is reported). The pore-filling
/// criteria run with `liquid.pore_filling = "fill"` (the default; "stop" and "pin" keep the
/// pores empty and only test them after the loop). Each sweep ends with the dead structures
/// dropped, the bridges freed by d1/d2 in the list and the cells no longer enclosed untrapped,
/// so indices are valid again. Returns whether it stopped (replay).
pub fn sweeps(
    cx: &Context,
    st: &mut State,
    rules: &mut Rules,
    res: &mut Resolver,
) -> Result<bool, BridgeError> {
    let cap = cx.liquid.clusters.max_sweeps.max(1);
    let n = cx.world.particles.len();
    for sweep in 0..cap {
        let before = res.applied;
        if let Some(laws) = &cx.laws {
            st.owners.build(laws.pores.shared_topology(), st.liq, &[]);
            if !res.run(rules.i1, cx, st, rules.event)? {
                return Ok(true);
            }
            if cx.liquid.clusters.pore_filling == crate::params::PoreFilling::Fill {
                if !res.run(rules.i2, cx, st, rules.event)?
                    || !res.run(rules.i3, cx, st, rules.event)?
                    || !res.run(rules.i4, cx, st, rules.event)?
                {
                    return Ok(true);
                }
                st.stats.refused_fills = rules.i2.refused + rules.i3.refused + rules.i4.refused;
                st.stats.held_fills = rules.i2.pinned + rules.i3.pinned + rules.i4.pinned;
            }
            if !res.run(rules.d1, cx, st, rules.event)? {
                return Ok(true);
            }
            if !res.run(rules.d2, cx, st, rules.event)? {
                return Ok(true);
            }
            st.stats.closed_throats = rules.d2.closed;
        }
        if !res.run(rules.d3, cx, st, rules.event)? {
            return Ok(true);
        }
        st.stats.sweeps += 1;
        st.adj.compact(&mut st.liq.bridges);
        if !st.new.is_empty() {
            st.liq.bridges.append(st.new);
            st.liq.bridges.sort_unstable_by_key(|b| b.key);
        }
        st.liq.clusters.retain(|c| !c.faces.is_empty());
        if let (Some(laws), false) = (&cx.laws, st.liq.trapped.is_empty()) {
            untrap(laws.pores.topology(), st.liq);
        }
        st.adj.build(&st.liq.bridges, n);
        if res.applied == before {
            return Ok(false);
        }
        // A rupture shares liquid with clusters: those are re-solved before the next sweep
        // tests them (every other event leaves its clusters solved).
        if let (Some(laws), false) = (&cx.laws, st.fed.is_empty()) {
            st.fed.sort_unstable();
            st.fed.dedup();
            for c in &mut st.liq.clusters {
                if st.fed.binary_search(&c.id).is_err() {
                    continue;
                }
                let guess = (c.clamp == crate::world::Clamp::Solved).then_some(c.pressure);
                let body = crate::step::liquid::pressure::Body::of(c);
                let (dp, clamp) = laws.solve_near(cx.world, body, &[], c.volume, guess)?;
                c.pressure = dp;
                c.clamp = clamp;
            }
            st.fed.clear();
        }
        if sweep + 1 == cap {
            st.stats.sweep_cap_reached = true;
        }
    }
    Ok(false)
}

/// Drops from the trapped cells those no longer enclosed by filled faces on all four sides.
fn untrap(topo: &crate::geometry::delaunay::Triangulation, liq: &mut Liquid) {
    let mut filled: Vec<u32> = liq
        .clusters
        .iter()
        .flat_map(|c| c.faces.iter().copied())
        .collect();
    filled.sort_unstable();
    liq.trapped.retain(|&c| {
        topo.cell_faces[c as usize]
            .iter()
            .all(|f| filled.binary_search(f).is_ok())
    });
}
