//! What Foxglove's 3D panel draws from `run.mcap`: the force arrows end at
//! their contacts from outside the object, scaled to it and labelled in N;
//! the task screw is drawn where it acts; a pose's simulated object lives for
//! that pose only.

use std::collections::BTreeMap;

mod common;

use common::*;
use grasp_metric::ModeKind;
use grasp_record::foxglove::{ArrowPrimitive, SceneUpdate};
use grasp_record::*;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The `/scene/...` updates of a topic, in log order, with their log times.
fn updates(bytes: &[u8], topic: &str) -> Vec<(u64, SceneUpdate)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect()
}

/// Tail and tip of an arrow (it points along `+x` of its pose).
fn ends(a: &ArrowPrimitive) -> ([f64; 3], [f64; 3]) {
    let q = a.pose.orientation;
    let r = UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z));
    let p = a.pose.position;
    let tail = Vector3::new(p.x, p.y, p.z);
    let tip = tail + r * Vector3::new(a.shaft_length + a.head_length, 0.0, 0.0);
    (tail.into(), tip.into())
}

#[test]
fn force_arrows_end_at_their_contacts_from_outside_scaled_to_the_object_and_labelled_in_newtons() {
    let (scenario, results) = solve("door_handle.toml");
    let record = RunRecord::from_results(&scenario, &results);
    let bytes = to_mcap_bytes(&record).unwrap();
    let forces = updates(&bytes, "/scene/forces");
    let total: usize = record.cases.iter().map(|c| c.poses.len()).sum();
    assert_eq!(forces.len(), total, "one update per pose");
    let mut k = 0;
    for case in &record.cases {
        let mut longest = 0.0f64;
        for pose in &case.poses {
            let e = &forces[k].1.entities[0];
            k += 1;
            assert_eq!(e.frame_id, "object");
            let drawn = drawing::force_arrows(
                pose,
                &drawing::CaseScale::of(&record.scenario.variants[case.variant], &case.poses),
            );
            for w in &pose.solution.fingers {
                let contact =
                    pose.problem.fingers.iter().find(|c| c.name == w.name).unwrap().body_from_contact.translation_m;
                let f = (w.wrench_body[0].powi(2) + w.wrench_body[1].powi(2) + w.wrench_body[2].powi(2)).sqrt();
                let label = format!("{} {} N", w.name, drawing::fmt3(f));
                let text = e.texts.iter().find(|t| t.text == label);
                assert!(text.is_some(), "{} pose {}: a label {label:?} in {:?}", case.id, pose.index, e.texts);
                if f < 1e-6 {
                    continue;
                }
                // the arrow whose tip is the contact
                let a = e
                    .arrows
                    .iter()
                    .map(ends)
                    .find(|(_, tip)| (0..3).all(|i| (tip[i] - contact[i]).abs() < 1e-6))
                    .unwrap_or_else(|| panic!("{} pose {}: no arrow ends at {}", case.id, pose.index, w.name));
                // from outside the handle (y in [-H/2, H/2]): the fingers push on its faces
                if f > 0.5 {
                    assert!(
                        a.0[1].abs() > 0.02 + 1e-3,
                        "{} pose {}: {} starts inside at {:?}",
                        case.id,
                        pose.index,
                        w.name,
                        a.0
                    );
                }
                longest = longest.max((0..3).map(|i| (a.1[i] - a.0[i]).powi(2)).sum::<f64>().sqrt());
                let same = drawn.iter().find(|d| d.name == w.name).unwrap();
                assert!((0..3).all(|i| (same.tail_m[i] - a.0[i]).abs() < 1e-9), "the Rerun recording's arrow");
            }
        }
        assert!((longest - 0.1).abs() < 1e-6, "{}: the longest arrow is half the 0.2 m handle ({longest})", case.id);
    }
}

