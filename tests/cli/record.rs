//! End-to-end tests of the recorders through `harness run`: `run.mcap` and
//! `run.rrd` next to `results.json`, the MCAP read back with the `mcap` crate
//! and its values equal to `results.json`, two runs giving the same MCAP
//! content apart from wall-clock metadata, `--no-log` writing neither, and a
//! replay of the recorded log.

use super::common::root;
use std::path::{Path, PathBuf};
use std::process::Command;

fn run(out: &Path, extra: &[&str]) {
    let _ = std::fs::remove_dir_all(out);
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "--no-sim", "--out", out.to_str().unwrap()])
        .args(extra)
        .arg("scenarios/door_handle.toml")
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("harness-record-{name}-{}", std::process::id()))
}

/// `harness replay MCAP --rrd RRD` exits 0 and writes a recording.
fn assert_replays(mcap: &Path, rrd: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness")).arg("replay").arg(mcap).arg("--rrd").arg(rrd).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::metadata(rrd).unwrap().len() > 1000);
}

/// Every message of a log as (topic, log time, data), wall-clock metadata excluded.
fn messages(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.to_vec())
        })
        .collect()
}

#[test]
fn run_writes_mcap_and_rrd_whose_values_equal_results_json() {
    let out = tmp("values");
    run(&out, &[]);
    let dir = out.join("door_handle");
    assert!(dir.join("run.mcap").exists() && dir.join("run.rrd").exists());
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["recording"]["status"], "written");

    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty(), "chunk index present");
    let stats = summary.stats.expect("statistics present");
    let msgs = messages(&bytes);
    assert_eq!(stats.message_count as usize, msgs.len());
    let solutions: Vec<serde_json::Value> = msgs
        .iter()
        .filter(|(t, _, _)| t == "/pose/solution")
        .map(|(_, _, d)| serde_json::from_slice(d).unwrap())
        .collect();
    let poses: usize = results["cases"].as_array().unwrap().iter().map(|c| c["poses"].as_array().unwrap().len()).sum();
    assert_eq!(solutions.len(), poses, "one /pose/solution per pose");
    // The eta of every pose equals results.json.
    let read = grasp_record::read_run(&dir.join("run.mcap")).unwrap();
    assert!(read.damage.is_none());
    for (case, rc) in results["cases"].as_array().unwrap().iter().zip(&read.record.cases) {
        assert_eq!(case["id"], rc.id.as_str());
        for (p, rp) in case["poses"].as_array().unwrap().iter().zip(&rc.poses) {
            assert_eq!(p["eta"].as_f64(), rp.solution.eta, "{} pose {}", rc.id, rp.index);
            assert_eq!(p["status"], rp.solution.status.as_str());
        }
    }
}

#[test]
fn two_runs_give_the_same_mcap_content() {
    let (a, b) = (tmp("det-a"), tmp("det-b"));
    run(&a, &[]);
    run(&b, &[]);
    let ma = messages(&std::fs::read(a.join("door_handle/run.mcap")).unwrap());
    let mb = messages(&std::fs::read(b.join("door_handle/run.mcap")).unwrap());
    assert!(!ma.is_empty());
    assert_eq!(ma, mb, "same topics, log times and payloads");
}

#[test]
fn no_log_writes_no_recording() {
    let out = tmp("nolog");
    run(&out, &["--no-log"]);
    let dir = out.join("door_handle");
    assert!(dir.join("results.json").exists());
    assert!(!dir.join("run.mcap").exists() && !dir.join("run.rrd").exists());
}

#[test]
fn a_recorded_run_replays() {
    let out = tmp("replay");
    run(&out, &[]);
    assert_replays(&out.join("door_handle/run.mcap"), &out.join("replayed.rrd"));
}

