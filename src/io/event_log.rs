//! The instability event log (ARCHITECTURE.md, "Checkpoints, event log, replay"): one record
//! per [`Event`], streamed to `RUN_DIR/events.wge` after every step.
//!
//! ```text
//! file   = "WGEVENTS" | log format version u32 LE | frame*
//! frame  = payload length u32 LE | payload | first 8 bytes of blake3(payload)
//! ```
//! **Version 2** (written): a payload is a list of tagged fields, so that fields can be added
//! without breaking the reading of older logs — a reader skips the tags it does not know and
//! gives the fields it does not find their empty or zero value:
//! ```text
//! payload   = field*              field = tag u8 | value length u32 LE | value
//!   1 id u64 | 2 step u64 | 3 order u32 | 4 criterion u8 | 5 grains [u32] | 6 edges [u64]
//!   | 7 faces [u32] | 8 cells [u32] | 9 film_before [f64] | 10 before structures
//!   | 11 digest [u8; 32] | 12 film_after [f64] | 13 after structures | 14 links [(u64, u64)]
//! [T]        = the values one after the other (the count is the length / the size of T)
//! structures = columns u8 | (tag u8 | width u8)* | count u32 | rows (each: the columns' values)
//!   structure columns: 1 id u64 | 2 volume f64 | 3 pressure f64 | 4 bridges u32
//!   | 5 menisci u32 | 6 filled_pores u32
//! ```
//! The structure lists carry their column schema, so a new structure property (a cluster's
//! trapped gas, say) is one new column that older readers skip. All values little-endian,
//! f64 as IEEE bits with −0.0 canonicalised.
//!
//! **Version 1** (read only): the same content in a fixed positional layout,
//! `id u64 | step u64 | order u32 | criterion u8 | grains: n u32, [u32] | edges: n u32, [u64] |
//! faces: n u32, [u32] | cells: n u32, [u32] | film_before [f64; grains] | n u32, [structure] |
//! digest | film_after [f64; grains] | n u32, [structure] | links: n u32, [(u64, u64)]` with
//! structure = id u64 | volume f64 | pressure f64 | bridges u32 | menisci u32 | filled_pores u32.
//!
//! The digest is defined by [`Event::seal_digest`], not by the file encoding, so it reads the
//! same from either version. Frames are checksummed, so a torn or truncated tail (a crash
//! mid-write) is detected and reading stops at the last complete record with a warning.
//! Encoding goes into a reused buffer ([`EventBuffer`]): no allocation per event once the buffer
//! has grown.

use crate::step::events::{Criterion, Event, EventSink, Structure};
use std::path::Path;

pub const MAGIC: &[u8; 8] = b"WGEVENTS";
/// The version this build writes.
pub const LOG_VERSION: u32 = 2;
/// The oldest version this build reads.
pub const OLDEST_VERSION: u32 = 1;
/// Bytes before the first frame.
pub const HEADER_LEN: usize = 12;
const CHECK_LEN: usize = 8;

/// The file name of the log in a run folder.
pub const FILE_NAME: &str = "events.wge";

/// Record field tags (version 2).
mod tag {
    pub const ID: u8 = 1;
    pub const STEP: u8 = 2;
    pub const ORDER: u8 = 3;
    pub const CRITERION: u8 = 4;
    pub const GRAINS: u8 = 5;
    pub const EDGES: u8 = 6;
    pub const FACES: u8 = 7;
    pub const CELLS: u8 = 8;
    pub const FILM_BEFORE: u8 = 9;
    pub const BEFORE: u8 = 10;
    pub const DIGEST: u8 = 11;
    pub const FILM_AFTER: u8 = 12;
    pub const AFTER: u8 = 13;
    pub const LINKS: u8 = 14;
}

/// Structure column tags and widths (version 2).
const STRUCTURE_COLUMNS: [(u8, u8); 6] = [(1, 8), (2, 8), (3, 8), (4, 4), (5, 4), (6, 4)];

/// Encodes the records of a step into log frames: the runner's [`EventSink`]; reused from
/// step to step.
#[derive(Debug)]
pub struct EventBuffer {
    /// Complete frames, ready to append to the log file.
    pub bytes: Vec<u8>,
    /// Records in `bytes`.
    pub count: u32,
    /// When false nothing is encoded (ids still advance: the state does not depend on it).
    pub enabled: bool,
}