#[test]
fn the_task_screw_is_drawn_where_it_acts() {
    // the door handle: a pure moment about -z through the hinge: a curl, an arrow at q, no line
    let (scenario, results) = solve("door_handle.toml");
    let record = RunRecord::from_results(&scenario, &results);
    let tasks = updates(&to_mcap_bytes(&record).unwrap(), "/scene/task");
    for (_, u) in &tasks {
        let e = &u.entities[0];
        assert_eq!(e.lines.len(), 1, "only the curl: no line of action for a moment");
        let (tail, _) = ends(e.arrows.last().unwrap());
        assert!(tail.iter().all(|x| x.abs() < 1e-9), "the moment arrow at q, the hinge: {tail:?}");
        assert!(e.texts[0].text.contains("turn: eta = ") && e.texts[0].text.ends_with(" N·m"), "{}", e.texts[0].text);
    }
    // the drawer: a force along +x through the origin of {b}: its line of action
    let (scenario, results) = solve("drawer.toml");
    let record = RunRecord::from_results(&scenario, &results);
    let tasks = updates(&to_mcap_bytes(&record).unwrap(), "/scene/task");
    for (_, u) in &tasks {
        let e = &u.entities[0];
        assert_eq!(e.lines.len(), 1, "the line of action, no curl");
        for p in &e.lines[0].points {
            assert!(p.y.abs() < 1e-9 && p.z.abs() < 1e-9, "on the x axis of {{b}}: {p:?}");
        }
        assert!(e.texts[0].text.contains("pull: eta = ") && e.texts[0].text.ends_with(" N"), "{}", e.texts[0].text);
    }
}

#[test]
fn a_pose_check_is_shown_at_its_pose_only() {
    let (scenario, results) = solve("door_handle.toml");
    let record = with_simulation(RunRecord::from_results(&scenario, &results), 50);
    let sims = updates(&to_mcap_bytes(&record).unwrap(), "/scene/sim");
    let (t, u) = &sims[0];
    // pose 3 of case 0 is at 3 s; the entity must be gone by pose 4 (4 s)
    assert_eq!(*t, 3 * NS_PER_POSE);
    let life = u.entities[0].lifetime;
    let end = t + u64::from(life.sec as u32) * NS_PER_POSE + u64::from(life.nsec);
    assert!(end <= 4 * NS_PER_POSE, "shown until {end} ns, past the next pose");
    assert!(life.sec > 0 || life.nsec > 0, "a lifetime (0 would be forever)");
}

#[test]
fn the_verdict_log_lists_non_passes_and_rollouts_at_the_levels_results_json_gives_them() {
    let (scenario, results) = solve("door_handle.toml");
    let mut record = RunRecord::from_results(&scenario, &results);
    let check = |pose: Option<usize>, kind: &str, expected: Option<&str>, as_expected: bool| SimCheckRecord {
        pose,
        steps: Vec::new(),
        verdict: Some(VerdictRecord {
            kind: grasp_sim::VerdictKind::from_name(kind).expect("a verdict kind"),
            expected: expected.map(|e| grasp_sim::VerdictKind::from_name(e).expect("a verdict kind")),
            as_expected,
            reason: "synthetic".into(),
            details: serde_json::json!({}),
        }),
    };
    record.cases[0].simulation = Some(SimRecord {
        status: grasp_sim::CaseSimStatus::Failed,
        details: serde_json::json!({}),
        checks: vec![
            check(Some(2), "pass", None, true),
            check(Some(3), "model_disagrees", Some("model_disagrees"), true),
            check(Some(4), "fail", None, false),
            check(None, "pass", None, true),
        ],
    });
    let logs: Vec<(u64, foxglove::Log)> = mcap::MessageStream::new(&to_mcap_bytes(&record).unwrap())
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/verdicts")
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect();
    let lines: Vec<(u8, &str)> = logs.iter().map(|(_, l)| (l.level, l.message.as_str())).collect();
    assert_eq!(lines.len(), 3, "no passing pose check: {lines:#?}");
    assert_eq!(lines[0].0, foxglove::LOG_WARNING);
    // the reason first and whole, then the check and its verdict
    assert!(lines[0].1.ends_with(" [x_c=0/turn pose_3: model_disagrees, documented]"), "{lines:#?}");
    assert!(!lines[0].1.starts_with('['), "{lines:#?}");
    assert_eq!(lines[1].0, foxglove::LOG_ERROR);
    assert!(lines[1].1.ends_with(" [x_c=0/turn pose_4: fail, not as expected: expected pass]"), "{lines:#?}");
    assert_eq!(lines[2].0, foxglove::LOG_INFO);
    assert!(lines[2].1.ends_with(" [x_c=0/turn rollout: pass]"), "{lines:#?}");
    // at the checked pose's time (1 s per pose)
    assert_eq!(logs[0].0, 3 * NS_PER_POSE);
    assert!(logs.iter().all(|(_, l)| l.name == "x_c=0/turn" && l.file == record.scenario.file));
}

