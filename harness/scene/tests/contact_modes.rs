//! Contact modes from the task motion (`[contact_modes] model =
//! "from_motion"`, docs/contact-modes.md) on the shipped cuboid geometry:
//! - the pivot (`scenarios/cuboid_pivot.toml`) with `keep = "all"` (every
//!   point parry finds on the ground) and the task axis on the pivot edge:
//!   lowering at 0 deg and lifting at 90 deg are `blocked` (the far edge of the
//!   face on the ground would go into it), lifting at 0 deg and lowering at 90
//!   deg lift that far edge off (`separating`), the poses in between keep the
//!   edge sticking, and every non-blocked pose's `eta` is the shipped
//!   scenario's (which models the edge only);
//! - the slide (`scenarios/cuboid_slide.toml`): the edge slides along the
//!   task, and `eta` falls below the sticking model's;
//! - the settings and their errors.

mod common;

use common::scenario_path;
use grasp_metric::{ContactMode, MetricSettings, MetricStatus, ModeKind};
use grasp_scene::{evaluate_cases, CaseResult, ContactModes, Scenario, SceneError};

const L: f64 = 0.3;
const H: f64 = 0.1;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(scenario_path(name)).unwrap()
}

fn load(text: &str) -> Result<Scenario, SceneError> {
    // in the scenarios folder, so that its relative paths hold
    Scenario::parse(text, &scenario_path("modes_test.toml"))
}

fn run(text: &str) -> (Scenario, Vec<CaseResult>) {
    let scenario = load(text).unwrap_or_else(|e| panic!("{e}"));
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    (scenario, results)
}

/// The shipped pivot with every ground point kept, the tasks' axis on the
/// pivot edge and modes from the motion.
fn pivot_with_modes() -> String {
    let text = shipped("cuboid_pivot.toml");
    let keep = "keep = \"motion_axis\"        # only the pivot edge: at alpha = 0 and 90 deg a whole face touches";
    assert!(text.contains(keep), "the shipped pivot changed: update this test");
    text.replace(keep, "keep = \"all\"")
        .replace("frame = \"body\"", "frame = \"body\"\npoint = [\"-L/2\", 0.0, \"-H/2\"]")
        + "\n[contact_modes]\nmodel = \"from_motion\"\n"
}

/// `(x in {b}, mode)` of every environment contact of a pose, sorted by x then z.
fn modes_at(r: &CaseResult, k: usize) -> Vec<(f64, f64, ContactMode)> {
    let mut out: Vec<(f64, f64, ContactMode)> =
        r.poses[k].problem.environment.iter().map(|c| (c.position().x, c.position().z, c.mode)).collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    out
}

fn is_pivot_edge(x: f64, z: f64) -> bool {
    (x + L / 2.0).abs() < 1e-6 && (z + H / 2.0).abs() < 1e-6
}

