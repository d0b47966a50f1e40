//! Serial manipulators (docs/models.md and docs/manipulators.md) against closed forms: a
//! planar two-link arm in a vertical plane, its gravity torques against the
//! scenario's gravity, its Jacobian, and `follow = "ik"` along a circular
//! motion of the contact against the analytic inverse kinematics.

use std::path::Path;

use grasp_metric::MetricStatus;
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
    // as if in scenarios/: the URDF files are found in ../assets/
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/two_link.toml");
    Scenario::parse(text, &path).unwrap_or_else(|e| panic!("{e}"))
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

/// The contact of [`two_link`] (the +x face's centre) after the cube moved by
/// `s` along +x, and after it turned by `s` about +z.
fn contact_translated(s: f64) -> Vector3<f64> {
    Vector3::new(CONTACT[0] + s, 0.0, 0.0)
}

#[test]
fn ik_beyond_the_reach_is_the_poses_unreachable_status_naming_the_finger_and_the_residual() {
    // a translation of the cube along +x by 0.2 m: the arm (reach L1 + L2 = 0.55 m from its base)
    // loses the contact at s = 0.0746 (between poses 7 and 8)
    let motion = "axis = [1.0, 0.0, 0.0]\npoint = [0.0, 0.0, 0.0]\npitch = \"inf\"\nmagnitude = 0.2\nsteps = 20";
    let q0 = [0.4, 0.9];
    let b = base(q0);
    let s = load(&two_link([0.0, -9.81, 0.0], q0, "follow = \"ik\"", motion));
    let results = grasp_scene::evaluate_cases(&s, &grasp_metric::MetricSettings::default()).unwrap();
    let case = &results[0];
    let mut first_unreachable = None;
    for p in &case.poses {
        let d = (contact_translated(p.s) - b).norm();
        assert_eq!(p.chains.len(), 1);
        let chain = &p.chains[0];
        assert_eq!((chain.finger.as_str(), chain.finger_index), ("tip", 0));
        assert_eq!(chain.joint_names, ["joints[0]", "joints[1]"]);
        if d > L1 + L2 {
            first_unreachable.get_or_insert(p.index);
            let MetricStatus::Unreachable { finger, residual_m } = p.solution.status() else {
                panic!("pose {} (d = {d}) is {:?}", p.index, p.solution.status())
            };
            assert_eq!(finger, "tip");
            // the closest the arm comes is stretched towards the contact: d - (L1 + L2)
            let want = d - (L1 + L2);
            assert!(
                (residual_m - want).abs() < 1e-10 && *residual_m >= want - 1e-12,
                "pose {}: {residual_m} vs {want}",
                p.index
            );
            assert_eq!(chain.unreachable_residual_m, Some(*residual_m));
            assert_eq!(p.solution.eta(), None);
            assert_eq!(p.solution.status().as_str(), "unreachable");
            // the angles reported are the stretched arm's: q2 = 0, q1 towards the contact
            let to = contact_translated(p.s) - b;
            assert!(angle_diff(chain.angles_rad[1], 0.0).abs() < 1e-3, "pose {}: {:?}", p.index, chain.angles_rad);
            assert!(angle_diff(chain.angles_rad[0], to.y.atan2(to.x)).abs() < 1e-3, "pose {}", p.index);
        } else {
            // solved (the hinge makes the translation's task unbounded: not this test's subject)
            assert_ne!(p.solution.status().kind(), grasp_metric::StatusKind::Unreachable, "pose {} (d = {d})", p.index);
            assert_eq!(chain.unreachable_residual_m, None);
        }
    }
    assert_eq!(first_unreachable, Some(8));
    assert_eq!(case.global.eta, None);
    // compile_pose (the grasp wrench space, the rollout) still refuses such a pose, located
    let m = &s.variants[0];
    let e = compile_pose(m, &m.tasks[0], &s.poses(0)[8]).unwrap_err();
    assert_eq!(e.field, "finger[0].manipulator");
    assert!(e.message.contains("\"tip\"") && e.message.contains("pose 8 "), "{e}");
    assert!(e.message.contains("cannot reach") && e.message.contains("tolerance 1e-6 m"), "{e}");
    // held never solves: every pose is optimal
    let held = load(&two_link([0.0, -9.81, 0.0], q0, "", motion));
    let results = grasp_scene::evaluate_cases(&held, &grasp_metric::MetricSettings::default()).unwrap();
    assert!(results[0].poses.iter().all(|p| p.solution.status().kind() != grasp_metric::StatusKind::Unreachable
        && p.chains[0].unreachable_residual_m.is_none()));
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
    // an elbow limit inside the range the motion needs: every pose beyond it is unreachable, with
    // the elbow at its limit and the residual the distance from the contact to the circle the
    // fingertip sweeps with the elbow there, |d - |L1 + L2 e^(i q2max)||
    let q2max = 0.5 * (q0[1] + q2_range.1);
    let tight = load(&two_link(
        [0.0, -9.81, 0.0],
        q0,
        &format!("follow = \"ik\"\nangle_max = [6, {q2max:?}]\ntorque_min = [-20, -20]\ntorque_max = [20, 20]"),
        motion,
    ));
    let results = grasp_scene::evaluate_cases(&tight, &grasp_metric::MetricSettings::default()).unwrap();
    let radius = (L1 * L1 + L2 * L2 + 2.0 * L1 * L2 * q2max.cos()).sqrt();
    let (mut reached, mut unreachable) = (0, 0);
    for p in &results[0].poses {
        let need = ik_closed_form(b, p.s, 1.0)[1];
        let chain = &p.chains[0];
        assert!(chain.angles_rad[1] <= q2max, "pose {}: the elbow beyond its limit", p.index);
        if need > q2max + 1e-6 {
            unreachable += 1;
            let MetricStatus::Unreachable { residual_m, .. } = p.solution.status() else {
                panic!("pose {} needs q2 = {need} > {q2max}: {:?}", p.index, p.solution.status())
            };
            let d = (0.05 * Vector3::new(p.s.cos(), p.s.sin(), 0.0) - b).norm();
            assert!(
                (residual_m - (d - radius).abs()).abs() < 1e-12,
                "pose {}: {residual_m} vs {}",
                p.index,
                (d - radius).abs()
            );
            assert!((chain.angles_rad[1] - q2max).abs() < 1e-9, "pose {}: the elbow at its limit", p.index);
        } else if need < q2max - 1e-6 {
            reached += 1;
            assert!(p.solution.is_optimal(), "pose {}: {:?}", p.index, p.solution.status());
            assert!(angle_diff(chain.angles_rad[1], need).abs() < 1e-8, "pose {}", p.index);
        }
    }
    assert!(reached > 10 && unreachable > 10, "{reached} reached, {unreachable} unreachable");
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

// ---------------------------------------------------------------------------
// URDF chains

/// The shipped planar arm `assets/urdf/planar_arm_3r.urdf`: link lengths,
/// masses with their centres (from each link's joint), efforts and angle limits.
const ARM_LENGTHS: [f64; 3] = [0.35, 0.30, 0.10];
const ARM_MASSES: [(f64, f64); 3] = [(1.2, 0.175), (0.8, 0.15), (0.15, 0.05)];
const ARM_EFFORTS: [f64; 3] = [6.0, 4.0, 1.5];
const ARM_LIMITS: [f64; 3] = [2.6, 2.6, 2.0];

/// The arm's tip in its base frame at angles `q` (the plane z = 0).
fn arm_tip_local(q: [f64; 3]) -> Vector3<f64> {
    let (mut x, mut y, mut a) = (0.0, 0.0, 0.0);
    for i in 0..3 {
        a += q[i];
        x += ARM_LENGTHS[i] * a.cos();
        y += ARM_LENGTHS[i] * a.sin();
    }
    Vector3::new(x, y, 0.0)
}

fn vec_toml(v: &Vector3<f64>) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

/// [`two_link`]'s cube with its finger on the chain `manipulator` (the body of
/// `[finger.manipulator]`) instead of the two-link arm.
fn cube_with(gravity: [f64; 3], manipulator: &str, motion: &str) -> String {
    let text = two_link(gravity, [0.4, 0.9], "", motion);
    let start = text.find("joints = ").unwrap();
    let end = text[start..].find("\n\n").unwrap() + start;
    format!("{}{}{}", &text[..start], manipulator, &text[end..])
}

/// The shipped arm placed with its base rotated by `angle` about `axis` and
/// positioned so that its tip is at the cube's contact at angles `q`: as a
/// URDF chain, and the same chain written as screw axes and links (the
/// URDF's effort and angle limits written out).
fn arm_both_ways(axis: [f64; 3], angle: f64, q: [f64; 3], extra: &str) -> (String, String) {
    let axis_unit = nalgebra::Unit::new_normalize(Vector3::from(axis));
    let r = nalgebra::UnitQuaternion::from_axis_angle(&axis_unit, angle);
    let base = Vector3::from(CONTACT) - r * arm_tip_local(q);
    let angles = format!("[{:?}, {:?}, {:?}]", q[0], q[1], q[2]);
    let urdf = format!(
        "urdf = \"urdf/planar_arm_3r.urdf\"\nbase_link = \"base\"\ntip_link = \"tip\"\nbase_position = {}\nbase_rotation = {{ axis = [{:?}, {:?}, {:?}], angle = {angle:?} }}\nangles = {angles}\n{extra}",
        vec_toml(&base),
        axis[0],
        axis[1],
        axis[2]
    );
    let z = r * Vector3::z();
    let mut joints = Vec::new();
    let mut links = Vec::new();
    let mut along = 0.0;
    for i in 0..3 {
        joints.push(format!(
            "{{ axis = {}, point = {} }}",
            vec_toml(&z),
            vec_toml(&(base + r * Vector3::new(along, 0.0, 0.0)))
        ));
        let (m, c) = ARM_MASSES[i];
        links.push(format!(
            "{{ mass = {m:?}, center_of_mass = {} }}",
            vec_toml(&(base + r * Vector3::new(along + c, 0.0, 0.0)))
        ));
        along += ARM_LENGTHS[i];
    }
    let list = |v: [f64; 3], sign: f64| format!("[{:?}, {:?}, {:?}]", sign * v[0], sign * v[1], sign * v[2]);
    let written = format!(
        "joints = [{}]\nlink = [{}]\nangles = {angles}\ntorque_min = {}\ntorque_max = {}\nangle_min = {}\nangle_max = {}\n{extra}",
        joints.join(", "),
        links.join(", "),
        list(ARM_EFFORTS, -1.0),
        list(ARM_EFFORTS, 1.0),
        list(ARM_LIMITS, -1.0),
        list(ARM_LIMITS, 1.0),
    );
    (urdf, written)
}

#[test]
fn a_urdf_chain_gives_the_same_j_g_and_limits_as_the_chain_written_as_screw_axes() {
    let gravity = [1.5, -9.81, -2.0];
    let turn = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 10.0\nsteps = 2";
    // held, with the arm's plane tilted: J and g at the grasp
    for (axis, angle, q) in [
        ([0.3, -0.5, 0.8], 0.7, [0.5, -0.8, 0.6]),
        ([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2, [-1.1, 2.2, -0.4]),
        ([0.0, 0.0, 1.0], 0.0, [0.0, 0.0, 0.0]),
    ] {
        let (urdf, written) = arm_both_ways(axis, angle, q, "");
        let a = load(&cube_with(gravity, &urdf, turn));
        let b = load(&cube_with(gravity, &written, turn));
        let (ja, ga) = compiled(&a, 0);
        let (jb, gb) = compiled(&b, 0);
        assert_close(&ja, &jb, 1e-12, &format!("J at q = {q:?}"));
        assert!((&ga - &gb).amax() < 1e-12, "g at q = {q:?}: {ga} vs {gb}");
        assert!(ga.amax() > 0.1, "the links load the joints: {ga}");
        let ma = a.variants[0].fingers[0].manipulator.as_ref().unwrap();
        let mb = b.variants[0].fingers[0].manipulator.as_ref().unwrap();
        assert_eq!(ma.joint_names, ["shoulder", "elbow", "wrist"]);
        assert_eq!(mb.joint_names, ["joints[0]", "joints[1]", "joints[2]"]);
        // the efforts are the torque limits, lower and upper the angle limits
        assert_eq!(ma.at_grasp.torque_min_nm, mb.at_grasp.torque_min_nm);
        assert_eq!(ma.at_grasp.torque_max_nm, mb.at_grasp.torque_max_nm);
        assert_eq!(ma.angle_min_rad, mb.angle_min_rad);
        assert_eq!(ma.angle_max_rad, mb.angle_max_rad);
        // the fingertip at the grasp is the tip link's origin
        let tip = ma.fingertip(&ma.grasp_angles_rad).translation.vector;
        assert!((tip - Vector3::from(CONTACT)).norm() < 1e-12);
        // the joints' axes at the grasp (for drawing the arm): the base turned by the angles before each
        let r = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::from(axis)), angle);
        let base = Vector3::from(CONTACT) - r * arm_tip_local(q);
        let mut at = Vector3::zeros();
        let mut turned = 0.0;
        for (i, (motion, direction, point)) in ma.joint_axes(&ma.grasp_angles_rad).into_iter().enumerate() {
            assert_eq!(motion, grasp_metric::JointMotion::Revolute);
            assert!((direction - r * Vector3::z()).norm() < 1e-12, "joint {i} axis");
            assert!((point - (base + r * at)).norm() < 1e-12, "joint {i} at {point} want {}", base + r * at);
            turned += q[i];
            at += ARM_LENGTHS[i] * Vector3::new(turned.cos(), turned.sin(), 0.0);
        }
    }
    // ik, the arm in the plane of the motion (base turned about z): the same angles, J, g and eta at every pose
    let motion = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 60.0\nsteps = 20";
    let (urdf, written) = arm_both_ways([0.0, 0.0, 1.0], 2.5, [0.6, -1.2, 0.7], "follow = \"ik\"");
    let a = load(&cube_with(gravity, &urdf, motion));
    let b = load(&cube_with(gravity, &written, motion));
    let settings = grasp_metric::MetricSettings::default();
    let ra = grasp_scene::evaluate_cases(&a, &settings).unwrap();
    let rb = grasp_scene::evaluate_cases(&b, &settings).unwrap();
    for (pa, pb) in ra[0].poses.iter().zip(&rb[0].poses) {
        let k = pa.index;
        assert!(pa.chains[0].unreachable_residual_m.is_none(), "pose {k} reachable");
        for (x, y) in pa.chains[0].angles_rad.iter().zip(&pb.chains[0].angles_rad) {
            assert!(
                (x - y).abs() < 1e-10,
                "pose {k}: angles {:?} vs {:?}",
                pa.chains[0].angles_rad,
                pb.chains[0].angles_rad
            );
        }
        let (ma, mb) = (&pa.problem.manipulators[0], &pb.problem.manipulators[0]);
        assert_close(&ma.jacobian, &mb.jacobian, 1e-10, &format!("J at pose {k}"));
        assert!((&ma.gravity_torque_nm - &mb.gravity_torque_nm).amax() < 1e-10, "g at pose {k}");
        let (ea, eb) = (pa.solution.eta().unwrap(), pb.solution.eta().unwrap());
        assert!((ea - eb).abs() < 1e-9 * (1.0 + eb.abs()), "eta at pose {k}: {ea} vs {eb}");
    }
    assert!(ra[0].poses.len() == 21);
}

