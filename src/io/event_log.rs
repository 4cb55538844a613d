//! The instability event log (DESIGN.md §5): one record per event, streamed to
//! `RUN_DIR/events.wge` after every step.
//!
//! ```text
//! file   = "WGEVENTS" | log format version u32 LE | frame*
//! frame  = payload length u32 LE | payload | first 8 bytes of blake3(payload)
//! payload (all little-endian; f64 as IEEE bits, -0.0 canonicalised):
//!   id u64 | step u64 | order u32 | criterion u8
//!   grains: n u32, [u32]   edges: n u32, [u64 pair key]   faces: n u32, [u32]   cells: n u32, [u32]
//!   before: film [f64; grains] | n u32, [Structure]
//!   digest [u8; 32]                      (blake3 of what the event reads, see below)
//!   after:  film [f64; grains] | n u32, [Structure] | links: n u32, [(parent u64, child u64)]
//! Structure = id u64 | volume f64 | pressure f64 | bridges u32 | menisci u32 | filled_pores u32
//! ```
//! `step` is the clock value at the start of the step the event happens in; `order` counts the
//! events within that step. A structure that is in `before` and not in `after` disappeared; one
//! only in `after` appeared; `links` name the lineage explicitly (0 = no structure: liquid from
//! or to films, or the liquid put in). Cluster events with many elements and several parents
//! and children fit the same record. The digest hashes the canonical bytes of what the event
//! reads: the grains' positions and radii, the gap (d3: and S_c; formation: and whether the pair
//! is a contact of this step), and the whole `before` section (films, structures).
//!
//! Frames are checksummed, so a torn or truncated tail (a crash mid-write) is detected and
//! reading stops at the last complete record with a warning. Encoding goes into a reused
//! buffer ([`EventBuffer`]): no allocation per event once the buffer has grown.

use std::path::Path;

pub const MAGIC: &[u8; 8] = b"WGEVENTS";
pub const LOG_VERSION: u32 = 1;
/// Bytes before the first frame.
pub const HEADER_LEN: usize = 12;
const CHECK_LEN: usize = 8;

/// The file name of the log in a run folder.
pub const FILE_NAME: &str = "events.wge";

/// Which criterion an event is (codes are part of the log format).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u8)]
pub enum Criterion {
    /// The liquid put in at the start of its phase (a source: no parents).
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
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Structure {
    pub id: u64,
    pub volume: f64,
    pub pressure: f64,
    pub bridges: u32,
    pub menisci: u32,
    pub filled_pores: u32,
}

/// Encodes this step's records; reused from step to step (lives in the `Workspace`).
#[derive(Debug)]
pub struct EventBuffer {
    /// Complete frames of this step, ready to append to the log file.
    pub bytes: Vec<u8>,
    /// Records in `bytes`.
    pub count: u32,
    /// When false nothing is encoded (ids still advance: the state does not depend on it).
    pub enabled: bool,
    frame: usize,
    mark: usize,
}

impl Default for EventBuffer {
    fn default() -> Self {
        EventBuffer {
            bytes: Vec::new(),
            count: 0,
            enabled: true,
            frame: 0,
            mark: 0,
        }
    }
}

impl EventBuffer {
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.count = 0;
    }
    /// Starts a frame with the record's fixed head.
    pub fn begin(&mut self, id: u64, step: u64, order: u32, criterion: Criterion) {
        self.frame = self.bytes.len();
        self.bytes.extend_from_slice(&[0; 4]);
        self.u64(id);
        self.u64(step);
        self.u32(order);
        self.bytes.push(criterion as u8);
    }
    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn u64(&mut self, x: u64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn f64(&mut self, x: f64) {
        self.bytes
            .extend_from_slice(&crate::math::canon(x).to_le_bytes());
    }
    pub fn structure(&mut self, s: &Structure) {
        self.u64(s.id);
        self.f64(s.volume);
        self.f64(s.pressure);
        self.u32(s.bridges);
        self.u32(s.menisci);
        self.u32(s.filled_pores);
    }
    /// Marks where the `before` section starts (its bytes go into the digest).
    pub fn mark_before(&mut self) {
        self.mark = self.bytes.len();
    }
    /// Writes the digest: `reads` (hashed by the caller: positions, radii, gap) then the bytes
    /// of the `before` section since [`EventBuffer::mark_before`].
    pub fn digest(&mut self, mut reads: blake3::Hasher) {
        reads.update(&self.bytes[self.mark..]);
        let d = reads.finalize();
        self.bytes.extend_from_slice(d.as_bytes());
    }
    /// Closes the frame: length and checksum.
    pub fn end(&mut self) {
        let start = self.frame + 4;
        let len = (self.bytes.len() - start) as u32;
        self.bytes[self.frame..start].copy_from_slice(&len.to_le_bytes());
        let sum = blake3::hash(&self.bytes[start..]);
        self.bytes.extend_from_slice(&sum.as_bytes()[..CHECK_LEN]);
        self.count += 1;
    }
}

/// Canonical bytes of f64 values into a digest.
pub fn hash_f64(h: &mut blake3::Hasher, values: &[f64]) {
    for v in values {
        h.update(&crate::math::canon(*v).to_le_bytes());
    }
}

/// One record read back.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EventRecord {
    pub id: u64,
    pub step: u64,
    pub order: u32,
    #[serde(serialize_with = "criterion_name")]
    pub criterion: Criterion,
    pub grains: Vec<u32>,
    pub edges: Vec<u64>,
    pub faces: Vec<u32>,
    pub cells: Vec<u32>,
    pub film_before: Vec<f64>,
    pub before: Vec<Structure>,
    #[serde(serialize_with = "hex_digest")]
    pub digest: [u8; 32],
    pub film_after: Vec<f64>,
    pub after: Vec<Structure>,
    /// (parent, child) structure ids; 0 = none.
    pub links: Vec<(u64, u64)>,
}