#[test]
fn the_pivot_far_edge_blocks_or_separates_at_the_ends_and_the_edge_sticks_between() {
    let (_, results) = run(&pivot_with_modes());
    let (_, sticking) = common::run_all("cuboid_pivot.toml");
    assert_eq!(results.len(), 6);
    for (r, base) in results.iter().zip(&sticking) {
        assert_eq!(r.id, base.id);
        let lift = r.task == "lift";
        let last = r.poses.len() - 1;
        assert_eq!(last, 90);
        for k in [0, last] {
            let modes = modes_at(r, k);
            assert_eq!(modes.len(), 4, "{} pose {k}: a whole face on the ground: {modes:?}", r.id);
            let (edge, far): (Vec<&(f64, f64, ContactMode)>, Vec<_>) =
                modes.iter().partition(|(x, z, _)| is_pivot_edge(*x, *z));
            assert_eq!(edge.len(), 2, "{} pose {k}: {modes:?}", r.id);
            assert!(edge.iter().all(|m| m.2 == ContactMode::Sticking), "{} pose {k}: {modes:?}", r.id);
            let status = r.poses[k].solution.status();
            // lowering at 0 deg and lifting at 90 deg drive the far edge into the ground
            if lift == (k == last) {
                assert!(far.iter().all(|m| m.2 == ContactMode::Blocked), "{} pose {k}: {modes:?}", r.id);
                let MetricStatus::Blocked { contacts } = status else { panic!("{} pose {k}: {status:?}", r.id) };
                assert_eq!(contacts.len(), 2);
                let blocked: Vec<&str> = r.poses[k]
                    .solution
                    .modes
                    .iter()
                    .filter(|m| m.mode == ModeKind::Blocked)
                    .map(|m| m.name.as_str())
                    .collect();
                assert_eq!(contacts.iter().map(String::as_str).collect::<Vec<_>>(), blocked);
                assert_eq!(r.poses[k].solution.eta(), None);
            } else {
                assert!(far.iter().all(|m| m.2 == ContactMode::Separating), "{} pose {k}: {modes:?}", r.id);
                let (got, want) = (common::eta(r, k), common::eta(base, k));
                assert!(
                    (got - want).abs() <= 1e-7 * (1.0 + want.abs()),
                    "{} pose {k}: {got} vs the edge model's {want}",
                    r.id
                );
            }
            // the figures behind the modes: the far edge moves at L = 0.3 (at 0 deg) or H = 0.1 (at 90 deg) m/rad
            let speed = if k == 0 { L } else { H };
            for m in &r.poses[k].contact_motion {
                let u = m.normal_velocity.abs();
                assert!(u < 1e-12 || (u - speed).abs() < 1e-9, "{} pose {k}: {m:?}", r.id);
            }
        }
        for k in 1..last {
            let modes = modes_at(r, k);
            assert_eq!(modes.len(), 2, "{} pose {k}: only the edge touches: {modes:?}", r.id);
            assert!(modes.iter().all(|m| is_pivot_edge(m.0, m.1) && m.2 == ContactMode::Sticking), "{} pose {k}", r.id);
            let (got, want) = (common::eta(r, k), common::eta(base, k));
            assert!((got - want).abs() <= 1e-7 * (1.0 + want.abs()), "{} pose {k}: {got} vs {want}", r.id);
        }
        // a blocked pose makes the whole motion blocked
        assert_eq!(r.global.status, grasp_metric::StatusKind::Blocked, "{}", r.id);
        assert_eq!(r.global.first_not_optimal, Some(if lift { last } else { 0 }));
    }
}

#[test]
fn a_given_twist_in_either_frame_is_the_default_one() {
    // body frame: [q x l; l] with q = (-L/2, 0, -H/2), l = -y (lift) or +y (lower)
    let task =
        |dir: &str| format!("direction = {dir}\npitch = \"inf\"\nframe = \"body\"\npoint = [\"-L/2\", 0.0, \"-H/2\"]");
    let body = pivot_with_modes()
        .replacen(
            &task("[0.0, -1.0, 0.0]"),
            &(task("[0.0, -1.0, 0.0]") + "\ntwist = [\"-H/2\", 0.0, \"L/2\", 0.0, -1.0, 0.0]"),
            1,
        )
        .replacen(
            &task("[0.0, 1.0, 0.0]"),
            &(task("[0.0, 1.0, 0.0]") + "\ntwist = [\"H/2\", 0.0, \"-L/2\", 0.0, 1.0, 0.0]"),
            1,
        );
    assert_eq!(body.matches("twist = ").count(), 2, "both tasks get a twist");
    // world frame, lifting only: the rotation about world -y through (-L/2, 0, 0); v is the world origin's velocity
    let world = pivot_with_modes()
        .replacen(
            "direction = [0.0, -1.0, 0.0]\npitch = \"inf\"\nframe = \"body\"\npoint = [\"-L/2\", 0.0, \"-H/2\"]",
            "direction = [0.0, -1.0, 0.0]\npitch = \"inf\"\nframe = \"world\"\npoint = [\"-L/2\", 0.0, 0.0]\ntwist = [0.0, 0.0, \"L/2\", 0.0, -1.0, 0.0]",
            1,
        );
    assert_ne!(world, pivot_with_modes(), "the world-frame task was not written");
    let (_, default) = run(&pivot_with_modes());
    for text in [body, world] {
        let (_, given) = run(&text);
        for (a, b) in given.iter().zip(&default) {
            for (p, q) in a.poses.iter().zip(&b.poses) {
                let modes = |p: &grasp_scene::PoseResult| p.solution.modes.iter().map(|m| m.mode).collect::<Vec<_>>();
                assert_eq!(modes(p), modes(q), "{} pose {}", a.id, p.index);
                assert_eq!(p.solution.status().kind(), q.solution.status().kind());
                if let (Some(x), Some(y)) = (p.solution.eta(), q.solution.eta()) {
                    assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{} pose {}: {x} vs {y}", a.id, p.index);
                }
            }
        }
    }
}

