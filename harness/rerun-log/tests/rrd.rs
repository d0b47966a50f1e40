//! The `.rrd` read back with the SDK's own decoder (`re_log_encoding`, as
//! re-exported by `rerun`): the expected entity paths are there, and a
//! recording replayed from the MCAP log carries the same poses and `eta`
//! values as the live one.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use grasp_metric::MetricSettings;
use grasp_record::*;
use grasp_scene::{evaluate_cases, Scenario};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

fn record() -> RunRecord {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/door_handle.toml");
    let scenario = Scenario::load(&path).unwrap();
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
    let mut r = RunRecord::from_results(&scenario, &results);
    let step = |t_s: f64| SimStepRecord {
        t_s,
        world_from_body: TransformRecord::IDENTITY,
        twist_world: [0.0; 6],
        applied: vec![AppliedForceRecord {
            name: "c1".into(),
            point_world_m: [0.05, 0.02, 0.0],
            force_world_n: [0.0, -20.0, 0.0],
            moment_world_nm: [0.0; 3],
        }],
        environment_contacts: Vec::new(),
    };
    let check = |pose: Option<usize>, kind: &str, expected: Option<&str>, as_expected: bool| SimCheckRecord {
        pose,
        steps: (0..=10).map(|i| step(0.001 * i as f64)).collect(),
        verdict: Some(VerdictRecord {
            kind: grasp_record::VerdictKind::from_name(kind).expect("a verdict kind"),
            expected: expected.map(|e| grasp_record::VerdictKind::from_name(e).expect("a verdict kind")),
            as_expected,
            reason: "synthetic".into(),
            details: serde_json::json!({}),
        }),
    };
    // the documented disagreement: a contact the metric does not have, which the motion drives into
    let mut documented = check(Some(3), "model_disagrees", Some("model_disagrees"), true);
    if let Some(v) = &mut documented.verdict {
        v.details = serde_json::json!({
            "unmodelled_blocking_world_m": [[0.2, 0.0, 0.0], [0.2, 0.02, 0.0]],
            "environment": [{"name": "unmodelled", "mode": "unmodelled", "sim_force_world_n": [0.0, 0.3, 0.4]}]
        });
    }
    r.cases[0].simulation = Some(SimRecord {
        status: grasp_record::CaseSimStatus::Passed,
        details: serde_json::json!({}),
        checks: vec![
            check(Some(2), "pass", None, true),
            documented,
            check(Some(4), "fail", None, false),
            check(None, "pass", None, true),
        ],
    });
    r
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grasp-rerun-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `eta` per entity: `(pose, eta)`.
type EtaSeries = BTreeMap<String, Vec<(i64, f64)>>;

/// Entity paths, and `eta/<case>` scalars per `pose`, of a recording.
fn decode(path: &Path) -> (BTreeSet<String>, EtaSeries) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut paths = BTreeSet::new();
    let mut eta = EtaSeries::new();
    let scalars = rerun::Scalars::descriptor_scalars().component;
    for msg in DecoderApp::decode_eager(file).unwrap() {
        let msg = msg.unwrap();
        let LogMsg::ArrowMsg(store, arrow) = msg else { continue };
        if store.kind() != rerun::StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let entity = chunk.entity_path().to_string();
        paths.insert(entity.clone());
        // the curves (a case's simulation marks are `eta/<case>/sim`)
        if entity.starts_with("/eta/") && entity != "/eta/zero" && !entity.ends_with("/sim") {
            let times: Vec<i64> =
                chunk.iter_component_indices("pose".into(), scalars).map(|(t, _)| t.as_i64()).collect();
            let values: Vec<f64> =
                chunk.iter_component::<rerun::components::Scalar>(scalars).map(|s| s[0].0 .0).collect();
            assert_eq!(times.len(), values.len());
            eta.entry(entity).or_default().extend(times.into_iter().zip(values));
        }
    }
    for v in eta.values_mut() {
        v.sort_by_key(|a| a.0);
    }
    (paths, eta)
}

/// Every chunk of a recording, with its store kind and recording id.
fn chunks(path: &Path) -> Vec<(rerun::StoreKind, String, Chunk)> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut out = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() else { continue };
        out.push((store.kind(), store.recording_id().to_string(), Chunk::from_arrow_msg(&arrow).unwrap()));
    }
    out
}

