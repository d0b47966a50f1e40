//! End-to-end tests of `harness gws` on the paper's cuboid at alpha = 50 deg,
//! x_E = 0.4 L: every boundary point verified (0.1% outward is outside, 0.1%
//! inward inside), the task wrenches of the pivot and slide scenarios on the
//! computed boundary, a closed surface and a closed slice polygon.

use super::common::root;
use std::path::PathBuf;
use std::process::Command;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-gws-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn harness(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_harness")).args(args).current_dir(root()).output().unwrap()
}

/// eta at pose 50 of a case, through `harness run`.
fn run_eta(scenario: &str, case: &str) -> f64 {
    let out = out_dir(&format!("run-{}", scenario.replace('/', "_")));
    let o = harness(&["run", "--no-sim", "--no-log", "--out", out.to_str().unwrap(), scenario]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let name = std::path::Path::new(scenario).file_stem().unwrap().to_str().unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap();
    let c = v["cases"].as_array().unwrap().iter().find(|c| c["id"] == case).unwrap();
    c["poses"][50]["eta"].as_f64().unwrap()
}

fn gws(scenario: &str, case: &str, extra: &[&str], name: &str) -> serde_json::Value {
    let out = out_dir(name);
    let mut args = vec!["gws", scenario, "--case", case, "--pose", "50", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = harness(&args);
    super::common::assert_code(&o, 0);
    let dir = std::fs::read_dir(out.join(std::path::Path::new(scenario).file_stem().unwrap()).join("gws"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    for f in ["boundary.csv", "boundary.obj", "boundary.svg", "boundary.png", "gws.json", "gws.mcap", "gws.rrd"] {
        assert!(dir.join(f).exists(), "{f} written");
    }
    // The recorded surface is the computed one.
    let bytes = std::fs::read(dir.join("gws.mcap")).unwrap();
    let msgs: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
    let topics: Vec<&str> = msgs.iter().map(|m| m.channel.topic.as_str()).collect();
    assert_eq!(topics, ["/gws/surface", "/gws/boundary"]);
    assert_eq!(msgs[0].channel.schema.as_ref().unwrap().name, "foxglove.SceneUpdate");
    let recorded: serde_json::Value = serde_json::from_slice(&msgs[1].data).unwrap();
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("gws.json")).unwrap()).unwrap();
    assert_eq!(recorded["points"].as_array().unwrap().len() as u64, v["points"].as_u64().unwrap());
    let obj = std::fs::read_to_string(dir.join("boundary.obj")).unwrap();
    let n = v["points"].as_u64().unwrap() as usize;
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), n);
    let mut v = v;
    v["obj"] = serde_json::Value::String(obj);
    v
}

#[test]
fn every_boundary_point_is_verified_and_the_task_wrenches_are_on_it() {
    for (scenario, case, tasks) in [
        ("scenarios/cuboid_pivot.toml", "x_E=0.12/lift", ["lift", "lower"]),
        ("scenarios/cuboid_slide.toml", "x_E=0.12/+X", ["+X", "-X"]),
    ] {
        let v = gws(scenario, case, &["--directions", "300"], &format!("3d-{}", tasks[0]));
        assert_eq!(v["method"], "ray_shooting");
        let n = v["points"].as_u64().unwrap();
        assert_eq!(v["verified"]["inside_at_0.999"].as_u64(), Some(n));
        assert_eq!(v["verified"]["outside_at_1.001"].as_u64(), Some(n));
        for t in tasks {
            let on = v["tasks"].as_array().unwrap().iter().find(|x| x["task"] == t).expect("task on the boundary");
            let case_id = format!("x_E=0.12/{t}");
            let eta = run_eta(scenario, &case_id);
            let got = on["eta"].as_f64().unwrap();
            assert!((got - eta).abs() <= 1e-6 * eta.abs().max(1.0), "{t}: boundary {got} vs eta {eta}");
        }
        // A closed surface: every edge of the triangulation is shared by exactly two faces.
        let faces: Vec<[usize; 3]> = serde_json::from_value(v["faces"].clone()).unwrap();
        assert!(faces.len() >= 2 * n as usize - 4 - 2, "{} faces for {n} points", faces.len());
        let mut edges = std::collections::HashMap::new();
        for f in &faces {
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&c| c == 2), "closed surface");
    }
}

