//! Writing a [`RunRecord`] as an MCAP log: zstd chunks (single-threaded, so
//! the bytes do not depend on the machine), message indexes, chunk indexes,
//! statistics and summary (the `mcap` Writer's defaults), channels in the
//! fixed order of [`TOPICS`], messages sorted by log time, and the wall-clock
//! values (creation time, solve times) in one `wall_clock` metadata record
//! written after every message, so that everything before it is identical
//! between two runs of the same scenario.

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use crate::drawing;
use crate::error::RecordError;
use crate::foxglove::{Duration, Log, Time};
use crate::messages::*;
use crate::model::{CaseRecord, PoseRecord, RunRecord, SceneRecord, SimRecord};
use crate::scene;

/// File name of the log in a run's output directory.
pub const MCAP_FILE_NAME: &str = "run.mcap";
/// Uncompressed chunk size, bytes (the mcap default). A chunk cut short is
/// still read up to its last complete zstd block (128 KiB).
pub const CHUNK_SIZE_BYTES: u64 = 1024 * 1024;
/// Name of the metadata record holding the deterministic run description.
pub const METADATA_RUN: &str = "run";
/// Name of the metadata record holding the wall-clock values.
pub const METADATA_WALL_CLOCK: &str = "wall_clock";

struct Pending {
    log_time: u64,
    topic: usize,
    data: Vec<u8>,
}

fn json<T: Serialize>(v: &T) -> Result<Vec<u8>, RecordError> {
    Ok(serde_json::to_vec(v)?)
}

/// Log time of the start of each case, ns (see [`NS_PER_POSE`]).
#[must_use]
pub fn case_starts_ns(record: &RunRecord) -> Vec<u64> {
    let mut starts = Vec::new();
    let mut t = 0u64;
    for c in &record.cases {
        starts.push(t);
        let rollout_s = c
            .simulation
            .iter()
            .flat_map(|s| &s.checks)
            .filter(|k| k.pose.is_none())
            .flat_map(|k| k.steps.last().map(|s| s.t_s))
            .fold(0.0f64, f64::max);
        t += (c.poses.len() as u64 + rollout_s.ceil() as u64 + 1) * NS_PER_POSE;
    }
    starts
}

/// How long a scene entity lives, unless replaced.
const LIFE: Duration = Duration { sec: 1, nsec: 0 };

/// The channel index of a topic of [`TOPICS`].
fn topic(name: &str) -> usize {
    TOPICS.iter().position(|(t, _)| *t == name).expect("known topic")
}

/// One case as its messages are written: where it is in the run, its
/// scene, its scale, when it starts and when each pose is logged.
struct CaseContext<'a> {
    record: &'a RunRecord,
    ci: usize,
    case: &'a CaseRecord,
    scene: &'a SceneRecord,
    scale: &'a scene::CaseScale,
    start: u64,
    pose_time: BTreeMap<usize, u64>,
}

fn messages(record: &RunRecord) -> Result<Vec<Pending>, RecordError> {
    let mut out = Vec::new();
    let mut scenario = record.scenario.clone();
    scenario.cases = record.case_infos();
    out.push(Pending { log_time: 0, topic: topic(TOPIC_SCENARIO), data: json(&scenario)? });
    for ((ci, case), start) in record.cases.iter().enumerate().zip(case_starts_ns(record)) {
        let scene_rec = record.scenario.variants.get(case.variant).ok_or_else(|| RecordError::Invalid {
            message: format!("case {} names variant {} of {}", case.id, case.variant, record.scenario.variants.len()),
        })?;
        let mut msgs = Vec::new();
        let case_msg = CaseMsg {
            case: ci,
            id: case.id.clone(),
            variant: case.variant,
            task: case.task.clone(),
            params: case.params.clone(),
            pose_count: case.poses.len(),
            global: case.global.clone(),
            start_ns: start,
        };
        msgs.push(Pending { log_time: start, topic: topic(TOPIC_CASE), data: json(&case_msg)? });
        let scale = scene::CaseScale::of(scene_rec, &case.poses);
        let pose_time: BTreeMap<usize, u64> =
            case.poses.iter().enumerate().map(|(k, p)| (p.index, start + k as u64 * NS_PER_POSE)).collect();
        let cx = CaseContext { record, ci, case, scene: scene_rec, scale: &scale, start, pose_time };
        for pose in &case.poses {
            pose_messages(&cx, pose, &mut msgs)?;
        }
        if let Some(sim) = &case.simulation {
            sim_messages(&cx, sim, &mut msgs)?;
        }
        // stable: messages of equal time keep their order above
        msgs.sort_by_key(|m| m.log_time);
        out.extend(msgs);
    }
    Ok(out)
}