impl Default for EventBuffer {
    fn default() -> Self {
        EventBuffer {
            bytes: Vec::new(),
            count: 0,
            enabled: true,
        }
    }
}

impl EventSink for EventBuffer {
    fn wants_records(&self) -> bool {
        self.enabled
    }
    fn record(&mut self, e: &Event) {
        self.push(e);
    }
}

impl EventBuffer {
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.count = 0;
    }

    /// Appends one frame: length, the version-2 payload, checksum.
    pub fn push(&mut self, e: &Event) {
        let frame = self.bytes.len();
        self.bytes.extend_from_slice(&[0; 4]);
        encode_into(&mut self.bytes, e);
        let start = frame + 4;
        let len = (self.bytes.len() - start) as u32;
        self.bytes[frame..start].copy_from_slice(&len.to_le_bytes());
        let sum = blake3::hash(&self.bytes[start..]);
        self.bytes.extend_from_slice(&sum.as_bytes()[..CHECK_LEN]);
        self.count += 1;
    }
}

/// The version-2 payload of `e`, appended to `out`.
pub fn encode_into(out: &mut Vec<u8>, e: &Event) {
    field(out, tag::ID, |o| o.extend_from_slice(&e.id.to_le_bytes()));
    field(out, tag::STEP, |o| {
        o.extend_from_slice(&e.step.to_le_bytes())
    });
    field(out, tag::ORDER, |o| {
        o.extend_from_slice(&e.order.to_le_bytes())
    });
    field(out, tag::CRITERION, |o| o.push(e.criterion as u8));
    field(out, tag::GRAINS, |o| put_u32s(o, &e.grains));
    field(out, tag::EDGES, |o| {
        for x in &e.edges {
            o.extend_from_slice(&x.to_le_bytes());
        }
    });
    field(out, tag::FACES, |o| put_u32s(o, &e.faces));
    field(out, tag::CELLS, |o| put_u32s(o, &e.cells));
    field(out, tag::FILM_BEFORE, |o| put_f64s(o, &e.film_before));
    field(out, tag::BEFORE, |o| put_structures(o, &e.before));
    field(out, tag::DIGEST, |o| o.extend_from_slice(&e.digest));
    field(out, tag::FILM_AFTER, |o| put_f64s(o, &e.film_after));
    field(out, tag::AFTER, |o| put_structures(o, &e.after));
    field(out, tag::LINKS, |o| {
        for (p, c) in &e.links {
            o.extend_from_slice(&p.to_le_bytes());
            o.extend_from_slice(&c.to_le_bytes());
        }
    });
}

fn field(out: &mut Vec<u8>, tag: u8, value: impl FnOnce(&mut Vec<u8>)) {
    out.push(tag);
    let at = out.len();
    out.extend_from_slice(&[0; 4]);
    value(out);
    let len = (out.len() - at - 4) as u32;
    out[at..at + 4].copy_from_slice(&len.to_le_bytes());
}

fn put_u32s(o: &mut Vec<u8>, xs: &[u32]) {
    for x in xs {
        o.extend_from_slice(&x.to_le_bytes());
    }
}

fn put_f64s(o: &mut Vec<u8>, xs: &[f64]) {
    for &x in xs {
        o.extend_from_slice(&crate::math::canon(x).to_le_bytes());
    }
}

fn put_structures(o: &mut Vec<u8>, list: &[Structure]) {
    o.push(STRUCTURE_COLUMNS.len() as u8);
    for (t, w) in STRUCTURE_COLUMNS {
        o.extend_from_slice(&[t, w]);
    }
    o.extend_from_slice(&(list.len() as u32).to_le_bytes());
    for s in list {
        o.extend_from_slice(&s.id.to_le_bytes());
        put_f64s(o, &[s.volume, s.pressure]);
        put_u32s(o, &[s.bridges, s.menisci, s.filled_pores]);
    }
}

#[derive(Debug, thiserror::Error)]
pub enum EventLogError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a wetgran event log (bad magic bytes)")]
    NotAnEventLog { path: String },
    #[error(
        "{path}: event log format version {found}, this build reads versions 1 to {supported}"
    )]
    VersionMismatch {
        path: String,
        found: u32,
        supported: u32,
    },
    #[error("{path}: record at byte {offset} has a valid checksum but does not decode: {reason}")]
    Corrupted {
        path: String,
        offset: u64,
        reason: String,
    },
}

