//! The timed pivot's `eta` per pose against an independent reference: the
//! same SOCP written out by hand (contact frames, gravity, the profile's
//! `t`, `s'`, `s''` and the inertial wrench from the closed forms of a box
//! turning about a fixed edge) and solved by clarabel directly, with nothing
//! of the harness between the scenario's numbers and the solver. Profiles
//! and durations other than the shipped ones: a trapezoid with
//! `accel_fraction = 0.3` in 0.37 s, minimum jerk in 0.8 s, and the shipped
//! 0.5 s trapezoid. Agreement to 1e-5 N·m at every pose of every case.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use common::scenario_path;
use grasp_metric::MetricSettings;
use nalgebra::{Matrix3, Rotation3, Vector3};

use grasp_scene::{evaluate_cases, Scenario};

const MASS_KG: f64 = 1.0;
const L: f64 = 0.3;
const W: f64 = 0.2;
const H: f64 = 0.1;
const G: f64 = 9.81;
/// Quarter turn in 90 steps.
const TOTAL_RAD: f64 = std::f64::consts::FRAC_PI_2;
const STEPS: usize = 90;

/// The profile's `(s', s'')` at `s` along a segment of `TOTAL_RAD`.
#[derive(Clone, Copy, Debug)]
enum RefProfile {
    Trapezoid { duration_s: f64, accel_fraction: f64 },
    MinimumJerk { duration_s: f64 },
}

impl RefProfile {
    fn rates(self, s: f64, last: bool) -> (f64, f64) {
        match self {
            RefProfile::Trapezoid { duration_s, accel_fraction } => {
                let t_a = accel_fraction * duration_s;
                let v = TOTAL_RAD / (duration_s - t_a);
                let a = v / t_a;
                let d_a = 0.5 * a * t_a * t_a;
                // a pose on a phase boundary takes the phase that begins there
                let eps = 1e-9;
                if last {
                    (0.0, -a)
                } else if s < d_a - eps {
                    ((2.0 * a * s).sqrt(), a)
                } else if s < TOTAL_RAD - d_a - eps {
                    (v, 0.0)
                } else {
                    ((2.0 * a * (TOTAL_RAD - s).max(0.0)).sqrt(), -a)
                }
            }
            RefProfile::MinimumJerk { duration_s: t } => {
                // u from s / S = 10u^3 - 15u^4 + 6u^5 (increasing on [0, 1]) by bisection
                let target = s / TOTAL_RAD;
                let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if mid * mid * mid * (10.0 - 15.0 * mid + 6.0 * mid * mid) < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                // the ends exactly: the polynomial is flat there
                let u = if target <= 0.0 {
                    0.0
                } else if target >= 1.0 {
                    1.0
                } else {
                    0.5 * (lo + hi)
                };
                let s_dot = TOTAL_RAD * 30.0 * u * u * (1.0 - u).powi(2) / t;
                let s_ddot = TOTAL_RAD * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (t * t);
                (s_dot, s_ddot)
            }
        }
    }
}

/// One contact written out: position and frame columns `(t, o, n)` in `{b}`.
struct RefContact {
    p: Vector3<f64>,
    t: Vector3<f64>,
    o: Vector3<f64>,
    n: Vector3<f64>,
    mu: f64,
    /// `e_n` for a soft finger (with `m_n`), `None` for a point contact.
    e_n: Option<f64>,
    fn_max: Option<f64>,
}

impl RefContact {
    fn new(p: Vector3<f64>, n: Vector3<f64>, mu: f64, e_n: Option<f64>, fn_max: Option<f64>) -> Self {
        let hint = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::z() };
        let t = (hint - n * n.dot(&hint)).normalize();
        RefContact { p, t, o: n.cross(&t), n, mu, e_n, fn_max }
    }
}

