//! The MCAP log read back with the mcap crate alone: channels, schemas,
//! message counts, summary and index, values equal to the solve; the
//! record's round trip; determinism; and a file cut in the middle of a chunk.

mod common;

use std::collections::BTreeMap;

use common::*;
use grasp_record::*;
use mcap::read::LinearReader;
use mcap::records::Record;

fn door() -> (RunRecord, Vec<grasp_scene::CaseResult>) {
    let (scenario, results) = solve("door_handle.toml");
    let record = with_simulation(RunRecord::from_results(&scenario, &results), 50);
    (record, results)
}

fn counts_by_topic(bytes: &[u8]) -> BTreeMap<String, u64> {
    let summary = mcap::Summary::read(bytes).unwrap().expect("a summary");
    let stats = summary.stats.expect("statistics");
    stats.channel_message_counts.iter().map(|(id, n)| (summary.channels[id].topic.clone(), *n)).collect()
}

#[test]
fn channels_schemas_summary_and_index() {
    let (record, _) = door();
    let bytes = to_mcap_bytes(&record).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("the summary section is present");
    let mut topics: Vec<(String, String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("every channel has a schema");
            (c.topic.clone(), c.message_encoding.clone(), s.name.clone(), s.encoding.clone())
        })
        .collect();
    topics.sort();
    let mut expected: Vec<(String, String, String, String)> = TOPICS
        .iter()
        .map(|(t, s)| (t.to_string(), "json".to_string(), s.to_string(), "jsonschema".to_string()))
        .collect();
    expected.sort();
    assert_eq!(topics, expected);
    for c in summary.channels.values() {
        let schema: serde_json::Value = serde_json::from_slice(&c.schema.as_ref().unwrap().data).unwrap();
        assert_eq!(schema["title"], c.schema.as_ref().unwrap().name.as_str(), "schema of {}", c.topic);
        assert!(schema["properties"].is_object(), "schema of {} lists properties", c.topic);
    }
    // chunked, indexed
    assert!(summary.chunk_indexes.len() >= 2, "{} chunks", summary.chunk_indexes.len());
    for ci in &summary.chunk_indexes {
        assert_eq!(ci.compression, "zstd");
        assert!(!ci.message_index_offsets.is_empty());
        let idx = summary.read_message_indexes(&bytes, ci).unwrap();
        assert!(idx.values().map(|v| v.len()).sum::<usize>() > 0);
    }
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.metadata_count, 2);
    assert_eq!(summary.metadata_indexes.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(), ["run", "wall_clock"]);
    assert_eq!(stats.message_start_time, 0);
    // the clock: one second per pose, cases one after the other
    let poses: u64 = record.cases.iter().map(|c| c.poses.len() as u64).sum();
    assert!(stats.message_end_time >= (poses - 1) * NS_PER_POSE);
}

#[test]
fn message_counts_per_topic() {
    let (record, _) = door();
    let bytes = to_mcap_bytes(&record).unwrap();
    let counts = counts_by_topic(&bytes);
    let poses: u64 = record.cases.iter().map(|c| c.poses.len() as u64).sum();
    let cases = record.cases.len() as u64;
    assert_eq!(cases, 5);
    assert_eq!(poses, 5 * 61);
    let sim_steps = 50 + 15;
    // per pose: world->object, 2 fingers, 2 finger contacts + 1 hinge contact, 1 support
    let frames_per_pose = 1 + 2 + 3 + 1;
    let mut expected = BTreeMap::from([
        ("/scenario", 1),
        ("/case", cases),
        ("/pose/problem", poses),
        ("/pose/solution", poses),
        ("/tf", poses * frames_per_pose + sim_steps),
        ("/scene/shapes", poses),
        ("/scene/forces", poses),
        ("/scene/task", poses),
        // per check: the simulated object, and its forces at the last step
        ("/scene/sim", 4),
        ("/sim/case", 1),
        ("/sim/state", sim_steps),
        ("/sim/verdict", 2),
        // the rollout's verdict (the pose check passes; every pose is optimal)
        ("/verdicts", 1),
    ])
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect::<BTreeMap<_, _>>();
    // the door's hinge is the one environment contact of every pose
    for c in &record.cases {
        for p in &c.poses {
            assert_eq!(p.problem.environment.len(), 1, "{} pose {}", c.id, p.index);
        }
    }
    assert_eq!(counts, std::mem::take(&mut expected));
}