/// The text values of component `component` of the recording's entity `entity`.
fn texts(chunks: &[(rerun::StoreKind, String, Chunk)], entity: &str, component: &'static str) -> Vec<String> {
    chunks
        .iter()
        .filter(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path().to_string() == entity)
        .flat_map(|(_, _, c)| {
            c.iter_component::<rerun::components::Text>(component.into())
                .flat_map(|v| v.iter().map(|t| t.0.to_string()).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn the_recording_carries_its_name_and_properties_and_a_fresh_id() {
    let r = record();
    let (a, b) = (tmp("props-a.rrd"), tmp("props-b.rrd"));
    write_rrd_checked(&a, &r);
    write_rrd_checked(&b, &r);
    let ca = chunks(&a);
    let name = rerun::archetypes::RecordingInfo::descriptor_name().component;
    let names: Vec<String> = ca
        .iter()
        .filter(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path().to_string() == "/__properties")
        .flat_map(|(_, _, c)| {
            c.iter_component::<rerun::components::Name>(name)
                .flat_map(|v| v.iter().map(|t| t.0.to_string()).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(names, ["door_handle"], "the recording name is sent");
    assert_eq!(texts(&ca, "/__properties/scenario", "name"), ["door_handle"]);
    assert_eq!(texts(&ca, "/__properties/scenario", "file"), [r.scenario.file.as_str()]);
    assert_eq!(texts(&ca, "/__properties/scenario", "harness_version"), [env!("CARGO_PKG_VERSION")]);
    let id = |c: &[(rerun::StoreKind, String, Chunk)]| {
        let ids: BTreeSet<&String> =
            c.iter().filter(|(k, _, _)| *k == rerun::StoreKind::Recording).map(|(_, id, _)| id).collect();
        assert_eq!(ids.len(), 1, "one recording per file");
        ids.into_iter().next().unwrap().clone()
    };
    let (ia, ib) = (id(&ca), id(&chunks(&b)));
    assert!(ia.starts_with("door_handle-"), "{ia}");
    assert_ne!(ia, ib, "two writes are two recordings");
}

#[test]
fn the_recording_has_the_expected_entities() {
    let r = record();
    let path = tmp("live.rrd");
    write_rrd_checked(&path, &r);
    let (paths, eta) = decode(&path);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    assert_eq!(c0, "x_c_0_turn");
    for p in [
        "/world".to_string(),
        "/scenario".to_string(),
        format!("/world/{c0}/object"),
        format!("/world/{c0}/object/shape/0"),
        format!("/world/{c0}/object/fingers/c1"),
        format!("/world/{c0}/object/fingers/c1/shape/0"),
        format!("/world/{c0}/object/contacts/c1"),
        format!("/world/{c0}/object/contacts/c2"),
        format!("/world/{c0}/object/contacts/hinge"),
        format!("/world/{c0}/object/forces/fingers"),
        format!("/world/{c0}/object/forces/environment"),
        format!("/world/{c0}/object/contacts/c1/axes"),
        format!("/world/{c0}/object/fingers/c1/marker"),
        format!("/world/{c0}/object/task_screw/line"),
        format!("/world/{c0}/object/task_screw/curl"),
        format!("/world/{c0}/object/task_screw/curl/head"),
        format!("/world/{c0}/object/task_screw/direction"),
        format!("/world/{c0}/supports/hinge"),
        format!("/world/{c0}/supports/hinge/axis"),
        format!("/world/{c0}/sim/pose_2/object"),
        format!("/world/{c0}/sim/pose_2/applied"),
        format!("/eta/{c0}"),
        "/eta/zero".to_string(),
        "/verdicts".to_string(),
    ] {
        assert!(paths.contains(&p), "{p} missing from {paths:#?}");
    }
    assert_eq!(eta.len(), 5, "one eta series per case");
    let live = &eta[&format!("/eta/{c0}")];
    let expected: Vec<(i64, f64)> =
        r.cases[0].poses.iter().map(|p| (p.index as i64, p.solution.eta.unwrap())).collect();
    assert_eq!(live, &expected, "eta per pose as solved");
}

fn write_rrd_checked(path: &Path, r: &RunRecord) {
    let written = grasp_rerun::write_rrd(path, r).unwrap();
    assert_eq!(written, path);
    assert!(!path.with_file_name(format!(".{}.partial", path.file_name().unwrap().to_string_lossy())).exists());
}

#[test]
fn a_replay_of_the_mcap_log_carries_the_same_poses_and_eta() {
    let r = record();
    let live = tmp("roundtrip-live.rrd");
    write_rrd_checked(&live, &r);
    let replayed = read_mcap(&to_mcap_bytes(&r).unwrap()).unwrap();
    assert!(replayed.damage.is_none());
    let replay = tmp("roundtrip-replay.rrd");
    write_rrd_checked(&replay, &replayed.record);
    let (pl, el) = decode(&live);
    let (pr, er) = decode(&replay);
    assert_eq!(pl, pr, "same entities");
    assert_eq!(el, er, "same poses and eta values");
    assert_eq!(el.values().map(Vec::len).sum::<usize>(), 5 * 61);
}

#[test]
fn the_wrench_space_recording_is_clipped_scaled_lit_with_axes_origin_and_task_arrows() {
    // an unbounded direction: one ray runs to 8000 N, the rest within 15 N; ty within 1 N·m
    let mut points = vec![[15.0, 0.0, 0.0], [0.0, 12.0, 0.0], [0.0, 0.0, 1.0], [-10.0, -10.0, -0.8]];
    for i in 0..60 {
        let a = f64::from(i) * 0.1;
        points.push([14.0 * a.cos(), 11.0 * a.sin(), 0.9 * (0.5 * a).cos()]);
    }
    points.push([8000.0, 6000.0, 500.0]);
    let n = points.len() as u32;
    let triangles: Vec<[u32; 3]> = (0..n - 2).map(|i| [i, i + 1, i + 2]).collect();
    let s = grasp_record::GwsSurface {
        scenario: "cuboid".into(),
        case: "x_E=0.12/+X".into(),
        pose: 50,
        axes: vec!["fx".into(), "fz".into(), "ty".into()],
        method: "ray_shooting".into(),
        points,
        triangles,
        polygon: Vec::new(),
        tasks: vec![grasp_record::GwsTask {
            name: "+X".into(),
            point: [4.0, -4.7, 0.0],
            boundary_value: 6.2073,
            eta: Some(6.2073),
        }],
    };
    let dir = std::env::temp_dir().join(format!("grasp-rerun-gws-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = grasp_rerun::write_gws_rrd(&dir, &s).unwrap();
    let all = chunks(&path);
    let (paths, _) = decode(&path);
    for p in [
        "/description",
        "/gws/surface",
        "/gws/boundary",
        "/gws/tasks",
        "/gws/origin",
        "/gws/axes/fx",
        "/gws/axes/ty/ends",
    ] {
        assert!(paths.contains(p), "{p} in {paths:?}");
    }
    let get = |e: &str| {
        all.iter()
            .find(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path() == &e.into())
            .unwrap()
            .2
            .clone()
    };
    let mesh = get("/gws/surface");
    let verts: Vec<[f32; 3]> =
        mesh.iter_slices::<[f32; 3]>(rerun::Mesh3D::descriptor_vertex_positions().component).next().unwrap().to_vec();
    assert!(verts.iter().flatten().all(|x| x.abs() <= 1.0 + 1e-6), "clipped and scaled to [-1, 1]");
    let normals = mesh.iter_slices::<[f32; 3]>(rerun::Mesh3D::descriptor_vertex_normals().component).next();
    assert_eq!(normals.map(|v| v.len()), Some(verts.len()), "a normal per vertex");
    // the far ray is clamped to the frame, not 8000 N out
    let far = verts.last().unwrap();
    assert!((far[0] - 1.0).abs() < 1e-6, "{far:?}");
    let boundary = get("/gws/boundary");
    let r = boundary
        .iter_component::<rerun::components::Radius>(rerun::Points3D::descriptor_radii().component)
        .next()
        .unwrap()[0];
    assert!(r.0 .0 < 0.0, "points sized in screen points");
    let tasks = get("/gws/tasks");
    let label: Vec<String> = get("/gws/tasks/names")
        .iter_component::<rerun::components::Text>(rerun::Points3D::descriptor_labels().component)
        .flat_map(|v| v.iter().map(|t| t.as_str().to_string()).collect::<Vec<_>>())
        .collect();
    assert_eq!(label, ["task +X: eta = 6.21"]);
    let origin = tasks.iter_slices::<[f32; 3]>(rerun::Arrows3D::descriptor_origins().component).next().unwrap()[0];
    assert_eq!(origin, [0.0; 3], "from the origin");
    let ends: Vec<String> = get("/gws/axes/fx/ends")
        .iter_component::<rerun::components::Text>(rerun::Points3D::descriptor_labels().component)
        .flat_map(|v| v.iter().map(|t| t.as_str().to_string()).collect::<Vec<_>>())
        .collect();
    assert!(ends[0].starts_with("fx = ") && ends[0].ends_with(" N"), "{ends:?}");
    let (bp, activations) = blueprint_of(&path);
    assert_eq!(activations, [(true, true)]);
    let views: Vec<String> = bp
        .iter()
        .filter(|(e, _)| e.starts_with("/view/") && e.matches('/').count() == 2)
        .map(|(_, c)| {
            first_text::<rerun::blueprint::components::ViewClass>(c, "ViewBlueprint:class_identifier").unwrap()
        })
        .collect();
    assert_eq!(views.len(), 2, "the 3D view and the text: {views:?}");
    assert!(bp.keys().any(|k| k.ends_with("/EyeControls3D")), "a camera on the frame");
}

/// The `pose` and `sim_time` (ns) times of a chunk's rows (`None` where it has not the timeline).
fn times(c: &Chunk, timeline: &'static str) -> Option<Vec<i64>> {
    c.timelines().get(&timeline.into()).map(|t| t.times_raw().to_vec())
}

#[test]
fn a_pose_check_is_drawn_only_at_its_pose_and_the_checks_follow_each_other_on_sim_time() {
    let r = record();
    let path = tmp("checks.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    let clear = rerun::Clear::descriptor_is_recursive().component;
    let mut spans: BTreeMap<String, (i64, i64)> = BTreeMap::new();
    for k in [2, 3, 4] {
        let root = format!("/world/{c0}/sim/pose_{k}");
        let mine: Vec<&Chunk> = all
            .iter()
            .filter(|(kind, _, _)| *kind == rerun::StoreKind::Recording)
            .map(|(_, _, c)| c)
            .filter(|c| c.entity_path().to_string().starts_with(&root))
            .collect();
        assert!(mine.len() >= 3, "shape, object, applied and a clear under {root}");
        let mut cleared_at = Vec::new();
        for c in &mine {
            assert!(!c.is_static(), "{}: nothing of a check is static (it would show at every pose)", c.entity_path());
            let poses = times(c, "pose").expect("on the pose timeline");
            if c.components().contains_component(clear) {
                assert_eq!(c.entity_path().to_string(), root);
                cleared_at.extend(poses);
            } else {
                assert!(poses.iter().all(|&p| p == k), "{} drawn at {poses:?}, not only at pose {k}", c.entity_path());
                let t = times(c, "sim_time").expect("on sim_time");
                let e = spans.entry(root.clone()).or_insert((i64::MAX, i64::MIN));
                e.0 = e.0.min(*t.iter().min().unwrap());
                e.1 = e.1.max(*t.iter().max().unwrap());
            }
        }
        assert_eq!(cleared_at, [k + 1], "{root}: a recursive Clear at the next pose");
    }
    let spans: Vec<(i64, i64)> = spans.into_values().collect();
    for w in spans.windows(2) {
        assert!(w[0].1 < w[1].0, "checks overlap on sim_time: {spans:?}");
    }
}

#[test]
fn verdict_levels_follow_results_json() {
    let r = record();
    let path = tmp("verdicts.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let text = rerun::TextLog::descriptor_text().component;
    let level = rerun::TextLog::descriptor_level().component;
    let mut lines = Vec::new();
    for (_, _, c) in
        all.iter().filter(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path() == &"verdicts".into())
    {
        let t: Vec<String> = c.iter_component::<rerun::components::Text>(text).map(|v| v[0].0.to_string()).collect();
        let l: Vec<String> =
            c.iter_component::<rerun::components::TextLogLevel>(level).map(|v| v[0].0.to_string()).collect();
        lines.extend(t.into_iter().zip(l));
    }
    let find = |what: &str| lines.iter().filter(|(t, _)| t.contains(what)).cloned().collect::<Vec<_>>();
    assert!(find("pose_2").is_empty(), "a passing pose check is not listed: {lines:#?}");
    let documented = find("pose_3");
    assert_eq!(documented.len(), 1, "{lines:#?}");
    assert_eq!(documented[0].1, "WARN");
    assert!(documented[0].0.ends_with("pose_3: model_disagrees, documented]"), "{documented:?}");
    let unexpected = find("pose_4");
    assert_eq!(unexpected.len(), 1);
    assert_eq!(unexpected[0].1, "ERROR");
    assert!(unexpected[0].0.ends_with("pose_4: fail, not as expected: expected pass]"), "{unexpected:?}");
    let rollout = find("rollout");
    assert_eq!(rollout.len(), 1);
    assert_eq!(rollout[0].1, "INFO");
}

#[test]
fn the_eta_curves_have_fixed_distinct_colours_names_a_zero_line_and_the_motion_coordinate() {
    let r = record();
    let path = tmp("eta.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let colors = rerun::SeriesLines::descriptor_colors().component;
    let names = rerun::SeriesLines::descriptor_names().component;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let mut style: BTreeMap<String, (u32, String)> = BTreeMap::new();
    let mut s_deg: BTreeMap<String, Vec<i64>> = BTreeMap::new();
    // the door handle turns in 1 deg steps: the motion coordinate in whole degrees
    assert_eq!(grasp_rerun::MotionAxis::of(&r).timeline, "s_deg");
    for (_, _, c) in all.iter().filter(|(k, _, c)| {
        let e = c.entity_path().to_string();
        *k == rerun::StoreKind::Recording && e.starts_with("/eta/") && !e.ends_with("/sim")
    }) {
        let e = c.entity_path().to_string();
        if c.is_static() {
            let col = c.iter_component::<rerun::components::Color>(colors).map(|v| v[0].0 .0).next().unwrap();
            let name = c.iter_component::<rerun::components::Name>(names).map(|v| v[0].0.to_string()).next().unwrap();
            style.insert(e, (col, name));
        } else if c.components().contains_component(scalars) {
            s_deg.entry(e).or_default().extend(times(c, "s_deg").expect("eta on the motion coordinate"));
        }
    }
    assert_eq!(style.len(), 6, "five cases and the zero line: {style:?}");
    let distinct: BTreeSet<u32> = style.values().map(|v| v.0).collect();
    assert_eq!(distinct.len(), 6, "one colour each: {style:?}");
    for c in &r.cases {
        assert_eq!(style[&format!("/eta/{}", grasp_rerun::case_part(&c.id))].1, c.id, "named by the case id");
    }
    assert_eq!(style["/eta/zero"].1, "eta = 0");
    let c0 = &r.cases[0];
    let mut got = s_deg[&format!("/eta/{}", grasp_rerun::case_part(&c0.id))].clone();
    got.sort_unstable();
    let expected: Vec<i64> = c0.poses.iter().map(|p| p.s.to_degrees().round() as i64).collect();
    assert_eq!(got, expected, "door handle: s in degrees");
    assert_eq!(*got.last().unwrap(), 60);
    let mut zero = s_deg["/eta/zero"].clone();
    zero.sort_unstable();
    assert_eq!(zero, [0, 60], "the zero line spans the motion");
}

/// Each checked pose's verdict is a mark on its case's `eta` curve (`eta/<case>/sim`) at the
/// pose's `eta`, coloured as the verdict log's levels: a pass green, a documented non-pass
/// amber, one not as expected red; a finer unit where the poses need it.
#[test]
fn each_checked_pose_is_a_mark_on_the_eta_curve_coloured_by_its_verdict() {
    let r = record();
    let path = tmp("marks.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let c0 = &r.cases[0];
    let entity = format!("/eta/{}/sim", grasp_rerun::case_part(&c0.id));
    let colors = rerun::SeriesPoints::descriptor_colors().component;
    let names = rerun::SeriesPoints::descriptor_names().component;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let mut marks: BTreeMap<i64, (f64, u32)> = BTreeMap::new();
    let mut name = None;
    for (_, _, c) in
        all.iter().filter(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path().to_string() == entity)
    {
        if c.is_static() {
            name = c.iter_component::<rerun::components::Name>(names).map(|v| v[0].0.to_string()).next();
            continue;
        }
        let t = times(c, "pose").expect("on the pose timeline");
        let e: Vec<f64> = c.iter_component::<rerun::components::Scalar>(scalars).map(|v| v[0].0 .0).collect();
        let k: Vec<u32> = c.iter_component::<rerun::components::Color>(colors).map(|v| v[0].0 .0).collect();
        for ((t, e), k) in t.into_iter().zip(e).zip(k) {
            marks.insert(t, (e, k));
        }
    }
    assert_eq!(name.as_deref(), Some(format!("{} simulated", c0.id).as_str()));
    let rgba = |[r, g, b, a]: [u8; 4]| u32::from_be_bytes([r, g, b, a]);
    let expected = [(2, rgba([44, 160, 44, 255])), (3, rgba([255, 165, 0, 255])), (4, rgba([230, 25, 25, 255]))];
    assert_eq!(marks.keys().copied().collect::<Vec<_>>(), [2, 3, 4], "one mark per pose check: {marks:?}");
    for (k, color) in expected {
        let eta = c0.poses[k as usize].solution.eta.unwrap();
        assert_eq!(marks[&k], (eta, color), "pose {k}");
    }
    // half-degree steps: the coordinate in tenths of a degree, every pose on a whole number
    let mut fine = r.clone();
    for c in &mut fine.cases {
        for p in &mut c.poses {
            p.s *= 0.5;
        }
    }
    assert_eq!(grasp_rerun::MotionAxis::of(&fine).timeline, "s_ddeg");
    assert_eq!(grasp_rerun::MotionAxis::of(&fine).at(fine.cases[0].poses[1].s), 5);
}

/// The blueprint's chunks by entity path (`/view/<id>`, `/view/<id>/EyeControls3D`, ...), and
/// the activation commands of the file.
/// A blueprint's chunks by entity path, and the file's activation commands (make_active, make_default).
type BlueprintChunks = (BTreeMap<String, Vec<Chunk>>, Vec<(bool, bool)>);

fn blueprint_of(path: &Path) -> BlueprintChunks {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut by_entity: BTreeMap<String, Vec<Chunk>> = BTreeMap::new();
    let mut activations = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        match msg.unwrap() {
            LogMsg::ArrowMsg(store, arrow) if store.kind() == rerun::StoreKind::Blueprint => {
                let c = Chunk::from_arrow_msg(&arrow).unwrap();
                by_entity.entry(c.entity_path().to_string()).or_default().push(c);
            }
            LogMsg::BlueprintActivationCommand(cmd) => activations.push((cmd.make_active, cmd.make_default)),
            _ => {}
        }
    }
    (by_entity, activations)
}

fn first_text<C: rerun::Component + std::ops::Deref<Target = rerun::datatypes::Utf8>>(
    chunks: &[Chunk],
    component: &'static str,
) -> Option<String> {
    chunks.iter().find_map(|c| c.iter_component::<C>(component.into()).next().map(|v| v[0].as_str().to_string()))
}

#[test]
fn the_blueprint_has_a_model_and_a_check_view_per_case_the_eta_plot_the_verdicts_and_the_scenario() {
    use rerun::blueprint::components::{QueryExpression, ViewClass};
    let r = record();
    assert!(r.scenario.description.is_some());
    let path = tmp("blueprint.rrd");
    write_rrd_checked(&path, &r);
    let (bp, activations) = blueprint_of(&path);
    assert_eq!(activations, [(true, true)], "the blueprint is activated when the file is opened");
    let views: Vec<(String, String, String)> = bp
        .iter()
        .filter(|(e, _)| e.starts_with("/view/") && e.matches('/').count() == 2)
        .map(|(e, c)| {
            let class = first_text::<ViewClass>(c, "ViewBlueprint:class_identifier").unwrap();
            let name = first_text::<rerun::components::Name>(c, "ViewBlueprint:display_name").unwrap();
            (e.clone(), class, name)
        })
        .collect();
    let of = |k: &str| {
        let mut v: Vec<String> = views.iter().filter(|(_, c, _)| c == k).map(|(_, _, n)| n.clone()).collect();
        v.sort();
        v
    };
    let mut expected: Vec<String> = r
        .cases
        .iter()
        .flat_map(|c| [format!("{}: the model at the pose", c.id), format!("{}: the pose's simulation check", c.id)])
        .collect();
    expected.sort();
    assert_eq!(of("3D"), expected, "a model view and a check view per case");
    assert_eq!(of("TimeSeries"), ["eta (N·m) over s (deg)"], "the door handle's task is a pure moment, in 1 deg steps");
    assert_eq!(of("TextLog"), ["verdicts: non-passes and rollouts"]);
    assert_eq!(of("TextDocument"), ["scenario door_handle"]);
    for (e, class, name) in &views {
        let prop = |p: &str| bp.get(&format!("{e}/{p}")).cloned().unwrap_or_default();
        let queries: Vec<String> = prop("ViewContents")
            .iter()
            .flat_map(|c| {
                c.iter_component::<QueryExpression>("ViewContents:query".into())
                    .flat_map(|v| v.iter().map(|q| q.as_str().to_string()).collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            })
            .collect();
        match class.as_str() {
            "3D" => {
                let model = name.ends_with("the model at the pose");
                let want: &[&str] = if model {
                    &["+ $origin/**", "- $origin/sim/**"]
                } else {
                    &["+ $origin/sim/**", "+ $origin/supports/**"]
                };
                assert_eq!(queries, want, "{name}: the model without the check, the check on its own");
                let eye = prop("EyeControls3D");
                let pos = first_vec3(&eye, "EyeControls3D:position").expect("a camera position");
                let target = first_vec3(&eye, "EyeControls3D:look_target").expect("a camera target");
                let d = (0..3).map(|i| (pos[i] - target[i]).powi(2)).sum::<f32>().sqrt();
                assert!(d > 0.2 && d < 2.0, "{name}: the camera {d} m from the handle's sweep");
            }
            "TimeSeries" => {
                assert!(
                    !prop("TimeAxis").is_empty() && !prop("ScalarAxis").is_empty() && !prop("PlotLegend").is_empty()
                );
            }
            "TextLog" => assert!(!prop("TextLogColumns").is_empty(), "the entity column is hidden"),
            _ => {}
        }
    }
    let timelines: Vec<String> = bp["/time_panel"]
        .iter()
        .flat_map(|c| {
            c.iter_component::<rerun::blueprint::components::TimelineName>("TimePanelBlueprint:timeline".into())
                .map(|v| v[0].0.to_string())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(timelines, ["s_deg"], "the time panel on the motion coordinate");
    // the same run gives the same blueprint (ids from names)
    let again = tmp("blueprint-again.rrd");
    write_rrd_checked(&again, &r);
    let ids = |b: &BTreeMap<String, Vec<Chunk>>| b.keys().cloned().collect::<Vec<_>>();
    assert_eq!(ids(&bp), ids(&blueprint_of(&again).0));
}

fn first_vec3(chunks: &[Chunk], component: &'static str) -> Option<[f32; 3]> {
    chunks.iter().find_map(|c| c.iter_slices::<[f32; 3]>(component.into()).next().and_then(|v| v.first().copied()))
}

/// Per pose: the rows of an entity's component (`(pose, values)`), from every chunk of it.
fn per_pose<C: rerun::Component + Clone>(
    all: &[(rerun::StoreKind, String, Chunk)],
    entity: &str,
    component: rerun::ComponentIdentifier,
) -> BTreeMap<i64, Vec<C>> {
    let mut out = BTreeMap::new();
    for (_, _, c) in
        all.iter().filter(|(k, _, c)| *k == rerun::StoreKind::Recording && c.entity_path() == &entity.into())
    {
        let times: Vec<i64> = c.iter_component_indices("pose".into(), component).map(|(t, _)| t.as_i64()).collect();
        let values: Vec<Vec<C>> = c.iter_component::<C>(component).map(|v| v.to_vec()).collect();
        assert_eq!(times.len(), values.len(), "{entity}");
        out.extend(times.into_iter().zip(values));
    }
    out
}

fn v3(v: &rerun::components::Vector3D) -> [f64; 3] {
    v.0 .0.map(f64::from)
}

fn p3(p: &rerun::components::Position3D) -> [f64; 3] {
    p.0 .0.map(f64::from)
}

#[test]
fn force_arrows_are_scaled_to_the_object_drawn_outside_it_ending_at_their_contacts_and_labelled_in_newtons() {
    let r = record();
    let path = tmp("forces.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    // the door handle: x in [0, L], y in [-H/2, H/2], z in [-W/2, W/2]
    let (l, h) = (0.20, 0.04);
    for case in &r.cases {
        let e = format!("/world/{}/object/forces/fingers", grasp_rerun::case_part(&case.id));
        let vectors =
            per_pose::<rerun::components::Vector3D>(&all, &e, rerun::Arrows3D::descriptor_vectors().component);
        let origins =
            per_pose::<rerun::components::Position3D>(&all, &e, rerun::Arrows3D::descriptor_origins().component);
        let labels = per_pose::<rerun::components::Text>(
            &all,
            &format!("{e}/labels"),
            rerun::Points3D::descriptor_labels().component,
        );
        let label_at = per_pose::<rerun::components::Position3D>(
            &all,
            &format!("{e}/labels"),
            rerun::Points3D::descriptor_positions().component,
        );
        assert_eq!(vectors.len(), case.poses.len(), "{e}: every pose");
        let mut longest = 0.0f64;
        for pose in &case.poses {
            let k = pose.index as i64;
            let (v, o, t) = (&vectors[&k], &origins[&k], &labels[&k]);
            assert_eq!(v.len(), 2, "two fingers");
            for (i, w) in pose.solution.fingers.iter().enumerate() {
                let contact = pose.problem.fingers.iter().find(|c| c.name == w.name).unwrap();
                let (vi, oi) = (v3(&v[i]), p3(&o[i]));
                let at = contact.body_from_contact.translation_m;
                assert!((0..3).all(|j| (oi[j] + vi[j] - at[j]).abs() < 1e-5), "{e} pose {k}: ends at {}", w.name);
                let f = (w.wrench_body[0].powi(2) + w.wrench_body[1].powi(2) + w.wrench_body[2].powi(2)).sqrt();
                let len = (vi[0].powi(2) + vi[1].powi(2) + vi[2].powi(2)).sqrt();
                longest = longest.max(len);
                if f > 0.5 {
                    // the tail is outside the handle (the fingers push on its top and bottom faces)
                    assert!(
                        oi[1].abs() > h / 2.0 + 1e-3,
                        "{e} pose {k}: {} starts at {oi:?}, inside the object",
                        w.name
                    );
                }
                assert_eq!(t[i].as_str(), format!("{} {} N", w.name, grasp_record::drawing::fmt3(f)), "{e} pose {k}");
                // the label beyond the arrow's tail: outside the handle, farther from the contact
                let at = p3(&label_at[&k][i]);
                if f > 0.5 {
                    assert!(
                        at[1].abs() > h / 2.0 + 1e-3,
                        "{e} pose {k}: {}'s label at {at:?} is on the object",
                        w.name
                    );
                    let dist = |p: [f64; 3]| {
                        (0..3).map(|j| (p[j] - contact.body_from_contact.translation_m[j]).powi(2)).sum::<f64>().sqrt()
                    };
                    assert!(dist(at) > dist(oi), "{e} pose {k}: {}'s label beyond its tail", w.name);
                }
            }
            // the two labels apart (they used to sit together where the arrows meet at x_c = 0)
            let (a, b) = (p3(&label_at[&k][0]), p3(&label_at[&k][1]));
            let gap = (0..3).map(|j| (a[j] - b[j]).powi(2)).sum::<f64>().sqrt();
            assert!(gap >= grasp_record::drawing::LABEL_GAP_FRACTION * l - 1e-6, "{e} pose {k}: labels {gap} m apart");
        }
        assert!((longest - 0.5 * l).abs() < 1e-6, "{e}: the longest arrow is half the handle ({longest} m)");
    }
}

#[test]
fn a_pure_moment_is_a_curl_about_its_axis_through_q_and_no_line() {
    let r = record();
    let path = tmp("task.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    let root = format!("/world/{c0}/object/task_screw");
    let strips = rerun::LineStrips3D::descriptor_strips().component;
    let lines = per_pose::<rerun::components::LineStrip3D>(&all, &format!("{root}/line"), strips);
    let curls = per_pose::<rerun::components::LineStrip3D>(&all, &format!("{root}/curl"), strips);
    let origins = per_pose::<rerun::components::Position3D>(
        &all,
        &format!("{root}/direction"),
        rerun::Arrows3D::descriptor_origins().component,
    );
    let vectors = per_pose::<rerun::components::Vector3D>(
        &all,
        &format!("{root}/direction"),
        rerun::Arrows3D::descriptor_vectors().component,
    );
    let labels = per_pose::<rerun::components::Text>(
        &all,
        &format!("{root}/label"),
        rerun::Points3D::descriptor_labels().component,
    );
    for pose in &r.cases[0].poses {
        let k = pose.index as i64;
        let s = &pose.problem.task;
        assert!(s.pitch_m.is_none());
        assert!(lines[&k].is_empty(), "pose {k}: a pure moment has no line of action");
        let q = s.point_m;
        let o = p3(&origins[&k][0]);
        assert!((0..3).all(|i| (o[i] - q[i]).abs() < 1e-6), "pose {k}: the moment arrow at q = {q:?}, not {o:?}");
        let v = v3(&vectors[&k][0]);
        let n = (v[0].powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt();
        assert!((0..3).all(|i| (v[i] / n - s.direction[i]).abs() < 1e-5), "pose {k}: along l");
        // the curl: a circle about the axis through q, in the plane through q normal to l
        let curl = &curls[&k];
        assert_eq!(curl.len(), 1);
        let radii: Vec<f64> = curl[0]
            .0
            .iter()
            .map(|p| {
                let d: Vec<f64> = (0..3).map(|i| f64::from(p.0[i]) - q[i]).collect();
                let along = (0..3).map(|i| d[i] * s.direction[i]).sum::<f64>();
                assert!(along.abs() < 1e-5, "pose {k}: the curl lies in the plane through q normal to l");
                (d.iter().map(|x| x * x).sum::<f64>() - along * along).sqrt()
            })
            .collect();
        assert!(
            radii.iter().all(|r| (r - radii[0]).abs() < 1e-5 && *r > 0.2),
            "pose {k}: a circle about the hinge around the handle"
        );
        let eta = pose.solution.eta.unwrap();
        assert_eq!(labels[&k][0].as_str(), format!("turn: eta = {} N·m", grasp_record::drawing::fmt3(eta)));
    }
}

#[test]
fn a_force_task_is_its_line_of_action_through_q_with_an_arrow_along_l() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/drawer.toml");
    let scenario = Scenario::load(&path).unwrap();
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
    let r = RunRecord::from_results(&scenario, &results);
    let out = tmp("drawer.rrd");
    write_rrd_checked(&out, &r);
    let all = chunks(&out);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    let root = format!("/world/{c0}/object/task_screw");
    let lines = per_pose::<rerun::components::LineStrip3D>(
        &all,
        &format!("{root}/line"),
        rerun::LineStrips3D::descriptor_strips().component,
    );
    let curls = per_pose::<rerun::components::LineStrip3D>(
        &all,
        &format!("{root}/curl"),
        rerun::LineStrips3D::descriptor_strips().component,
    );
    let labels = per_pose::<rerun::components::Text>(
        &all,
        &format!("{root}/label"),
        rerun::Points3D::descriptor_labels().component,
    );
    for pose in &r.cases[0].poses {
        let k = pose.index as i64;
        let s = &pose.problem.task;
        assert_eq!(s.pitch_m, Some(0.0), "a pure force");
        let line = &lines[&k];
        assert_eq!(line.len(), 1, "pose {k}: the line of action");
        for p in &line[0].0 {
            // on the line through q along l
            let d: Vec<f64> = (0..3).map(|i| f64::from(p.0[i]) - s.point_m[i]).collect();
            let along = (0..3).map(|i| d[i] * s.direction[i]).sum::<f64>();
            let off = (d.iter().map(|x| x * x).sum::<f64>() - along * along).max(0.0).sqrt();
            assert!(off < 1e-5, "pose {k}: {p:?} off the line of action by {off}");
        }
        assert!(curls[&k].is_empty(), "pose {k}: no curl for a force");
        assert!(labels[&k][0].as_str().starts_with("pull: eta = ") && labels[&k][0].as_str().ends_with(" N"));
    }
}

#[test]
fn contact_frames_are_a_fifth_of_the_object_and_fingers_have_a_marker_in_screen_points() {
    let r = record();
    let path = tmp("frames.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    let axes = per_pose::<rerun::components::Vector3D>(
        &all,
        &format!("/world/{c0}/object/contacts/c1/axes"),
        rerun::Arrows3D::descriptor_vectors().component,
    );
    for (k, v) in &axes {
        assert_eq!(v.len(), 3, "pose {k}: t, o, n");
        for a in v {
            let n = v3(a).iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((n - 0.2 * 0.20).abs() < 1e-6, "pose {k}: {n} m");
        }
    }
    let marker = all
        .iter()
        .find(|(k, _, c)| {
            *k == rerun::StoreKind::Recording
                && c.entity_path() == &format!("/world/{c0}/object/fingers/c1/marker").into()
        })
        .map(|(_, _, c)| c)
        .expect("a marker per finger");
    let radius = marker
        .iter_component::<rerun::components::Radius>(rerun::Points3D::descriptor_radii().component)
        .next()
        .unwrap()[0];
    assert!(radius.0 .0 < 0.0, "negative: ui points, the same size at any zoom");
}

/// The door handle turned by the shipped URDF arm (`scenarios/door_handle_arm.toml`).
fn arm_record() -> RunRecord {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/door_handle_arm.toml");
    let scenario = Scenario::load(&path).unwrap();
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
    RunRecord::from_results(&scenario, &results)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn the_arm_is_drawn_at_every_pose_following_the_handle_from_the_joint_angles_of_the_results() {
    let r = arm_record();
    let path = tmp("arm.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    // the URDF's links: shoulder to elbow, elbow to wrist, wrist to the tip link
    let links_m = [0.35, 0.30, 0.10];
    let mut unreachable_seen = 0;
    for case in &r.cases {
        let root = format!("/world/{}/arms/c1", grasp_rerun::case_part(&case.id));
        let strips = per_pose::<rerun::components::LineStrip3D>(
            &all,
            &format!("{root}/links"),
            rerun::LineStrips3D::descriptor_strips().component,
        );
        let joints = per_pose::<rerun::components::Position3D>(
            &all,
            &format!("{root}/joints"),
            rerun::Points3D::descriptor_positions().component,
        );
        let joint_labels = per_pose::<rerun::components::Text>(
            &all,
            &format!("{root}/joints/labels"),
            rerun::Points3D::descriptor_labels().component,
        );
        let tip_labels = per_pose::<rerun::components::Text>(
            &all,
            &format!("{root}/fingertip"),
            rerun::Points3D::descriptor_labels().component,
        );
        assert_eq!(strips.len(), case.poses.len(), "{root}: every pose");
        let base = strips[&0][0].0[0].0.map(f64::from);
        let mut tips = Vec::new();
        for pose in &case.poses {
            let k = pose.index as i64;
            let chain = &pose.chains[0];
            let points: Vec<[f64; 3]> = strips[&k][0].0.iter().map(|p| p.0.map(f64::from)).collect();
            assert_eq!(points.len(), 4, "{root} pose {k}: three joints and the fingertip");
            // the base stays where it is; the links keep their lengths
            assert!(dist(points[0], base) < 1e-6, "{root} pose {k}: the base moved");
            for (i, l) in links_m.iter().enumerate() {
                assert!((dist(points[i], points[i + 1]) - l).abs() < 1e-5, "{root} pose {k}: link {i}");
            }
            // the polyline is the record's chain: the joints' points, then the fingertip
            for (p, q) in points.iter().zip(chain.joint_points_world_m.iter().chain([&chain.fingertip_world_m])) {
                assert!(dist(*p, *q) < 1e-6, "{root} pose {k}");
            }
            let j: Vec<[f64; 3]> = joints[&k].iter().map(p3).collect();
            assert_eq!(j.len(), 3);
            for (a, b) in j.iter().zip(&points) {
                assert!(dist(*a, *b) < 1e-6);
            }
            // the fingertip is at the contact, which turns with the handle, unless out of reach
            let contact = pose.problem.fingers[0].body_from_contact.translation_m;
            let contact_world = pose.world_from_body.transform_point(contact);
            let tip_label = tip_labels[&k][0].as_str().to_string();
            match chain.unreachable_residual_m {
                None => {
                    assert!(dist(points[3], contact_world) < 1e-5, "{root} pose {k}: the tip at the contact");
                    assert!(tip_label.is_empty(), "{root} pose {k}: {tip_label}");
                }
                Some(residual) => {
                    unreachable_seen += 1;
                    assert!((dist(points[3], contact_world) - residual).abs() < 1e-5, "{root} pose {k}");
                    assert!(tip_label.starts_with("c1 out of reach by "), "{tip_label}");
                }
            }
            tips.push(points[3]);
            // the joints' labels: name, torque, and the limit it reaches as results.json says
            let labels: Vec<&str> = joint_labels[&k].iter().map(|t| t.as_str()).collect();
            for (i, name) in ["shoulder", "elbow", "wrist"].iter().enumerate() {
                assert!(labels[i].starts_with(name), "{root} pose {k}: {labels:?}");
                match chain.binding.get(i).cloned().flatten() {
                    Some(b) => assert!(labels[i].ends_with(&format!("N·m ({b})")), "{root} pose {k}: {labels:?}"),
                    None => assert!(!labels[i].contains('('), "{root} pose {k}: {labels:?}"),
                }
            }
        }
        // the arm follows: its tip sweeps the handle's arc
        assert!(dist(tips[0], tips[tips.len() - 1]) > 0.05, "{root}: the tip moved with the handle");
    }
    assert_eq!(unreachable_seen, 11, "x_c = 0.20's last 11 poses are out of reach");
    // some joint binds somewhere, as the scenario documents
    assert!(r.cases.iter().flat_map(|c| &c.poses).any(|p| p.chains[0].binding.iter().any(Option::is_some)));
}

#[test]
fn a_scenario_without_arms_draws_none() {
    let r = record();
    let path = tmp("no-arms.rrd");
    write_rrd_checked(&path, &r);
    let (paths, _) = decode(&path);
    assert!(!paths.iter().any(|p| p.contains("/arms/")), "{paths:?}");
}

/// What made a pose disagree is drawn in its check's view: the contacts the metric does not
/// have where the motion drives the object into the support, in the verdict's colour, labelled
/// with the force the simulation's unmodelled contacts carried; a passing check has none.
#[test]
fn a_disagreeing_pose_check_draws_the_contacts_the_metric_does_not_have() {
    let r = record();
    let path = tmp("unmodelled.rrd");
    write_rrd_checked(&path, &r);
    let all = chunks(&path);
    let c0 = grasp_rerun::case_part(&r.cases[0].id);
    let of = |k: usize| -> Vec<&Chunk> {
        let e = format!("/world/{c0}/sim/pose_{k}/unmodelled");
        all.iter().filter(|(_, _, c)| c.entity_path().to_string() == e).map(|(_, _, c)| c).collect()
    };
    assert!(of(2).is_empty() && of(4).is_empty(), "only where the figures name such contacts");
    let chunks3 = of(3);
    assert_eq!(chunks3.len(), 1);
    let positions = rerun::Points3D::descriptor_positions().component;
    let labels = rerun::Points3D::descriptor_labels().component;
    let colors = rerun::Points3D::descriptor_colors().component;
    let p: Vec<[f32; 3]> = chunks3[0]
        .iter_component::<rerun::components::Position3D>(positions)
        .flat_map(|v| v.iter().map(|q| [q.x(), q.y(), q.z()]).collect::<Vec<_>>())
        .collect();
    assert_eq!(p, [[0.2, 0.0, 0.0], [0.2, 0.02, 0.0]]);
    let text: Vec<String> = chunks3[0]
        .iter_component::<rerun::components::Text>(labels)
        .flat_map(|v| v.iter().map(|t| t.to_string()).collect::<Vec<_>>())
        .collect();
    assert_eq!(text[0], "not in the model: blocking, 0.500 N");
    let color: Vec<u32> = chunks3[0].iter_component::<rerun::components::Color>(colors).map(|v| v[0].0 .0).collect();
    assert_eq!(color, [u32::from_be_bytes([255, 165, 0, 255])], "documented: amber");
}