fn criterion_name<S: serde::Serializer>(c: &Criterion, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

fn hex_digest<S: serde::Serializer>(d: &[u8; 32], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&crate::diag::hex(d))
}

impl EventRecord {
    /// Every structure id the record names, before or after.
    pub fn touches_structure(&self, id: u64) -> bool {
        self.before.iter().chain(&self.after).any(|s| s.id == id)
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
    #[error("{path}: event log format version {found}, this build reads version {supported}")]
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
    pub bytes: Vec<u8>,
    pub records: Vec<EventRecord>,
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
    if version != LOG_VERSION {
        return Err(EventLogError::VersionMismatch {
            path: path.to_string(),
            found: version,
            supported: LOG_VERSION,
        });
    }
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
        let rec = decode(payload).map_err(|reason| EventLogError::Corrupted {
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
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.b.len() - self.at < n {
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
        if n.saturating_mul(item) > self.b.len() - self.at {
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
    fn structures(&mut self) -> Result<Vec<Structure>, String> {
        let n = self.count(36)?;
        self.list(n, |r| {
            Ok(Structure {
                id: r.u64()?,
                volume: r.f64()?,
                pressure: r.f64()?,
                bridges: r.u32()?,
                menisci: r.u32()?,
                filled_pores: r.u32()?,
            })
        })
    }
}

/// Decodes one payload.
pub fn decode(payload: &[u8]) -> Result<EventRecord, String> {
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
    let before = r.structures()?;
    let digest: [u8; 32] = r.take(32)?.try_into().unwrap();
    let film_after = r.list(grains.len(), Reader::f64)?;
    let after = r.structures()?;
    let n = r.count(16)?;
    let links = r.list(n, |r| Ok((r.u64()?, r.u64()?)))?;
    if r.at != payload.len() {
        return Err(format!("{} trailing bytes", payload.len() - r.at));
    }
    Ok(EventRecord {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(buf: &mut EventBuffer, id: u64) {
        buf.begin(id, 7, 2, Criterion::D3);
        buf.u32(2);
        buf.u32(3);
        buf.u32(9);
        buf.u32(1);
        buf.u64(3 << 32 | 9);
        buf.u32(0);
        buf.u32(0);
        buf.mark_before();
        buf.f64(-0.0);
        buf.f64(0.5);
        buf.u32(1);
        let s = Structure {
            id: 4,
            volume: 0.25,
            pressure: f64::NAN,
            bridges: 1,
            menisci: 0,
            filled_pores: 0,
        };
        buf.structure(&s);
        buf.digest(blake3::Hasher::new());
        buf.f64(0.125);
        buf.f64(0.625);
        buf.u32(0);
        buf.u32(1);
        buf.u64(4);
        buf.u64(0);
        buf.end();
    }

    #[test]
    fn records_round_trip_and_a_cut_tail_stops_reading() {
        let mut buf = EventBuffer::default();
        sample(&mut buf, 0);
        sample(&mut buf, 1);
        assert_eq!(buf.count, 2);
        let mut file = header_bytes().to_vec();
        file.extend_from_slice(&buf.bytes);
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
            parse(b"WGEVENTS\x02\0\0\0".to_vec(), "v"),
            Err(EventLogError::VersionMismatch { found: 2, .. })
        ));
        assert!(matches!(
            parse(b"nope".to_vec(), "m"),
            Err(EventLogError::NotAnEventLog { .. })
        ));
    }
}
