//! Timed motions (SPEC section 12) against closed forms: the door handle's
//! eta shifts by exactly the inertial moment `I_hinge s''`; a free box pushed
//! along a line needs `m a` more; the shipped timed pivot's start; a
//! `--dump-problems` file of a timed pose reproduces its eta; the timing's
//! errors.

mod common;

use common::{case, eta, run_all, scenario_path};
use grasp_metric::{parse_problem, problem_to_toml, solve, MetricSettings, ProblemFormat};
use grasp_scene::{evaluate_cases, Scenario};

/// The handle: a 0.2 x 0.04 x 0.03 m box of 0.3 kg, centre 0.1 m from the hinge.
const I_HINGE: f64 = 0.3 * (0.2 * 0.2 + 0.04 * 0.04) / 12.0 + 0.3 * 0.1 * 0.1;

#[test]
fn the_timed_door_handle_shifts_eta_by_the_inertial_moment_i_hinge_s_ddot() {
    let (_, quasi) = run_all("door_handle.toml");
    let (_, timed) = run_all("door_handle_timed.toml");
    let (v_max, a) = (60_f64.to_radians() / 0.1875, 60_f64.to_radians() / 0.1875 / 0.0625);
    for (q, t) in quasi.iter().zip(&timed) {
        assert_eq!(q.id, t.id);
        for (k, p) in t.poses.iter().enumerate() {
            let timing = p.timing.expect("every pose of a timed motion has its timing");
            // 10 deg accelerating, 40 at v_max, 10 braking; the boundary takes the phase that begins there
            let (s_dot, s_ddot) = match k {
                0..=9 => ((2.0 * a * p.s).sqrt(), a),
                10..=49 => (v_max, 0.0),
                _ => ((2.0 * a * (60_f64.to_radians() - p.s)).max(0.0).sqrt(), -a),
            };
            assert!((timing.s_dot - s_dot).abs() < 1e-9 && timing.s_ddot == s_ddot, "pose {k}: {timing:?}");
            let expected = eta(q, k) - I_HINGE * s_ddot;
            assert!((eta(t, k) - expected).abs() < 1e-6, "{} pose {k}: {} vs {expected}", t.id, eta(t, k));
        }
    }
    // the issue's number: 0.36 N·m of eta while accelerating
    assert!((I_HINGE * a - 0.361).abs() < 1e-3);
}

