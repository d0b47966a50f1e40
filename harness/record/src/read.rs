//! Reading a log back into a [`RunRecord`], tolerant of damage.
//!
//! The file is read front to back with the mcap crate's [`LinearReader`]
//! (records in file order, chunks whole) and each chunk's records with its
//! [`ChunkReader`]; the summary is not needed. When the linear reader stops
//! on an error (a file cut in the middle of a chunk, or damaged bytes), the
//! records before it are kept, and the record it stopped on is located by
//! walking the record framing (`opcode: u8, length: u64, body`); if it is a
//! chunk cut short, its zstd stream is decoded as far as it goes and every
//! complete message in it is recovered too. The [`Damage`] report says where
//! the file broke and what the log promised (its `/scenario` message lists
//! every case's pose and simulation counts) but does not hold.

use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::Path;

use mcap::read::{parse_record, ChunkReader, LinearReader, Options};
use mcap::records::{op, Record};
use serde::de::DeserializeOwned;

use crate::error::RecordError;
use crate::messages::*;
use crate::model::*;
use crate::write::METADATA_WALL_CLOCK;

/// What a damaged log lost.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    /// The reader's error, as the mcap crate (or the JSON decoder) put it.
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

/// Reads `path` (see [`read_mcap`]).
pub fn read_run(path: &Path) -> Result<ReadOutcome, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io { path: path.display().to_string(), source })?;
    read_mcap(&bytes).map_err(|e| match e {
        RecordError::Unreadable { message, .. } => {
            RecordError::Unreadable { path: path.display().to_string(), message }
        }
        e => e,
    })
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

    fn record(&mut self, rec: Record<'_>) -> Result<(), mcap::McapError> {
        match rec {
            Record::Channel(c) => {
                self.channels.insert(c.id, c.topic);
            }
            Record::Message { header, data } if !self.past_data_end => self.message(header.channel_id, &data),
            Record::Chunk { header, data } => {
                for inner in ChunkReader::new(header, &data)? {
                    self.record(inner?)?;
                }
            }
            Record::Metadata(m) if m.name == METADATA_WALL_CLOCK => self.wall_clock = Some(m.metadata),
            Record::DataEnd(_) => self.past_data_end = true,
            _ => {}
        }
        Ok(())
    }
}

/// Walks the top-level record framing: the offset of record `n` (after the magic), if the file reaches it.
fn record_offset(buf: &[u8], n: usize) -> Option<usize> {
    let mut off = mcap::MAGIC.len();
    for _ in 0..n {
        let len = u64::from_le_bytes(buf.get(off + 1..off + 9)?.try_into().ok()?);
        off = off.checked_add(9)?.checked_add(usize::try_from(len).ok()?)?;
    }
    Some(off)
}

fn take<'a>(b: &mut &'a [u8], n: usize) -> Option<&'a [u8]> {
    if b.len() < n {
        return None;
    }
    let (head, rest) = b.split_at(n);
    *b = rest;
    Some(head)
}

