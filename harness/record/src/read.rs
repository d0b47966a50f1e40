//! Reading a log back into a [`RunRecord`], tolerant of damage.
//!
//! The file is walked front to back by a small bounds-checked scanner of the
//! MCAP record framing (`opcode: u8, length: u64, body`), not by the mcap
//! crate's readers: those trust the lengths in the file (a chunk's
//! `uncompressed_size` is allocated as is), so one flipped byte could make
//! them reserve exabytes. Every length is checked against what remains of the
//! file or chunk before anything is sliced or allocated, a chunk's
//! decompressed size is capped ([`MAX_CHUNK_UNCOMPRESSED_BYTES`],
//! [`MAX_CHUNK_COMPRESSION_RATIO`]) and its CRC checked before its records are
//! used, and the data and summary CRCs are checked too; the summary is
//! otherwise not needed.
//!
//! A record that frames correctly but does not read (a chunk with a bad CRC
//! or an impossible size) is reported and skipped, and the walk goes on; it
//! stops where the framing is lost. If the file ends inside a chunk, that
//! chunk's zstd stream is decoded as far as it goes and every complete
//! message in it is recovered too. The [`Damage`] report says where the file
//! broke and what the log promised (its `/scenario` message lists every
//! case's pose and simulation counts) but does not hold.

use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::Path;

use mcap::records::op;
use serde::de::DeserializeOwned;

use crate::error::RecordError;
use crate::messages::*;
use crate::model::*;
use crate::write::METADATA_WALL_CLOCK;

/// What a damaged log lost.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    /// What could not be read, one line each (record framing, chunk sizes and CRCs, JSON decoding).
    pub errors: Vec<String>,
    /// Byte offset of the first record that could not be read, if the file broke there.
    pub offset: Option<u64>,
    /// The file's length.
    pub file_len: u64,
    /// Messages recovered from a chunk that was cut short.
    pub recovered_from_partial_chunk: usize,
    /// What the log promised but does not hold, one line each.
    pub missing: Vec<String>,
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.offset {
            Some(o) => writeln!(f, "damaged log: unreadable from byte {o} of {}", self.file_len)?,
            None => writeln!(f, "damaged log ({} bytes)", self.file_len)?,
        }
        for e in &self.errors {
            writeln!(f, "  error: {e}")?;
        }
        if self.recovered_from_partial_chunk > 0 {
            writeln!(f, "  recovered {} messages from a chunk cut short", self.recovered_from_partial_chunk)?;
        }
        for m in &self.missing {
            writeln!(f, "  missing: {m}")?;
        }
        Ok(())
    }
}

/// What was read: the run as far as it could be rebuilt, and the damage, if any.
#[derive(Clone, Debug)]
pub struct ReadOutcome {
    /// The run (complete when `damage` is `None`).
    pub record: RunRecord,
    /// Messages read per topic.
    pub message_counts: BTreeMap<String, usize>,
    /// `None` for an intact log.
    pub damage: Option<Damage>,
}

/// Reads `path` (see [`read_mcap`]); its errors name the file.
pub fn read_run(path: &Path) -> Result<ReadOutcome, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io { path: path.display().to_string(), source })?;
    read_named(&bytes, &path.display().to_string())
}

#[derive(Default)]
struct Collector {
    channels: BTreeMap<u16, String>,
    scenario: Option<ScenarioRecord>,
    cases: BTreeMap<usize, CaseMsg>,
    problems: BTreeMap<(usize, usize), PoseProblemMsg>,
    solutions: BTreeMap<(usize, usize), PoseSolutionMsg>,
    sim_cases: BTreeMap<usize, SimCaseMsg>,
    states: BTreeMap<(usize, usize, usize), SimStateMsg>,
    verdicts: BTreeMap<(usize, usize), SimVerdictMsg>,
    wall_clock: Option<BTreeMap<String, String>>,
    counts: BTreeMap<String, usize>,
    errors: Vec<String>,
    past_data_end: bool,
}

fn decode<T: DeserializeOwned>(data: &[u8]) -> Result<T, serde_json::Error> {
    serde_json::from_slice(data)
}

