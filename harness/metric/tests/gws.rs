//! The grasp wrench space probes (issue 7's numeric core) on the paper's
//! cuboid at alpha = 50 deg, x_E = 0.4 L, in the (f_x, f_z, tau_y) subspace.

mod common;

use common::*;
use grasp_metric::prelude::*;
use grasp_metric::{even_directions, Probe};
use nalgebra::Vector6;

const AXES: [usize; 3] = [0, 2, 4];

fn embed(v: &[f64]) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for (k, &axis) in AXES.iter().enumerate() {
        w[axis] = v[k];
    }
    w
}

fn problem() -> GraspProblem {
    cuboid(f64::to_radians(50.0), 0.12, CuboidTask::Lift)
}

#[test]
fn every_ray_boundary_point_is_on_the_boundary() {
    let p = problem();
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    for d in even_directions(3, 60) {
        let dir = embed(&d);
        let Probe::Optimal { value, wrench } = solver.ray(&p, &Vector6::zeros(), &dir).unwrap() else {
            panic!("ray {d:?} did not reach the boundary");
        };
        assert!(value > 0.0, "the origin is inside: t = {value} along {d:?}");
        assert!(solver.contains(&p, &(wrench * 0.999)).unwrap(), "0.999 p inside along {d:?}");
        assert!(!solver.contains(&p, &(wrench * 1.001)).unwrap(), "1.001 p outside along {d:?}");
        // Off-subspace components stay zero.
        assert!(wrench[1].abs() < 1e-12 && wrench[3].abs() < 1e-12 && wrench[5].abs() < 1e-12);
    }
}

#[test]
fn the_task_wrenches_lie_on_the_boundary() {
    let alpha = f64::to_radians(50.0);
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    for task in [CuboidTask::Lift, CuboidTask::Lower, CuboidTask::PlusX, CuboidTask::MinusX] {
        let p = cuboid(alpha, 0.12, task);
        let eta = solve(&p, &MetricSettings::default()).unwrap().eta().unwrap();
        let unit = p.task.unit_wrench().to_vector();
        let Probe::Optimal { value, .. } = solver.ray(&p, &Vector6::zeros(), &unit).unwrap() else { panic!() };
        assert!((value - eta).abs() <= 1e-6 * eta.abs().max(1.0), "{task:?}: ray {value} vs eta {eta}");
        for k in [1, 3, 5] {
            assert!(unit[k].abs() < 1e-12, "{task:?} lies in the (fx, fz, ty) subspace");
        }
    }
}

#[test]
fn support_points_bound_every_ray_point() {
    // Convexity: for every direction d the support value is at least d . p
    // for every boundary point p found by ray shooting.
    let p = problem();
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let points: Vec<Vector6<f64>> = even_directions(3, 40)
        .iter()
        .map(|d| match solver.ray(&p, &Vector6::zeros(), &embed(d)).unwrap() {
            Probe::Optimal { wrench, .. } => wrench,
            other => panic!("{other:?}"),
        })
        .collect();
    let basis: Vec<Vector6<f64>> = AXES.iter().map(|&a| Vector6::ith(a, 1.0)).collect();
    let (mut bounded, mut unbounded) = (0, 0);
    for d in even_directions(3, 25) {
        let (value, wrench) = match solver.support(&p, &Vector6::zeros(), &basis, &d).unwrap() {
            Probe::Optimal { value, wrench } => (value, wrench),
            // The ground's normal force is unbounded: with tau_y free, the
            // slice is unbounded towards it (a planar fan of recession
            // directions that rays miss).
            Probe::Unbounded(names) => {
                assert_eq!(names, vec!["e1".to_string(), "e2".to_string()], "along {d:?}");
                unbounded += 1;
                continue;
            }
            other => panic!("support along {d:?}: {other:?}"),
        };
        bounded += 1;
        let dw = embed(&d);
        assert!((dw.dot(&wrench) - value).abs() < 1e-6);
        for q in &points {
            assert!(dw.dot(q) <= value + 1e-6, "support {value} below a boundary point {}", dw.dot(q));
        }
        assert!(solver.contains(&p, &(wrench * 0.999)).unwrap());
    }
    assert!(bounded > 5 && unbounded > 0, "bounded {bounded}, unbounded {unbounded}");
}

#[test]
fn a_grasp_that_cannot_hold_the_object_has_an_empty_slice() {
    // The cuboid in the air, too weak for its weight: nothing in W at all.
    let mut p = problem();
    p.environment.clear();
    for c in &mut p.fingers {
        c.fn_max_n = Some(5.0);
    }
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    assert_eq!(solver.ray(&p, &Vector6::zeros(), &embed(&[1.0, 0.0, 0.0])).unwrap(), Probe::Empty);
    assert!(!solver.contains(&p, &Vector6::zeros()).unwrap());
}
