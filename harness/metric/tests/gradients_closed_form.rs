//! Gradients of `eta` on the paper's three tasks (docs/paper-tasks.md) and
//! the shipped problem files against finite differences of the solver;
//! closed forms (a frictionless pinch, the door handle's `d eta / d x_c`);
//! invariances (a rigid motion of the whole scene, force limits scaled);
//! a degenerate optimum flagged with its undetermined derivatives withheld.

mod common;
mod gradient_support;

use common::*;
use gradient_support::{assert_all_agree, ABS, REL};
use grasp_metric::prelude::*;
use grasp_metric::{Gradients, NoGradients};
use nalgebra::{Isometry3, Vector3, Vector6};

fn gradients(p: &GraspProblem) -> (Solution, Gradients) {
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let (s, g) = solver.solve_with_gradients(p).unwrap();
    (s, g.unwrap_or_else(|e| panic!("no gradients: {e}")))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= ABS.max(REL * b.abs())
}

#[test]
fn the_paper_tasks_agree_with_finite_differences() {
    let mut problems = Vec::new();
    for x_c in [0.0, 0.002, 0.05, 0.1, 0.15] {
        for deg in [0.0, 10.0, 30.0] {
            problems.push((format!("door x_c={x_c} theta={deg}"), door(x_c, f64::to_radians(deg))));
        }
    }
    for deg in [0.0, 10.0, 30.0, 60.0] {
        for x_e in [0.0, 0.1] {
            let a = f64::to_radians(deg);
            problems.push((format!("pivot alpha={deg} x_e={x_e}"), with_task_modes(&cuboid(a, x_e, CuboidTask::Lift))));
            // at 60 degrees the slide is within 1e-3 N·m of infeasible (a moved
            // problem has no optimum): no finite difference exists there
            if deg < 45.0 {
                let slide = with_task_modes(&cuboid(a, x_e, CuboidTask::PlusX));
                problems.push((format!("slide +x alpha={deg} x_e={x_e}"), slide));
            }
        }
    }
    let n = problems.len();
    let tally = assert_all_agree(problems.iter().map(|(l, p)| (l.clone(), p)));
    eprintln!("{n} paper problems: {tally:?}");
    assert!(tally.optimal >= n - 4, "{tally:?}");
    assert!(tally.derivatives >= 20 * tally.optimal, "{tally:?}");
}

#[test]
fn the_shipped_problem_files_agree_with_finite_differences() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/problems");
    let mut problems = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            problems.push((path.display().to_string(), grasp_metric::read_problem(&path).unwrap()));
        }
    }
    problems.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(problems.len() >= 4, "{dir:?}");
    let tally = assert_all_agree(problems.iter().map(|(l, p)| (l.clone(), p)));
    eprintln!("{} problem files: {tally:?}", problems.len());
    assert!(tally.optimal >= 3, "{tally:?}");
}

/// The door handle (docs/paper-tasks.md): `eta = 20 (x_c + mu H / 2) + 20
/// max(0, mu H / 2 - x_c) - k_t theta`, so `d eta / d x_c` (both fingers
/// moved along x) is 20 N beyond `mu H / 2` and 0 before it; `d eta / d
/// theta` through the hinge's held `mz = k_t theta` is `-1` per N·m of it
/// (the spring resists the turn); `d eta / d fn_max` of c1 is `x_c + mu H /
/// 2`.
#[test]
fn door_handle_derivatives_equal_the_closed_form() {
    let a = DOOR_MU * DOOR_H / 2.0;
    for (x_c, d_x_c) in [(0.0, 0.0), (0.002, 0.0), (0.05, 20.0), (0.15, 20.0)] {
        let (_, g) = gradients(&door(x_c, 0.2));
        assert!(!g.degenerate.is_degenerate(), "x_c={x_c}: {:?}", g.degenerate);
        let along_x: f64 = g.fingers.iter().map(|f| f.position.unwrap()[0]).sum();
        assert!(close(along_x, d_x_c), "x_c={x_c}: d eta / d x_c {along_x} vs {d_x_c}");
        let hinge = g.environment[0].held["mz"].unwrap();
        assert!(close(hinge, -1.0), "x_c={x_c}: d eta / d mz {hinge}");
        let fn_max = g.fingers[0].fn_max.flatten().unwrap();
        assert!(close(fn_max, x_c + a), "x_c={x_c}: d eta / d fn_max(c1) {fn_max} vs {}", x_c + a);
    }
}

