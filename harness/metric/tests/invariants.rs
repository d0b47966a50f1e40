//! Invariants of the metric as property tests (proptest):
//! - a rigid transform of the whole problem leaves `eta` unchanged;
//! - scaling every force bound by k, with no external wrench and no held
//!   values, scales `eta` by k;
//! - adding a contact never lowers `eta`;
//! - the returned wrenches satisfy every cone, bound and the equilibrium.

mod common;

use common::strategies::{point, unit_vec};
use common::*;
use grasp_metric::prelude::*;
use nalgebra::Vector6;
use proptest::prelude::*;

fn contact(name: String) -> impl Strategy<Value = Contact> {
    (point(), unit_vec(), 0..3usize, 0.1..1.0f64, 0.3..2.0f64, 0.3..2.0f64, 0.01..0.08f64, 2.0..40.0f64).prop_map(
        move |(p, n, kind, mu, e_t, e_o, e_n, fn_max)| {
            let frame = contact_frame(p, n, None).unwrap();
            let fr = Friction { mu, e_t, e_o, e_n_m: e_n, sigma_m: None };
            let model = match kind {
                0 => ContactModel::Sfce(fr),
                1 => ContactModel::Pcwf(fr),
                _ => ContactModel::Frictionless,
            };
            Contact::new(name.clone(), frame, model).with_fn_max(fn_max)
        },
    )
}

fn task() -> impl Strategy<Value = Screw> {
    (unit_vec(), point(), prop_oneof![Just(None), (-0.1..0.1f64).prop_map(Some)])
        .prop_map(|(l, q, h)| Screw::new(l, q, h.map_or(Pitch::Infinite, Pitch::Finite)).unwrap())
}

fn problem() -> impl Strategy<Value = GraspProblem> {
    (task(), prop::collection::vec(0..1u8, 2..5)).prop_flat_map(|(task, slots)| {
        let contacts: Vec<_> = (0..slots.len()).map(|i| contact(format!("c{i}"))).collect();
        contacts.prop_map(move |fingers| {
            let mut p = GraspProblem::new(task);
            p.fingers = fingers;
            p
        })
    })
}

fn isometry() -> impl Strategy<Value = nalgebra::Isometry3<f64>> {
    (point(), unit_vec(), -3.0..3.0f64)
        .prop_map(|(t, axis, angle)| iso([t.x * 5.0, t.y * 5.0, t.z * 5.0], axis.into(), angle))
}

fn eta_of(p: &GraspProblem) -> (MetricStatus, f64) {
    let s = solve(p, &MetricSettings::default()).unwrap();
    (s.status().clone(), s.eta().unwrap_or(f64::NAN))
}

/// Checks cones, bounds and equilibrium of a solution to 1e-6 relative.
fn check_solution(p: &GraspProblem, s: &Solution) {
    let scale = 1.0
        + s.fingers
            .iter()
            .chain(s.environment.iter())
            .map(|c| c.wrench_contact.iter().fold(0.0f64, |m, v| m.max(v.abs())))
            .fold(0.0, f64::max);
    let tol = 1e-6 * scale;
    let mut total = p.external.to_vector();
    for (c, w) in p.fingers.iter().chain(p.environment.iter()).zip(s.fingers.iter().chain(s.environment.iter())) {
        let f = w.wrench_contact;
        match c.model {
            ContactModel::Sfce(fr) => {
                let u = ((f[0] / fr.e_t).powi(2) + (f[1] / fr.e_o).powi(2) + (f[5] / fr.e_n_m).powi(2)).sqrt();
                assert!(u <= fr.mu * f[2] + tol, "{}: sfce cone {u} > {}", c.name, fr.mu * f[2]);
                assert!(f[3].abs() < tol && f[4].abs() < tol);
            }
            ContactModel::Pcwf(fr) => {
                let u = ((f[0] / fr.e_t).powi(2) + (f[1] / fr.e_o).powi(2)).sqrt();
                assert!(u <= fr.mu * f[2] + tol, "{}: pcwf cone", c.name);
                assert!(f[3].abs() < tol && f[4].abs() < tol && f[5].abs() < tol);
            }
            ContactModel::Frictionless => {
                assert!(f[2] >= -tol);
                for k in [0, 1, 3, 4, 5] {
                    assert!(f[k].abs() < tol);
                }
            }
            ContactModel::Fixed(_) => {}
        }
        if let Some(max) = c.fn_max_n {
            assert!(f[2] <= max + tol, "{}: f_n {} above {max}", c.name, f[2]);
        }
        if let Some(min) = c.fn_min_n {
            assert!(f[2] >= min - tol);
        }
        let body = grasp_metric::wrench_adjoint(&c.body_from_contact) * Vector6::from_column_slice(&f);
        assert!((body - Vector6::from_column_slice(&w.wrench_body)).norm() < tol);
        total += body;
    }
    let expected = p.task.unit_wrench().to_vector() * s.eta().unwrap();
    assert!((total - expected).norm() < tol, "equilibrium residual {}", (total - expected).norm());
}