#[test]
fn the_scenario_overrides_the_urdfs_effort_and_angle_limits_side_by_side() {
    let turn = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 10.0\nsteps = 2";
    let (urdf, _) = arm_both_ways(
        [0.0, 0.0, 1.0],
        0.0,
        [0.5, -0.8, 0.6],
        "torque_max = [1.0, 2.0, 3.0]\nangle_min = [-1.0, -1.5, -0.5]",
    );
    let s = load(&cube_with([0.0, -9.81, 0.0], &urdf, turn));
    let m = s.variants[0].fingers[0].manipulator.as_ref().unwrap();
    assert_eq!(m.at_grasp.torque_max_nm.as_slice(), [1.0, 2.0, 3.0]);
    assert_eq!(m.at_grasp.torque_min_nm.as_slice(), [-6.0, -4.0, -1.5]);
    assert_eq!(m.angle_min_rad.as_slice(), [-1.0, -1.5, -0.5]);
    assert_eq!(m.angle_max_rad.as_slice(), [2.6, 2.6, 2.0]);
    // the grasp's angles must lie within the URDF's limits, and the message names the joint and its line
    let (outside, _) = arm_both_ways([0.0, 0.0, 1.0], 0.0, [0.5, -0.8, 2.1], "");
    let e = Scenario::parse(
        &cube_with([0.0, -9.81, 0.0], &outside, turn),
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/arm.toml"),
    )
    .expect_err("outside")
    .to_string();
    assert!(e.contains("angles[2]") && e.contains("[-2, 2]") && e.contains("URDF joint \"wrist\""), "{e}");
    assert!(e.contains("planar_arm_3r.urdf line 62"), "{e}");
}