/// The local `eta` of the pivot at angle `alpha` lifted (`lift`) or lowered,
/// fingers at `x_e`, with the object's twist `s'` and acceleration `s''`
/// about the edge (rad/s, rad/s²) along the lift.
fn reference_eta(x_e: f64, lift: bool, alpha: f64, s_dot: f64, s_ddot: f64) -> f64 {
    // {b} at the centroid; the world rotates it about -y through the edge
    let world_from_body = Rotation3::from_axis_angle(&-Vector3::y_axis(), alpha);
    let up_body = world_from_body.inverse() * Vector3::z();
    let edge = Vector3::new(-L / 2.0, 0.0, -H / 2.0);
    let contacts = [
        RefContact::new(Vector3::new(x_e, W / 2.0, 0.0), -Vector3::y(), 0.15, Some(0.06), Some(25.0)),
        RefContact::new(Vector3::new(x_e, -W / 2.0, 0.0), Vector3::y(), 0.15, Some(0.06), Some(30.0)),
        RefContact::new(edge + Vector3::y() * (W / 2.0), up_body, 0.25, None, None),
        RefContact::new(edge - Vector3::y() * (W / 2.0), up_body, 0.25, None, None),
    ];
    // the box's inertia about its centroid, and its motion about the edge
    let inertia = Matrix3::from_diagonal(&Vector3::new(W * W + H * H, L * L + H * H, L * L + W * W)) * (MASS_KG / 12.0);
    let omega = -Vector3::y() * s_dot;
    let alpha_dot = -Vector3::y() * s_ddot;
    let r = -edge; // from the edge to the centre of mass
    let a_com = alpha_dot.cross(&r) + omega.cross(&omega.cross(&r));
    let f_in = a_com * MASS_KG;
    let tau_in = inertia * alpha_dot + omega.cross(&(inertia * omega));
    let f_ext = up_body * (-G * MASS_KG);
    // what the contacts and eta must balance: G f - eta w = -(f_ext - f_in), moment about the centroid
    let rhs_force = -(f_ext - f_in);
    let rhs_moment = tau_in;
    let l: Vector3<f64> = if lift { -Vector3::y() } else { Vector3::y() };

    // variables: eta, then per contact (f_t, f_o, f_n[, m_n])
    let mut cols = vec![0_usize];
    for c in &contacts {
        cols.push(cols.last().unwrap() + if c.e_n.is_some() { 4 } else { 3 });
    }
    let n_var = 1 + cols.last().unwrap();
    let offset = |i: usize| 1 + cols[i];
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let push = |r: usize, c: usize, v: f64, ri: &mut Vec<usize>, ci: &mut Vec<usize>, vi: &mut Vec<f64>| {
        if v != 0.0 {
            ri.push(r);
            ci.push(c);
            vi.push(v);
        }
    };
    // equilibrium rows 0..6: force, then moment
    for k in 0..3 {
        push(3 + k, 0, -l[k], &mut ri, &mut ci, &mut vi);
    }
    for (i, c) in contacts.iter().enumerate() {
        for (j, axis) in [c.t, c.o, c.n].iter().enumerate() {
            let moment = c.p.cross(axis);
            for k in 0..3 {
                push(k, offset(i) + j, axis[k], &mut ri, &mut ci, &mut vi);
                push(3 + k, offset(i) + j, moment[k], &mut ri, &mut ci, &mut vi);
            }
        }
        if c.e_n.is_some() {
            for k in 0..3 {
                push(3 + k, offset(i) + 3, c.n[k], &mut ri, &mut ci, &mut vi);
            }
        }
    }
    b.extend(rhs_force.iter().chain(rhs_moment.iter()));
    let mut row = 6;
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(6)];
    // f_n <= f_n_max
    let bounded: Vec<usize> = (0..contacts.len()).filter(|i| contacts[*i].fn_max.is_some()).collect();
    for &i in &bounded {
        push(row, offset(i) + 2, 1.0, &mut ri, &mut ci, &mut vi);
        b.push(contacts[i].fn_max.unwrap());
        row += 1;
    }
    cones.push(NonnegativeConeT(bounded.len()));
    // (mu f_n, f_t, f_o[, m_n / e_n]) in the second-order cone (e_t = e_o = 1)
    for (i, c) in contacts.iter().enumerate() {
        push(row, offset(i) + 2, -c.mu, &mut ri, &mut ci, &mut vi);
        push(row + 1, offset(i), -1.0, &mut ri, &mut ci, &mut vi);
        push(row + 2, offset(i) + 1, -1.0, &mut ri, &mut ci, &mut vi);
        let dim = if let Some(e_n) = c.e_n {
            push(row + 3, offset(i) + 3, -1.0 / e_n, &mut ri, &mut ci, &mut vi);
            4
        } else {
            3
        };
        b.extend(std::iter::repeat_n(0.0, dim));
        cones.push(SecondOrderConeT(dim));
        row += dim;
    }
    let a = CscMatrix::new_from_triplets(row, n_var, ri, ci, vi);
    let mut q = vec![0.0; n_var];
    q[0] = -1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-11)
        .tol_gap_rel(1e-11)
        .tol_feas(1e-11)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&CscMatrix::zeros((n_var, n_var)), &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved),
        "reference solve at alpha = {alpha}: {:?}",
        solver.solution.status
    );
    solver.solution.x[0]
}