/// Why reading stopped before the end of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Truncation {
    /// Byte offset of the first incomplete or damaged frame (= length of the valid log).
    pub offset: u64,
    pub file_len: u64,
    pub records: usize,
    pub reason: &'static str,
}

impl std::fmt::Display for Truncation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "event log ends in {} at byte {} of {}: read {} complete records up to there",
            self.reason, self.offset, self.file_len, self.records
        )
    }
}

/// A log read back: records, the byte span of each payload in `bytes`, and where reading
/// stopped early (if it did).
#[derive(Debug)]
pub struct EventLog {
    /// The file's format version.
    pub version: u32,
    pub bytes: Vec<u8>,
    pub records: Vec<Event>,
    pub payloads: Vec<std::ops::Range<usize>>,
    /// End of the last complete frame.
    pub valid_len: u64,
    pub truncation: Option<Truncation>,
}

impl EventLog {
    pub fn payload(&self, k: usize) -> &[u8] {
        &self.bytes[self.payloads[k].clone()]
    }
    pub fn find(&self, id: u64) -> Option<usize> {
        self.records.binary_search_by_key(&id, |r| r.id).ok()
    }
}

pub fn header_bytes() -> [u8; HEADER_LEN] {
    let mut h = [0; HEADER_LEN];
    h[..8].copy_from_slice(MAGIC);
    h[8..].copy_from_slice(&LOG_VERSION.to_le_bytes());
    h
}

/// Parses a whole log held in memory; `path` names it in errors.
pub fn parse(bytes: Vec<u8>, path: &str) -> Result<EventLog, EventLogError> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(EventLogError::NotAnEventLog {
            path: path.to_string(),
        });
    }
    let mut log = EventLog {
        version: LOG_VERSION,
        bytes: Vec::new(),
        records: Vec::new(),
        payloads: Vec::new(),
        valid_len: HEADER_LEN as u64,
        truncation: None,
    };
    let mut at = HEADER_LEN;
    let stop = |at: usize, n: usize, reason| Truncation {
        offset: at as u64,
        file_len: bytes.len() as u64,
        records: n,
        reason,
    };
    if bytes.len() < HEADER_LEN {
        log.valid_len = 8;
        log.truncation = Some(stop(8, 0, "a truncated header"));
        log.bytes = bytes;
        return Ok(log);
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if !(OLDEST_VERSION..=LOG_VERSION).contains(&version) {
        return Err(EventLogError::VersionMismatch {
            path: path.to_string(),
            found: version,
            supported: LOG_VERSION,
        });
    }
    log.version = version;
    while at < bytes.len() {
        let n = log.records.len();
        if bytes.len() - at < 4 {
            log.truncation = Some(stop(at, n, "a truncated record"));
            break;
        }
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let start = at + 4;
        if bytes.len() - start < len + CHECK_LEN {
            log.truncation = Some(stop(at, n, "a truncated record"));
            break;
        }
        let payload = &bytes[start..start + len];
        if blake3::hash(payload).as_bytes()[..CHECK_LEN]
            != bytes[start + len..start + len + CHECK_LEN]
        {
            log.truncation = Some(stop(at, n, "a record with a bad checksum"));
            break;
        }
        let rec = decode(payload, version).map_err(|reason| EventLogError::Corrupted {
            path: path.to_string(),
            offset: at as u64,
            reason,
        })?;
        log.records.push(rec);
        log.payloads.push(start..start + len);
        at = start + len + CHECK_LEN;
        log.valid_len = at as u64;
    }
    log.bytes = bytes;
    Ok(log)
}