/// A joint of the spatial test chain: name, type, parent, child, origin xyz
/// and rpy, axis, and `<limit lower upper effort>` (`None`: no element).
type JointRow =
    (&'static str, &'static str, &'static str, &'static str, [f64; 3], [f64; 3], [f64; 3], Option<[f64; 3]>);

/// A spatial chain with every kind of joint the reader takes, origins with
/// rpy, axes off the frame's axes, fixed joints inside the chain, links that
/// hang from it off the path (fixed, and behind a movable side joint), a link
/// beyond the tip, and links above and beside the base that load nothing.
const SPATIAL_JOINTS: [JointRow; 10] = [
    ("mount", "fixed", "stand", "base", [0.1, 0.0, 0.0], [0.0, 0.0, 0.3], [1.0, 0.0, 0.0], None),
    ("beside", "revolute", "base", "side", [0.0, 0.2, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], Some([-1.0, 1.0, 5.0])),
    ("j1", "revolute", "base", "l1", [0.05, 0.02, 0.1], [0.3, -0.2, 0.5], [0.0, 0.0, 1.0], Some([-3.0, 3.0, 7.0])),
    ("j2", "prismatic", "l1", "l2", [0.2, 0.0, 0.05], [0.0, 0.7, 0.0], [1.0, 1.0, 0.0], Some([-0.1, 0.3, 40.0])),
    ("bend", "fixed", "l2", "l2b", [0.1, -0.05, 0.0], [0.2, 0.1, -0.4], [1.0, 0.0, 0.0], None),
    ("spin", "revolute", "l2", "side_arm", [0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], Some([-1.0, 1.0, 2.0])),
    ("j3", "continuous", "l2b", "l3", [0.0, 0.15, 0.0], [-0.5, 0.0, 0.3], [0.3, -0.4, 0.866], Some([0.0, 0.0, 2.5])),
    ("sensor_mount", "fixed", "l3", "sensor", [0.02, 0.0, 0.05], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], None),
    ("j4", "revolute", "l3", "l4", [0.12, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 1.0, 0.0], Some([-2.0, 2.0, 3.0])),
    ("tip_mount", "fixed", "l4", "tip", [0.08, 0.0, 0.01], [0.0, -0.3, 0.0], [1.0, 0.0, 0.0], None),
];
/// The links with an inertial: name, mass, centre of mass (xyz of the
/// inertial's origin, with an rpy that must not matter), and the movable
/// chain joints (indices into j1..j4) whose motion carries them.
const SPATIAL_LINKS: [(&str, f64, [f64; 3], &[usize]); 11] = [
    ("stand", 9.0, [0.0, 0.0, 0.5], &[]),
    ("base", 3.0, [0.0, 0.0, -0.1], &[]),
    ("side", 2.0, [0.1, 0.0, 0.0], &[]),
    ("l1", 1.1, [0.1, 0.01, -0.02], &[0]),
    ("l2", 0.7, [0.05, 0.0, 0.03], &[0, 1]),
    ("l2b", 0.3, [0.0, 0.02, 0.0], &[0, 1]),
    ("side_arm", 0.5, [0.1, 0.0, 0.0], &[0, 1]),
    ("l3", 0.4, [0.03, 0.03, 0.0], &[0, 1, 2]),
    ("sensor", 0.25, [0.0, 0.0, 0.01], &[0, 1, 2]),
    ("l4", 0.2, [0.04, 0.0, 0.0], &[0, 1, 2, 3]),
    ("pad", 0.05, [0.0, 0.0, 0.0], &[0, 1, 2, 3]),
];