/// A pose's messages: its problem and solution, frames, scene updates, a
/// warning when it is not optimal.
fn pose_messages(cx: &CaseContext<'_>, pose: &PoseRecord, msgs: &mut Vec<Pending>) -> Result<(), RecordError> {
    let t = cx.pose_time[&pose.index];
    let ft = Time::from_ns(t);
    let problem = PoseProblemMsg {
        case: cx.ci,
        id: cx.case.id.clone(),
        pose: pose.index,
        s: pose.s,
        segment: pose.segment,
        world_from_body: pose.world_from_body,
        problem: pose.problem.clone(),
        chains: pose.chains.clone(),
    };
    msgs.push(Pending { log_time: t, topic: topic(TOPIC_POSE_PROBLEM), data: json(&problem)? });
    let solution = PoseSolutionMsg {
        case: cx.ci,
        id: cx.case.id.clone(),
        pose: pose.index,
        s: pose.s,
        solution: pose.solution.clone(),
    };
    msgs.push(Pending { log_time: t, topic: topic(TOPIC_POSE_SOLUTION), data: json(&solution)? });
    for f in scene::pose_frames(ft, cx.scene, pose) {
        msgs.push(Pending { log_time: t, topic: topic(TOPIC_TF), data: json(&f)? });
    }
    let shapes = scene::shapes_update(ft, LIFE, cx.scene, cx.scale);
    msgs.push(Pending { log_time: t, topic: topic(TOPIC_SCENE_SHAPES), data: json(&shapes)? });
    let forces = scene::forces_update(ft, LIFE, pose, cx.scale);
    msgs.push(Pending { log_time: t, topic: topic(TOPIC_SCENE_FORCES), data: json(&forces)? });
    let task = scene::task_update(ft, LIFE, pose, &cx.case.task, cx.scale);
    msgs.push(Pending { log_time: t, topic: topic(TOPIC_SCENE_TASK), data: json(&task)? });
    if !pose.chains.is_empty() {
        let arms = scene::arms_update(ft, LIFE, pose, cx.scale);
        msgs.push(Pending { log_time: t, topic: topic(TOPIC_SCENE_ARMS), data: json(&arms)? });
    }
    if let Some(line) = drawing::pose_line(&cx.case.id, pose) {
        let log = log_line(ft, line, drawing::LogLevel::Warn, &cx.case.id, &cx.record.scenario.file);
        msgs.push(Pending { log_time: t, topic: topic(TOPIC_VERDICTS), data: json(&log)? });
    }
    Ok(())
}

/// A case's simulation messages: the summary, every check's states and
/// frames, its verdict and, where listed, the verdict's log line.
fn sim_messages(cx: &CaseContext<'_>, sim: &SimRecord, msgs: &mut Vec<Pending>) -> Result<(), RecordError> {
    let sim_case = SimCaseMsg {
        case: cx.ci,
        id: cx.case.id.clone(),
        status: sim.status,
        details: sim.details.clone(),
        check_count: sim.checks.len(),
    };
    msgs.push(Pending { log_time: cx.start, topic: topic(TOPIC_SIM_CASE), data: json(&sim_case)? });
    let rollout_start = cx.start + cx.case.poses.len() as u64 * NS_PER_POSE;
    for (k, check) in sim.checks.iter().enumerate() {
        let base = match check.pose {
            Some(p) => cx.pose_time.get(&p).copied().unwrap_or(rollout_start),
            None => rollout_start,
        };
        let duration_s = check.steps.last().map_or(0.0, |s| s.t_s);
        if !check.steps.is_empty() {
            let sim_life = Duration { sec: duration_s.ceil().max(1.0) as i32, nsec: 0 };
            let up = scene::sim_update(Time::from_ns(base), sim_life, cx.scene);
            msgs.push(Pending { log_time: base, topic: topic(TOPIC_SCENE_SIM), data: json(&up)? });
            if let Some(last) = check.steps.last() {
                let forces = scene::sim_forces_update(Time::from_ns(base), sim_life, last, cx.scale);
                msgs.push(Pending { log_time: base, topic: topic(TOPIC_SCENE_SIM), data: json(&forces)? });
            }
        }
        for (i, step) in check.steps.iter().enumerate() {
            let t = base + ns(step.t_s);
            let m = SimStateMsg {
                case: cx.ci,
                id: cx.case.id.clone(),
                check: k,
                pose: check.pose,
                step: i,
                state: step.clone(),
            };
            msgs.push(Pending { log_time: t, topic: topic(TOPIC_SIM_STATE), data: json(&m)? });
            let f = scene::world_frame(Time::from_ns(t), "sim/object", &step.world_from_body);
            msgs.push(Pending { log_time: t, topic: topic(TOPIC_TF), data: json(&f)? });
        }
        if let Some(v) = &check.verdict {
            let m =
                SimVerdictMsg { case: cx.ci, id: cx.case.id.clone(), check: k, pose: check.pose, verdict: v.clone() };
            let t = base + ns(duration_s);
            msgs.push(Pending { log_time: t, topic: topic(TOPIC_SIM_VERDICT), data: json(&m)? });
            if drawing::verdict_listed(check, v) {
                let (line, level) = drawing::verdict_line(&cx.case.id, &drawing::check_name(check), v);
                let log = log_line(Time::from_ns(t), line, level, &cx.case.id, &cx.record.scenario.file);
                msgs.push(Pending { log_time: t, topic: topic(TOPIC_VERDICTS), data: json(&log)? });
            }
        }
    }
    Ok(())
}

