//! Contact modes (docs/contact-modes.md) against numbers derived by hand:
//! - a block pushed along a plane by frictionless fingers: with the ground
//!   sliding, `eta = F - mu (m g + N)`; with the paper's sticking cone it is
//!   `F + mu (m g + N)`;
//! - a puck spun on the ground (sfce spin): `eta = 2 r F -/+ mu e_n m g`, and
//!   with a binding torsion cap `sigma < mu e_n`: `2 r F -/+ sigma m g`;
//! - the cuboid at alpha = 0 with its whole bottom face on the ground: lifting
//!   about the pivot edge separates the far edge (`eta` equals the problem
//!   without it), lowering is blocked;
//! - invariants: a sliding contact never raises `eta` above the sticking
//!   model's, reversing the slip of a contact that only resists flips its
//!   friction, structure reuse across modes and slips.

mod common;

use common::strategies::{point, unit_vec};
use common::*;
use grasp_metric::prelude::*;
use grasp_metric::{modes_from_twist, ModeKind, Probe, Twist, MODE_TOLERANCE};
use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

const MG: f64 = 9.81;
const MU: f64 = 0.3;
/// Half-height of the block and half-distance between its ground contacts, m.
const H: f64 = 0.05;
const B: f64 = 0.1;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + b.abs())
}

/// A contact frame with `t` along `+x` where the normal allows it.
fn frame(p: [f64; 3], n: [f64; 3]) -> nalgebra::Isometry3<f64> {
    let hint = (n[0] == 0.0).then(Vector3::x);
    contact_frame(Vector3::from(p), Vector3::from(n), hint).unwrap()
}