fn spatial_urdf() -> String {
    let v = |a: [f64; 3]| format!("{:?} {:?} {:?}", a[0], a[1], a[2]);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"spatial\">\n");
    for (name, mass, com, _) in SPATIAL_LINKS {
        s += &format!(
            "  <link name=\"{name}\">\n    <inertial>\n      <origin xyz=\"{}\" rpy=\"0.3 0.2 0.1\"/>\n      <mass value=\"{mass:?}\"/>\n      <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\n    </inertial>\n  </link>\n",
            v(com)
        );
    }
    s += "  <link name=\"tip\"/>\n";
    for (name, kind, parent, child, xyz, rpy, axis, limit) in SPATIAL_JOINTS {
        s += &format!(
            "  <joint name=\"{name}\" type=\"{kind}\">\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    <axis xyz=\"{}\"/>\n",
            v(xyz),
            v(rpy),
            v(axis)
        );
        if let Some([lo, hi, effort]) = limit {
            s += &format!("    <limit lower=\"{lo:?}\" upper=\"{hi:?}\" effort=\"{effort:?}\" velocity=\"1.0\"/>\n");
        }
        s += "  </joint>\n";
    }
    // a link beyond the tip
    s += "  <link name=\"pad\"/>\n";
    s.replace(
        "  <link name=\"pad\"/>\n",
        "  <joint name=\"after_tip\" type=\"fixed\">\n    <origin xyz=\"0 0 0.01\"/>\n    <parent link=\"tip\"/>\n    <child link=\"pad\"/>\n  </joint>\n",
    ) + "</robot>\n"
}

/// A 4 x 4 homogeneous matrix from a rotation matrix and a translation.
fn homogeneous(r: &nalgebra::Matrix3<f64>, p: &Vector3<f64>) -> nalgebra::Matrix4<f64> {
    let mut t = nalgebra::Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(p);
    t
}

/// URDF's rpy written out: `Rz(yaw) Ry(pitch) Rx(roll)`.
fn rpy_matrix(rpy: [f64; 3]) -> nalgebra::Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let rx = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = nalgebra::Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = nalgebra::Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// The se(3) matrix of the twist `(omega, v)` times `q`.
fn twist_matrix(omega: &Vector3<f64>, v: &Vector3<f64>, q: f64) -> nalgebra::Matrix4<f64> {
    let mut m = nalgebra::Matrix4::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(omega.cross_matrix() * q));
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&(v * q));
    m
}

