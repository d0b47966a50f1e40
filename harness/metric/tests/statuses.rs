//! Every outcome of docs/metric.md, each with its expected status and value.

mod common;

use common::*;
use grasp_metric::prelude::*;
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};

/// The cuboid held in the air by its two fingers only (no ground).
fn cuboid_in_the_air(fn_max: f64) -> GraspProblem {
    let mut p = cuboid(0.0, 0.06, CuboidTask::Lift);
    p.environment.clear();
    for c in &mut p.fingers {
        c.fn_max_n = Some(fn_max);
    }
    p
}

#[test]
fn a_grasp_too_weak_for_the_weight_is_infeasible() {
    // Friction can lift at most 2 * mu * fn_max = 2 * 0.15 * 25 = 7.5 N < 9.81 N.
    let s = solve(&cuboid_in_the_air(25.0), &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Infeasible);
    assert_eq!(s.eta(), None, "infeasible is never reported with a number");
    assert!(s.fingers.is_empty());
    // The dense method declines (it cannot certify infeasibility); clarabel
    // decides, and the iterations count both.
    assert_eq!(s.solver, SolverUsed::Clarabel);
    let c = solve(&cuboid_in_the_air(25.0), &MetricSettings::default().with_dense_ipm(false)).unwrap();
    assert_eq!(*c.status(), MetricStatus::Infeasible);
    assert!(s.iterations > c.iterations, "{} vs {}", s.iterations, c.iterations);
}

#[test]
fn a_grasp_just_too_weak_is_still_infeasible() {
    // The threshold is 9.81 / (2 * 0.15) = 32.7 N; just below it.
    for fn_max in [32.6, 32.69] {
        let s = solve(&cuboid_in_the_air(fn_max), &MetricSettings::default()).unwrap();
        assert_eq!(*s.status(), MetricStatus::Infeasible, "fn_max = {fn_max}");
    }
    // Just above it the grasp holds, with a small eta, and both solvers agree on it.
    let s = solve(&cuboid_in_the_air(33.5), &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Optimal);
    let c = solve(&cuboid_in_the_air(33.5), &MetricSettings::default().with_dense_ipm(false)).unwrap();
    assert_eq!(c.solver, SolverUsed::Clarabel);
    assert!((s.eta().unwrap() - c.eta().unwrap()).abs() < 1e-7, "{:?} vs {:?}", s.eta(), c.eta());
}