/// A block (centroid at the origin of `{b}`) on the ground at `z = -H`: two
/// pcwf ground contacts at `x = -B, +B` (`t = +x`), a frictionless finger
/// pushing along `+x` at the height of the centroid with `fn_max = F`, its
/// weight `m g`; the task a force along `+x` through the centroid.
fn block(finger_fn_max: f64) -> GraspProblem {
    let mut p = GraspProblem::new(Screw::new(Vector3::x(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap());
    p.fingers = vec![Contact::new("push", frame([-B, 0.0, 0.0], [1.0, 0.0, 0.0]), ContactModel::Frictionless)
        .with_fn_max(finger_fn_max)];
    let ground = ContactModel::Pcwf(Friction::isotropic(MU, 1.0));
    p.environment = vec![
        Contact::new("g1", frame([-B, 0.0, -H], [0.0, 0.0, 1.0]), ground),
        Contact::new("g2", frame([B, 0.0, -H], [0.0, 0.0, 1.0]), ground),
    ];
    p.external = Wrench::new(Vector3::new(0.0, 0.0, -MG), Vector3::zeros());
    p
}

/// The slip of a sliding contact (panics on any other mode).
fn slip_of(c: &Contact) -> [f64; 3] {
    match c.mode {
        ContactMode::Sliding { slip } => slip,
        other => panic!("{} is {other:?}, not sliding", c.name),
    }
}

fn near3(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12)
}

fn with_slip(mut p: GraspProblem, slip: [f64; 3]) -> GraspProblem {
    for c in &mut p.environment {
        c.mode = ContactMode::Sliding { slip };
    }
    p
}

fn eta(p: &GraspProblem) -> f64 {
    let s = solve(p, &MetricSettings::default()).unwrap();
    s.eta().unwrap_or_else(|| panic!("not optimal: {:?}", s.status()))
}

#[test]
fn a_block_pushed_along_a_plane_loses_the_kinetic_friction() {
    let f = 20.0;
    let sticking = block(f);
    assert!(close(eta(&sticking), f + MU * MG, 1e-7), "the paper's cone lets the ground push: {}", eta(&sticking));
    // the task motion: a translation along +x slides both ground contacts along t
    let twist = sticking.task.task_motion_twist().unwrap();
    let (sliding, motion) = modes_from_twist(&sticking, &twist, MODE_TOLERANCE).unwrap();
    for (c, m) in sliding.environment.iter().zip(&motion) {
        assert!(near3(slip_of(c), [1.0, 0.0, 0.0]), "{}: {:?}", c.name, c.mode);
        assert_eq!(m.mode, Some(ModeKind::Sliding));
        assert!(m.normal_velocity.abs() < 1e-15);
    }
    let s = solve(&sliding, &MetricSettings::default()).unwrap();
    let expected = f - MU * MG;
    assert!(close(s.eta().unwrap(), expected, 1e-7), "eta {} vs F - mu m g = {expected}", s.eta().unwrap());
    // each ground contact: friction -mu f_n along t, the normals carry m g and the moment of the friction
    let (w1, w2) = (s.environment[0].wrench_contact, s.environment[1].wrench_contact);
    assert!(close(w1[2] + w2[2], MG, 1e-7));
    for w in [w1, w2] {
        assert!((w[0] + MU * w[2]).abs() < 1e-9 && w[1].abs() < 1e-12 && w[5] == 0.0, "{w:?}");
    }
    // moment about y: -H (f_t1 + f_t2) + B (f_n1 - f_n2) = 0
    assert!(close(w1[2] - w2[2], -H * MU * MG / B, 1e-6), "{} {}", w1[2], w2[2]);
    assert_eq!(s.modes.iter().map(|m| m.mode).collect::<Vec<_>>(), [ModeKind::Sliding, ModeKind::Sliding]);
    assert!(near3(s.modes[0].slip.unwrap(), [1.0, 0.0, 0.0]));
    // only the direction of the slip matters
    assert!(close(eta(&with_slip(block(f), [7.5, 0.0, 3.0])), expected, 1e-7));
}

#[test]
fn a_second_finger_adds_its_push_and_a_pressing_finger_its_friction() {
    // a second finger pushing along +x with fn_max 10, 2 cm higher (the ground's normal forces take its
    // moment): eta = 30 - mu m g
    let mut two = block(20.0);
    two.fingers.push(
        Contact::new("push2", frame([-B, 0.0, 0.02], [1.0, 0.0, 0.0]), ContactModel::Frictionless).with_fn_max(10.0),
    );
    let sliding = with_slip(two.clone(), [1.0, 0.0, 0.0]);
    assert!(close(eta(&sliding), 30.0 - MU * MG, 1e-7), "{}", eta(&sliding));
    assert!(close(eta(&two), 30.0 + MU * MG, 1e-7));
    // a finger pressing down on the top with exactly N = 5 N: the ground carries m g + N
    let n = 5.0;
    let mut pressed = block(20.0);
    pressed.fingers.push(
        Contact::new("press", frame([0.0, 0.0, H], [0.0, 0.0, -1.0]), ContactModel::Frictionless)
            .with_fn_min(n)
            .with_fn_max(n),
    );
    let sliding = with_slip(pressed.clone(), [1.0, 0.0, 0.0]);
    assert!(close(eta(&sliding), 20.0 - MU * (MG + n), 1e-7), "{}", eta(&sliding));
    assert!(close(eta(&pressed), 20.0 + MU * (MG + n), 1e-7));
}

#[test]
fn reversing_the_slip_of_a_resisting_contact_flips_its_friction() {
    let forward = solve(&with_slip(block(20.0), [1.0, 0.0, 0.0]), &MetricSettings::default()).unwrap();
    let backward = solve(&with_slip(block(20.0), [-1.0, 0.0, 0.0]), &MetricSettings::default()).unwrap();
    for (a, b) in forward.environment.iter().zip(&backward.environment) {
        let (fa, fb) = (a.wrench_contact, b.wrench_contact);
        assert!(fa[0] < -0.1 && fb[0] > 0.1, "{}: {} then {}", a.name, fa[0], fb[0]);
        assert!((fa[0] + MU * fa[2]).abs() < 1e-9 && (fb[0] - MU * fb[2]).abs() < 1e-9);
    }
    // the normal forces are the block's weight either way: the friction flips sign, not magnitude
    let sum = |s: &Solution, k: usize| s.environment.iter().map(|c| c.wrench_contact[k]).sum::<f64>();
    assert!(close(sum(&forward, 0), -sum(&backward, 0), 1e-7));
    assert!(close(backward.eta().unwrap(), 20.0 + MU * MG, 1e-7), "slipping backwards the friction helps");
}

#[test]
fn a_lifted_block_separates_from_the_ground_and_cannot_be_held() {
    // lifting straight up: every ground contact separates; a finger pushing along x cannot hold the weight
    let mut p = block(20.0);
    p.task = Screw::new(Vector3::z(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let (lifted, motion) = modes_from_twist(&p, &p.task.task_motion_twist().unwrap(), MODE_TOLERANCE).unwrap();
    assert!(lifted.environment.iter().all(|c| c.mode == ContactMode::Separating));
    assert!(motion.iter().all(|m| (m.normal_velocity - 1.0).abs() < 1e-15));
    for dense in [true, false] {
        let s = solve(&lifted, &MetricSettings::default().with_dense_ipm(dense)).unwrap();
        // the task along z absorbs the weight: eta = -m g (the grasp's best is backwards)
        assert!(close(s.eta().unwrap(), -MG, 1e-7), "dense {dense}: {:?} {:?}", s.status(), s.eta());
        assert!(s.environment.iter().all(|c| c.wrench_contact == [0.0; 6]));
    }
    // a separating contact's bounds are dropped: a required 50 N changes nothing
    let mut bounded = lifted.clone();
    bounded.environment[0].fn_min_n = Some(50.0);
    assert!(close(eta(&bounded), -MG, 1e-7));
}

/// A puck on the ground spun about `+z` by two frictionless fingers forming
/// a couple `2 r F`, its one sfce ground contact at the centre.
fn puck(friction: Friction) -> GraspProblem {
    let (r, f) = (0.05, 10.0);
    let mut p = GraspProblem::new(Screw::new(Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap());
    p.fingers = vec![
        Contact::new("a", frame([r, 0.0, 0.0], [0.0, 1.0, 0.0]), ContactModel::Frictionless).with_fn_max(f),
        Contact::new("b", frame([-r, 0.0, 0.0], [0.0, -1.0, 0.0]), ContactModel::Frictionless).with_fn_max(f),
    ];
    p.environment = vec![Contact::new("g", frame([0.0, 0.0, -H], [0.0, 0.0, 1.0]), ContactModel::Sfce(friction))];
    p.external = Wrench::new(Vector3::new(0.0, 0.0, -MG), Vector3::zeros());
    p
}

#[test]
fn a_spun_puck_loses_its_torsional_friction_and_a_binding_torsion_cap_limits_it() {
    let (mu, e_n, couple) = (0.5, 0.02, 2.0 * 0.05 * 10.0);
    let free = Friction::isotropic(mu, e_n);
    let capped = free.with_torsion_cap(0.004); // below mu e_n = 0.01 m: it binds
    for (fr, torsion) in [(free, mu * e_n), (capped, 0.004)] {
        let sticking = puck(fr);
        assert!(
            close(eta(&sticking), couple + torsion * MG, 1e-7),
            "sticking: {} (sigma {:?})",
            eta(&sticking),
            fr.sigma_m
        );
        let (spun, motion) = modes_from_twist(&sticking, &sticking.task.task_motion_twist().unwrap(), 1e-9).unwrap();
        assert!(near3(slip_of(&spun.environment[0]), [0.0, 0.0, 1.0]), "{:?}", spun.environment[0].mode);
        assert!(near3(motion[0].slip, [0.0, 0.0, 1.0]));
        let s = solve(&spun, &MetricSettings::default()).unwrap();
        assert!(
            close(s.eta().unwrap(), couple - torsion * MG, 1e-7),
            "sliding: {:?} (sigma {:?})",
            s.eta(),
            fr.sigma_m
        );
        let w = s.environment[0].wrench_contact;
        assert!(close(w[5], -torsion * w[2], 1e-9) && close(w[2], MG, 1e-9), "{w:?}");
    }
    // a cap above mu e_n changes nothing
    assert!(close(eta(&puck(free.with_torsion_cap(0.05))), couple + mu * e_n * MG, 1e-7));
}

#[test]
fn the_torsion_cap_binds_with_the_ellipse_on_a_finger() {
    // Two sfce fingers squeezing a free block along y with fn_max 10 N each,
    // task a moment about y (their common normal): each finger's m_n is
    // capped at sigma f_n, so eta = 2 sigma fn_max with the cap binding
    // (sigma < mu e_n), 2 mu e_n fn_max without.
    let (mu, e_n) = (0.4, 0.03);
    for (fr, per_n) in
        [(Friction::isotropic(mu, e_n), mu * e_n), (Friction::isotropic(mu, e_n).with_torsion_cap(0.005), 0.005)]
    {
        let mut p = GraspProblem::new(Screw::new(Vector3::y(), Vector3::zeros(), Pitch::Infinite).unwrap());
        p.fingers = vec![
            Contact::new("l", frame([0.0, -0.04, 0.0], [0.0, 1.0, 0.0]), ContactModel::Sfce(fr)).with_fn_max(10.0),
            Contact::new("r", frame([0.0, 0.04, 0.0], [0.0, -1.0, 0.0]), ContactModel::Sfce(fr)).with_fn_max(10.0),
        ];
        let s = solve(&p, &MetricSettings::default()).unwrap();
        assert!(close(s.eta().unwrap(), 2.0 * per_n * 10.0, 1e-7), "{:?} (sigma {:?})", s.eta(), fr.sigma_m);
        for c in &s.fingers {
            assert!(c.wrench_contact[5].abs() <= per_n * c.wrench_contact[2] + 1e-9, "{c:?}");
        }
    }
}

/// The cuboid at alpha = 0 with its whole bottom face on the ground: the
/// pivot edge `e1, e2` (x = -L/2) and the far edge `f1, f2` (x = +L/2).
fn cuboid_on_its_face(task: CuboidTask) -> GraspProblem {
    let mut p = cuboid(0.0, 0.06, task);
    let ground = p.environment[0].model;
    for (name, y) in [("f1", CUB_W / 2.0), ("f2", -CUB_W / 2.0)] {
        p.environment.push(Contact::new(
            name,
            contact_frame(Vector3::new(CUB_L / 2.0, y, -CUB_H / 2.0), Vector3::z(), None).unwrap(),
            ground,
        ));
    }
    p
}

#[test]
fn lifting_about_the_pivot_edge_separates_the_far_edge() {
    let p = cuboid_on_its_face(CuboidTask::Lift);
    let (moded, motion) = modes_from_twist(&p, &p.task.task_motion_twist().unwrap(), MODE_TOLERANCE).unwrap();
    let modes: Vec<ContactMode> = moded.environment.iter().map(|c| c.mode).collect();
    assert_eq!(modes, [ContactMode::Sticking, ContactMode::Sticking, ContactMode::Separating, ContactMode::Separating]);
    // the far edge rises at L = 0.3 m per rad of lift
    assert!((motion[2].normal_velocity - CUB_L).abs() < 1e-12 && motion[0].normal_velocity.abs() < 1e-15);
    let with_modes = solve(&moded, &MetricSettings::default()).unwrap();
    let edge_only = solve(&cuboid(0.0, 0.06, CuboidTask::Lift), &MetricSettings::default()).unwrap();
    assert!(close(with_modes.eta().unwrap(), edge_only.eta().unwrap(), 1e-8));
    // the paper's model lets the far edge push the lifted end up (as far as the weight and the fingers' friction allow)
    assert!(eta(&p) > with_modes.eta().unwrap() + 1.0, "{} vs {}", eta(&p), with_modes.eta().unwrap());
    assert!(with_modes.environment[2].wrench_contact == [0.0; 6]);
}

#[test]
fn lowering_into_the_ground_is_blocked_without_a_solve() {
    let p = cuboid_on_its_face(CuboidTask::Lower);
    let (moded, _) = modes_from_twist(&p, &p.task.task_motion_twist().unwrap(), MODE_TOLERANCE).unwrap();
    let s = solve(&moded, &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Blocked { contacts: vec!["f1".into(), "f2".into()] });
    assert_eq!(s.status().as_str(), "blocked");
    assert_eq!((s.eta(), s.solver, s.iterations), (None, SolverUsed::None, 0));
    let kinds: Vec<ModeKind> = s.modes.iter().map(|m| m.mode).collect();
    assert_eq!(kinds, [ModeKind::Sticking, ModeKind::Sticking, ModeKind::Blocked, ModeKind::Blocked]);
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["status"], "blocked");
    assert_eq!(json["contacts"], serde_json::json!(["f1", "f2"]));
    assert_eq!(json["modes"][2]["mode"], "blocked");
    assert!(json["eta"].is_null());
    // the wrench-space probes refuse a blocked problem, naming the field
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let err = solver.ray(&moded, &Vector6::zeros(), &p.task.unit_wrench().to_vector()).unwrap_err();
    assert!(err.to_string().starts_with("environment[2].mode:"), "{err}");
}

#[test]
fn the_wrench_space_probes_see_the_modes() {
    let sliding = with_slip(block(20.0), [1.0, 0.0, 0.0]);
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let unit = sliding.task.unit_wrench().to_vector();
    let Probe::Optimal { value, .. } = solver.ray(&sliding, &Vector6::zeros(), &unit).unwrap() else { panic!() };
    assert!(close(value, 20.0 - MU * MG, 1e-7), "{value}");
    assert!(solver.contains(&sliding, &(unit * (20.0 - MU * MG - 0.01))).unwrap());
    assert!(!solver.contains(&sliding, &(unit * (20.0 - MU * MG + 0.01))).unwrap());
    // the sticking model contains the wrench the sliding model does not
    assert!(solver.contains(&block(20.0), &(unit * (20.0 - MU * MG + 0.01))).unwrap());
}

#[test]
fn modes_are_validated_where_they_cannot_apply() {
    let err = |p: &GraspProblem| solve(p, &MetricSettings::default()).unwrap_err().to_string();
    let mut p = block(20.0);
    p.fingers[0].mode = ContactMode::Separating;
    assert!(
        err(&p).starts_with("finger[0].mode: is \"separating\", but a finger moves with the object"),
        "{}",
        err(&p)
    );
    let mut p = block(20.0);
    let hinge = ContactModel::Fixed([Component::Free; 6]);
    p.environment.push(Contact::new("hinge", frame([0.0; 3], [0.0, 0.0, 1.0]), hinge).with_mode(ContactMode::Blocked));
    assert!(err(&p).starts_with("environment[2].mode: is \"blocked\", but a fixed support"), "{}", err(&p));
    let p = with_slip(block(20.0), [0.0, 0.0, 1.0]);
    assert!(err(&p).starts_with("environment[0].slip: [s_t, s_o] must not be zero"), "{}", err(&p));
    let p = with_slip(block(20.0), [f64::NAN, 1.0, 0.0]);
    assert!(err(&p).starts_with("environment[0].slip: entry 0 must be a finite number"), "{}", err(&p));
    let mut p = block(20.0);
    p.environment[1].model = ContactModel::Pcwf(Friction::isotropic(MU, 1.0).with_torsion_cap(0.01));
    assert!(err(&p).starts_with("environment[1].sigma: the torsion cap is read by sfce only"), "{}", err(&p));
    let mut p = puck(Friction::isotropic(0.5, 0.02).with_torsion_cap(-1.0));
    assert!(err(&p).starts_with("environment[0].sigma: must be a finite length >= 0"), "{}", err(&p));
    p.environment[0].model = ContactModel::Sfce(Friction::isotropic(0.5, 0.02));
    let bad = Twist::new(Vector3::new(f64::INFINITY, 0.0, 0.0), Vector3::zeros());
    assert!(modes_from_twist(&p, &bad, 1e-9).unwrap_err().to_string().starts_with("task.twist: must be finite"));
    assert!(modes_from_twist(&p, &Twist::default(), -1.0).is_err());
}

#[test]
fn structure_reuse_follows_modes_and_slips() {
    // a slip direction is data, a mode is structure: reuse must give what fresh solves give
    let f = 20.0;
    let mut reuse = MetricSolver::new(MetricSettings::default().with_dense_ipm(false)).unwrap();
    // one ground contact alone cannot take the friction's moment: infeasible
    let mut separating = block(f);
    separating.environment[1].mode = ContactMode::Separating;
    assert_eq!(*solve(&separating, &MetricSettings::default()).unwrap().status(), MetricStatus::Infeasible);
    let problems = [
        with_slip(block(f), [1.0, 0.0, 0.0]),
        with_slip(block(f), [-1.0, 0.0, 0.0]),
        with_slip(block(f), [1.0, 1.0, 0.0]),
        block(f),
        separating,
        with_slip(block(f), [1.0, 0.0, 0.0]),
    ];
    for (k, p) in problems.iter().enumerate() {
        let fresh = solve(p, &MetricSettings::default().with_dense_ipm(false)).unwrap();
        let reused = reuse.solve(p).unwrap();
        assert_eq!(fresh.status(), reused.status(), "problem {k}");
        match (fresh.eta(), reused.eta()) {
            (Some(a), Some(b)) => assert!(close(a, b, 1e-8), "problem {k}: {a} vs {b}"),
            (a, b) => assert_eq!(a, b, "problem {k}"),
        }
    }
    // the same counts of bound rows on different contacts are different structures
    let mut a = block(f);
    a.environment[0].fn_max_n = Some(100.0);
    let mut b = block(f);
    b.environment[1].fn_max_n = Some(100.0);
    for p in [a, b] {
        let fresh = solve(&p, &MetricSettings::default().with_dense_ipm(false)).unwrap();
        assert!(close(reuse.solve(&p).unwrap().eta().unwrap(), fresh.eta().unwrap(), 1e-8));
    }
}

/// Random fingers (every model, with bounds) and environment contacts
/// (pcwf and sfce, some with a torsion cap, with `fn_max` so that nothing is
/// unbounded), each environment contact with a random slip. When written:
/// 99 of 200 optimal in both models, 33 optimal only when sticking, 68 infeasible in both.
fn problem_with_slips() -> impl Strategy<Value = (GraspProblem, Vec<[f64; 3]>)> {
    let finger = (point(), unit_vec(), 0..3usize, 0.1..1.0f64, 0.01..0.08f64, 2.0..40.0f64);
    let env = (
        point(),
        unit_vec(),
        any::<bool>(),
        0.1..1.0f64,
        0.3..2.0f64,
        0.01..0.08f64,
        prop::option::of(0.001..0.05f64),
        5.0..50.0f64,
    );
    let slip = (-1.0..1.0f64, -1.0..1.0f64, -20.0..20.0f64);
    (
        unit_vec(),
        point(),
        prop_oneof![Just(Pitch::Infinite), Just(Pitch::Finite(0.0)), (-0.1..0.1f64).prop_map(Pitch::Finite)],
        prop::collection::vec(finger, 3..6),
        prop::collection::vec((env, slip), 1..4),
        (unit_vec(), 0.0..1.0f64),
    )
        .prop_map(|(l, q, h, fingers, env, (g, mg))| {
            let mut p = GraspProblem::new(Screw::new(l, q, h).unwrap());
            p.fingers = fingers
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, kind, mu, e_n, fn_max))| {
                    let fr = Friction::isotropic(mu, e_n);
                    let model = [ContactModel::Sfce(fr), ContactModel::Pcwf(fr), ContactModel::Frictionless][kind];
                    Contact::new(format!("c{i}"), contact_frame(pt, n, None).unwrap(), model).with_fn_max(fn_max)
                })
                .collect();
            let mut slips = Vec::new();
            p.environment = env
                .into_iter()
                .enumerate()
                .map(|(i, ((pt, n, sfce, mu, e_t, e_n, sigma, fn_max), (st, so, wn)))| {
                    let fr = Friction { mu, e_t, e_o: 1.0, e_n_m: e_n, sigma_m: sigma.filter(|_| sfce) };
                    let model = if sfce { ContactModel::Sfce(fr) } else { ContactModel::Pcwf(fr) };
                    slips.push([st + 0.05, so, wn]);
                    Contact::new(format!("e{i}"), contact_frame(pt, n, None).unwrap(), model).with_fn_max(fn_max)
                })
                .collect();
            p.external = Wrench::new(g * mg, Vector3::zeros());
            (p, slips)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0913), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_sliding_contact_never_raises_eta((p, slips) in problem_with_slips()) {
        let mut sliding = p.clone();
        for (c, slip) in sliding.environment.iter_mut().zip(&slips) {
            c.mode = ContactMode::Sliding { slip: *slip };
        }
        let stick = solve(&p, &MetricSettings::default()).unwrap();
        let slide = solve(&sliding, &MetricSettings::default()).unwrap();
        match (stick.eta(), slide.eta()) {
            (Some(a), Some(b)) => prop_assert!(b <= a + 1e-7 * (1.0 + a.abs()), "sliding {} above sticking {}", b, a),
            (None, Some(b)) => prop_assert!(false, "sticking {:?} but sliding optimal at {}", stick.status(), b),
            (_, None) => prop_assert_eq!(slide.status(), &MetricStatus::Infeasible),
        }
        if let Some(e) = slide.eta() {
            // every sliding wrench opposes its slip on the cone's boundary (or the cap), and equilibrium holds
            let mut total = sliding.external.to_vector();
            for (c, w) in sliding.environment.iter().zip(&slide.environment) {
                let f = w.wrench_contact;
                let ContactMode::Sliding { slip } = c.mode else { unreachable!() };
                let (ContactModel::Sfce(fr) | ContactModel::Pcwf(fr)) = c.model else { unreachable!() };
                let dissipation = f[0] * slip[0] + f[1] * slip[1] + f[5] * slip[2];
                prop_assert!(dissipation <= 1e-9 * (1.0 + f[2]), "{}: f . s = {}", c.name, dissipation);
                let u = ((f[0] / fr.e_t).powi(2) + (f[1] / fr.e_o).powi(2) + (f[5] / fr.e_n_m).powi(2)).sqrt();
                let capped = fr.sigma_m.is_some_and(|s| (f[5].abs() - s * f[2]).abs() <= 1e-9 * (1.0 + f[2]));
                prop_assert!(capped || (u - fr.mu * f[2]).abs() <= 1e-7 * (1.0 + f[2]), "{}: off the boundary", c.name);
                total += Vector6::from_column_slice(&w.wrench_body);
            }
            for w in &slide.fingers {
                total += Vector6::from_column_slice(&w.wrench_body);
            }
            let residual = (total - sliding.task.unit_wrench().to_vector() * e).norm();
            prop_assert!(residual <= 1e-6 * (1.0 + e.abs()), "equilibrium residual {}", residual);
        }
    }
}
