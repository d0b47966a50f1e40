//! A helical (screw) joint support against its closed form.
//!
//! Derivation. `{b}` and the joint's frame share the origin and the z axis;
//! the joint advances `p` metres along +z per radian turned about +z, so its
//! one free motion is the twist `xi = [p z; z]` and its reaction (free fx, fy,
//! mx, my and `f_z (e_fz - p e_mz)`, plus the held `m_z = M`) does power `M`
//! along it and nothing else. The task is a pure moment about +z: `w = [0;
//! z]`, `w . xi = 1`, so the balance along `xi` reads
//!
//!     eta = (power of the finger) + (power of the external wrench) + M.
//!
//! A frictionless finger at `(r, 0, 0)` pushing along +y with `f_n <= F`:
//! the point moves at `p z + z x (r, 0, 0) = (0, r, p)`, power `r f_n`. A
//! weight `W` along -z at the origin: power `-W p`. Hence
//!
//!     eta = r F - W p + M,
//!
//! and the joint's z force is `W` (it holds the weight), its y force `-F`
//! (it holds the finger's push), its z moment `M - p W`. A plain hinge (`p = 0`) would give `r F + M`: the test fails
//! without the coupling, and with the wrong sign of it.

use grasp_metric::prelude::*;
use grasp_metric::{parse_problem, problem_to_toml, ProblemFormat};
use nalgebra::{Isometry3, Vector3};

const R: f64 = 0.02;
const F: f64 = 10.0;
const W: f64 = 50.0;
const M: f64 = -0.03;

fn screw_problem(pitch_m_per_rad: f64) -> GraspProblem {
    let task = Screw::new(Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap();
    let mut p = GraspProblem::new(task);
    let frame = contact_frame(Vector3::new(R, 0.0, 0.0), Vector3::y(), Some(Vector3::x())).unwrap();
    p.fingers = vec![Contact::new("push", frame, ContactModel::Frictionless).with_fn_max(F)];
    let mut joint = [Component::Free; 6];
    joint[2] = Component::Helical { pitch_m_per_rad };
    joint[5] = Component::Value(M);
    p.environment = vec![Contact::new("screw", Isometry3::identity(), ContactModel::Fixed(joint))];
    p.external = Wrench::new(Vector3::new(0.0, 0.0, -W), Vector3::zeros());
    p
}

fn settings(dense_ipm: bool) -> MetricSettings {
    MetricSettings { dense_ipm, ..MetricSettings::default() }
}

#[test]
fn a_helical_joint_s_eta_is_the_power_along_its_twist() {
    for dense in [true, false] {
        for pitch in [0.0, 1e-4, 0.8e-3 / std::f64::consts::TAU, 2e-3, -2e-3] {
            let s = solve(&screw_problem(pitch), &settings(dense)).unwrap();
            assert_eq!(*s.status(), MetricStatus::Optimal, "pitch {pitch}, dense {dense}");
            let eta = s.eta().unwrap();
            let expected = R * F - W * pitch + M;
            assert!((eta - expected).abs() < 1e-7, "pitch {pitch}, dense {dense}: eta {eta} vs {expected}");
            // the joint's wrench in its frame: it holds the weight and the
            // finger's push, and its z moment moves with the z force
            let joint = s.environment[0].wrench_contact;
            assert!((joint[1] + F).abs() < 1e-6, "f_y {joint:?}");
            assert!((joint[2] - W).abs() < 1e-6, "f_z {joint:?}");
            assert!((joint[5] - (M - pitch * W)).abs() < 1e-7, "m_z {joint:?}");
            for k in [0, 3, 4] {
                assert!(joint[k].abs() < 1e-6, "component {k}: {joint:?}");
            }
            // and in {b} the same wrench
            for (k, (body, frame)) in s.environment[0].wrench_body.iter().zip(&joint).enumerate() {
                assert!((body - frame).abs() < 1e-9, "{k}");
            }
        }
    }
}

#[test]
fn a_helical_joint_s_normal_bound_is_a_bound_on_its_thread_force() {
    // pressed with at least 2 W: the weight alone cannot, so the finger's
    // force would have to, and it pushes sideways: infeasible
    let mut p = screw_problem(1e-3);
    p.environment[0] = p.environment[0].clone().with_fn_min(2.0 * W);
    let s = solve(&p, &settings(true)).unwrap();
    assert_eq!(s.status().kind(), grasp_metric::StatusKind::Infeasible, "{:?}", s.status());
    // at most the weight: as before
    let mut p = screw_problem(1e-3);
    p.environment[0] = p.environment[0].clone().with_fn_min(0.5 * W).with_fn_max(W);
    let s = solve(&p, &settings(true)).unwrap();
    assert!((s.eta().unwrap() - (R * F - W * 1e-3 + M)).abs() < 1e-7);
}

#[test]
fn a_helical_joint_survives_a_problem_file() {
    let p = screw_problem(1.5e-4);
    let text = problem_to_toml(&p);
    assert!(text.contains("helical_pitch"), "{text}");
    let back = parse_problem(&text, "screw.toml", ProblemFormat::Toml).unwrap();
    assert_eq!(back.environment[0].model, p.environment[0].model);
    // a helical fz with a held fz is refused, naming the field
    assert!(!text.contains("bounds"), "{text}");
    let bad = text.replace("helical_pitch", "bounds = { fz = [0.0, 1.0] }\nhelical_pitch");
    let err = parse_problem(&bad, "screw.toml", ProblemFormat::Toml).unwrap_err().to_string();
    assert!(err.contains("helical_pitch"), "{err}");
}

#[test]
fn only_fz_can_be_helical() {
    let mut p = screw_problem(1e-3);
    let mut joint = [Component::Free; 6];
    joint[5] = Component::Helical { pitch_m_per_rad: 1e-3 };
    p.environment[0].model = ContactModel::Fixed(joint);
    let err = solve(&p, &settings(true)).unwrap_err().to_string();
    assert!(err.contains("mz") && err.contains("helical"), "{err}");
    let mut joint = [Component::Free; 6];
    joint[2] = Component::Helical { pitch_m_per_rad: f64::NAN };
    p.environment[0].model = ContactModel::Fixed(joint);
    let err = solve(&p, &settings(true)).unwrap_err().to_string();
    assert!(err.contains("pitch"), "{err}");
}
