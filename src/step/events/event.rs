//! The typed instability event: what a criterion did, the state it read, the structures
//! before and after, and the lineage. The event log (`io::event_log`) stores it; a replay
//! compares it; a test collects it.

use serde::Serialize;

/// Which criterion an event is (codes are part of the event-log format).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u8)]
pub enum Criterion {
    /// The liquid put in at the start of its phase (a source: no parents).
    #[default]
    Wetting = 0,
    /// Bridge formation at contact.
    Formation = 1,
    D1 = 2,
    D2 = 3,
    /// Bridge rupture at S_c.
    D3 = 4,
    I1 = 5,
    I2 = 6,
    I3 = 7,
    I4 = 8,
}

const CRITERIA: [Criterion; 9] = [
    Criterion::Wetting,
    Criterion::Formation,
    Criterion::D1,
    Criterion::D2,
    Criterion::D3,
    Criterion::I1,
    Criterion::I2,
    Criterion::I3,
    Criterion::I4,
];

impl Criterion {
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Wetting => "wetting",
            Criterion::Formation => "formation",
            Criterion::D1 => "d1",
            Criterion::D2 => "d2",
            Criterion::D3 => "d3",
            Criterion::I1 => "i1",
            Criterion::I2 => "i2",
            Criterion::I3 => "i3",
            Criterion::I4 => "i4",
        }
    }
    pub fn from_code(c: u8) -> Option<Criterion> {
        CRITERIA.get(c as usize).copied()
    }
    pub fn parse(s: &str) -> Option<Criterion> {
        CRITERIA
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(s))
    }
}

/// A liquid structure as an event sees it. In the pendular regime every structure is one
/// bridge (1 bridge, 0 menisci, 0 filled pores); `pressure` is NaN where the bridge law gives
/// none (Willett's closed form gives a force only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Structure {
    pub id: u64,
    pub volume: f64,
    pub pressure: f64,
    pub bridges: u32,
    pub menisci: u32,
    pub filled_pores: u32,
}

/// One instability event. `step` is the clock value at the start of the step it happens in;
/// `order` counts the events within that step. A structure in `before` and not in `after`
/// disappeared; one only in `after` appeared; `links` name the lineage explicitly (parent,
/// child; 0 = no structure: liquid from or to films, or the liquid put in). `digest` is the
/// blake3 of what the event read (see [`Event::seal_digest`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Event {
    pub id: u64,
    pub step: u64,
    pub order: u32,
    #[serde(serialize_with = "criterion_name")]
    pub criterion: Criterion,
    pub grains: Vec<u32>,
    /// Grain pairs (contact keys).
    pub edges: Vec<u64>,
    pub faces: Vec<u32>,
    pub cells: Vec<u32>,
    /// The films of `grains` before the event.
    pub film_before: Vec<f64>,
    pub before: Vec<Structure>,
    #[serde(serialize_with = "hex_digest")]
    pub digest: [u8; 32],
    pub film_after: Vec<f64>,
    pub after: Vec<Structure>,
    pub links: Vec<(u64, u64)>,
}

fn criterion_name<S: serde::Serializer>(c: &Criterion, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

fn hex_digest<S: serde::Serializer>(d: &[u8; 32], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&crate::diag::hex(d))
}

/// Canonical bytes of f64 values into a digest (-0.0 as +0.0).
pub fn hash_f64(h: &mut blake3::Hasher, values: &[f64]) {
    for v in values {
        h.update(&crate::math::canon(*v).to_le_bytes());
    }
}

impl Event {
    /// Empties every list and resets the head, keeping the lists' room (reused per event).
    pub fn reset(&mut self, id: u64, step: u64, order: u32, criterion: Criterion) {
        (self.id, self.step, self.order, self.criterion) = (id, step, order, criterion);
        self.grains.clear();
        self.edges.clear();
        self.faces.clear();
        self.cells.clear();
        self.film_before.clear();
        self.before.clear();
        self.digest = [0; 32];
        self.film_after.clear();
        self.after.clear();
        self.links.clear();
    }

    /// Every structure id the record names, before or after.
    pub fn touches_structure(&self, id: u64) -> bool {
        self.before.iter().chain(&self.after).any(|s| s.id == id)
    }

    /// Sets the digest: `reads` (what the criterion hashed: positions, radii, gaps) followed by
    /// the canonical bytes of the `before` section — each film f64, the structure count u32,
    /// then per structure id u64, volume f64, pressure f64, bridges u32, menisci u32,
    /// filled_pores u32, all little-endian. Fixed by this definition, not by the log's file
    /// encoding, so a digest reads the same in every log version.
    pub fn seal_digest(&mut self, mut reads: blake3::Hasher) {
        hash_f64(&mut reads, &self.film_before);
        reads.update(&(self.before.len() as u32).to_le_bytes());
        for s in &self.before {
            reads.update(&s.id.to_le_bytes());
            hash_f64(&mut reads, &[s.volume, s.pressure]);
            reads.update(&s.bridges.to_le_bytes());
            reads.update(&s.menisci.to_le_bytes());
            reads.update(&s.filled_pores.to_le_bytes());
        }
        self.digest = *reads.finalize().as_bytes();
    }
}

/// Where the step's events go: the runner's event log, a replay's or a test's collector.
pub trait EventSink {
    /// Whether the events are wanted at all. False: the criteria build no records (ids and
    /// order still advance, so the state does not depend on it).
    fn wants_records(&self) -> bool {
        true
    }
    fn record(&mut self, event: &Event);
}

/// Takes no records (the plain [`crate::step::step`]).
pub struct Discard;

impl EventSink for Discard {
    fn wants_records(&self) -> bool {
        false
    }
    fn record(&mut self, _: &Event) {}
}

/// Keeps every event (tests, replay).
#[derive(Default, Debug)]
pub struct Collect(pub Vec<Event>);

impl EventSink for Collect {
    fn record(&mut self, event: &Event) {
        self.0.push(event.clone());
    }
}