/// `/topic{field==value}.a.b` -> (topic, filter, fields).
fn message_path(p: &str) -> (String, Option<(String, f64)>, Vec<String>) {
    let end = p.find(['{', '.']).unwrap_or(p.len());
    let topic = p[..end].to_string();
    let mut rest = &p[end..];
    let mut filter = None;
    if let Some(r) = rest.strip_prefix('{') {
        let close = r.find('}').unwrap();
        let (field, value) = r[..close].split_once("==").unwrap();
        filter = Some((field.to_string(), value.parse().unwrap()));
        rest = &r[close + 1..];
    }
    (topic, filter, rest.split('.').filter(|s| !s.is_empty()).map(str::to_string).collect())
}

#[test]
fn the_shipped_foxglove_layout_reads_topics_and_fields_the_log_has() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/foxglove/grasp-harness.json");
    let layout: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let (scenario, results) = solve("door_handle.toml");
    let record = with_simulation(RunRecord::from_results(&scenario, &results), 5);
    let bytes = to_mcap_bytes(&record).unwrap();
    let msgs: Vec<(String, String, serde_json::Value)> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .map(|m| {
            let schema = m.channel.schema.as_ref().unwrap().name.clone();
            (m.channel.topic.clone(), schema, serde_json::from_slice(&m.data).unwrap())
        })
        .collect();
    let schema_of = |topic: &str| msgs.iter().find(|(t, _, _)| t == topic).map(|(_, s, _)| s.clone());
    let panels = layout["configById"].as_object().unwrap();
    let kinds: Vec<&str> = panels.keys().map(|k| k.split('!').next().unwrap()).collect();
    assert_eq!(kinds, ["3D", "Plot", "RosOut"], "a 3D panel, the eta plot and the verdict log");
    // every panel named in the layout tree is configured
    let tree = layout["layout"].to_string();
    assert!(panels.keys().all(|k| tree.contains(k.as_str())));
    let three_d = &panels["3D!grasp-scene"];
    assert_eq!(three_d["followTf"], "world");
    // the arms are drawn where a finger is on a chain: the arm scenario's log has them
    let (arm_scenario, arm_results) = solve("door_handle_arm.toml");
    let arm_bytes = to_mcap_bytes(&RunRecord::from_results(&arm_scenario, &arm_results)).unwrap();
    let arm_topics: BTreeMap<String, String> = mcap::MessageStream::new(&arm_bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .map(|m| (m.channel.topic.clone(), m.channel.schema.as_ref().unwrap().name.clone()))
        .collect();
    for topic in three_d["topics"].as_object().unwrap().keys() {
        let schema = schema_of(topic).or_else(|| arm_topics.get(topic).cloned());
        assert_eq!(schema.as_deref(), Some("foxglove.SceneUpdate"), "{topic}");
    }
    assert!(three_d["topics"].get("/scene/arms").is_some(), "the 3D panel shows the arms");
    assert_eq!(
        schema_of(panels["RosOut!grasp-verdicts"]["topicToRender"].as_str().unwrap()).as_deref(),
        Some("foxglove.Log")
    );
    let plot = &panels["Plot!grasp-eta"];
    let mut series = 0;
    for p in plot["paths"].as_array().unwrap() {
        let value = p["value"].as_str().unwrap();
        if value.parse::<f64>().is_ok() {
            assert_eq!(value, "0", "the reference line at eta = 0");
            continue;
        }
        for path in [value, p["xValuePath"].as_str().unwrap()] {
            let (topic, filter, fields) = message_path(path);
            let mut found = 0;
            for (_, _, m) in msgs.iter().filter(|(t, _, _)| *t == topic) {
                if let Some((f, v)) = &filter {
                    assert!(m.get(f).is_some(), "{path}: no field {f} to filter on");
                    if m[f].as_f64() != Some(*v) {
                        continue;
                    }
                }
                let leaf = fields.iter().fold(m, |m, f| &m[f]);
                assert!(leaf.is_number(), "{path}: {leaf}");
                found += 1;
            }
            let case = filter.map(|(_, v)| v as usize).unwrap();
            assert_eq!(found, record.cases.get(case).map_or(0, |c| c.poses.len()), "{path}");
        }
        series += 1;
    }
    assert!(series >= record.cases.len(), "a series per case");
}