pub fn read(path: &Path) -> Result<EventLog, EventLogError> {
    let bytes = std::fs::read(path).map_err(|source| EventLogError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse(bytes, &path.display().to_string())
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn left(&self) -> usize {
        self.b.len() - self.at
    }
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.left() < n {
            return Err(format!("ends at byte {} inside a field", self.b.len()));
        }
        self.at += n;
        Ok(&self.b[self.at - n..self.at])
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// A count, checked against the bytes left so a corrupted count cannot allocate wildly.
    fn count(&mut self, item: usize) -> Result<usize, String> {
        let n = self.u32()? as usize;
        if n.saturating_mul(item) > self.left() {
            return Err(format!("count {n} exceeds the record"));
        }
        Ok(n)
    }
    fn list<T>(
        &mut self,
        n: usize,
        mut f: impl FnMut(&mut Self) -> Result<T, String>,
    ) -> Result<Vec<T>, String> {
        (0..n).map(|_| f(self)).collect()
    }
    /// Every remaining value of a field of `size`-byte items.
    fn rest<T>(
        &mut self,
        size: usize,
        f: impl FnMut(&mut Self) -> Result<T, String>,
    ) -> Result<Vec<T>, String> {
        if !self.left().is_multiple_of(size) {
            return Err(format!(
                "a field of {} bytes is not a list of {size}-byte values",
                self.left()
            ));
        }
        self.list(self.left() / size, f)
    }
    fn structure_v1(&mut self) -> Result<Structure, String> {
        Ok(Structure {
            id: self.u64()?,
            volume: self.f64()?,
            pressure: self.f64()?,
            bridges: self.u32()?,
            menisci: self.u32()?,
            filled_pores: self.u32()?,
        })
    }
    fn structures_v1(&mut self) -> Result<Vec<Structure>, String> {
        let n = self.count(36)?;
        self.list(n, Reader::structure_v1)
    }
    /// A version-2 structure table: known columns are read, unknown ones skipped by their
    /// width, missing ones left at zero.
    fn structures_v2(&mut self) -> Result<Vec<Structure>, String> {
        let ncol = self.u8()? as usize;
        let mut cols = [(0u8, 0u8); 256];
        let mut width = 0usize;
        for c in cols.iter_mut().take(ncol) {
            *c = (self.u8()?, self.u8()?);
            width += c.1 as usize;
        }
        let n = self.count(width.max(1))?;
        if n * width != self.left() {
            return Err(format!(
                "a structure table of {n} rows of {width} bytes in {} bytes",
                self.left()
            ));
        }
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let mut s = Structure::default();
            for &(t, w) in &cols[..ncol] {
                let known = STRUCTURE_COLUMNS.iter().any(|&(kt, kw)| kt == t && kw == w);
                if !known {
                    if STRUCTURE_COLUMNS.iter().any(|&(kt, _)| kt == t) {
                        return Err(format!("structure column {t} of width {w}"));
                    }
                    self.take(w as usize)?;
                    continue;
                }
                match t {
                    1 => s.id = self.u64()?,
                    2 => s.volume = self.f64()?,
                    3 => s.pressure = self.f64()?,
                    4 => s.bridges = self.u32()?,
                    5 => s.menisci = self.u32()?,
                    _ => s.filled_pores = self.u32()?,
                }
            }
            out.push(s);
        }
        Ok(out)
    }
}

/// Decodes one payload of a log of `version`.
pub fn decode(payload: &[u8], version: u32) -> Result<Event, String> {
    match version {
        1 => decode_v1(payload),
        _ => decode_v2(payload),
    }
}

fn decode_v1(payload: &[u8]) -> Result<Event, String> {
    let mut r = Reader { b: payload, at: 0 };
    let id = r.u64()?;
    let step = r.u64()?;
    let order = r.u32()?;
    let code = r.u8()?;
    let criterion = Criterion::from_code(code).ok_or(format!("unknown criterion code {code}"))?;
    let n = r.count(4)?;
    let grains = r.list(n, Reader::u32)?;
    let n = r.count(8)?;
    let edges = r.list(n, Reader::u64)?;
    let n = r.count(4)?;
    let faces = r.list(n, Reader::u32)?;
    let n = r.count(4)?;
    let cells = r.list(n, Reader::u32)?;
    let film_before = r.list(grains.len(), Reader::f64)?;
    let before = r.structures_v1()?;
    let digest: [u8; 32] = r.take(32)?.try_into().unwrap();
    let film_after = r.list(grains.len(), Reader::f64)?;
    let after = r.structures_v1()?;
    let n = r.count(16)?;
    let links = r.list(n, |r| Ok((r.u64()?, r.u64()?)))?;
    if r.at != payload.len() {
        return Err(format!("{} trailing bytes", payload.len() - r.at));
    }
    Ok(Event {
        id,
        step,
        order,
        criterion,
        grains,
        edges,
        faces,
        cells,
        film_before,
        before,
        digest,
        film_after,
        after,
        links,
    })
}

