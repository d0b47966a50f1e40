//! Serial manipulators (SPEC sections 2 and 13) against closed forms: a
//! planar two-link arm in a vertical plane, its gravity torques against the
//! scenario's gravity, its Jacobian, and `follow = "ik"` along a circular
//! motion of the contact against the analytic inverse kinematics.

use std::path::Path;

use grasp_scene::{compile_pose, Scenario};
use nalgebra::{DVector, Vector3};

/// Link lengths and centres of mass (from each link's joint) and masses of the two-link arm.
const L1: f64 = 0.3;
const L2: f64 = 0.25;
const C1: f64 = 0.12;
const C2: f64 = 0.1;
const M1: f64 = 0.8;
const M2: f64 = 0.5;
/// The contact: on the +x face of a 0.1 m cube at the origin.
const CONTACT: [f64; 3] = [0.05, 0.0, 0.0];

/// The base of the arm so that its tip is at the contact at angles `q`.
fn base(q: [f64; 2]) -> Vector3<f64> {
    Vector3::from(CONTACT)
        - Vector3::new(L1 * q[0].cos() + L2 * (q[0] + q[1]).cos(), L1 * q[0].sin() + L2 * (q[0] + q[1]).sin(), 0.0)
}

/// A cube held by one finger on a planar two-link arm (joints about +z in
/// the plane z = 0, links along +x in the home pose) whose tip is at the
/// contact at angles `q`; `extra` goes into `[finger.manipulator]`, `motion`
/// is the `[[motion]]` table's body.
fn two_link(gravity: [f64; 3], q: [f64; 2], extra: &str, motion: &str) -> String {
    let b = base(q);
    let (bx, by) = (b.x, b.y);
    format!(
        r#"
name = "two_link"
gravity = [{gx:?}, {gy:?}, {gz:?}]

[object]
mass = 1.0
shape = {{ type = "box", size = [0.1, 0.1, 0.1] }}

[[finger]]
name = "tip"
at = [0.05, 0.0, 0.0]
approach = [-1.0, 0.0, 0.0]
tangent = [0.0, 1.0, 0.0]
model = "pcwf"
mu = 0.5

[finger.manipulator]
joints = [ {{ axis = [0, 0, 1], point = [{bx:?}, {by:?}, 0.0] }}, {{ axis = [0, 0, 1], point = [{j2:?}, {by:?}, 0.0] }} ]
angles = [{q0:?}, {q1:?}]
link = [ {{ mass = {M1:?}, center_of_mass = [{k1:?}, {by:?}, 0.0] }}, {{ mass = {M2:?}, center_of_mass = [{k2:?}, {by:?}, 0.0] }} ]
{extra}

[[support]]
name = "hinge"
type = "hinge"
point = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]

[[motion]]
{motion}

[[task]]
name = "turn"
"#,
        gx = gravity[0],
        gy = gravity[1],
        gz = gravity[2],
        j2 = bx + L1,
        k1 = bx + C1,
        k2 = bx + L1 + C2,
        q0 = q[0],
        q1 = q[1],
    )
}