#[test]
fn the_arms_are_drawn_in_the_world_at_every_pose_from_the_chains_of_the_record() {
    let (scenario, results) = solve("door_handle_arm.toml");
    let record = RunRecord::from_results(&scenario, &results);
    let arms = updates(&to_mcap_bytes(&record).unwrap(), "/scene/arms");
    let poses: Vec<&PoseRecord> = record.cases.iter().flat_map(|c| &c.poses).collect();
    assert_eq!(arms.len(), poses.len(), "one update per pose");
    for ((_, u), pose) in arms.iter().zip(&poses) {
        assert_eq!(u.entities.len(), 1, "one chain: c1's");
        let e = &u.entities[0];
        assert_eq!((e.frame_id.as_str(), e.id.as_str()), ("world", "arm/c1"));
        let chain = &pose.chains[0];
        let want: Vec<[f64; 3]> = chain.joint_points_world_m.iter().copied().chain([chain.fingertip_world_m]).collect();
        let got: Vec<[f64; 3]> = e.lines[0].points.iter().map(|p| [p.x, p.y, p.z]).collect();
        assert_eq!(got, want, "pose {}: the links from the base through the joints to the tip", pose.index);
        // a sphere per joint and the fingertip; a label per joint (and the fingertip out of reach)
        assert_eq!(e.spheres.len(), 4);
        let texts: Vec<&str> = e.texts.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts.len(), 3 + usize::from(chain.unreachable_residual_m.is_some()), "{texts:?}");
        for (i, b) in chain.binding.iter().enumerate() {
            if let Some(b) = b {
                assert!(texts[i].ends_with(&format!("({b})")), "pose {}: {texts:?}", pose.index);
            }
        }
    }
}