#[test]
fn a_free_box_pushed_along_a_line_needs_m_a_more() {
    // one finger pushing a 2 kg box (weight neglected) along +x, 0.5 m in 1 s on a trapezoid
    let text = |timing: &str| {
        format!(
            r#"name = "push"
[object]
mass = 2.0
shape = {{ type = "box", size = [0.1, 0.1, 0.1] }}
weight_neglected = true
[[finger]]
name = "f"
at = [-0.05, 0.0, 0.0]
approach = [1.0, 0.0, 0.0]
model = "pcwf"
mu = 0.5
fn_max = 10.0
[[motion]]
axis = [1.0, 0.0, 0.0]
pitch = "inf"
magnitude = 0.5
steps = 8
{timing}
[[task]]
name = "push"
[validation]
simulate = false
"#
        )
    };
    let run = |t: &str| {
        let s = Scenario::parse(&text(t), &scenario_path("push_test.toml")).unwrap_or_else(|e| panic!("{e}"));
        evaluate_cases(&s, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"))
    };
    let quasi = run("");
    let timed = run("duration_s = 1.0\nprofile = \"trapezoid\"\naccel_fraction = 0.5");
    // accel_fraction 0.5: a triangle, a = 0.5 / 0.25 = 2 m/s² then -2
    for (k, (q, t)) in quasi[0].poses.iter().zip(&timed[0].poses).enumerate() {
        let s_ddot = t.timing.unwrap().s_ddot;
        assert_eq!(s_ddot, if k < 4 { 2.0 } else { -2.0 }, "pose {k}");
        let (eq, et) = (q.solution.eta().unwrap(), t.solution.eta().unwrap());
        assert!((eq - 10.0).abs() < 1e-6, "{eq}");
        assert!((et - (eq - 2.0 * s_ddot)).abs() < 1e-6, "pose {k}: {et} vs {eq} - m a");
    }
}

#[test]
fn the_timed_pivot_starts_with_the_inertial_moment_against_the_lift() {
    let (_, quasi) = run_all("cuboid_pivot.toml");
    let (_, timed) = run_all("cuboid_pivot_timed.toml");
    let (_, smooth) = run_all("cuboid_pivot_timed_smooth.toml");
    let (q, t, m) = (case(&quasi, "x_E=0.12/lift"), case(&timed, "x_E=0.12/lift"), case(&smooth, "x_E=0.12/lift"));
    assert!((eta(q, 0) - 0.630).abs() < 1e-3 && (eta(t, 0) + 0.452).abs() < 1e-3, "{} {}", eta(q, 0), eta(t, 0));
    // the minimum-jerk profile starts at rest with no acceleration: the quasi-static eta
    assert!((eta(m, 0) - eta(q, 0)).abs() < 1e-9);
    // lowering is helped where lifting is hindered
    let (ql, tl) = (case(&quasi, "x_E=0.12/lower"), case(&timed, "x_E=0.12/lower"));
    assert!(eta(tl, 0) > eta(ql, 0) + 0.5);
    // at constant speed (45 deg) only the centripetal force remains: close to the quasi-static eta
    assert!((eta(t, 45) - eta(q, 45)).abs() < 0.2 * eta(q, 45).abs());
}

#[test]
fn a_timed_pose_dumped_as_a_problem_file_solves_to_its_eta() {
    let (_, timed) = run_all("cuboid_pivot_timed.toml");
    let r = case(&timed, "x_E=0.06/lift");
    for k in [0, 10, 45, 80, 90] {
        let p = &r.poses[k];
        assert!(p.problem.inertial.to_vector().norm() > 0.0, "pose {k}");
        let text = problem_to_toml(&p.problem);
        assert!(text.contains("[inertial]"), "{text}");
        let back = parse_problem(&text, "dump.toml", ProblemFormat::Toml).unwrap();
        let again = solve(&back, &MetricSettings::default()).unwrap().eta().unwrap();
        assert!((again - eta(r, k)).abs() < 1e-9, "pose {k}");
    }
}

#[test]
fn timing_errors_name_their_field() {
    let door = std::fs::read_to_string(scenario_path("door_handle_timed.toml")).unwrap();
    for (from, to, field, says) in [
        ("duration_s = 0.25", "duration_s = 0.0", "motion[0].duration_s", "> 0"),
        ("profile = \"trapezoid\"", "profile = \"cubic\"", "motion[0].profile", "minimum_jerk"),
        (
            "profile = \"trapezoid\"",
            "profile = \"trapezoid\"\naccel_fraction = 0.7",
            "motion[0].accel_fraction",
            "(0, 0.5]",
        ),
        ("duration_s = 0.25", "", "motion[0].profile", "needs `duration_s`"),
    ] {
        let text = door.replacen(from, to, 1);
        let e = Scenario::parse(&text, &scenario_path("t.toml")).err().unwrap_or_else(|| panic!("{to} accepted"));
        let msg = e.to_string();
        assert!(msg.contains(field) && msg.contains(says), "{to}: {msg}");
    }
    // every segment timed or none
    let two =
        door.replacen("[[task]]", "[[motion]]\naxis = [0.0, 0.0, -1.0]\nangle_deg = 10.0\nsteps = 5\n\n[[task]]", 1);
    let msg = Scenario::parse(&two, &scenario_path("t.toml")).err().unwrap().to_string();
    assert!(msg.contains("motion[1]") && msg.contains("every [[motion]] segment is timed"), "{msg}");
}