fn decode_v2(payload: &[u8]) -> Result<Event, String> {
    let mut r = Reader { b: payload, at: 0 };
    let mut e = Event::default();
    let mut head = [false; 4];
    while r.left() > 0 {
        let t = r.u8()?;
        let n = r.u32()? as usize;
        let mut f = Reader {
            b: r.take(n)?,
            at: 0,
        };
        match t {
            tag::ID => e.id = f.u64()?,
            tag::STEP => e.step = f.u64()?,
            tag::ORDER => e.order = f.u32()?,
            tag::CRITERION => {
                let code = f.u8()?;
                e.criterion =
                    Criterion::from_code(code).ok_or(format!("unknown criterion code {code}"))?;
            }
            tag::GRAINS => e.grains = f.rest(4, Reader::u32)?,
            tag::EDGES => e.edges = f.rest(8, Reader::u64)?,
            tag::FACES => e.faces = f.rest(4, Reader::u32)?,
            tag::CELLS => e.cells = f.rest(4, Reader::u32)?,
            tag::FILM_BEFORE => e.film_before = f.rest(8, Reader::f64)?,
            tag::BEFORE => e.before = f.structures_v2()?,
            tag::DIGEST => e.digest = f.take(32)?.try_into().unwrap(),
            tag::FILM_AFTER => e.film_after = f.rest(8, Reader::f64)?,
            tag::AFTER => e.after = f.structures_v2()?,
            tag::LINKS => e.links = f.rest(16, |r| Ok((r.u64()?, r.u64()?)))?,
            // A field of a newer version: skipped.
            _ => continue,
        }
        if f.left() != 0 {
            return Err(format!("field {t}: {} trailing bytes", f.left()));
        }
        if let Some(h) = head.get_mut(t as usize - 1) {
            *h = true;
        }
    }
    if let Some(k) = head.iter().position(|&h| !h) {
        let name = ["id", "step", "order", "criterion"][k];
        return Err(format!("no {name} field"));
    }
    for (what, films) in [
        ("film_before", &e.film_before),
        ("film_after", &e.film_after),
    ] {
        if films.len() != e.grains.len() {
            return Err(format!(
                "{what}: {} films for {} grains",
                films.len(),
                e.grains.len()
            ));
        }
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(id: u64) -> Event {
        let mut e = Event::default();
        e.reset(id, 7, 2, Criterion::D3);
        e.grains.extend([3, 9]);
        e.edges.push(3 << 32 | 9);
        e.film_before.extend([-0.0, 0.5]);
        e.before.push(Structure {
            id: 4,
            volume: 0.25,
            pressure: f64::NAN,
            bridges: 1,
            menisci: 0,
            filled_pores: 0,
        });
        e.seal_digest(blake3::Hasher::new());
        e.film_after.extend([0.125, 0.625]);
        e.links.push((4, 0));
        e
    }

    fn file_of(events: &[Event]) -> Vec<u8> {
        let mut buf = EventBuffer::default();
        for e in events {
            buf.record(e);
        }
        assert_eq!(buf.count as usize, events.len());
        let mut file = header_bytes().to_vec();
        file.extend_from_slice(&buf.bytes);
        file
    }

    #[test]
    fn records_round_trip_and_a_cut_tail_stops_reading() {
        let file = file_of(&[sample(0), sample(1)]);
        let log = parse(file.clone(), "mem").unwrap();
        assert!(log.truncation.is_none());
        assert_eq!(log.records.len(), 2);
        let r = &log.records[1];
        assert_eq!(
            (r.id, r.step, r.order, r.criterion),
            (1, 7, 2, Criterion::D3)
        );
        assert_eq!(r.grains, vec![3, 9]);
        assert_eq!(
            r.film_before[0].to_bits(),
            0.0f64.to_bits(),
            "-0.0 canonicalised"
        );
        assert!(r.before[0].pressure.is_nan());
        assert_eq!(r.links, vec![(4, 0)]);
        assert_eq!(r.digest, sample(1).digest);
        let one = log.payloads[0].end + CHECK_LEN;
        let whole = parse(file[..one].to_vec(), "one").unwrap();
        assert!(whole.records.len() == 1 && whole.truncation.is_none());
        for cut in one + 1..file.len() {
            let log = parse(file[..cut].to_vec(), "cut").unwrap();
            assert_eq!(log.records.len(), 1, "cut at {cut}");
            let t = log.truncation.expect("a warning");
            assert_eq!(t.offset, one as u64);
        }
        let mut flipped = file.clone();
        flipped[one + 20] ^= 1;
        let t = parse(flipped, "flip").unwrap().truncation.unwrap();
        assert_eq!(t.reason, "a record with a bad checksum");
        assert!(matches!(
            parse(b"WGEVENTS\x03\0\0\0".to_vec(), "v"),
            Err(EventLogError::VersionMismatch { found: 3, .. })
        ));
        assert!(matches!(
            parse(b"nope".to_vec(), "m"),
            Err(EventLogError::NotAnEventLog { .. })
        ));
    }

    /// A record of a newer writer — an unknown field, an unknown structure column — reads
    /// with every known field intact; a known field of the wrong size is an error.
    #[test]
    fn unknown_fields_and_columns_are_skipped() {
        let e = sample(5);
        let mut p = Vec::new();
        encode_into(&mut p, &e);
        // An unknown field 200 between the others, then a structure table with a seventh
        // column (tag 9, 2 bytes) for the `after` list.
        field(&mut p, 200, |o| o.extend_from_slice(b"future"));
        let mut newer = e.clone();
        newer.after.push(Structure {
            id: 8,
            volume: 1.5,
            pressure: -2.0,
            bridges: 3,
            menisci: 1,
            filled_pores: 2,
        });
        field(&mut p, tag::AFTER, |o| {
            o.push(7);
            for (t, w) in STRUCTURE_COLUMNS.iter().chain(&[(9, 2)]) {
                o.extend_from_slice(&[*t, *w]);
            }
            o.extend_from_slice(&1u32.to_le_bytes());
            let s = &newer.after[0];
            o.extend_from_slice(&s.id.to_le_bytes());
            put_f64s(o, &[s.volume, s.pressure]);
            put_u32s(o, &[s.bridges, s.menisci, s.filled_pores]);
            o.extend_from_slice(&[0xab, 0xcd]);
        });
        let back = decode(&p, LOG_VERSION).unwrap();
        assert_eq!(back.after, newer.after);
        assert_eq!((back.id, back.grains.clone()), (5, e.grains.clone()));
        assert_eq!(back.digest, e.digest);
        let mut bad = Vec::new();
        field(&mut bad, tag::ID, |o| o.extend_from_slice(&[1, 2, 3]));
        assert!(decode(&bad, LOG_VERSION).is_err());
        assert!(decode(&[], LOG_VERSION).unwrap_err().contains("no id"));
    }

    /// The version-1 layout, written out here as the old encoder wrote it, reads to the same
    /// event (tests/events.rs also reads a whole log written by the old encoder).
    #[test]
    fn version_one_records_read() {
        let e = sample(3);
        let mut p = Vec::new();
        let u32s = |p: &mut Vec<u8>, xs: &[u32]| put_u32s(p, xs);
        p.extend_from_slice(&e.id.to_le_bytes());
        p.extend_from_slice(&e.step.to_le_bytes());
        p.extend_from_slice(&e.order.to_le_bytes());
        p.push(e.criterion as u8);
        u32s(&mut p, &[2, 3, 9, 1]);
        p.extend_from_slice(&e.edges[0].to_le_bytes());
        u32s(&mut p, &[0, 0]);
        put_f64s(&mut p, &e.film_before);
        let structure = |p: &mut Vec<u8>, s: &Structure| {
            p.extend_from_slice(&s.id.to_le_bytes());
            put_f64s(p, &[s.volume, s.pressure]);
            put_u32s(p, &[s.bridges, s.menisci, s.filled_pores]);
        };
        u32s(&mut p, &[1]);
        structure(&mut p, &e.before[0]);
        p.extend_from_slice(&e.digest);
        put_f64s(&mut p, &e.film_after);
        u32s(&mut p, &[0, 1]);
        p.extend_from_slice(&4u64.to_le_bytes());
        p.extend_from_slice(&0u64.to_le_bytes());
        let back = decode(&p, 1).unwrap();
        assert_eq!(back.grains, e.grains);
        assert_eq!(back.links, e.links);
        assert_eq!(back.digest, e.digest);
        assert_eq!(back.film_after, e.film_after);
        assert_eq!(back.before[0].id, 4);
        p.push(0);
        assert!(decode(&p, 1).unwrap_err().contains("trailing"));
    }
}