#[test]
fn a_free_support_component_along_the_task_is_unbounded_and_named() {
    // A slider whose x force is free; the task pushes along x.
    let task = Screw::new(Vector3::x(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let mut p = GraspProblem::new(task);
    let frame = contact_frame(Vector3::new(-0.1, 0.0, 0.0), Vector3::x(), None).unwrap();
    p.fingers = vec![Contact::new("pusher", frame, ContactModel::Frictionless).with_fn_max(10.0)];
    let mut slider = [Component::Value(0.0); 6];
    slider[0] = Component::Free;
    slider[2] = Component::Free;
    p.environment = vec![Contact::new("slider", Isometry3::identity(), ContactModel::Fixed(slider))];
    let s = solve(&p, &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Unbounded { supports: vec!["slider".to_string()] });
    assert_eq!(s.eta(), None);
}

#[test]
fn an_unbounded_cone_along_the_task_is_unbounded_and_named() {
    // A frictionless support with no upper bound pushing along the task.
    let task = Screw::new(Vector3::x(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let mut p = GraspProblem::new(task);
    let frame = contact_frame(Vector3::new(-0.1, 0.0, 0.0), Vector3::x(), None).unwrap();
    p.environment = vec![Contact::new("wall", frame, ContactModel::Frictionless)];
    let s = solve(&p, &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Unbounded { supports: vec!["wall".to_string()] });
}

/// One frictionless finger at the origin pushing along +x, held by a
/// one-joint manipulator: `J` maps the joint rate to the contact point's
/// twist in `{c}`, whose z axis is the normal +x. With `J = [0, 0, -0.5, 0, 0, 0]^T`
/// the joint torque is `tau = J^T f + g = -0.5 f_n + g`.
fn torque_limited(g: f64, tau_min: f64, tau_max: f64) -> GraspProblem {
    let task = Screw::new(Vector3::x(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let mut p = GraspProblem::new(task);
    let frame = contact_frame(Vector3::zeros(), Vector3::x(), None).unwrap();
    p.fingers = vec![Contact::new("tip", frame, ContactModel::Frictionless).with_fn_max(100.0)];
    p.manipulators = vec![Manipulator {
        finger: 0,
        jacobian: DMatrix::from_column_slice(6, 1, &[0.0, 0.0, -0.5, 0.0, 0.0, 0.0]),
        gravity_torque_nm: DVector::from_element(1, g),
        torque_min_nm: DVector::from_element(1, tau_min),
        torque_max_nm: DVector::from_element(1, tau_max),
    }];
    p
}

#[test]
fn only_the_joint_torque_limit_binds_and_its_sign_is_physical() {
    // tau = -0.5 f_n in [-1, 3]: f_n <= 2. With the paper's -J^T sign it would be 6.
    let s = solve(&torque_limited(0.0, -1.0, 3.0), &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Optimal);
    assert!((s.eta().unwrap() - 2.0).abs() < 1e-6, "eta {:?}", s.eta());
    assert!((s.joint_torques[0].torque_nm[0] + 1.0).abs() < 1e-6, "the lower limit binds: {:?}", s.joint_torques);
    assert!(s.fingers[0].wrench_contact[2] < 100.0 - 1e-3, "fn_max does not bind");
    // The gravity torque shifts the window: -0.5 f_n + 0.5 >= -1 gives f_n <= 3.
    let s = solve(&torque_limited(0.5, -1.0, 3.0), &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - 3.0).abs() < 1e-6, "eta {:?}", s.eta());
    assert!((s.joint_torques[0].torque_nm[0] + 1.0).abs() < 1e-6);
}

#[test]
fn a_torque_window_that_excludes_zero_force_needs_a_push() {
    // tau = -0.5 f_n in [-4, -3] forces 6 <= f_n <= 8: eta = 8.
    let s = solve(&torque_limited(0.0, -4.0, -3.0), &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - 8.0).abs() < 1e-6);
}

#[test]
fn a_negative_eta_is_a_result() {
    // A pivot lift at x_E = 0 near the ground cannot overcome the weight.
    let s = solve(&cuboid(f64::to_radians(10.0), 0.0, CuboidTask::Lift), &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Optimal);
    assert!(s.eta().unwrap() < 0.0);
}

#[test]
fn a_minimum_normal_force_is_respected() {
    // The screwdriver tip must press at least 5 N: pcwf support with fn_min, task a
    // force along -n (pulling away) is then bounded by what the finger can pull... here
    // the finger pushes along +x against a tip that must carry >= 5 N.
    let task = Screw::new(Vector3::x(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let mut p = GraspProblem::new(task);
    let finger = contact_frame(Vector3::new(-0.1, 0.0, 0.0), Vector3::x(), None).unwrap();
    let tip = contact_frame(Vector3::new(0.1, 0.0, 0.0), -Vector3::x(), None).unwrap();
    p.fingers = vec![Contact::new("hand", finger, ContactModel::Frictionless).with_fn_max(12.0)];
    p.environment = vec![Contact::new("tip", tip, ContactModel::Frictionless).with_fn_min(5.0)];
    let s = solve(&p, &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - 7.0).abs() < 1e-6, "12 N push less the 5 N the tip must take: {:?}", s.eta());
    assert!((s.environment[0].wrench_contact[2] - 5.0).abs() < 1e-6);
}

#[test]
fn boxed_support_components_are_respected() {
    // A door hinge whose z moment is boxed in [-0.05, 0.05] instead of a spring value.
    let mut p = door(0.05, 0.0);
    if let ContactModel::Fixed(ref mut comps) = p.environment[0].model {
        comps[5] = Component::Boxed { min: -0.05, max: 0.05 };
    }
    let s = solve(&p, &MetricSettings::default()).unwrap();
    // The hinge helps with up to 0.05 N·m about -z (mz = -0.05).
    assert!((s.eta().unwrap() - (1.08 + 0.05)).abs() < 1e-6, "{:?}", s.eta());
}

#[test]
fn a_solver_that_stops_early_never_reports_its_own_status_as_the_answer() {
    // Two iterations are not enough for clarabel to decide anything: the
    // phase-one problem must classify the outcome.
    let starved = MetricSettings::default().with_max_iter(2);
    let s = solve(&cuboid_in_the_air(25.0), &starved).unwrap();
    assert_eq!(*s.status(), MetricStatus::Infeasible);
    let s = solve(&door(0.05, 0.2), &starved).unwrap();
    assert_eq!(*s.status(), MetricStatus::Optimal);
    assert!((s.eta().unwrap() - (1.08 - 0.12)).abs() < 1e-6);
}