/// The frames of every link of the spatial chain, by the URDF's own
/// recursion (parent * origin * the joint's motion), base at `world_from_base`.
fn spatial_frames(
    world_from_base: &nalgebra::Matrix4<f64>,
    q: &[f64; 4],
) -> std::collections::HashMap<&'static str, nalgebra::Matrix4<f64>> {
    let mut frames = std::collections::HashMap::new();
    frames.insert("base", *world_from_base);
    let chain = ["j1", "j2", "j3", "j4"];
    let mut rows: Vec<_> = SPATIAL_JOINTS.iter().filter(|j| j.0 != "mount").collect();
    rows.push(&("after_tip", "fixed", "tip", "pad", [0.0, 0.0, 0.01], [0.0; 3], [1.0, 0.0, 0.0], None));
    while !rows.is_empty() {
        rows.retain(|&&(name, kind, parent, child, xyz, rpy, axis, _)| {
            let Some(parent_frame) = frames.get(parent).copied() else { return true };
            let qi = chain.iter().position(|c| *c == name).map_or(0.0, |i| q[i]);
            let a = Vector3::from(axis).normalize();
            let motion = match kind {
                "prismatic" => homogeneous(&nalgebra::Matrix3::identity(), &(a * qi)),
                "fixed" => nalgebra::Matrix4::identity(),
                _ => {
                    // Rodrigues' formula, written out
                    let k = a.cross_matrix();
                    let r = nalgebra::Matrix3::identity() + k * qi.sin() + k * k * (1.0 - qi.cos());
                    homogeneous(&r, &Vector3::zeros())
                }
            };
            frames.insert(child, parent_frame * homogeneous(&rpy_matrix(rpy), &Vector3::from(xyz)) * motion);
            false
        });
    }
    frames
}

/// A twist `(omega, v)`, world.
type Twist = (Vector3<f64>, Vector3<f64>);

/// The product of exponentials of the spatial chain at `q`: the space-frame
/// screws `S_i = (omega_i, v_i)` of j1..j4 at the home pose, the space
/// Jacobian's columns `Ad(e^[S_1] q_1 ... e^[S_(i-1)] q_(i-1)) S_i`, and
/// `e^[S_1] q_1 ... e^[S_4] q_4` (the motion of the tip link from home).
fn spatial_poe(world_from_base: &nalgebra::Matrix4<f64>, q: &[f64; 4]) -> (Vec<Twist>, nalgebra::Matrix4<f64>) {
    let home = spatial_frames(world_from_base, &[0.0; 4]);
    let mut columns = Vec::new();
    let mut t = nalgebra::Matrix4::identity();
    for (i, (joint, child)) in [("j1", "l1"), ("j2", "l2"), ("j3", "l3"), ("j4", "l4")].into_iter().enumerate() {
        let row = SPATIAL_JOINTS.iter().find(|j| j.0 == joint).unwrap();
        // the joint's frame at home is its child's frame (the motion is the identity at 0)
        let m = home[child];
        let r = m.fixed_view::<3, 3>(0, 0).into_owned();
        let p = m.fixed_view::<3, 1>(0, 3).into_owned();
        let a = r * Vector3::from(row.6).normalize();
        let (omega, v) = if row.1 == "prismatic" { (Vector3::zeros(), a) } else { (a, -a.cross(&p)) };
        // the column: the screw carried by the joints before it
        let rt = t.fixed_view::<3, 3>(0, 0).into_owned();
        let pt = t.fixed_view::<3, 1>(0, 3).into_owned();
        columns.push((rt * omega, pt.cross(&(rt * omega)) + rt * v));
        t *= twist_matrix(&omega, &v, q[i]).exp();
    }
    (columns, t)
}