/// Recovers the complete records of a chunk whose body is cut short.
fn partial_chunk(body: &[u8], c: &mut Collector) -> usize {
    let mut b = body;
    let Some(fixed) = take(&mut b, 8 + 8 + 8 + 4) else { return 0 };
    let uncompressed_size = u64::from_le_bytes(fixed[16..24].try_into().expect("8 bytes"));
    let Some(len) = take(&mut b, 4) else { return 0 };
    let len = u32::from_le_bytes(len.try_into().expect("4 bytes")) as usize;
    let Some(compression) = take(&mut b, len) else { return 0 };
    let compression = String::from_utf8_lossy(compression).to_string();
    if take(&mut b, 8).is_none() {
        return 0;
    }
    let data: Vec<u8> = match compression.as_str() {
        "" => b.to_vec(),
        "zstd" => {
            let mut out = Vec::new();
            if let Ok(mut dec) = zstd::stream::read::Decoder::new(b) {
                let mut buf = [0u8; 16 * 1024];
                // read until the stream ends or breaks: everything decoded so far is kept
                while let Ok(n) = dec.read(&mut buf) {
                    if n == 0 || out.len() as u64 >= uncompressed_size {
                        break;
                    }
                    out.extend_from_slice(&buf[..n]);
                }
            }
            out
        }
        _ => return 0,
    };
    let mut rest = &data[..];
    let mut recovered = 0;
    while rest.len() >= 9 {
        let opcode = rest[0];
        let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes")) as usize;
        if rest.len() < 9 + len {
            break;
        }
        let body = &rest[9..9 + len];
        rest = &rest[9 + len..];
        match parse_record(opcode, body) {
            Ok(Record::Message { header, data }) => {
                let before = c.counts.values().sum::<usize>();
                c.message(header.channel_id, &data);
                recovered += c.counts.values().sum::<usize>() - before;
            }
            Ok(r) => {
                let _ = c.record(r);
            }
            Err(_) => break,
        }
    }
    recovered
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
    let unreadable = |message: String| RecordError::Unreadable { path: "<memory>".into(), message };
    if !buf.starts_with(mcap::MAGIC) {
        return Err(RecordError::NotMcap { path: "<memory>".into() });
    }
    let reader = LinearReader::new_with_options(buf, Options::IgnoreEndMagic.into())
        .map_err(|e| unreadable(format!("not an MCAP file: {e}")))?;
    let mut c = Collector::default();
    let mut ok_records = 0usize;
    let mut broke = None;
    for rec in reader {
        match rec.and_then(|r| c.record(r)) {
            Ok(()) => ok_records += 1,
            Err(e) => {
                broke = Some(e.to_string());
                break;
            }
        }
    }
    let complete_file = buf.ends_with(mcap::MAGIC) && broke.is_none();
    let mut damage_offset = None;
    let mut recovered = 0;
    if let Some(e) = &broke {
        c.errors.insert(0, e.clone());
        if let Some(off) = record_offset(buf, ok_records) {
            damage_offset = Some(off as u64);
            if buf.get(off) == Some(&op::CHUNK) {
                recovered = partial_chunk(&buf[(off + 9).min(buf.len())..], &mut c);
            }
        }
    } else if !complete_file {
        c.errors.push("the file does not end with the MCAP magic (its end is missing)".into());
        damage_offset = Some(buf.len() as u64);
    }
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
        let mut poses = Vec::new();
        let mut lost = Vec::new();
        let pose_keys: Vec<usize> = c.problems.range((ci, 0)..(ci + 1, 0)).map(|(k, _)| k.1).collect();
        for (k, pose_index) in pose_keys.iter().enumerate() {
            let problem = c.problems.remove(&(ci, *pose_index)).expect("listed");
            let Some(sol) = c.solutions.remove(&(ci, *pose_index)) else {
                lost.push(*pose_index);
                continue;
            };
            let mut solution = sol.solution;
            solution.solve_us = solve_us.get(k).copied().unwrap_or(0.0);
            poses.push(PoseRecord {
                index: problem.pose,
                s: problem.s,
                segment: problem.segment,
                world_from_body: problem.world_from_body,
                problem: problem.problem,
                solution,
            });
        }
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
        let simulation = c.sim_cases.remove(&ci).map(|sc| {
            let mut checks: Vec<SimCheckRecord> =
                (0..sc.check_count).map(|_| SimCheckRecord { pose: None, steps: Vec::new(), verdict: None }).collect();
            let keys: Vec<(usize, usize, usize)> =
                c.states.range((ci, 0, 0)..(ci + 1, 0, 0)).map(|(k, _)| *k).collect();
            for key in keys {
                let m = c.states.remove(&key).expect("listed");
                if let Some(check) = checks.get_mut(m.check) {
                    check.pose = m.pose;
                    check.steps.push(m.state);
                }
            }
            let keys: Vec<(usize, usize)> = c.verdicts.range((ci, 0)..(ci + 1, 0)).map(|(k, _)| *k).collect();
            for key in keys {
                let m = c.verdicts.remove(&key).expect("listed");
                if let Some(check) = checks.get_mut(m.check) {
                    check.pose = m.pose;
                    check.verdict = Some(m.verdict);
                }
            }
            SimRecord { status: sc.status, details: sc.details, checks }
        });
        let steps: usize = simulation.iter().flat_map(|s| &s.checks).map(|k| k.steps.len()).sum();
        let verdicts = simulation.iter().flat_map(|s| &s.checks).filter(|k| k.verdict.is_some()).count();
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