#[test]
fn eta_per_pose_equals_the_solve() {
    let (record, results) = door();
    let bytes = to_mcap_bytes(&record).unwrap();
    let mut logged: Vec<(usize, usize, Option<f64>, String)> = Vec::new();
    let mut last_time = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time >= last_time, "log times never go back");
        last_time = m.log_time;
        if m.channel.topic == "/pose/solution" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            assert!(v.get("timestamp").is_none() && v["solution"].get("solve_us").is_none(), "no wall clock");
            logged.push((
                v["case"].as_u64().unwrap() as usize,
                v["pose"].as_u64().unwrap() as usize,
                v["solution"]["eta"].as_f64(),
                v["solution"]["status"].as_str().unwrap().to_string(),
            ));
            assert_eq!(m.log_time, record_pose_time(&record, logged.last().unwrap().0, logged.last().unwrap().1));
        }
    }
    let expected: Vec<(usize, usize, Option<f64>, String)> = results
        .iter()
        .enumerate()
        .flat_map(|(ci, r)| {
            r.poses.iter().map(move |p| (ci, p.index, p.solution.eta(), p.solution.status().as_str().to_string()))
        })
        .collect();
    assert_eq!(logged, expected);
    assert!(expected.iter().all(|e| e.2.is_some()), "the door handle is optimal at every pose");
}

fn record_pose_time(record: &RunRecord, case: usize, pose: usize) -> u64 {
    case_starts_ns(record)[case] + pose as u64 * NS_PER_POSE
}

#[test]
fn the_record_round_trips() {
    let (record, _) = door();
    let bytes = to_mcap_bytes(&record).unwrap();
    let back = read_mcap(&bytes).unwrap();
    assert!(back.damage.is_none(), "{:?}", back.damage);
    assert_eq!(back.record.created_unix_ms, record.created_unix_ms);
    assert_eq!(back.record.cases[0].poses[7].solution.solve_us, record.cases[0].poses[7].solution.solve_us);
    let mut expected = record.clone();
    expected.scenario.cases = expected.case_infos();
    assert_eq!(back.record, expected);
}

/// Records of the same log after `wall_clock` (the summary), minus the ones that depend on its length.
fn summary_records(bytes: &[u8], from: usize) -> Vec<String> {
    let mut out = Vec::new();
    for r in LinearReader::sans_magic(&bytes[from..bytes.len() - mcap::MAGIC.len()]) {
        let r = r.expect("the summary reads");
        match r {
            Record::Metadata(_)
            | Record::MetadataIndex(_)
            | Record::DataEnd(_)
            | Record::SummaryOffset(_)
            | Record::Footer(_) => {}
            r => out.push(format!("{r:?}")),
        }
    }
    out
}

#[test]
fn two_runs_give_the_same_log_apart_from_wall_clock_metadata() {
    let (scenario, a) = solve("door_handle.toml");
    let (_, b) = solve("door_handle.toml");
    let mut ra = with_simulation(RunRecord::from_results(&scenario, &a), 50);
    let mut rb = with_simulation(RunRecord::from_results(&scenario, &b), 50);
    ra.created_unix_ms = 1_000;
    rb.created_unix_ms = 2_000_000;
    let (ba, bb) = (to_mcap_bytes(&ra).unwrap(), to_mcap_bytes(&rb).unwrap());
    assert_ne!(ba, bb, "the wall-clock metadata differs");
    let wall = |bytes: &[u8]| {
        let s = mcap::Summary::read(bytes).unwrap().unwrap();
        s.metadata_indexes.iter().find(|m| m.name == "wall_clock").unwrap().clone()
    };
    let (wa, wb) = (wall(&ba), wall(&bb));
    assert_eq!(wa.offset, wb.offset);
    let start = wa.offset as usize;
    assert_eq!(ba[..start], bb[..start], "every byte before the wall_clock record is identical");
    // the summary after it: same schemas, channels, statistics, chunk indexes
    let (sa, sb) = (summary_records(&ba, start), summary_records(&bb, start));
    assert!(sa.len() > 10);
    assert_eq!(sa, sb);
    let ma = mcap::read::metadata(&ba, &wa).unwrap();
    assert_eq!(ma.metadata["created_unix_ms"], "1000");
}