fn load(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("two_link.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// `J` and `g` compiled at pose `k` of the first task.
fn compiled(s: &Scenario, k: usize) -> (nalgebra::DMatrix<f64>, DVector<f64>) {
    let m = &s.variants[0];
    let p = compile_pose(m, &m.tasks[0], &s.poses(0)[k]).unwrap();
    assert_eq!(p.manipulators.len(), 1);
    (p.manipulators[0].jacobian.clone(), p.manipulators[0].gravity_torque_nm.clone())
}

/// The holding torques of the two-link arm at angles `q` against gravity
/// `(gx, gy, 0)`: `g = -(r x m gvec) . z` summed over the links each joint carries.
fn g_closed_form(q: [f64; 2], gx: f64, gy: f64) -> [f64; 2] {
    let (c1, s1) = (q[0].cos(), q[0].sin());
    let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
    // moment arm of each centre of mass from joint 1 and joint 2, in the plane
    let r1 = (C1 * c1, C1 * s1);
    let r2_from_1 = (L1 * c1 + C2 * c12, L1 * s1 + C2 * s12);
    let r2_from_2 = (C2 * c12, C2 * s12);
    let hold = |r: (f64, f64), m: f64| -(r.0 * m * gy - r.1 * m * gx);
    [hold(r1, M1) + hold(r2_from_1, M2), hold(r2_from_2, M2)]
}

/// The cube (and the contact with it) turns about +z through the origin.
const TURN: &str = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 10.0\nsteps = 2";

const ANGLES: [[f64; 2]; 5] = [[0.0, 0.0], [0.4, 0.7], [1.2, -0.9], [-0.6, 1.8], [2.5, -2.0]];

#[test]
fn link_gravity_was_a_fixed_minus_z_instead_of_the_scenarios_gravity() {
    for q in ANGLES {
        // the arm in the vertical x-y plane, gravity along -y
        let (_, g) = compiled(&load(&two_link([0.0, -9.81, 0.0], q, "", TURN)), 0);
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        let want = [9.81 * (M1 * C1 * c1 + M2 * (L1 * c1 + C2 * c12)), 9.81 * M2 * C2 * c12];
        for j in 0..2 {
            assert!((g[j] - want[j]).abs() < 1e-12, "q = {q:?}: g[{j}] = {} want {}", g[j], want[j]);
        }
        // gravity flipped: g flips
        let (_, up) = compiled(&load(&two_link([0.0, 9.81, 0.0], q, "", TURN)), 0);
        // gravity along -x, twice as strong: the closed form with the sines
        let (_, side) = compiled(&load(&two_link([-19.62, 0.0, 0.0], q, "", TURN)), 0);
        // gravity along the joint axes: no torque at all (the old fixed -z gave this for every scenario)
        let (_, along) = compiled(&load(&two_link([0.0, 0.0, -9.81], q, "", TURN)), 0);
        let want_side = g_closed_form(q, -19.62, 0.0);
        for j in 0..2 {
            assert!((up[j] + want[j]).abs() < 1e-12, "q = {q:?}: reversed g[{j}] = {}", up[j]);
            assert!(
                (side[j] - want_side[j]).abs() < 1e-12,
                "q = {q:?}: side g[{j}] = {} want {}",
                side[j],
                want_side[j]
            );
            assert!(along[j].abs() < 1e-12, "q = {q:?}: g along the axes = {}", along[j]);
        }
        let check = g_closed_form(q, 0.0, -9.81);
        assert!((check[0] - want[0]).abs() < 1e-12 && (check[1] - want[1]).abs() < 1e-12);
    }
}

/// The contact frame's axes (t, o, n) in the world at the start: n = -x into
/// the cube, t = +y (the hint), o = n x t = -z.
fn contact_axes_start() -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::from_columns(&[Vector3::y(), -Vector3::z(), -Vector3::x()])
}

/// The two-link arm's `J` in `{c}` at angles `q` when the cube has turned by `s` about +z.
fn j_closed_form(q: [f64; 2], s: f64) -> nalgebra::DMatrix<f64> {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    // world: v = z x (tip - joint), omega = z
    let v = [Vector3::new(-L1 * s1 - L2 * s12, L1 * c1 + L2 * c12, 0.0), Vector3::new(-L2 * s12, L2 * c12, 0.0)];
    let r_wc = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), s).matrix() * contact_axes_start();
    let mut j = nalgebra::DMatrix::zeros(6, 2);
    for i in 0..2 {
        let vc = r_wc.transpose() * v[i];
        let wc = r_wc.transpose() * Vector3::z();
        for r in 0..3 {
            j[(r, i)] = vc[r];
            j[(r + 3, i)] = wc[r];
        }
    }
    j
}

fn assert_close(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}");
    assert!((a - b).amax() < tol, "{what}: {a} vs {b}");
}