#[test]
fn force_labels_are_apart_and_environment_contacts_show_their_modes() {
    // the pivot, every ground point kept and modes from the motion: lifting at 0 deg the far
    // edge of the bottom face separates
    let text = std::fs::read_to_string(scenario_path("cuboid_pivot.toml"))
        .unwrap()
        .replace("keep = \"motion_axis\"", "keep = \"all\"")
        .replace("frame = \"body\"", "frame = \"body\"\npoint = [\"-L/2\", 0.0, \"-H/2\"]")
        + "\n[contact_modes]\nmodel = \"from_motion\"\n";
    let scenario = grasp_scene::Scenario::parse(&text, &scenario_path("cuboid_pivot.toml")).unwrap();
    let results = grasp_scene::evaluate_cases(&scenario, &grasp_metric::MetricSettings::default()).unwrap();
    let record = RunRecord::from_results(&scenario, &results);
    let case = record.cases.iter().find(|c| c.id == "x_E=0/lift").unwrap();
    let scale = drawing::CaseScale::of(&record.scenario.variants[case.variant], &case.poses);
    let pose = &case.poses[0];
    let separating: Vec<&str> =
        pose.solution.modes.iter().filter(|m| m.mode == ModeKind::Separating).map(|m| m.name.as_str()).collect();
    assert!(!separating.is_empty(), "{:?}", pose.solution.modes);
    let arrows = drawing::force_arrows(pose, &scale);
    for a in arrows.iter().filter(|a| !a.finger) {
        let mode = pose.solution.modes.iter().find(|m| m.name == a.name).map(|m| m.mode);
        assert_eq!(a.mode, mode, "{}", a.name);
        if mode == Some(ModeKind::Separating) {
            assert_eq!(a.label, format!("{} separating", a.name));
        }
    }
    let marks = drawing::mode_marks(pose);
    assert_eq!(marks.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(), separating);
    // every two labels at least LABEL_GAP_FRACTION of the object's size apart
    for (i, a) in arrows.iter().enumerate() {
        for b in &arrows[i + 1..] {
            let d = (0..3).map(|k| (a.label_at_m[k] - b.label_at_m[k]).powi(2)).sum::<f64>().sqrt();
            assert!(d >= drawing::LABEL_GAP_FRACTION * scale.size_m - 1e-9, "{} and {}: {d} m", a.name, b.name);
        }
    }
    // the Foxglove scene colours a separating contact's marker grey and names its mode
    let forces = updates(&to_mcap_bytes(&record).unwrap(), "/scene/forces");
    let k = record.cases.iter().position(|c| c.id == case.id).unwrap();
    let first = record.cases[..k].iter().map(|c| c.poses.len()).sum::<usize>();
    let e = &forces[first].1.entities[0];
    for name in &separating {
        assert!(e.metadata.iter().any(|kv| kv.key == format!("{name}.mode") && kv.value == "separating"));
    }
}

#[test]
fn a_pose_checks_forces_are_drawn_in_the_world_for_that_pose_only_the_environments_in_teal() {
    let (scenario, results) = solve("door_handle.toml");
    let record = with_simulation(RunRecord::from_results(&scenario, &results), 50);
    let sims = updates(&to_mcap_bytes(&record).unwrap(), "/scene/sim");
    let (t, u) = sims.iter().find(|(_, u)| u.entities[0].id == "sim/forces").expect("the check's forces");
    assert_eq!(*t, 3 * NS_PER_POSE, "at the checked pose");
    let e = &u.entities[0];
    assert_eq!(e.frame_id, "world");
    let life = e.lifetime;
    assert!(t + u64::from(life.sec as u32) * NS_PER_POSE + u64::from(life.nsec) <= 4 * NS_PER_POSE);
    // the fixture's last step: c1 pushes 20 N, the ground holds 9.81 N
    let texts: Vec<&str> = e.texts.iter().map(|x| x.text.as_str()).collect();
    assert_eq!(texts, ["c1 20.0 N", "ground1 9.81 N"]);
    assert_eq!(e.arrows.len(), 2);
    let (red, teal) = (e.arrows[0].color, e.arrows[1].color);
    assert!(red.r > 0.8 && red.g < 0.2, "{red:?}");
    assert!(teal.g > 0.6 && teal.b > 0.6 && teal.r < 0.2, "{teal:?}: not the model's blue");
    // each ends at its point
    let last = record.cases[0].simulation.as_ref().unwrap().checks[0].steps.last().unwrap().clone();
    for (a, point) in e.arrows.iter().zip([last.applied[0].point_world_m, last.environment_contacts[0].point_world_m]) {
        let (_, tip) = ends(a);
        assert!((0..3).all(|i| (tip[i] - point[i]).abs() < 1e-9), "{tip:?} vs {point:?}");
    }
}
