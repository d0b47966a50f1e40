//! The dense interior-point method against clarabel alone: on the paper's
//! three problem kinds over their whole grids (the slide also with its edge
//! sliding, docs/contact-modes.md), and on random problems with external wrenches
//! and fixed supports, and with sliding environment contacts and torsion
//! caps (proptest, fixed seed). Both must
//! give the same status and `eta` to 1e-7 relative; the dense method must
//! answer every optimal door pose and all but a few optimal cuboid poses
//! itself (that is what makes the solves fast; a degenerate pose where it
//! stalls near the end goes to clarabel), and never a non-optimal one.

mod common;

use common::strategies::{point, unit_vec};
use common::*;
use grasp_metric::prelude::*;
use nalgebra::Vector3;
use proptest::prelude::*;

fn both(p: &GraspProblem) -> (Solution, Solution) {
    let dense = solve(p, &MetricSettings::default()).unwrap();
    let clarabel = solve(p, &MetricSettings::default().with_dense_ipm(false)).unwrap();
    (dense, clarabel)
}

fn assert_agree(label: &str, dense: &Solution, clarabel: &Solution) {
    assert_eq!(dense.status(), clarabel.status(), "{label}: status");
    assert_ne!(clarabel.solver, SolverUsed::DenseIpm, "{label}: dense_ipm = false still used it");
    if let (Some(a), Some(b)) = (dense.eta(), clarabel.eta()) {
        assert!((a - b).abs() <= 1e-7 * (1.0 + b.abs()), "{label}: dense {a} vs clarabel {b}");
    }
    if *dense.status() != MetricStatus::Optimal {
        assert_ne!(dense.solver, SolverUsed::DenseIpm, "{label}: the dense method answered a non-optimal problem");
    }
}

#[test]
fn door_handle_grid() {
    for x_c in [0.0, 0.02, 0.05, 0.1, 0.15, 0.2] {
        for deg in (0..=60).step_by(5) {
            let p = door(x_c, f64::to_radians(f64::from(deg)));
            let (d, c) = both(&p);
            let label = format!("door x_c={x_c} theta={deg}");
            assert_agree(&label, &d, &c);
            assert_eq!(d.solver, SolverUsed::DenseIpm, "{label}");
        }
    }
}

#[test]
fn cuboid_pivot_and_slide_grids() {
    let (mut optimal, mut infeasible, mut declined) = (0, 0, 0);
    for task in [CuboidTask::Lift, CuboidTask::Lower, CuboidTask::PlusX, CuboidTask::MinusX] {
        for x_e in [0.0, 0.06, 0.12] {
            for deg in (0..=90).step_by(3) {
                let p = cuboid(f64::to_radians(f64::from(deg)), x_e, task);
                let (d, c) = both(&p);
                let label = format!("cuboid {task:?} x_E={x_e} alpha={deg}");
                assert_agree(&label, &d, &c);
                if *d.status() == MetricStatus::Optimal {
                    optimal += 1;
                    if d.solver != SolverUsed::DenseIpm {
                        declined += 1;
                    }
                } else {
                    infeasible += 1;
                }
            }
        }
    }
    // Both kinds of pose occur on these grids (350 optimal, 22 not, when written).
    assert!(optimal > 300 && infeasible > 10, "{optimal} optimal, {infeasible} not");
    // One pose (+X, x_E = 0, alpha = 33 deg) went to clarabel when written.
    assert!(declined * 100 <= optimal, "the dense method declined {declined} of {optimal} optimal poses");
}

#[test]
fn cuboid_slide_grid_with_the_edge_sliding() {
    let (mut optimal, mut infeasible, mut declined) = (0, 0, 0);
    for task in [CuboidTask::PlusX, CuboidTask::MinusX] {
        for x_e in [0.0, 0.06, 0.12] {
            for deg in (0..=90).step_by(3) {
                let p = with_task_modes(&cuboid(f64::to_radians(f64::from(deg)), x_e, task));
                assert!(p.environment.iter().all(|c| matches!(c.mode, ContactMode::Sliding { .. })));
                let (d, c) = both(&p);
                let label = format!("sliding cuboid {task:?} x_E={x_e} alpha={deg}");
                assert_agree(&label, &d, &c);
                if *d.status() == MetricStatus::Optimal {
                    optimal += 1;
                    declined += usize::from(d.solver != SolverUsed::DenseIpm);
                } else {
                    infeasible += 1;
                }
            }
        }
    }
    // 152 optimal, 34 infeasible, one declined when written
    assert!(optimal > 100 && infeasible > 5, "{optimal} optimal, {infeasible} not");
    assert!(declined * 50 <= optimal, "the dense method declined {declined} of {optimal} optimal poses");
}

fn component() -> impl Strategy<Value = Component> {
    prop_oneof![
        Just(Component::Free),
        (-1.0..1.0f64).prop_map(Component::Value),
        (-3.0..0.0f64, 0.0..3.0f64).prop_map(|(min, max)| Component::Boxed { min, max }),
    ]
}