/// The shipped timed pivot with its timing replaced.
fn pivot_with(profile: RefProfile) -> Scenario {
    let text = std::fs::read_to_string(scenario_path("cuboid_pivot_timed.toml")).unwrap();
    let timing = match profile {
        RefProfile::Trapezoid { duration_s, accel_fraction } => {
            format!("duration_s = {duration_s}\nprofile = \"trapezoid\"\naccel_fraction = {accel_fraction}\n")
        }
        RefProfile::MinimumJerk { duration_s } => format!("duration_s = {duration_s}\nprofile = \"minimum_jerk\"\n"),
    };
    let start = text.find("duration_s = 0.5").expect("the shipped timing");
    let end = start + text[start..].find("\n\n").expect("the motion table ends");
    let text = format!("{}{timing}{}", &text[..start], &text[end..]);
    Scenario::parse(&text, &scenario_path("pivot_reference.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn compare(profile: RefProfile) {
    let scenario = pivot_with(profile);
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(results.len(), 6);
    let mut worst = 0.0_f64;
    for r in &results {
        let x_e = r.params["x_E"];
        let lift = r.task == "lift";
        assert_eq!(r.poses.len(), STEPS + 1);
        for (k, p) in r.poses.iter().enumerate() {
            let alpha = TOTAL_RAD * k as f64 / STEPS as f64;
            let (s_dot, s_ddot) = profile.rates(alpha, k == STEPS);
            let timing = p.timing.expect("timed");
            assert!(
                (timing.s_dot - s_dot).abs() < 1e-9 && (timing.s_ddot - s_ddot).abs() < 1e-9,
                "{profile:?} {} pose {k}: {timing:?} vs ({s_dot}, {s_ddot})",
                r.id
            );
            let expected = reference_eta(x_e, lift, alpha, s_dot, s_ddot);
            let got = p.solution.eta().unwrap_or_else(|| panic!("{} pose {k}: {:?}", r.id, p.solution.status()));
            worst = worst.max((got - expected).abs());
            assert!((got - expected).abs() < 1e-5, "{profile:?} {} pose {k}: {got} vs reference {expected}", r.id);
        }
    }
    eprintln!("{profile:?}: largest difference from the reference {worst:.2e} N·m");
}

#[test]
fn the_timed_pivot_matches_a_hand_built_socp_on_a_trapezoid_with_accel_fraction_0_3() {
    compare(RefProfile::Trapezoid { duration_s: 0.37, accel_fraction: 0.3 });
}

#[test]
fn the_timed_pivot_matches_a_hand_built_socp_on_the_shipped_trapezoid() {
    compare(RefProfile::Trapezoid { duration_s: 0.5, accel_fraction: 0.25 });
}

#[test]
fn the_timed_pivot_matches_a_hand_built_socp_on_minimum_jerk() {
    compare(RefProfile::MinimumJerk { duration_s: 0.8 });
}