#[test]
fn two_link_jacobian_and_gravity_match_the_closed_form_at_the_grasp() {
    for q in ANGLES {
        let s = load(&two_link([0.0, -9.81, 0.0], q, "", TURN));
        let r = s.variants[0].fingers[0].contact.body_from_contact.rotation.to_rotation_matrix();
        assert!((r.matrix() - contact_axes_start()).amax() < 1e-12, "the contact frame is (y, -z, -x)");
        let (j, g) = compiled(&s, 0);
        assert_close(&j, &j_closed_form(q, 0.0), 1e-12, &format!("J at q = {q:?}"));
        let want = g_closed_form(q, 0.0, -9.81);
        assert!((g[0] - want[0]).abs() < 1e-12 && (g[1] - want[1]).abs() < 1e-12, "g at q = {q:?}");
    }
}

#[test]
fn held_keeps_the_grasps_j_and_g_over_the_motion_written_or_by_default() {
    let q = [0.4, 0.9];
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 60.0\nsteps = 12";
    let default = load(&two_link([0.0, -9.81, 0.0], q, "", motion));
    let held = load(&two_link([0.0, -9.81, 0.0], q, "follow = \"held\"", motion));
    let (j0, g0) = compiled(&default, 0);
    for k in 0..=12 {
        let (j, g) = compiled(&default, k);
        let (jh, gh) = compiled(&held, k);
        // exactly (bit for bit) the grasp's, in {c}, as before `follow` existed
        assert_eq!(j, j0, "pose {k}");
        assert_eq!(g, g0, "pose {k}");
        assert_eq!(jh, j0, "pose {k}");
        assert_eq!(gh, g0, "pose {k}");
    }
}