/// Fingers of every model, an external wrench, and a fixed support.
fn problem() -> impl Strategy<Value = GraspProblem> {
    let finger = (point(), unit_vec(), 0..3usize, 0.1..1.0f64, 0.01..0.08f64, 2.0..40.0f64, 0.0..1.0f64);
    (
        unit_vec(),
        point(),
        prop::collection::vec(finger, 2..5),
        (unit_vec(), 0.0..3.0f64),
        prop::collection::vec(component(), 6),
        any::<bool>(),
    )
        .prop_map(|(l, q, fingers, (f_dir, f_mag), comps, with_support)| {
            let mut p = GraspProblem::new(Screw::new(l, q, Pitch::Infinite).unwrap());
            p.fingers = fingers
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, kind, mu, e_n, fn_max, fn_min_frac))| {
                    let fr = Friction { mu, e_t: 1.0, e_o: 1.0, e_n_m: e_n, sigma_m: None };
                    let model = match kind {
                        0 => ContactModel::Sfce(fr),
                        1 => ContactModel::Pcwf(fr),
                        _ => ContactModel::Frictionless,
                    };
                    let c =
                        Contact::new(format!("c{i}"), contact_frame(pt, n, None).unwrap(), model).with_fn_max(fn_max);
                    if i == 0 {
                        c.with_fn_min(fn_min_frac * fn_max * 0.2)
                    } else {
                        c
                    }
                })
                .collect();
            p.external = Wrench::new(f_dir * f_mag, Vector3::zeros());
            if with_support {
                let comps: [Component; 6] = comps.try_into().unwrap();
                p.environment =
                    vec![Contact::new("support", contact_frame(q, l, None).unwrap(), ContactModel::Fixed(comps))];
            }
            p
        })
}

/// Sfce and pcwf fingers (some sfce with a torsion cap) and one to three
/// sliding environment contacts (pcwf or sfce, random slip and spin), an
/// external wrench (119 optimal, 118 of them answered by the dense method,
/// and 81 infeasible of 200 when written).
fn sliding_problem() -> impl Strategy<Value = GraspProblem> {
    let finger = (
        point(),
        unit_vec(),
        any::<bool>(),
        0.1..1.0f64,
        0.01..0.08f64,
        prop::option::of(0.001..0.05f64),
        2.0..40.0f64,
    );
    let env = (
        point(),
        unit_vec(),
        any::<bool>(),
        0.1..1.0f64,
        0.01..0.08f64,
        (-1.0..1.0f64, -1.0..1.0f64, -20.0..20.0f64),
        5.0..60.0f64,
    );
    (
        unit_vec(),
        point(),
        prop::collection::vec(finger, 3..6),
        prop::collection::vec(env, 1..4),
        (unit_vec(), 0.0..1.0f64),
    )
        .prop_map(|(l, q, fingers, env, (f_dir, f_mag))| {
            let mut p = GraspProblem::new(Screw::new(l, q, Pitch::Infinite).unwrap());
            p.fingers = fingers
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, sfce, mu, e_n, sigma, fn_max))| {
                    let fr = Friction { mu, e_t: 1.0, e_o: 1.0, e_n_m: e_n, sigma_m: sigma.filter(|_| sfce) };
                    let model = if sfce { ContactModel::Sfce(fr) } else { ContactModel::Pcwf(fr) };
                    Contact::new(format!("c{i}"), contact_frame(pt, n, None).unwrap(), model).with_fn_max(fn_max)
                })
                .collect();
            p.environment = env
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, sfce, mu, e_n, (st, so, wn), fn_max))| {
                    let fr = Friction::isotropic(mu, e_n);
                    let model = if sfce { ContactModel::Sfce(fr) } else { ContactModel::Pcwf(fr) };
                    Contact::new(format!("e{i}"), contact_frame(pt, n, None).unwrap(), model)
                        .with_fn_max(fn_max)
                        .with_mode(ContactMode::Sliding { slip: [st + 0.05, so, wn] })
                })
                .collect();
            p.external = Wrench::new(f_dir * f_mag, Vector3::zeros());
            p
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(0x1f3d_2026), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_dense_method_and_clarabel_agree_with_sliding_contacts(p in sliding_problem()) {
        let (d, c) = both(&p);
        prop_assert_eq!(&d.status(), &c.status());
        if let (Some(a), Some(b)) = (d.eta(), c.eta()) {
            prop_assert!((a - b).abs() <= 1e-7 * (1.0 + b.abs()), "dense {} vs clarabel {}", a, b);
        }
        if *d.status() != MetricStatus::Optimal {
            prop_assert_ne!(d.solver, SolverUsed::DenseIpm);
        }
    }

    #[test]
    fn the_dense_method_and_clarabel_agree(p in problem()) {
        let (d, c) = both(&p);
        prop_assert_eq!(&d.status(), &c.status());
        if let (Some(a), Some(b)) = (d.eta(), c.eta()) {
            prop_assert!((a - b).abs() <= 1e-7 * (1.0 + b.abs()), "dense {} vs clarabel {}", a, b);
        }
        if *d.status() != MetricStatus::Optimal {
            prop_assert_ne!(d.solver, SolverUsed::DenseIpm);
        }
    }
}