#[test]
fn a_simulated_run_records_the_sim_state_and_replays() {
    let out = tmp("sim-state");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "--out", out.to_str().unwrap(), "scenarios/door_handle.toml"])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("door_handle");
    let results = std::fs::read_to_string(dir.join("results.json")).unwrap();
    assert!(!results.contains("\"trajectory\""), "trajectories stay out of results.json");

    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let states: Vec<serde_json::Value> = messages(&bytes)
        .iter()
        .filter(|(t, _, _)| t == "/sim/state")
        .map(|(_, _, d)| serde_json::from_slice(d).unwrap())
        .collect();
    assert!(!states.is_empty(), "/sim/state has messages");
    let mut last: std::collections::BTreeMap<(u64, u64), f64> = Default::default();
    for m in &states {
        let key = (m["case"].as_u64().unwrap(), m["check"].as_u64().unwrap());
        let t = m["state"]["t_s"].as_f64().unwrap();
        if let Some(prev) = last.insert(key, t) {
            assert!(t > prev, "t_s increases within a check: {prev} then {t} in {key:?}");
        } else {
            assert_eq!(t, 0.0, "a check starts at t = 0");
        }
    }
    // The first sample of a pose check is the pose's world_from_body.
    let read = grasp_record::read_run(&dir.join("run.mcap")).unwrap();
    assert!(read.damage.is_none());
    let (mut pose_checks, mut rollouts) = (0, 0);
    for case in &read.record.cases {
        let sim = case.simulation.as_ref().expect("simulated");
        rollouts += sim.checks.iter().filter(|k| k.pose.is_none() && k.steps.len() >= 2).count();
        for check in &sim.checks {
            assert!(check.verdict.is_some());
            let Some(k) = check.pose else { continue };
            let pose = case.poses.iter().find(|p| p.index == k).unwrap();
            let (a, b) = (&check.steps[0].world_from_body, &pose.world_from_body);
            for (x, y) in
                a.translation_m.iter().zip(&b.translation_m).chain(a.rotation_xyzw.iter().zip(&b.rotation_xyzw))
            {
                assert!((x - y).abs() < 1e-12, "{} pose {k}: {a:?} vs {b:?}", case.id);
            }
            assert!(check.steps.len() >= 2);
            pose_checks += 1;
        }
    }
    assert!(pose_checks > 0);
    assert_eq!(rollouts, 1, "the x_c = 0 rollout's states");

    assert_replays(&dir.join("run.mcap"), &out.join("replayed.rrd"));
}

/// A timed motion's recording carries each pose's `t`, `s'`, `s''` and
/// inertial wrench (`/pose/problem`, read back), equal to `results.json`.
#[test]
fn a_timed_run_records_each_pose_s_timing_and_inertial_wrench() {
    let out = tmp("timed");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "--no-sim", "--no-plots", "--out", out.to_str().unwrap(), "scenarios/door_handle_timed.toml"])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("door_handle_timed");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    let read = grasp_record::read_run(&dir.join("run.mcap")).unwrap();
    let mut accelerating = 0;
    for (case, rc) in results["cases"].as_array().unwrap().iter().zip(&read.record.cases) {
        for (p, rp) in case["poses"].as_array().unwrap().iter().zip(&rc.poses) {
            let t = rp.problem.timing.as_ref().expect("a timed pose records its timing");
            let want = &p["timing"];
            assert_eq!(want["t_s"].as_f64(), Some(t.t_s));
            assert_eq!(want["s_dot"].as_f64(), Some(t.s_dot));
            assert_eq!(want["s_ddot"].as_f64(), Some(t.s_ddot));
            let inertial: Vec<f64> =
                want["inertial_body"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            assert_eq!(inertial, t.inertial_wrench.to_vec(), "{} pose {}", rc.id, rp.index);
            accelerating += usize::from(t.s_ddot > 0.0 && t.inertial_wrench[5].abs() > 0.0);
        }
    }
    // 10 accelerating poses per case, five cases
    assert_eq!(accelerating, 50);
}