#[test]
fn the_slice_is_a_closed_polygon_through_the_slide_tasks() {
    let v = gws("scenarios/cuboid_slide.toml", "x_E=0.12/-X", &["--slice", "ty=0", "--directions", "200"], "slice");
    assert_eq!(v["axes"], serde_json::json!(["fx", "fz"]));
    let n = v["points"].as_u64().unwrap();
    assert_eq!(v["verified"]["outside_at_1.001"].as_u64(), Some(n));
    let obj = v["obj"].as_str().unwrap();
    let line = obj.lines().find(|l| l.starts_with("l ")).expect("a polyline");
    let idx: Vec<&str> = line.split_whitespace().skip(1).collect();
    assert_eq!(idx.first(), idx.last(), "closed");
    assert_eq!(idx.len() as u64, n + 1);
    let plus = v["tasks"].as_array().unwrap().iter().find(|x| x["task"] == "+X").unwrap()["eta"].as_f64().unwrap();
    let minus = v["tasks"].as_array().unwrap().iter().find(|x| x["task"] == "-X").unwrap()["eta"].as_f64().unwrap();
    assert!(minus > plus, "-X {minus} exceeds +X {plus}");
}

#[test]
fn bad_gws_arguments_exit_2() {
    for args in [
        vec!["gws", "scenarios/cuboid_slide.toml", "--case", "nope", "--pose", "0"],
        vec!["gws", "scenarios/cuboid_slide.toml", "--case", "x_E=0.12/+X", "--pose", "999"],
        vec!["gws", "scenarios/cuboid_slide.toml", "--case", "x_E=0.12/+X", "--pose", "0", "--axes", "fx,qq"],
        vec!["gws", "scenarios/cuboid_slide.toml", "--case", "x_E=0.12/+X", "--pose", "0", "--slice", "tz=0"],
    ] {
        let o = harness(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

/// Issue 31: every task's `eta` in `gws.json` is the metric's at the pose,
/// what `harness run` reports, whatever the boundary's value along it: the
/// screwdriver's task screw has a pitch, so the ray along its unit wrench is
/// longer than `eta` (49.68588 against 49.68526 at pose 10), and the old
/// `eta` was that ray length. On a set unbounded along the default axes (the
/// screwdriver's screw joint carries fx, fy, tx and ty), axes along which it
/// is bounded are chosen and the choice is said; a hinge that leaves one
/// bounded axis (the door knob) is an error naming it, exit 2, nothing written.
#[test]
fn task_eta_is_the_metrics_and_unbounded_default_axes_are_replaced_or_explained() {
    let out = out_dir("screw");
    let run = harness(&[
        "run",
        "--no-sim",
        "--no-log",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
        "scenarios/screwdriver.toml",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("screwdriver/results.json")).unwrap()).unwrap();
    let case = &results["cases"][0];
    let id = case["id"].as_str().unwrap();
    // one pose of a scenario, into `out`, with more arguments
    let at = |scenario: &str, case: &str, pose: &str, more: &[&str], out: &std::path::Path| {
        let mut args = vec!["gws", scenario, "--case", case, "--pose", pose, "--out", out.to_str().unwrap()];
        args.extend_from_slice(more);
        harness(&args)
    };
    let o = at("scenarios/screwdriver.toml", id, "10", &["--directions", "200", "--no-log"], &out);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("axes: the set is unbounded along fx (by \"screw\")") && stdout.contains("using fz, tz"),
        "{stdout}"
    );
    let dir = out.join("screwdriver/gws").join(format!("{}_pose10_fz-tz", id.replace(['/', '='], "_")));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("gws.json")).unwrap()).unwrap();
    assert_eq!(v["axes"], serde_json::json!(["fz", "tz"]));
    let task = case["task"].as_str().unwrap();
    let on =
        v["tasks"].as_array().unwrap().iter().find(|t| t["task"] == task).expect("the case's task on the boundary");
    let eta = case["poses"][10]["eta"].as_f64().unwrap();
    assert!((on["eta"].as_f64().unwrap() - eta).abs() <= 1e-9 * eta.abs(), "{on} vs run's {eta}");
    assert_eq!(on["eta_status"], "optimal");
    assert!(
        on["boundary_value"].as_f64().unwrap() > eta * (1.0 + 1e-6),
        "{on}: the ray along the unit wrench reaches further"
    );

    let knob = out_dir("knob");
    let o = at("scenarios/door_knob.toml", "mu=0.3/turn", "0", &[], &knob);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("unbounded along fx (by \"spindle\")") && err.contains("bounded along tx only"), "{err}");
    assert!(
        !knob.join("door_knob/gws").exists() || std::fs::read_dir(knob.join("door_knob/gws")).unwrap().next().is_none()
    );
    // given axes along which it is unbounded: the bounded ones named
    let o = at("scenarios/screwdriver.toml", id, "10", &["--axes", "fx,fy"], &knob);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("give --axes among fz, tz"), "{err}");
}