#[test]
fn the_slide_slides_its_edge_and_loses_to_the_sticking_model() {
    let text = shipped("cuboid_slide.toml") + "\n[contact_modes]\nmodel = \"from_motion\"\ntolerance = 1e-9\n";
    let (scenario, results) = run(&text);
    assert_eq!(scenario.variants[0].contact_modes, ContactModes::FromMotion { tolerance: 1e-9 });
    let (_, sticking) = common::run_all("cuboid_slide.toml");
    let (mut compared, mut below) = (0, 0);
    for (r, base) in results.iter().zip(&sticking) {
        let sign = if r.task == "+X" { 1.0 } else { -1.0 };
        for (p, q) in r.poses.iter().zip(&base.poses) {
            assert!(!p.problem.environment.is_empty());
            for c in &p.problem.environment {
                let ContactMode::Sliding { slip } = c.mode else { panic!("{} pose {}: {c:?}", r.id, p.index) };
                // the slip is the task's direction (world +-X) in the contact frame: along t (hint +x), length 1
                let t = c.body_from_contact.rotation * nalgebra::Vector3::x();
                let x_world_b = p.problem.task.direction.into_inner() * sign;
                assert!((slip[0] - sign * t.dot(&x_world_b)).abs() < 1e-12, "{slip:?}");
                assert!((slip[0].hypot(slip[1]) - 1.0).abs() < 1e-12, "{slip:?}");
            }
            match (p.solution.eta(), q.solution.eta()) {
                (Some(a), Some(b)) => {
                    compared += 1;
                    assert!(
                        a <= b + 1e-7 * (1.0 + b.abs()),
                        "{} pose {}: sliding {a} above sticking {b}",
                        r.id,
                        p.index
                    );
                    below += usize::from(a < b - 0.1);
                    // the ground's friction opposes the slide: f_t has the sign opposite to the slip
                    for (c, w) in p.problem.environment.iter().zip(&p.solution.environment) {
                        let ContactMode::Sliding { slip } = c.mode else { unreachable!() };
                        assert!(w.wrench_contact[0] * slip[0] <= 1e-9, "{} pose {}: {w:?}", r.id, p.index);
                    }
                }
                (None, Some(_)) => {
                    assert_eq!(*p.solution.status(), MetricStatus::Infeasible, "{} pose {}", r.id, p.index)
                }
                (Some(a), None) => panic!(
                    "{} pose {}: sliding optimal ({a}) where sticking is {:?}",
                    r.id,
                    p.index,
                    q.solution.status()
                ),
                (None, None) => {}
            }
        }
    }
    // every optimal pose of the sticking model lets the ground push along the task; sliding never does
    assert!(compared > 200 && below * 10 >= compared * 9, "{below} of {compared} poses clearly below");
}

#[test]
fn the_sticking_model_is_the_default_and_changes_nothing() {
    let text = shipped("cuboid_slide.toml");
    let scenario = load(&text).unwrap();
    assert_eq!(scenario.variants[0].contact_modes, ContactModes::Sticking);
    let explicit = load(&(text + "\n[contact_modes]\nmodel = \"sticking\"\n")).unwrap();
    assert_eq!(explicit.variants[0].contact_modes, ContactModes::Sticking);
    let results = evaluate_cases(&explicit, &MetricSettings::default()).unwrap();
    for r in &results {
        for p in &r.poses {
            assert!(p.contact_motion.is_empty());
            assert!(p.solution.modes.iter().all(|m| m.mode == ModeKind::Sticking));
        }
    }
}

/// Loads `text` and expects an error at `field`; returns the message.
fn error_at(text: &str, field: &str) -> String {
    match load(text) {
        Ok(_) => panic!("accepted (expected an error at {field})"),
        Err(SceneError::File(e)) => {
            assert_eq!(e.field, field, "{e}");
            assert!(e.line >= 1, "{e}");
            e.message
        }
        Err(other) => panic!("{other}"),
    }
}