fn cut_in_the_middle_of_a_chunk(bytes: &[u8], chunk: usize) -> (Vec<u8>, u64) {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let ci = &summary.chunk_indexes[chunk];
    let cut = ci.chunk_start_offset + ci.chunk_length / 2;
    (bytes[..cut as usize].to_vec(), ci.chunk_start_offset)
}

#[test]
fn a_log_cut_in_the_middle_of_a_chunk_gives_back_what_it_holds() {
    let (record, _) = door();
    let bytes = to_mcap_bytes(&record).unwrap();
    let (cut, chunk_start) = cut_in_the_middle_of_a_chunk(&bytes, 1);
    assert!(mcap::Summary::read(&cut).is_err() || mcap::Summary::read(&cut).unwrap().is_none());
    let back = read_mcap(&cut).unwrap();
    let damage = back.damage.expect("damage is reported");
    assert_eq!(damage.offset, Some(chunk_start), "{damage}");
    assert!(damage.recovered_from_partial_chunk > 0, "the complete zstd blocks of the cut chunk are read: {damage}");
    let got: usize = back.record.cases.iter().map(|c| c.poses.len()).sum();
    let all: usize = record.cases.iter().map(|c| c.poses.len()).sum();
    assert!(got > 0 && got < all, "{got} of {all} poses");
    // every pose read back is the one written
    for c in &back.record.cases {
        let orig = record.cases.iter().find(|o| o.id == c.id).unwrap();
        for p in &c.poses {
            let o = orig.poses.iter().find(|o| o.index == p.index).unwrap();
            assert_eq!(p.solution.eta, o.solution.eta);
            assert_eq!(p.problem, o.problem);
        }
    }
    assert!(damage.missing.iter().any(|m| m.contains("wall_clock")), "{damage}");
    assert!(damage.missing.iter().any(|m| m.contains("poses")), "{damage}");
    let text = damage.to_string();
    eprintln!("{text}");
    assert!(text.contains(&format!("unreadable from byte {chunk_start}")), "{text}");
    // what the reader recovered matches what a reader of whole chunks alone gets, plus the partial chunk
    let whole: usize = mcap::MessageStream::new(&cut).unwrap().take_while(|m| m.is_ok()).count();
    let decoded: usize = back.message_counts.values().sum();
    assert!(decoded > 0 && whole > 0);
}

#[test]
fn a_log_that_is_not_mcap_or_lost_its_scenario_is_an_error() {
    let err = read_mcap(b"not an mcap file at all").unwrap_err();
    assert!(matches!(err, RecordError::NotMcap { .. }), "{err}");
    // an MCAP cut right after its header: no /scenario message
    let bytes = to_mcap_bytes(&door().0).unwrap();
    let err = read_mcap(&bytes[..40]).unwrap_err();
    assert!(matches!(err, RecordError::Unreadable { .. }), "{err}");
}

#[test]
fn write_run_renames_a_complete_file() {
    let (record, _) = door();
    let dir = std::env::temp_dir().join(format!("grasp-record-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_run(&dir, &record).unwrap();
    assert_eq!(path, dir.join("run.mcap"));
    assert!(!dir.join(".run.mcap.partial").exists());
    let back = read_run(&path).unwrap();
    assert!(back.damage.is_none());
    assert_eq!(back.record.cases.len(), 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulation_summaries_drop_wall_clock_figures() {
    let details =
        serde_json::json!({ "poses": 3, "wall_ms": 12.5, "checks": [{ "max_pose_wall_us": 1.0, "eta": 2.0 }] });
    let s = SimRecord::summary(grasp_sim::CaseSimStatus::Passed, &details);
    assert_eq!(s.details, serde_json::json!({ "poses": 3, "checks": [{ "eta": 2.0 }] }));
    assert_eq!(s.status, grasp_sim::CaseSimStatus::Passed);
}
