//! Serial manipulators (SPEC sections 2 and 13) against closed forms: a
//! planar two-link arm in a vertical plane, its gravity torques against the
//! scenario's gravity.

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
/// contact at angles `q`; the cube turns about +z by `turn_deg` in `steps`.
fn two_link(gravity: [f64; 3], q: [f64; 2], extra: &str, turn_deg: f64, steps: usize) -> String {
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
axis = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 0.0]
angle_deg = {turn_deg:?}
steps = {steps}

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

const ANGLES: [[f64; 2]; 5] = [[0.0, 0.0], [0.4, 0.7], [1.2, -0.9], [-0.6, 1.8], [2.5, -2.0]];

#[test]
fn link_gravity_was_a_fixed_minus_z_instead_of_the_scenarios_gravity() {
    for q in ANGLES {
        // the arm in the vertical x-y plane, gravity along -y
        let (_, g) = compiled(&load(&two_link([0.0, -9.81, 0.0], q, "", 10.0, 2)), 0);
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        let want = [9.81 * (M1 * C1 * c1 + M2 * (L1 * c1 + C2 * c12)), 9.81 * M2 * C2 * c12];
        for j in 0..2 {
            assert!((g[j] - want[j]).abs() < 1e-12, "q = {q:?}: g[{j}] = {} want {}", g[j], want[j]);
        }
        // gravity flipped: g flips
        let (_, up) = compiled(&load(&two_link([0.0, 9.81, 0.0], q, "", 10.0, 2)), 0);
        // gravity along -x, twice as strong: the closed form with the sines
        let (_, side) = compiled(&load(&two_link([-19.62, 0.0, 0.0], q, "", 10.0, 2)), 0);
        // gravity along the joint axes: no torque at all (the old fixed -z gave this for every scenario)
        let (_, along) = compiled(&load(&two_link([0.0, 0.0, -9.81], q, "", 10.0, 2)), 0);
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