proptest! {
    // Deterministic: a fixed seed, so CI runs the same cases every time.
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a55_2024), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn rigid_transform_leaves_eta_unchanged(p in problem(), t in isometry()) {
        let (s0, e0) = eta_of(&p);
        let (s1, e1) = eta_of(&transformed(&p, &t));
        prop_assert_eq!(&s0, &s1);
        if s0 == MetricStatus::Optimal {
            prop_assert!((e0 - e1).abs() <= 1e-6 * (1.0 + e0.abs()), "eta {} vs {}", e0, e1);
        }
    }

    #[test]
    fn rigid_transform_of_the_cuboid_leaves_eta_unchanged(alpha in 0.0..1.5f64, t in isometry(), lift in any::<bool>()) {
        let task = if lift { CuboidTask::Lift } else { CuboidTask::MinusX };
        let p = cuboid(alpha, 0.06, task);
        let (s0, e0) = eta_of(&p);
        let (s1, e1) = eta_of(&transformed(&p, &t));
        prop_assert_eq!(&s0, &s1);
        if s0 == MetricStatus::Optimal {
            prop_assert!((e0 - e1).abs() <= 1e-6 * (1.0 + e0.abs()), "eta {} vs {}", e0, e1);
        }
    }

    #[test]
    fn scaling_every_force_bound_scales_eta(p in problem(), k in 0.1..10.0f64) {
        let mut q = p.clone();
        for c in &mut q.fingers {
            c.fn_max_n = c.fn_max_n.map(|v| v * k);
        }
        let (s0, e0) = eta_of(&p);
        let (s1, e1) = eta_of(&q);
        prop_assert_eq!(&s0, &s1);
        prop_assert!((e1 - k * e0).abs() <= 1e-6 * (1.0 + (k * e0).abs()), "eta {} * {} vs {}", e0, k, e1);
    }

    #[test]
    fn adding_a_contact_never_lowers_eta(p in problem(), extra in contact("extra".to_string())) {
        let (_, e0) = eta_of(&p);
        let mut q = p.clone();
        q.fingers.push(extra);
        let (s1, e1) = eta_of(&q);
        prop_assert_eq!(s1, MetricStatus::Optimal);
        prop_assert!(e1 >= e0 - 1e-6 * (1.0 + e0.abs()), "eta fell from {} to {}", e0, e1);
    }

    #[test]
    fn returned_wrenches_satisfy_every_constraint(p in problem()) {
        let s = solve(&p, &MetricSettings::default()).unwrap();
        prop_assert_eq!(s.status(), &MetricStatus::Optimal);
        check_solution(&p, &s);
    }

    #[test]
    fn cuboid_wrenches_satisfy_every_constraint(alpha in 0.0..1.5f64, x_e in 0.0..0.14f64, which in 0..4usize) {
        let task = [CuboidTask::Lift, CuboidTask::Lower, CuboidTask::PlusX, CuboidTask::MinusX][which];
        let p = cuboid(alpha, x_e, task);
        let s = solve(&p, &MetricSettings::default()).unwrap();
        if *s.status() == MetricStatus::Optimal {
            check_solution(&p, &s);
        } else {
            prop_assert_eq!(s.status(), &MetricStatus::Infeasible);
        }
    }

    #[test]
    fn structure_reuse_gives_the_same_answer(alphas in prop::collection::vec(0.0..1.5f64, 1..12)) {
        let mut reuse = MetricSolver::new(MetricSettings::default()).unwrap();
        for a in alphas {
            let p = cuboid(a, 0.12, CuboidTask::Lift);
            let fresh = solve(&p, &MetricSettings::default()).unwrap();
            let reused = reuse.solve(&p).unwrap();
            prop_assert_eq!(&fresh.status(), &reused.status());
            if let (Some(x), Some(y)) = (fresh.eta(), reused.eta()) {
                prop_assert!((x - y).abs() <= 1e-6 * (1.0 + x.abs()), "{} vs {}", x, y);
            }
        }
    }
}

#[test]
fn door_wrenches_satisfy_every_constraint() {
    for x_c in [0.0, 0.05, 0.2] {
        let p = door(x_c, 0.5);
        let s = solve(&p, &MetricSettings::default()).unwrap();
        check_solution(&p, &s);
    }
}