#[test]
fn mode_settings_are_checked_with_their_place() {
    let slide = shipped("cuboid_slide.toml");
    let m = error_at(&(slide.clone() + "\n[contact_modes]\nmodel = \"sometimes\"\n"), "contact_modes.model");
    assert!(m.contains("from_motion"), "{m}");
    let m = error_at(
        &(slide.clone() + "\n[contact_modes]\nmodel = \"from_motion\"\ntolerance = -1.0\n"),
        "contact_modes.tolerance",
    );
    assert!(m.contains(">= 0"), "{m}");
    let m = error_at(&(slide.clone() + "\n[contact_modes]\ntolerance = 1e-6\n"), "contact_modes.tolerance");
    assert!(m.contains("from_motion"), "{m}");
    let twisted = slide.replacen("frame = \"world\"", "frame = \"world\"\ntwist = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]", 1);
    let m = error_at(&twisted, "task[0].twist");
    assert!(m.contains("is read only with [contact_modes] model = \"from_motion\""), "{m}");
    let zero = slide.replacen("frame = \"world\"", "frame = \"world\"\ntwist = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]", 1)
        + "\n[contact_modes]\nmodel = \"from_motion\"\n";
    assert!(error_at(&zero, "task[0].twist").contains("is zero"));
    // a finite, non-zero wrench pitch has no default motion
    let screw = slide.replacen("pitch = 0.0", "pitch = 0.01", 1) + "\n[contact_modes]\nmodel = \"from_motion\"\n";
    let m = error_at(&screw, "task[0].twist");
    assert!(m.contains("is required") && m.contains("0.01"), "{m}");
    let given = slide.replacen("pitch = 0.0", "pitch = 0.01\ntwist = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]", 1)
        + "\n[contact_modes]\nmodel = \"from_motion\"\n";
    load(&given).unwrap_or_else(|e| panic!("{e}"));
    // the torsion cap: sfce only, a length >= 0
    let m = error_at(
        &slide.replacen("model = \"pcwf\"\nmu = 0.25", "model = \"pcwf\"\nmu = 0.25\nsigma = 0.01", 1),
        "support[0].sigma",
    );
    assert!(m.contains("sfce only"), "{m}");
    let capped =
        slide.replacen("e = [1.0, 1.0, 0.06]\nfn_max = 25.0", "e = [1.0, 1.0, 0.06]\nsigma = 0.002\nfn_max = 25.0", 1);
    let scenario = load(&capped).unwrap_or_else(|e| panic!("{e}"));
    let grasp_metric::ContactModel::Sfce(fr) = scenario.variants[0].fingers[0].contact.model else { panic!() };
    assert_eq!(fr.sigma_m, Some(0.002));
    let m = error_at(&capped.replace("sigma = 0.002", "sigma = -0.002"), "finger[0].sigma");
    assert!(m.contains(">= 0"), "{m}");
}

/// The shipped companion scenarios are what these tests derive from the
/// paper's scenarios: every pose's status and `eta` equal.
#[test]
fn the_shipped_companion_scenarios_equal_the_derived_ones() {
    let slide_derived = shipped("cuboid_slide.toml").replace("keep = \"motion_axis\"", "keep = \"all\"")
        + "\n[contact_modes]\nmodel = \"from_motion\"\n";
    for (name, derived) in [("cuboid_pivot_modes.toml", pivot_with_modes()), ("cuboid_slide_modes.toml", slide_derived)]
    {
        let (_, a) = run(&shipped(name));
        let (_, b) = run(&derived);
        assert_eq!(a.len(), b.len(), "{name}");
        for (ca, cb) in a.iter().zip(&b) {
            assert_eq!(ca.id, cb.id);
            for (pa, pb) in ca.poses.iter().zip(&cb.poses) {
                assert_eq!(pa.solution.status(), pb.solution.status(), "{name} {} pose {}", ca.id, pa.index);
                assert_eq!(pa.solution.eta(), pb.solution.eta(), "{name} {} pose {}", ca.id, pa.index);
            }
        }
    }
}
