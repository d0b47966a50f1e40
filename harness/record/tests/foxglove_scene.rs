//! What Foxglove's 3D panel draws from `run.mcap`: the force arrows end at
//! their contacts from outside the object, scaled to it and labelled in N;
//! the task screw is drawn where it acts; a pose's simulated object lives for
//! that pose only.

mod common;

use common::*;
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