fn log_line(t: Time, message: String, level: drawing::LogLevel, case: &str, file: &str) -> Log {
    Log { timestamp: t, level: Log::level_of(level), message, name: case.to_string(), file: file.to_string(), line: 0 }
}

/// The wall-clock metadata: creation time and the solve time of every pose.
#[must_use]
pub fn wall_clock_metadata(record: &RunRecord) -> Metadata {
    let mut m = BTreeMap::new();
    m.insert("created_unix_ms".to_string(), record.created_unix_ms.to_string());
    for (ci, c) in record.cases.iter().enumerate() {
        let times: Vec<String> = c.poses.iter().map(|p| format!("{}", p.solution.solve_us)).collect();
        m.insert(format!("solve_us/{ci}"), times.join(","));
    }
    Metadata { name: METADATA_WALL_CLOCK.to_string(), metadata: m }
}

/// Writes the log of a run to any seekable writer.
pub fn write_mcap<W: Write + Seek>(w: W, record: &RunRecord) -> Result<W, RecordError> {
    let msgs = messages(record)?;
    let mut writer = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .chunk_size(Some(CHUNK_SIZE_BYTES))
        .profile("grasp-harness")
        .create(w)?;
    let mut schema_ids: BTreeMap<&str, u16> = BTreeMap::new();
    let mut channel_ids = Vec::new();
    for (topic, schema) in TOPICS {
        let sid = match schema_ids.get(schema) {
            Some(id) => *id,
            None => {
                let id = writer.add_schema(schema, "jsonschema", &schema_json(schema))?;
                schema_ids.insert(schema, id);
                id
            }
        };
        channel_ids.push(writer.add_channel(sid, topic, "json", &BTreeMap::new())?);
    }
    for (seq, m) in msgs.iter().enumerate() {
        let header = MessageHeader {
            channel_id: channel_ids[m.topic],
            sequence: seq as u32,
            log_time: m.log_time,
            publish_time: m.log_time,
        };
        writer.write_to_known_channel(&header, &m.data)?;
    }
    let mut run = BTreeMap::new();
    run.insert("scenario".to_string(), record.scenario.name.clone());
    run.insert("recorder".to_string(), format!("grasp-record {}", env!("CARGO_PKG_VERSION")));
    run.insert("clock".to_string(), "1 s of log time per pose; simulated time within the pose's second".to_string());
    writer.write_metadata(&Metadata { name: METADATA_RUN.to_string(), metadata: run })?;
    writer.write_metadata(&wall_clock_metadata(record))?;
    writer.finish()?;
    Ok(writer.into_inner())
}

/// The log of a run, in memory.
pub fn to_mcap_bytes(record: &RunRecord) -> Result<Vec<u8>, RecordError> {
    Ok(write_mcap(std::io::Cursor::new(Vec::new()), record)?.into_inner())
}

/// Writes `dir/run.mcap` whole or not at all ([`grasp_io::AtomicFile`]:
/// written beside it, synced, renamed when complete). Returns its path.
pub fn write_run(dir: &Path, record: &RunRecord) -> Result<PathBuf, RecordError> {
    let path = dir.join(MCAP_FILE_NAME);
    let file = write_mcap(grasp_io::AtomicFile::create(&path)?, record)?;
    Ok(file.commit()?)
}