#[test]
fn a_spatial_urdf_chain_matches_an_independent_product_of_exponentials() {
    let dir = std::env::temp_dir().join(format!("grasp-urdf-spatial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("spatial.urdf"), spatial_urdf()).unwrap();
    let gravity = [1.0, -3.0, -9.0];
    let base_axis = Vector3::new(0.2, 0.9, -0.4).normalize();
    let base_rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(base_axis), 0.8);
    for (qi, q) in [[0.4, 0.12, -0.7, 0.9], [0.0, 0.0, 0.0, 0.0], [-2.5, -0.05, 4.0, -1.7]].into_iter().enumerate() {
        // the base placed so that the tip link's origin is at the contact at q
        let at_origin = spatial_frames(&homogeneous(base_rot.matrix(), &Vector3::zeros()), &q)["tip"];
        let base = Vector3::from(CONTACT) - at_origin.fixed_view::<3, 1>(0, 3);
        let world_from_base = homogeneous(base_rot.matrix(), &base);
        let manipulator = format!(
            "urdf = \"spatial.urdf\"\nbase_link = \"base\"\ntip_link = \"tip\"\nbase_position = {}\nbase_rotation = {{ axis = {}, angle = 0.8 }}\nangles = [{:?}, {:?}, {:?}, {:?}]",
            vec_toml(&base),
            vec_toml(&base_axis),
            q[0],
            q[1],
            q[2],
            q[3]
        );
        let turn = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 10.0\nsteps = 2";
        let path = dir.join(format!("spatial_{qi}.toml"));
        let s = Scenario::parse(&cube_with(gravity, &manipulator, turn), &path).unwrap_or_else(|e| panic!("{e}"));
        let (j, g) = compiled(&s, 0);
        let (columns, t) = spatial_poe(&world_from_base, &q);
        // the PoE derivation is right: its motion of the tip link is the URDF recursion's
        let frames = spatial_frames(&world_from_base, &q);
        let home = spatial_frames(&world_from_base, &[0.0; 4]);
        assert!((t * home["tip"] - frames["tip"]).amax() < 1e-12, "PoE vs URDF recursion at q = {q:?}");
        // J: the contact point's twist in {c}
        let contact = s.variants[0].object.world_from_body_start * s.variants[0].fingers[0].contact.body_from_contact;
        let r_cw = contact.rotation.inverse();
        let pc = contact.translation.vector;
        for (i, (omega, v)) in columns.iter().enumerate() {
            let vc = r_cw * (v + omega.cross(&pc));
            let wc = r_cw * omega;
            for r in 0..3 {
                assert!((j[(r, i)] - vc[r]).abs() < 1e-12, "q = {q:?}: J[{r}, {i}] = {} want {}", j[(r, i)], vc[r]);
                assert!((j[(r + 3, i)] - wc[r]).abs() < 1e-12, "q = {q:?}: J[{}, {i}]", r + 3);
            }
        }
        // g: minus the virtual work of every link's weight at a unit rate of each joint
        let gvec = Vector3::from(gravity);
        let mut want = [0.0; 4];
        for (name, mass, com, moves_with) in SPATIAL_LINKS.into_iter().filter(|l| !l.3.is_empty()) {
            let c = frames[name] * nalgebra::Vector4::new(com[0], com[1], com[2], 1.0);
            let c = Vector3::new(c.x, c.y, c.z);
            for &i in moves_with {
                let (omega, v) = &columns[i];
                want[i] -= (gvec * mass).dot(&(v + omega.cross(&c)));
            }
        }
        for i in 0..4 {
            assert!((g[i] - want[i]).abs() < 1e-12, "q = {q:?}: g[{i}] = {} want {}", g[i], want[i]);
        }
        // the limits: lower/upper and effort of j1, j2, j4; a continuous joint has no angle limits
        let m = s.variants[0].fingers[0].manipulator.as_ref().unwrap();
        assert_eq!(m.joint_names, ["j1", "j2", "j3", "j4"]);
        assert_eq!(m.angle_min_rad.as_slice(), [-3.0, -0.1, f64::NEG_INFINITY, -2.0]);
        assert_eq!(m.angle_max_rad.as_slice(), [3.0, 0.3, f64::INFINITY, 2.0]);
        assert_eq!(m.at_grasp.torque_max_nm.as_slice(), [7.0, 40.0, 2.5, 3.0]);
        assert_eq!(m.at_grasp.torque_min_nm.as_slice(), [-7.0, -40.0, -2.5, -3.0]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Loads `manipulator` on the cube from a scenario file at `path` and returns
/// the error, checking that it is bad input (exit code 2) located at `field`
/// on the line where that field is written.
fn urdf_error(path: &Path, manipulator: &str, field: &str) -> String {
    let turn = "axis = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\nangle_deg = 10.0\nsteps = 2";
    let text = cube_with([0.0, -9.81, 0.0], manipulator, turn);
    let e = Scenario::parse(&text, path).expect_err(field);
    assert!(e.is_bad_input(), "{e}");
    let key = field.rsplit('.').next().unwrap();
    let line =
        text.lines().position(|l| l.starts_with(&format!("{key} ="))).map(|i| i + 1).expect("the field is written");
    let e = e.to_string();
    assert!(
        e.starts_with(&format!("{}:{line}:", path.display()))
            && e.contains(&format!(": finger[0].manipulator.{field}: ")),
        "{field} at line {line}: {e}"
    );
    e
}

#[test]
fn urdf_errors_are_located_at_the_field_and_name_the_urdfs_line() {
    let dir = std::env::temp_dir().join(format!("grasp-urdf-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("arm.toml");
    let shipped = include_str!("../../../assets/urdf/planar_arm_3r.urdf");
    // beside the scenario, where the reader looks (next to it)
    std::fs::create_dir_all(dir.join("urdf")).unwrap();
    std::fs::write(dir.join("urdf/planar_arm_3r.urdf"), shipped).unwrap();
    let (good, _) = arm_both_ways([0.0, 0.0, 1.0], 0.0, [0.5, -0.8, 0.6], "");
    Scenario::parse(&cube_with([0.0, -9.81, 0.0], &good, TURN), &scenario).unwrap();
    let with = |from: &str, to: &str| good.replacen(from, to, 1);

    // the file: missing, absolute, leaving the scenario's tree
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", "urdf/missing.urdf"), "urdf");
    assert!(e.contains("\"urdf/missing.urdf\" not found"), "{e}");
    let abs = dir.join("abs.urdf");
    std::fs::write(&abs, shipped).unwrap();
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", &abs.display().to_string()), "urdf");
    assert!(e.contains("is an absolute path"), "{e}");
    for escaping in ["../abs.urdf", "urdf/../../abs.urdf", "../../assets/urdf/planar_arm_3r.urdf"] {
        let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", escaping), "urdf");
        assert!(e.contains("leaves the scenario's folder"), "{escaping}: {e}");
    }
    // ... while next to the scenario, and ../assets/ beside it, are read
    std::fs::write(dir.join("local.urdf"), shipped).unwrap();
    Scenario::parse(&cube_with([0.0, -9.81, 0.0], &with("urdf/planar_arm_3r.urdf", "./local.urdf"), TURN), &scenario)
        .unwrap();
    let in_scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/arm.toml");
    let sibling = with("urdf/planar_arm_3r.urdf", "../assets/urdf/planar_arm_3r.urdf");
    Scenario::parse(&cube_with([0.0, -9.81, 0.0], &sibling, TURN), &in_scenarios).unwrap();

    // the links: unknown, or a tip that does not hang from the base
    let e = urdf_error(&scenario, &with("base_link = \"base\"", "base_link = \"bse\""), "base_link");
    assert!(e.contains("no link \"bse\"") && e.contains("base, upper_arm, forearm, finger, tip"), "{e}");
    let e = urdf_error(&scenario, &with("tip_link = \"tip\"", "tip_link = \"top\""), "tip_link");
    assert!(e.contains("no link \"top\""), "{e}");
    let e = urdf_error(
        &scenario,
        &with("base_link = \"base\"", "base_link = \"forearm\"")
            .replace("tip_link = \"tip\"", "tip_link = \"upper_arm\""),
        "tip_link",
    );
    assert!(
        e.contains("\"upper_arm\" does not hang from base_link \"forearm\"") && e.contains("upper_arm <- base"),
        "{e}"
    );
    let e = urdf_error(&scenario, &with("base_link = \"base\"", "base_link = \"finger\""), "urdf");
    assert!(e.contains("has no movable joint"), "{e}");

    // the joints: a type a chain cannot take, a type URDF does not have (with the URDF's line)
    std::fs::write(
        dir.join("planar.urdf"),
        shipped.replacen("name=\"elbow\" type=\"revolute\"", "name=\"elbow\" type=\"planar\"", 1),
    )
    .unwrap();
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", "planar.urdf"), "urdf");
    assert!(
        e.contains("joint \"elbow\" (planar.urdf line 42)")
            && e.contains("is planar: a chain takes revolute, continuous, prismatic and fixed joints"),
        "{e}"
    );
    std::fs::write(
        dir.join("ball.urdf"),
        shipped.replacen("name=\"wrist\" type=\"revolute\"", "name=\"wrist\" type=\"ball\"", 1),
    )
    .unwrap();
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", "ball.urdf"), "urdf");
    assert!(e.contains("ball.urdf line 62: joint \"wrist\" has type \"ball\"; URDF joint types are revolute"), "{e}");
    std::fs::write(dir.join("broken.urdf"), &shipped[..shipped.len() / 2]).unwrap();
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", "broken.urdf"), "urdf");
    assert!(e.contains("URDF broken.urdf: not valid XML"), "{e}");
    std::fs::write(dir.join("zero_axis.urdf"), shipped.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 1))
        .unwrap();
    let e = urdf_error(&scenario, &with("urdf/planar_arm_3r.urdf", "zero_axis.urdf"), "urdf");
    assert!(e.contains("joint \"shoulder\" (zero_axis.urdf line 22): its axis must be a non-zero direction"), "{e}");

    // the fields: a URDF chain's tip away from the contact, fields that belong to the other kind of chain
    let e = urdf_error(&scenario, &with("angles = [0.5", "angles = [0.55"), "tip_link");
    assert!(e.contains("the tip link's origin is") && e.contains("from the contact at the grasp's angles"), "{e}");
    let e = urdf_error(&scenario, &format!("{good}joints = [ {{ axis = [0, 0, 1], point = [0, 0, 0] }} ]\n"), "joints");
    assert!(e.contains("give `joints` or a `urdf` chain, not both"), "{e}");
    let e = urdf_error(&scenario, &format!("{good}link = [ {{ mass = 1.0, center_of_mass = [0, 0, 0] }} ]\n"), "link");
    assert!(e.contains("takes its links' masses from the file"), "{e}");
    // (a missing field is located at its table)
    let e =
        Scenario::parse(&cube_with([0.0, -9.81, 0.0], &good.replace("base_link = \"base\"\n", ""), TURN), &scenario)
            .expect_err("no base_link")
            .to_string();
    assert!(
        e.contains(": finger[0].manipulator.base_link: is required with `urdf` (the first link of the chain)"),
        "{e}"
    );
    let written = "joints = [ { axis = [0, 0, 1], point = [0, 0, 0] } ]\nbase_link = \"base\"\n";
    let e = urdf_error(&scenario, written, "base_link");
    assert!(e.contains("is read only with a `urdf` chain"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------
// The shipped two-finger hand (`assets/urdf/planar_hand_2f.urdf`, `scenarios/pinch_hand.toml`)

/// The hand's finger links (proximal, distal), m, and where each finger hangs from the palm.
const HAND_LINKS: [f64; 2] = [0.07, 0.05];
const HAND_BASE_X: f64 = 0.04;
/// The link masses and their centres from each link's joint, kg and m.
const HAND_MASSES: [(f64, f64); 2] = [(0.05, 0.035), (0.03, 0.025)];

/// A finger's tip from its base at angles `q` (links along `-y` at 0, about `+z`).
fn hand_tip(q: [f64; 2]) -> Vector3<f64> {
    let u = |a: f64| Vector3::new(a.sin(), -a.cos(), 0.0);
    HAND_LINKS[0] * u(q[0]) + HAND_LINKS[1] * u(q[0] + q[1])
}

/// The analytic inverse kinematics of a finger for its tip at `d` from its base, on the
/// branch of the distal joint's sign `branch`.
fn hand_ik(d: Vector3<f64>, branch: f64) -> [f64; 2] {
    let [l1, l2] = HAND_LINKS;
    let c2 = (d.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = branch.signum() * c2.clamp(-1.0, 1.0).acos();
    // angles measured from -y: the standard two-link solution turned by 90 degrees
    let theta1 = d.y.atan2(d.x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    [theta1 + std::f64::consts::FRAC_PI_2, q2]
}

#[test]
fn the_shipped_hand_pinches_and_lifts_with_the_analytic_ik_mirrored_torques_and_its_efforts_binding() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pinch_hand.toml");
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let results = grasp_scene::evaluate_cases(&s, &grasp_metric::MetricSettings::default()).unwrap();
    let (q1, q2) = (0.35, -0.7);
    // the left tip sits at -W/2 (its base at x = -0.04 plus the tip's offset), D below the palm
    let half_width = HAND_BASE_X - hand_tip([q1, q2]).x;
    let depth = -hand_tip([q1, q2]).y;
    for (case, r) in s.cases.iter().zip(&results) {
        let m = s.model(case);
        assert_eq!(m.fingers.len(), 2);
        for f in &m.fingers {
            let chain = f.manipulator.as_ref().unwrap();
            assert_eq!(chain.joints(), 2, "{}: the palm to its tip", f.contact.name);
        }
        let left = m.fingers[0].manipulator.as_ref().unwrap();
        let right = m.fingers[1].manipulator.as_ref().unwrap();
        assert_eq!(left.joint_names, ["left_proximal", "left_distal"]);
        assert_eq!(right.joint_names, ["right_proximal", "right_distal"]);
        assert_eq!(left.at_grasp.torque_max_nm.as_slice(), [0.6, 0.4], "the URDF's efforts");
        assert_eq!(r.poses.len(), 31);
        for p in &r.poses {
            // the box rises by s: the left contact at (-W/2, -D + s) from the palm at the origin
            let contact = Vector3::new(-half_width, -depth + p.s, 0.0);
            let want = hand_ik(contact - Vector3::new(-HAND_BASE_X, 0.0, 0.0), q2);
            let (l, rt) = (&p.chains[0], &p.chains[1]);
            assert!(l.unreachable_residual_m.is_none() && rt.unreachable_residual_m.is_none(), "pose {}", p.index);
            for i in 0..2 {
                assert!(
                    (l.angles_rad[i] - want[i]).abs() < 1e-8,
                    "pose {}: left q[{i}] {:?} want {want:?}",
                    p.index,
                    l.angles_rad
                );
                // the right finger mirrors the left one
                assert!(
                    (rt.angles_rad[i] + want[i]).abs() < 1e-8,
                    "pose {}: right q[{i}] {:?}",
                    p.index,
                    rt.angles_rad
                );
            }
            // g closed form: each link's weight (-y) times its centre's x offset from the joint
            let g = &p.problem.manipulators[0].gravity_torque_nm;
            let u_x = |a: f64| a.sin();
            let (a1, a12) = (want[0], want[0] + want[1]);
            let (m1, c1) = HAND_MASSES[0];
            let (m2, c2) = HAND_MASSES[1];
            let g1 = 9.81 * (m1 * c1 * u_x(a1) + m2 * (HAND_LINKS[0] * u_x(a1) + c2 * u_x(a12)));
            let g2 = 9.81 * m2 * c2 * u_x(a12);
            assert!((g[0] - g1).abs() < 1e-9 && (g[1] - g2).abs() < 1e-9, "pose {}: g {g} want [{g1}, {g2}]", p.index);
            // mirrored torques at the optimum; the proximal joints' efforts bind
            let eta = p.solution.eta().unwrap_or_else(|| panic!("pose {} optimal", p.index));
            assert!(eta > 0.0);
            let (tl, tr) = (&p.solution.joint_torques[0].torque_nm, &p.solution.joint_torques[1].torque_nm);
            for i in 0..2 {
                assert!((tl[i] + tr[i]).abs() < 1e-6, "pose {}: torques {tl:?} {tr:?} mirror", p.index);
            }
            assert!((tl[0] - 0.6).abs() < 1e-6, "pose {}: the left proximal joint at its effort: {tl:?}", p.index);
        }
        // without the joints' limits the lift would be friction against weight, 2 mu fn_max - m g
        let mu = m.params["mu"];
        let free = 2.0 * mu * 10.0 - 0.1 * 9.81;
        assert!(r.global.eta.unwrap() < free - 1.0, "{}: the efforts bind ({:?} < {free})", case.id, r.global.eta);
    }
}

/// The analytic inverse kinematics of the shipped three-link planar arm for its tip at `d`
/// from its base with the last link at absolute angle `phi` (the one redundant coordinate):
/// the wrist is at `d - a3 (cos phi, sin phi)`, and the shoulder and elbow are the two-link
/// solution for it on the elbow branch `branch`.
fn arm_ik_given_phi(d: Vector3<f64>, phi: f64, branch: f64) -> [f64; 3] {
    let [a1, a2, a3] = ARM_LENGTHS;
    let w = d - a3 * Vector3::new(phi.cos(), phi.sin(), 0.0);
    let c2 = (w.norm_squared() - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
    let q2 = branch.signum() * c2.clamp(-1.0, 1.0).acos();
    let q1 = w.y.atan2(w.x) - (a2 * q2.sin()).atan2(a1 + a2 * q2.cos());
    [q1, q2, phi - q1 - q2]
}

#[test]
fn ik_of_the_three_link_arm_along_the_handles_circle_matches_the_analytic_ik() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/door_handle_arm.toml");
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let results = grasp_scene::evaluate_cases(&s, &grasp_metric::MetricSettings::default()).unwrap();
    let (q1, q2) = (-0.3, -0.9);
    let q3 = -std::f64::consts::FRAC_PI_2 - q1 - q2;
    let h = 0.04;
    let mut checked = 0;
    for (case, r) in s.cases.iter().zip(&results) {
        let x_c = s.model(case).params["x_c"];
        let base = Vector3::new(x_c, h / 2.0, 0.0) - arm_tip_local([q1, q2, q3]);
        for p in &r.poses {
            let chain = &p.chains[0];
            if chain.unreachable_residual_m.is_some() {
                continue;
            }
            // the contact on its circle about the hinge: turned by s about -z
            let (c, sn) = (p.s.cos(), (-p.s).sin());
            let contact = Vector3::new(c * x_c - sn * h / 2.0, sn * x_c + c * h / 2.0, 0.0);
            let q = &chain.angles_rad;
            let tip = base + arm_tip_local([q[0], q[1], q[2]]);
            assert!(
                (tip - contact).norm() < 1e-9,
                "{} pose {}: tip {tip} on the circle at {contact}",
                case.id,
                p.index
            );
            let want = arm_ik_given_phi(contact - base, q[0] + q[1] + q[2], q2);
            for i in 0..3 {
                let d = angle_diff(q[i], want[i]);
                assert!(d.abs() < 1e-8, "{} pose {}: q[{i}] = {} want {} ({d:e})", case.id, p.index, q[i], want[i]);
            }
            assert!(q[1] < 0.0, "the elbow stays on its branch");
            checked += 1;
        }
    }
    assert_eq!(checked, 61 + 50, "every reachable pose");
}

/// Issue 31: the asset lookup also tried a path baked into the binary at
/// build time (the repository's `assets/`), so a scenario found a URDF that
/// an installed binary would not. Written where no `urdf/` and no
/// `../assets/` are (and run from a folder without `assets/`), the shipped
/// arm's URDF is not found, and the error says where it looked.
#[test]
fn a_urdf_is_found_only_where_the_scenario_reader_documents_it() {
    let dir = std::env::temp_dir().join(format!("grasp-urdf-nowhere-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    let text = include_str!("../../../scenarios/door_handle_arm.toml");
    assert!(!Path::new("assets").exists(), "the test runs in a folder without assets/");
    let e = Scenario::parse(text, &dir.join("scenarios/arm.toml")).expect_err("no URDF beside it").to_string();
    assert!(e.contains("finger[0].manipulator.urdf") && e.contains("not found (looked for"), "{e}");
    assert!(!e.contains(env!("CARGO_MANIFEST_DIR")), "{e}");
    // beside it, in ../assets/: found
    std::fs::create_dir_all(dir.join("assets/urdf")).unwrap();
    std::fs::write(dir.join("assets/urdf/planar_arm_3r.urdf"), include_str!("../../../assets/urdf/planar_arm_3r.urdf"))
        .unwrap();
    Scenario::parse(text, &dir.join("scenarios/arm.toml")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