impl Collector {
    fn message(&mut self, channel: u16, data: &[u8]) {
        let Some(topic) = self.channels.get(&channel).cloned() else {
            self.errors.push(format!("a message on channel {channel}, which no channel record declared"));
            return;
        };
        let result = match topic.as_str() {
            TOPIC_SCENARIO => decode(data).map(|m| self.scenario = Some(m)),
            TOPIC_CASE => decode::<CaseMsg>(data).map(|m| {
                self.cases.insert(m.case, m);
            }),
            TOPIC_POSE_PROBLEM => decode::<PoseProblemMsg>(data).map(|m| {
                self.problems.insert((m.case, m.pose), m);
            }),
            TOPIC_POSE_SOLUTION => decode::<PoseSolutionMsg>(data).map(|m| {
                self.solutions.insert((m.case, m.pose), m);
            }),
            TOPIC_SIM_CASE => decode::<SimCaseMsg>(data).map(|m| {
                self.sim_cases.insert(m.case, m);
            }),
            TOPIC_SIM_STATE => decode::<SimStateMsg>(data).map(|m| {
                self.states.insert((m.case, m.check, m.step), m);
            }),
            TOPIC_SIM_VERDICT => decode::<SimVerdictMsg>(data).map(|m| {
                self.verdicts.insert((m.case, m.check), m);
            }),
            // drawings: derived from the messages above, not read back
            _ => Ok(()),
        };
        match result {
            Ok(()) => *self.counts.entry(topic).or_default() += 1,
            Err(e) => self.errors.push(format!("a {topic} message does not decode: {e}")),
        }
    }
}

/// Largest decompressed chunk the reader accepts, bytes (the writer's chunks are 1 MiB).
pub const MAX_CHUNK_UNCOMPRESSED_BYTES: u64 = 1 << 30;
/// Largest decompressed-to-compressed size ratio the reader accepts for a chunk.
pub const MAX_CHUNK_COMPRESSION_RATIO: u64 = 1000;
/// Largest zstd window the reader decodes with (`2^24` bytes; the writer's are `2^21` at most),
/// so a damaged frame header cannot make the decoder reserve zstd's default limit of 128 MiB.
const ZSTD_WINDOW_LOG_MAX: u32 = 24;

/// Bounds-checked little-endian reads from a byte slice: every length is checked
/// against what remains before anything is sliced or allocated.
struct Bytes<'a>(&'a [u8]);

impl<'a> Bytes<'a> {
    fn take(&mut self, n: u64) -> Result<&'a [u8], String> {
        let n = usize::try_from(n)
            .ok()
            .filter(|n| *n <= self.0.len())
            .ok_or_else(|| format!("a length of {n} bytes where {} remain", self.0.len()))?;
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self.take(N as u64)?.try_into().expect("N bytes"))
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn string(&mut self) -> Result<String, String> {
        let n = self.u32()?;
        String::from_utf8(self.take(u64::from(n))?.to_vec()).map_err(|_| "a string that is not UTF-8".to_string())
    }
    fn string_map(&mut self) -> Result<BTreeMap<String, String>, String> {
        let n = self.u32()?;
        let mut inner = Bytes(self.take(u64::from(n))?);
        let mut map = BTreeMap::new();
        while !inner.0.is_empty() {
            let k = inner.string()?;
            let v = inner.string()?;
            map.insert(k, v);
        }
        Ok(map)
    }
}

/// The record framing: opcode, length, body. `Err` with the length when the body is cut short.
fn frame(b: &[u8]) -> Option<(u8, Result<&[u8], u64>)> {
    let opcode = *b.first()?;
    let len = u64::from_le_bytes(b.get(1..9)?.try_into().ok()?);
    let rest = &b[9..];
    Some((opcode, usize::try_from(len).ok().filter(|l| *l <= rest.len()).map(|l| &rest[..l]).ok_or(len)))
}

fn op_name(opcode: u8) -> String {
    let name = match opcode {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        _ => return format!("opcode {opcode:#04x}"),
    };
    format!("{name} record")
}