/// Two frictionless fingers squeeze along y; a support takes every other
/// component freely, so only the y row of the equilibrium is left. c1 at
/// `+a y` pushes along `n1 = (-sin b, -cos b, 0)` up to 10 N, c2 at `-a y`
/// along `+y` up to 15 N; the task is a force along `-y`. So `eta = 10 cos b
/// minus f_n2`, at `f_n2 = 0`: `d eta / d fn_max(c1) = cos b`, `d eta / d
/// fn_max(c2) = 0`, `d eta / d b = -10 sin b` along `dn1/db = (-cos b, sin b, 0)`,
/// `d eta / d f_ext = (0, -1, 0, 0, 0, 0)` and no position matters.
#[test]
fn a_frictionless_pinch_equals_its_closed_form() {
    let (half, b) = (0.03, 0.3_f64);
    let task = Screw::new(-Vector3::y(), Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let n1 = Vector3::new(-b.sin(), -b.cos(), 0.0);
    let c1 = contact_frame(Vector3::new(0.0, half, 0.0), n1, Some(Vector3::z())).unwrap();
    let c2 = contact_frame(Vector3::new(0.0, -half, 0.0), Vector3::y(), Some(Vector3::z())).unwrap();
    let mut support = [Component::Free; 6];
    support[1] = Component::Value(0.0);
    let mut p = GraspProblem::new(task);
    p.fingers = vec![
        Contact::new("c1", c1, ContactModel::Frictionless).with_fn_max(10.0),
        Contact::new("c2", c2, ContactModel::Frictionless).with_fn_max(15.0),
    ];
    p.environment = vec![Contact::new("support", Isometry3::identity(), ContactModel::Fixed(support))];
    let (s, g) = gradients(&p);
    assert!((s.eta().unwrap() - 10.0 * b.cos()).abs() < 1e-6, "{:?}", s.eta());
    assert!(!g.degenerate.is_degenerate(), "{:?}", g.degenerate);
    assert!(close(g.fingers[0].fn_max.flatten().unwrap(), b.cos()));
    assert!(close(g.fingers[1].fn_max.flatten().unwrap(), 0.0));
    let dn = Vector3::new(-b.cos(), b.sin(), 0.0);
    let along = Vector3::from(g.fingers[0].normal.unwrap()).dot(&dn);
    assert!(close(along, -10.0 * b.sin()), "d eta / d b {along}");
    for f in &g.fingers {
        assert!(Vector3::from(f.position.unwrap()).norm() < ABS, "{f:?}");
    }
    let ext = g.external_wrench.unwrap();
    for (k, want) in [0.0, -1.0, 0.0, 0.0, 0.0, 0.0].iter().enumerate() {
        assert!(close(ext[k], *want), "d eta / d f_ext {ext:?}");
    }
    let tally = assert_all_agree([("pinch".to_string(), &p)]);
    assert_eq!(tally.optimal, 1);
}

/// The derivative of `eta` along a rigid motion of the whole scene (every
/// contact frame, the task screw, the external wrench): zero, since `eta`
/// does not change. A translation `t` moves every point; a small rotation
/// `w` turns every frame, point and direction.
fn along_rigid_motion(p: &GraspProblem, g: &Gradients, t: Vector3<f64>, w: Vector3<f64>) -> f64 {
    let contacts: Vec<_> = p.contacts().map(|(_, _, c)| c).collect();
    let mut sum = 0.0;
    for (c, cg) in contacts.iter().zip(g.fingers.iter().chain(&g.environment)) {
        let dp = t + w.cross(&c.position());
        sum += Vector3::from(cg.position.unwrap()).dot(&dp) + Vector3::from(cg.rotation.unwrap()).dot(&w);
    }
    let l = p.task.direction.into_inner();
    sum += Vector3::from(g.task.direction.unwrap()).dot(&w.cross(&l));
    if let Pitch::Finite(_) = p.task.pitch {
        sum += Vector3::from(g.task.point.unwrap()).dot(&(t + w.cross(&p.task.point_m)));
    }
    // the external wrench [f; tau] about the origin moves to [f + w x f; tau + w x tau + t x f]
    let (f, tau) = (p.external.force_n, p.external.moment_nm);
    let df = w.cross(&f);
    let dtau = w.cross(&tau) + t.cross(&f);
    let d_ext = Vector6::new(df.x, df.y, df.z, dtau.x, dtau.y, dtau.z);
    sum + Vector6::from(g.external_wrench.unwrap()).dot(&d_ext)
}

#[test]
fn a_rigid_motion_of_the_whole_scene_changes_nothing() {
    let problems = [door(0.05, 0.2), cuboid(0.3, 0.1, CuboidTask::Lift), cuboid(0.2, 0.05, CuboidTask::PlusX)];
    let motions = [
        (Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()),
        (Vector3::new(0.0, -0.5, 2.0), Vector3::zeros()),
        (Vector3::zeros(), Vector3::new(0.0, 0.0, 1.0)),
        (Vector3::zeros(), Vector3::new(0.3, -1.0, 0.2)),
        (Vector3::new(0.2, 0.1, -0.3), Vector3::new(-0.5, 0.4, 0.7)),
    ];
    for (i, p) in problems.iter().enumerate() {
        let (s, g) = gradients(p);
        assert!(!g.degenerate.is_degenerate(), "problem {i}: {:?}", g.degenerate);
        let scale = s.eta().unwrap().abs().max(1.0);
        for (t, w) in motions {
            let d = along_rigid_motion(p, &g, t, w);
            assert!(d.abs() <= 1e-7 * scale, "problem {i}, motion {t:?} {w:?}: {d}");
        }
        // the same gradients, moved with the scene, at the moved problem
        let moved = transformed(p, &iso([0.1, -0.2, 0.3], [1.0, 2.0, -1.0], 0.7));
        let (s2, _) = gradients(&moved);
        assert!((s2.eta().unwrap() - s.eta().unwrap()).abs() <= 1e-7 * scale);
    }
}

/// With no external wrench and no held value `eta` is homogeneous of degree
/// one in the force limits: scaling them all by `k` scales `eta` by `k` and
/// leaves their gradients as they are, and `sum limit * d eta / d limit =
/// eta` (Euler).
#[test]
fn scaling_every_force_limit_scales_eta_and_keeps_the_limit_gradients() {
    let scaled = |p: &GraspProblem, k: f64| {
        let mut q = p.clone();
        for c in q.fingers.iter_mut().chain(q.environment.iter_mut()) {
            c.fn_max_n = c.fn_max_n.map(|v| v * k);
            c.fn_min_n = c.fn_min_n.map(|v| v * k);
        }
        q
    };
    for (label, p) in [("door x_c=0.05", door(0.05, 0.0)), ("door x_c=0.001", door(0.001, 0.0))] {
        let (s, g) = gradients(&p);
        let limits = |g: &Gradients, p: &GraspProblem| -> Vec<(f64, f64)> {
            p.fingers
                .iter()
                .zip(&g.fingers)
                .map(|(c, cg)| (c.fn_max_n.unwrap(), cg.fn_max.flatten().unwrap()))
                .collect()
        };
        let euler: f64 = limits(&g, &p).iter().map(|(v, d)| v * d).sum();
        assert!(close(euler, s.eta().unwrap()), "{label}: sum fn_max d eta / d fn_max {euler} vs eta {:?}", s.eta());
        for k in [0.5, 3.0] {
            let q = scaled(&p, k);
            let (s2, g2) = gradients(&q);
            assert!(close(s2.eta().unwrap(), k * s.eta().unwrap()), "{label} k={k}");
            for ((_, d1), (_, d2)) in limits(&g, &p).iter().zip(limits(&g2, &q)) {
                assert!(close(d2, *d1), "{label} k={k}: {d2} vs {d1}");
            }
        }
    }
}

/// At `x_c = mu H / 2` c2's normal force adds nothing to `eta` (its
/// contribution `f_n2 (mu H / 2 - x_c)` vanishes): the optimum is not
/// unique, and what depends on c2's force is withheld, never guessed.
#[test]
fn a_non_unique_optimum_is_flagged_and_withholds_what_it_leaves_open() {
    let (_, g) = gradients(&door(DOOR_MU * DOOR_H / 2.0, 0.1));
    assert!(g.degenerate.is_degenerate(), "{g:?}");
    let text = g.degenerate.reasons.join("; ");
    assert!(text.contains("c2"), "{text}");
    assert!(g.fingers[1].position.is_none() && g.fingers[1].normal.is_none(), "{:?}", g.fingers[1]);
    let json = serde_json::to_value(&g).unwrap();
    assert!(json["degenerate"].is_string(), "{json}");
    assert!(json["fingers"][1]["position"].is_null(), "{json}");
}

#[test]
fn no_optimum_has_no_gradients() {
    // the hinge's free components along the task: unbounded
    let mut p = door(0.05, 0.0);
    p.environment[0].model = ContactModel::Fixed([Component::Free; 6]);
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let (s, g) = solver.solve_with_gradients(&p).unwrap();
    assert!(!s.is_optimal());
    assert!(matches!(g, Err(NoGradients::NotOptimal(_))), "{g:?}");
}