/// The analytic inverse kinematics of the two-link arm for the contact at
/// angle `s` on the circle of radius 0.05 about the origin, on the elbow
/// branch of `elbow` (its sign).
fn ik_closed_form(base: Vector3<f64>, s: f64, elbow: f64) -> [f64; 2] {
    let d = 0.05 * Vector3::new(s.cos(), s.sin(), 0.0) - base;
    let c2 = (d.norm_squared() - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
    let q2 = elbow.signum() * c2.acos();
    let q1 = d.y.atan2(d.x) - (L2 * q2.sin()).atan2(L1 + L2 * q2.cos());
    [q1, q2]
}

/// `a - b` wrapped into (-pi, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

#[test]
fn ik_follows_a_circular_motion_of_the_contact_on_the_warm_started_elbow_branch() {
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 300.0\nsteps = 100";
    for q0 in [[0.4, 0.9], [1.2, -0.9]] {
        let b = base(q0);
        let s = load(&two_link([0.0, -9.81, 0.0], q0, "follow = \"ik\"", motion));
        let m = &s.variants[0];
        let finger = &m.fingers[0];
        let chain = finger.manipulator.as_ref().unwrap();
        let poses = s.poses(0);
        assert_eq!(poses.len(), 101);
        for pose in &poses {
            let q = chain.angles_at(pose, &finger.contact.body_from_contact).unwrap();
            let want = ik_closed_form(b, pose.s, q0[1]);
            for i in 0..2 {
                let d = angle_diff(q[i], want[i]);
                assert!(
                    d.abs() < 1e-8,
                    "q0 = {q0:?} pose {} (s = {}): q[{i}] = {} want {} ({d:e})",
                    pose.index,
                    pose.s,
                    q[i],
                    want[i]
                );
            }
            assert!(q[1].signum() == q0[1].signum(), "the elbow stays on its branch");
            // the fingertip is at the contact
            let tip = chain.fingertip(&q).translation.vector;
            let contact = 0.05 * Vector3::new(pose.s.cos(), pose.s.sin(), 0.0);
            assert!((tip - contact).norm() < 1e-9, "pose {}: tip {tip} vs contact {contact}", pose.index);
            // J and g of the compiled problem follow the solved angles
            let (j, g) = compiled(&s, pose.index);
            assert_close(&j, &j_closed_form(want, pose.s), 1e-8, &format!("J at pose {}", pose.index));
            let gw = g_closed_form(want, 0.0, -9.81);
            assert!((g[0] - gw[0]).abs() < 1e-8 && (g[1] - gw[1]).abs() < 1e-8, "g at pose {}", pose.index);
        }
        // at the grasp held and ik agree exactly
        let held = load(&two_link([0.0, -9.81, 0.0], q0, "", motion));
        assert_eq!(compiled(&held, 0), compiled(&s, 0));
    }
}

#[test]
fn ik_beyond_the_reach_is_a_located_error_naming_the_finger_the_pose_and_the_residual() {
    // a translation of the cube along +x by 0.2 m: the arm (reach 0.55 m from its base) loses the contact
    let motion = "axis = [1.0, 0.0, 0.0]\npoint = [0.0, 0.0, 0.0]\npitch = \"inf\"\nmagnitude = 0.2\nsteps = 20";
    let text = two_link([0.0, -9.81, 0.0], [0.4, 0.9], "follow = \"ik\"", motion);
    let e = Scenario::parse(&text, Path::new("two_link.toml")).expect_err("out of reach").to_string();
    assert!(e.contains("finger[0].manipulator") && e.contains("\"tip\""), "{e}");
    assert!(e.contains("pose ") && e.contains("cannot reach") && e.contains("tolerance 1e-6 m"), "{e}");
    // held never solves: the same motion loads
    let held = two_link([0.0, -9.81, 0.0], [0.4, 0.9], "", motion);
    Scenario::parse(&held, Path::new("two_link.toml")).unwrap();
}

#[test]
fn ik_stays_within_the_angle_limits_and_reports_what_they_forbid() {
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 300.0\nsteps = 100";
    let q0 = [0.4, 0.9];
    // loose limits: the same angles as without
    let loose =
        load(&two_link([0.0, -9.81, 0.0], q0, "follow = \"ik\"\nangle_min = [-6, -6]\nangle_max = [6, 6]", motion));
    let finger = &loose.variants[0].fingers[0];
    let chain = finger.manipulator.as_ref().unwrap();
    let b = base(q0);
    let mut q2_range = (f64::INFINITY, f64::NEG_INFINITY);
    for pose in loose.poses(0) {
        let q = chain.angles_at(&pose, &finger.contact.body_from_contact).unwrap();
        let want = ik_closed_form(b, pose.s, 1.0);
        assert!(angle_diff(q[1], want[1]).abs() < 1e-8);
        q2_range = (q2_range.0.min(q[1]), q2_range.1.max(q[1]));
    }
    // an elbow limit inside the range the motion needs: the first pose beyond it is out of reach
    let tight = two_link(
        [0.0, -9.81, 0.0],
        q0,
        &format!("follow = \"ik\"\nangle_max = [6, {:?}]", 0.5 * (q0[1] + q2_range.1)),
        motion,
    );
    let e = Scenario::parse(&tight, Path::new("two_link.toml")).expect_err("limited").to_string();
    assert!(e.contains("cannot reach"), "{e}");
    // grasp angles outside the limits are refused
    let outside = two_link([0.0, -9.81, 0.0], q0, "angle_max = [0.3, 6]", motion);
    let e = Scenario::parse(&outside, Path::new("two_link.toml")).expect_err("outside").to_string();
    assert!(e.contains("angles[0]") && e.contains("outside the joint's limits"), "{e}");
}

/// The cube of [`two_link`] held by a chain of revolute `joints` (axis,
/// point; home pose, world) at angles `q0`, with `follow = "ik"`, no links;
/// the cube turns about +z through the origin by 120 degrees.
fn chain(joints: &[([f64; 3], [f64; 3])], q0: &[f64]) -> Scenario {
    let joints: Vec<String> = joints
        .iter()
        .map(|(a, p)| {
            format!("{{ axis = [{:?}, {:?}, {:?}], point = [{:?}, {:?}, {:?}] }}", a[0], a[1], a[2], p[0], p[1], p[2])
        })
        .collect();
    let angles: Vec<String> = q0.iter().map(|q| format!("{q:?}")).collect();
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 120.0\nsteps = 40";
    let text = two_link([0.0, -9.81, 0.0], [0.4, 0.9], "", motion);
    // replace the two-link arm by this chain
    let start = text.find("joints = ").unwrap();
    let end = text[start..].find("\n\n").unwrap() + start;
    let manipulator = format!("joints = [{}]\nangles = [{}]\nfollow = \"ik\"", joints.join(", "), angles.join(", "));
    load(&format!("{}{}{}", &text[..start], manipulator, &text[end..]))
}

/// A chain whose first joint is the motion's axis (+z through the origin)
/// follows it with that joint alone: `q(s) = q0 + s e_1`, the only solution
/// near the warm start of a chain that is not redundant. Checked at every
/// pose to 1e-8, with the fingertip at the contact (and, for six joints, in
/// the contact's orientation).
fn follows_with_the_first_joint(joints: &[([f64; 3], [f64; 3])], q0: &[f64]) {
    let s = chain(joints, q0);
    let finger = &s.variants[0].fingers[0];
    let arm = finger.manipulator.as_ref().unwrap();
    for pose in s.poses(0) {
        let q = arm.angles_at(&pose, &finger.contact.body_from_contact).unwrap();
        for i in 0..q0.len() {
            let want = if i == 0 { q0[0] + pose.s } else { q0[i] };
            let d = angle_diff(q[i], want);
            assert!(d.abs() < 1e-8, "{} joints, pose {}: q[{i}] = {} want {want} ({d:e})", q0.len(), pose.index, q[i]);
        }
        let tip = arm.fingertip(&q);
        let contact = pose.world_from_body * finger.contact.body_from_contact;
        assert!((tip.translation.vector - contact.translation.vector).norm() < 1e-9, "pose {}", pose.index);
        if q0.len() >= 6 {
            assert!(tip.rotation.angle_to(&contact.rotation) < 1e-9, "pose {}: orientation", pose.index);
        }
        // J in the contact frame at the pose: the first joint's column is the
        // contact's twist under the motion itself, z x p and z, in {c}
        let (j, _) = compiled(&s, pose.index);
        let r_cw = contact.rotation.inverse();
        let v = r_cw * Vector3::z().cross(&contact.translation.vector);
        let w = r_cw * Vector3::z();
        for r in 0..3 {
            assert!(
                (j[(r, 0)] - v[r]).abs() < 1e-9 && (j[(r + 3, 0)] - w[r]).abs() < 1e-9,
                "pose {}: J[:, 0]",
                pose.index
            );
        }
    }
}

#[test]
fn ik_of_a_spatial_three_joint_arm_positions_the_fingertip_only() {
    // base yaw about the motion axis, shoulder and elbow pitch
    let joints =
        [([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]), ([0.0, 1.0, 0.0], [0.2, 0.1, 0.3]), ([0.0, 1.0, 0.0], [0.45, 0.1, 0.3])];
    follows_with_the_first_joint(&joints, &[0.3, 0.5, -0.8]);
}

#[test]
fn ik_of_a_six_joint_arm_keeps_the_fingertips_position_and_orientation() {
    // base yaw about the motion axis, shoulder, elbow, and a spherical wrist
    let joints = [
        ([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.1, 0.0, 0.3]),
        ([0.0, 1.0, 0.0], [0.4, 0.0, 0.3]),
        ([1.0, 0.0, 0.0], [0.6, 0.0, 0.3]),
        ([0.0, 1.0, 0.0], [0.6, 0.0, 0.3]),
        ([1.0, 0.0, 0.0], [0.6, 0.0, 0.3]),
    ];
    follows_with_the_first_joint(&joints, &[0.3, 0.5, -0.8, 0.4, 0.6, -0.3]);
}

#[test]
fn an_ik_scenario_evaluates_every_pose_with_the_solved_j_and_g() {
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 90.0\nsteps = 30";
    let s = load(&two_link(
        [0.0, -9.81, 0.0],
        [0.4, 0.9],
        "follow = \"ik\"\ntorque_min = [-20, -20]\ntorque_max = [20, 20]",
        motion,
    ));
    let results = grasp_scene::evaluate_cases(&s, &grasp_metric::MetricSettings::default()).unwrap();
    assert_eq!(results.len(), 1);
    assert_eq!(results[0].poses.len(), 31);
    for (k, p) in results[0].poses.iter().enumerate() {
        let (j, g) = compiled(&s, k);
        assert_eq!(p.problem.manipulators[0].jacobian, j, "pose {k}");
        assert_eq!(p.problem.manipulators[0].gravity_torque_nm, g, "pose {k}");
    }
}
