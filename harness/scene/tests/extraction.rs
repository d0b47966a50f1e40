//! Contact extraction through parry against hand-computed points and frames:
//! the door handle's faces, the cuboid's edge vertices and ground normal.

mod common;

use common::scenario_path;
use grasp_metric::{problem_to_toml, read_problem, MetricSettings, MetricSolver};
use grasp_scene::{compile_pose, Scenario};
use nalgebra::Vector3;

fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
    (a - b).norm() < 1e-9
}

#[test]
fn door_handle_fingers_sit_on_the_top_and_bottom_faces() {
    let s = Scenario::load(&scenario_path("door_handle.toml")).unwrap();
    for m in &s.variants {
        let x_c = m.params["x_c"];
        let c1 = &m.fingers[0].contact;
        let c2 = &m.fingers[1].contact;
        assert!(close(c1.position(), Vector3::new(x_c, 0.02, 0.0)), "c1 at {}", c1.position());
        assert!(close(c2.position(), Vector3::new(x_c, -0.02, 0.0)), "c2 at {}", c2.position());
        assert!(close(c1.normal(), -Vector3::y()) && close(c2.normal(), Vector3::y()));
        let r = c1.body_from_contact.rotation;
        assert!(close(r * Vector3::x(), Vector3::x()), "t = +x (the hint)");
        assert!(close(r * Vector3::y(), Vector3::z()), "o = n x t = -y x x = +z");
    }
}

#[test]
fn cuboid_edge_gives_its_two_vertices_and_the_ground_normal() {
    let s = Scenario::load(&scenario_path("cuboid_pivot.toml")).unwrap();
    let m = &s.variants[0];
    let poses = s.poses(0);
    for k in [0usize, 1, 30, 50, 89, 90] {
        let alpha = (k as f64).to_radians();
        let p = compile_pose(m, &m.tasks[0], &poses[k]).unwrap();
        assert_eq!(
            p.environment.len(),
            2,
            "alpha = {k} deg: {:?}",
            p.environment.iter().map(|c| c.position()).collect::<Vec<_>>()
        );
        assert_eq!((p.environment[0].name.as_str(), p.environment[1].name.as_str()), ("e1", "e2"));
        // the vertices of the pivot edge, in {b}, sorted by y
        assert!(
            close(p.environment[0].position(), Vector3::new(-0.15, -0.1, -0.05)),
            "{}",
            p.environment[0].position()
        );
        assert!(close(p.environment[1].position(), Vector3::new(-0.15, 0.1, -0.05)));
        // the ground normal +z (world) seen from {b}: the +x end is up, so world up
        // leans toward +x in {b}: R_bw z = Ry(alpha) z = (sin a, 0, cos a)
        let n = Vector3::new(alpha.sin(), 0.0, alpha.cos());
        for c in &p.environment {
            assert!((c.normal() - n).norm() < 1e-9, "alpha = {k}: normal {} vs {n}", c.normal());
        }
        // gravity rotated into {b}
        let g = -9.81 * n;
        assert!((p.external.force_n - g).norm() < 1e-9, "alpha = {k}: {} vs {g}", p.external.force_n);
    }
}

#[test]
fn without_keep_the_resting_face_gives_four_points() {
    let text =
        std::fs::read_to_string(scenario_path("cuboid_pivot.toml")).unwrap().replace("keep = \"motion_axis\"", "");
    let s = Scenario::parse(&text, &scenario_path("cuboid_pivot.toml")).unwrap();
    let m = &s.variants[0];
    let poses = s.poses(0);
    assert_eq!(compile_pose(m, &m.tasks[0], &poses[0]).unwrap().environment.len(), 4);
    assert_eq!(compile_pose(m, &m.tasks[0], &poses[40]).unwrap().environment.len(), 2);
}

#[test]
fn dumped_problems_solve_to_the_same_numbers() {
    for (file, poses) in
        [("door_handle.toml", vec![0, 10, 60]), ("cuboid_pivot.toml", vec![0, 50, 90]), ("cuboid_slide.toml", vec![50])]
    {
        let s = Scenario::load(&scenario_path(file)).unwrap();
        let dir = std::env::temp_dir().join(format!("grasp-scene-roundtrip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for case in &s.cases {
            let m = s.model(case);
            let all = s.poses(case.variant);
            for &k in &poses {
                let problem = compile_pose(m, &m.tasks[case.task], &all[k]).unwrap();
                let path = dir.join("pose.toml");
                std::fs::write(&path, problem_to_toml(&problem)).unwrap();
                let back = read_problem(&path).unwrap();
                let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
                let a = solver.solve(&problem).unwrap();
                let b = MetricSolver::new(MetricSettings::default()).unwrap().solve(&back).unwrap();
                assert_eq!(a.status(), b.status(), "{file} {} pose {k}", case.id);
                let (ea, eb) = (a.eta().unwrap(), b.eta().unwrap());
                assert!((ea - eb).abs() <= 1e-9 * (1.0 + ea.abs()), "{file} {} pose {k}: {ea} vs {eb}", case.id);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
