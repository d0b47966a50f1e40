//! Timed motions (docs/timed-motions.md) against closed forms: the door handle's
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

/// A profile's `s''` at a distance along the segment.
type SDdotAt = Box<dyn Fn(f64) -> f64>;

/// The door handle on profiles and durations the shipped scenario does not
/// use: at every pose `eta` is the quasi-static one less `I_hinge s''`, with
/// `s''` computed here from docs/timed-motions.md's formulas (the minimum-jerk
/// time found by bisection), to 1e-5.
#[test]
fn the_door_handle_shifts_eta_by_i_hinge_s_ddot_on_other_profiles_and_durations() {
    let (_, quasi) = run_all("door_handle.toml");
    let text = std::fs::read_to_string(scenario_path("door_handle_timed.toml")).unwrap();
    let total = 60_f64.to_radians();
    // s'' at the distance d along the segment: trapezoid (accel fraction f, duration T), minimum jerk (T)
    let trapezoid = |f: f64, big_t: f64| {
        move |d: f64| {
            let (t_a, v) = (f * big_t, total / ((1.0 - f) * big_t));
            let (a, d_a) = (v / t_a, 0.5 * v * t_a);
            let tol = 1e-9 * total;
            if d < d_a - tol {
                a
            } else if d < total - d_a - tol {
                0.0
            } else {
                -a
            }
        }
    };
    let minimum_jerk = |big_t: f64| {
        move |d: f64| {
            let s = |u: f64| total * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5));
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if s(mid) < d {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            // the end is flat (s' = 0 there): no bisection finds it to better than 1e-5
            let u = if d >= total { 1.0 } else { 0.5 * (lo + hi) };
            total / (big_t * big_t) * (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3))
        }
    };
    let cases: [(&str, SDdotAt); 3] = [
        ("duration_s = 0.4\nprofile = \"trapezoid\"\naccel_fraction = 0.4", Box::new(trapezoid(0.4, 0.4))),
        ("duration_s = 0.17\nprofile = \"trapezoid\"\naccel_fraction = 0.1", Box::new(trapezoid(0.1, 0.17))),
        ("duration_s = 0.6\nprofile = \"minimum_jerk\"", Box::new(minimum_jerk(0.6))),
    ];
    for (timing, s_ddot_at) in cases {
        let edited = text.replacen(
            "duration_s = 0.25           # rest to rest in a quarter second (docs/timed-motions.md)\nprofile = \"trapezoid\"",
            timing,
            1,
        );
        assert_ne!(edited, text, "the shipped timing lines moved");
        let scenario =
            Scenario::parse(&edited, &scenario_path("door_handle_timed.toml")).unwrap_or_else(|e| panic!("{e}"));
        let timed = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
        for (q, t) in quasi.iter().zip(&timed) {
            for (k, p) in t.poses.iter().enumerate() {
                let s_ddot = s_ddot_at(p.s);
                assert!(
                    (p.timing.unwrap().s_ddot - s_ddot).abs() < 1e-6 * s_ddot.abs().max(1.0),
                    "{timing} pose {k}: {} vs {s_ddot}",
                    p.timing.unwrap().s_ddot
                );
                let expected = eta(q, k) - I_HINGE * s_ddot;
                assert!(
                    (eta(t, k) - expected).abs() < 1e-5,
                    "{timing}: {} pose {k}: {} vs {expected}",
                    t.id,
                    eta(t, k)
                );
            }
        }
    }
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