impl Collector {
    /// A record found at the top level or in a chunk (not a chunk itself).
    fn plain_record(&mut self, opcode: u8, body: &[u8]) -> Result<(), String> {
        let mut b = Bytes(body);
        match opcode {
            op::CHANNEL => {
                let id = b.u16()?;
                let _schema_id = b.u16()?;
                let topic = b.string()?;
                let _encoding = b.string()?;
                let _metadata = b.string_map()?;
                self.channels.insert(id, topic);
            }
            op::MESSAGE => {
                let channel = b.u16()?;
                let _sequence = b.u32()?;
                let _log_time = b.u64()?;
                let _publish_time = b.u64()?;
                if !self.past_data_end {
                    self.message(channel, b.0);
                }
            }
            op::METADATA => {
                let name = b.string()?;
                let metadata = b.string_map()?;
                if name == METADATA_WALL_CLOCK {
                    self.wall_clock = Some(metadata);
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Reads a chunk record's body; `cut` when the file ends inside it. Returns
    /// the messages read. A complete chunk is read whole or not at all (its
    /// CRC is checked before any of its records is used); of a chunk cut
    /// short, every complete record of the part that decompresses is read.
    fn chunk(&mut self, body: &[u8], cut: bool) -> Result<usize, String> {
        let mut b = Bytes(body);
        let _start = b.u64()?;
        let _end = b.u64()?;
        let uncompressed_size = b.u64()?;
        let crc = b.u32()?;
        let compression = b.string().map_err(|e| format!("chunk header: compression: {e}"))?;
        let compressed_size = b.u64()?;
        if compressed_size > b.0.len() as u64 && !cut {
            return Err(format!(
                "compressed size {compressed_size} larger than the {} bytes the chunk holds",
                b.0.len()
            ));
        }
        if uncompressed_size > MAX_CHUNK_UNCOMPRESSED_BYTES
            || uncompressed_size > compressed_size.saturating_mul(MAX_CHUNK_COMPRESSION_RATIO)
        {
            return Err(format!(
                "impossible uncompressed size {uncompressed_size} for {compressed_size} compressed bytes \
                 (limits: {MAX_CHUNK_UNCOMPRESSED_BYTES} bytes, {MAX_CHUNK_COMPRESSION_RATIO}x)"
            ));
        }
        let data = &b.0[..b.0.len().min(compressed_size as usize)];
        let (records, broke) = match compression.as_str() {
            "" if uncompressed_size != compressed_size => {
                return Err(format!("uncompressed chunk of {compressed_size} bytes claims {uncompressed_size}"))
            }
            "" => (data.to_vec(), None),
            "zstd" => {
                let mut out = Vec::new();
                let broke = zstd::stream::read::Decoder::with_buffer(data)
                    .and_then(|mut d| {
                        d.window_log_max(ZSTD_WINDOW_LOG_MAX)?;
                        // grows with what is decoded, never more than the (capped) uncompressed size
                        d.take(uncompressed_size).read_to_end(&mut out)
                    })
                    .err()
                    .map(|e| format!("zstd: {e}"));
                (out, broke)
            }
            other => return Err(format!("unsupported chunk compression {other:?}")),
        };
        let whole = records.len() as u64 == uncompressed_size;
        if !cut && !whole {
            return Err(format!(
                "chunk decompresses to {} of its {uncompressed_size} bytes{}",
                records.len(),
                broke.map_or(String::new(), |e| format!(" ({e})"))
            ));
        }
        if whole && crc != 0 {
            let calculated = crc32fast::hash(&records);
            if calculated != crc {
                return Err(format!("chunk CRC mismatch (saved {crc:#010x}, calculated {calculated:#010x})"));
            }
        }
        let before: usize = self.counts.values().sum();
        let mut rest = &records[..];
        while !rest.is_empty() {
            let Some((opcode, Ok(body))) = frame(rest) else {
                if cut {
                    break;
                }
                return Err("a record in the chunk is cut short".into());
            };
            if ![op::SCHEMA, op::CHANNEL, op::MESSAGE].contains(&opcode) {
                return Err(format!("a {} inside a chunk", op_name(opcode)));
            }
            self.plain_record(opcode, body).map_err(|e| format!("{} in a chunk: {e}", op_name(opcode)))?;
            rest = &rest[9 + body.len()..];
        }
        Ok(self.counts.values().sum::<usize>() - before)
    }
}

/// What walking the file's records found.
#[derive(Default)]
struct Scan {
    /// Offset of the first record that could not be read.
    damage_offset: Option<u64>,
    /// Messages read from a chunk cut short by the end of the file.
    recovered: usize,
    /// The file ends with a footer and the end magic.
    complete: bool,
}

/// Walks the records of `buf` (which starts with the magic, or with a damaged
/// one before a header record), checking every length against what remains
/// before using it. A record that frames correctly but does not read (a chunk
/// with a bad CRC, an impossible size, ...) is reported and skipped; the walk
/// stops where the framing itself is lost (a length past the end of the file,
/// an unknown opcode).
fn scan(buf: &[u8], c: &mut Collector) -> Scan {
    let mut s = Scan::default();
    let mut off = mcap::MAGIC.len();
    let mut data_end: Option<usize> = None;
    let mut footer = false;
    let damaged = |s: &mut Scan, c: &mut Collector, off: usize, e: String| {
        s.damage_offset.get_or_insert(off as u64);
        c.errors.push(e);
    };
    while off < buf.len() {
        if footer {
            if &buf[off..] != mcap::MAGIC {
                damaged(
                    &mut s,
                    c,
                    off,
                    format!("byte {off}: the file does not end with the MCAP magic after its footer"),
                );
            } else {
                s.complete = true;
            }
            break;
        }
        let Some((opcode, body)) = frame(&buf[off..]) else {
            damaged(&mut s, c, off, format!("byte {off}: a record header cut short by the end of the file"));
            break;
        };
        if !(op::HEADER..=op::DATA_END).contains(&opcode) {
            damaged(&mut s, c, off, format!("byte {off}: unknown record {opcode:#04x}: the record framing is lost"));
            break;
        }
        let body = match body {
            Ok(body) => body,
            Err(len) => {
                let have = buf.len() - off - 9;
                damaged(
                    &mut s,
                    c,
                    off,
                    format!("byte {off}: a {} of {len} bytes, of which the file holds {have}", op_name(opcode)),
                );
                if opcode == op::CHUNK {
                    match c.chunk(&buf[off + 9..], true) {
                        Ok(n) => s.recovered = n,
                        Err(e) => c.errors.push(format!("byte {off}: the chunk cut short: {e}")),
                    }
                }
                break;
            }
        };
        if off == mcap::MAGIC.len() && opcode != op::HEADER {
            damaged(&mut s, c, off, format!("byte {off}: the file starts with a {}, not a header", op_name(opcode)));
        }
        let result = match opcode {
            op::CHUNK => c.chunk(body, false).map(|_| ()),
            op::DATA_END => {
                c.past_data_end = true;
                data_end = Some(off + 9 + body.len());
                Bytes(body).u32().map(|saved| {
                    if saved != 0 && crc32fast::hash(&buf[..off]) != saved {
                        c.errors.push(
                            "the data section's CRC does not match: a byte outside the chunks' contents is damaged \
                             (record framing, chunk headers, message indexes or metadata)"
                                .into(),
                        );
                    }
                })
            }
            op::FOOTER => {
                footer = true;
                let mut b = Bytes(body);
                (|| {
                    let _summary_start = b.u64()?;
                    let _summary_offset_start = b.u64()?;
                    let saved = b.u32()?;
                    if let Some(from) = data_end.filter(|_| saved != 0) {
                        if crc32fast::hash(&buf[from..off + 9 + 16]) != saved {
                            c.errors.push("the summary section's CRC does not match".into());
                        }
                    }
                    Ok(())
                })()
            }
            _ => c.plain_record(opcode, body),
        };
        if let Err(e) = result {
            damaged(&mut s, c, off, format!("byte {off}: {}: {e}", op_name(opcode)));
        }
        off += 9 + body.len();
    }
    if !s.complete && s.damage_offset.is_none() {
        s.damage_offset = Some(buf.len() as u64);
        c.errors.push("the file ends before its footer and end magic (it is incomplete)".into());
    }
    s
}

/// Whether `buf` holds a header record right after a (possibly damaged) 8-byte magic.
fn header_after_magic(buf: &[u8]) -> bool {
    let Some((op::HEADER, Ok(body))) = buf.get(mcap::MAGIC.len()..).and_then(frame) else { return false };
    let mut b = Bytes(body);
    b.string().and_then(|_| b.string()).is_ok() && b.0.is_empty()
}

fn ranges(missing: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < missing.len() {
        let mut j = i;
        while j + 1 < missing.len() && missing[j + 1] == missing[j] + 1 {
            j += 1;
        }
        parts.push(if i == j { format!("{}", missing[i]) } else { format!("{}..={}", missing[i], missing[j]) });
        i = j + 1;
    }
    parts.join(", ")
}

/// Reads a log from memory. An intact log gives back the [`RunRecord`] that
/// was written (with its solve times and creation time from the
/// `wall_clock` metadata); a damaged one gives back every case, pose and
/// simulation step that could be read, in order, with a [`Damage`] report.
/// Fails when the bytes are not MCAP, or when not even the `/scenario` message can be read.
pub fn read_mcap(buf: &[u8]) -> Result<ReadOutcome, RecordError> {
    read_named(buf, "<memory>")
}

/// [`read_mcap`], with `name` in the errors.
fn read_named(buf: &[u8], name: &str) -> Result<ReadOutcome, RecordError> {
    let unreadable = |message: String| RecordError::Unreadable { path: name.into(), message };
    let mut c = Collector::default();
    if buf.len() < mcap::MAGIC.len() {
        return Err(RecordError::TooShort { path: name.into(), bytes: buf.len() });
    }
    if !buf.starts_with(mcap::MAGIC) {
        if !header_after_magic(buf) {
            return Err(RecordError::NotMcap { path: name.into() });
        }
        c.errors.push("the file's start magic is damaged (a header record follows it)".into());
    }
    let Scan { damage_offset, recovered, complete } = scan(buf, &mut c);
    let complete_file = complete;
    let scenario = c.scenario.take().ok_or_else(|| {
        unreadable(format!(
            "the /scenario message is missing ({})",
            c.errors.first().map_or("no error", |e| e.as_str())
        ))
    })?;
    let mut missing = Vec::new();
    let wall: BTreeMap<String, String> = c.wall_clock.take().unwrap_or_else(|| {
        missing.push("the wall_clock metadata record (creation time and solve times are 0)".to_string());
        BTreeMap::new()
    });
    let mut cases = Vec::new();
    for (ci, info) in scenario.cases.iter().enumerate() {
        let Some(head) = c.cases.remove(&ci) else {
            missing.push(format!("case {ci} ({}): all of it ({} poses)", info.id, info.pose_count));
            continue;
        };
        let solve_us: Vec<f64> = wall
            .get(&format!("solve_us/{ci}"))
            .map(|s| s.split(',').filter(|x| !x.is_empty()).map(|x| x.parse().unwrap_or(0.0)).collect())
            .unwrap_or_default();
        let poses = c.take_poses(ci, &solve_us);
        let have: Vec<usize> = poses.iter().map(|p| p.index).collect();
        // pose indices run 0..n in every motion the scene crate builds
        let absent: Vec<usize> = (0..info.pose_count).filter(|i| !have.contains(i)).collect();
        if !absent.is_empty() {
            missing.push(format!(
                "case {ci} ({}): {} of {} poses: {}",
                info.id,
                absent.len(),
                info.pose_count,
                ranges(&absent)
            ));
        }
        let simulation = c.take_simulation(ci);
        missing_simulation(ci, info, simulation.as_ref(), &mut missing);
        cases.push(CaseRecord {
            id: head.id,
            variant: head.variant,
            task: head.task,
            params: head.params,
            poses,
            global: head.global,
            simulation,
        });
    }
    if !complete_file && c.errors.is_empty() {
        c.errors.push("the file is incomplete".into());
    }
    let damage = (!complete_file || !c.errors.is_empty() || !missing.is_empty()).then(|| Damage {
        errors: c.errors.clone(),
        offset: damage_offset,
        file_len: buf.len() as u64,
        recovered_from_partial_chunk: recovered,
        missing,
    });
    let created_unix_ms = wall.get("created_unix_ms").and_then(|s| s.parse().ok()).unwrap_or(0);
    Ok(ReadOutcome { record: RunRecord { scenario, cases, created_unix_ms }, message_counts: c.counts, damage })
}

impl Collector {
    /// The poses of case `ci` whose problem and solution were both read, in
    /// order, with their solve times.
    fn take_poses(&mut self, ci: usize, solve_us: &[f64]) -> Vec<PoseRecord> {
        let mut poses = Vec::new();
        let pose_keys: Vec<usize> = self.problems.range((ci, 0)..(ci + 1, 0)).map(|(k, _)| k.1).collect();
        for (k, pose_index) in pose_keys.iter().enumerate() {
            let problem = self.problems.remove(&(ci, *pose_index)).expect("listed");
            let Some(sol) = self.solutions.remove(&(ci, *pose_index)) else { continue };
            let mut solution = sol.solution;
            solution.solve_us = solve_us.get(k).copied().unwrap_or(0.0);
            poses.push(PoseRecord {
                index: problem.pose,
                s: problem.s,
                segment: problem.segment,
                world_from_body: problem.world_from_body,
                problem: problem.problem,
                solution,
                chains: problem.chains,
            });
        }
        poses
    }

    /// The simulation check of case `ci` (its summary, and the states and
    /// verdicts that were read, under their checks); `None` without a summary.
    fn take_simulation(&mut self, ci: usize) -> Option<SimRecord> {
        self.sim_cases.remove(&ci).map(|sc| {
            let mut checks: Vec<SimCheckRecord> =
                (0..sc.check_count).map(|_| SimCheckRecord { pose: None, steps: Vec::new(), verdict: None }).collect();
            let keys: Vec<(usize, usize, usize)> =
                self.states.range((ci, 0, 0)..(ci + 1, 0, 0)).map(|(k, _)| *k).collect();
            for key in keys {
                let m = self.states.remove(&key).expect("listed");
                if let Some(check) = checks.get_mut(m.check) {
                    check.pose = m.pose;
                    check.steps.push(m.state);
                }
            }
            let keys: Vec<(usize, usize)> = self.verdicts.range((ci, 0)..(ci + 1, 0)).map(|(k, _)| *k).collect();
            for key in keys {
                let m = self.verdicts.remove(&key).expect("listed");
                if let Some(check) = checks.get_mut(m.check) {
                    check.pose = m.pose;
                    check.verdict = Some(m.verdict);
                }
            }
            SimRecord { status: sc.status, details: sc.details, checks }
        })
    }
}

/// What of case `ci`'s simulation check (`info` counts it) was not read.
fn missing_simulation(ci: usize, info: &CaseInfo, simulation: Option<&SimRecord>, missing: &mut Vec<String>) {
    let steps: usize = simulation.into_iter().flat_map(|s| &s.checks).map(|k| k.steps.len()).sum();
    let verdicts = simulation.into_iter().flat_map(|s| &s.checks).filter(|k| k.verdict.is_some()).count();
    if info.sim_step_count + info.sim_verdict_count > 0 && simulation.is_none() {
        missing.push(format!("case {ci} ({}): its simulation summary (/sim/case)", info.id));
    }
    if steps < info.sim_step_count {
        missing.push(format!(
            "case {ci} ({}): {} of {} simulation steps",
            info.id,
            info.sim_step_count - steps,
            info.sim_step_count
        ));
    }
    if verdicts < info.sim_verdict_count {
        missing.push(format!(
            "case {ci} ({}): {} of {} simulation verdicts",
            info.id,
            info.sim_verdict_count - verdicts,
            info.sim_verdict_count
        ));
    }
}
