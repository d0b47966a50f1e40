//! The paper's qualitative findings (docs/paper-tasks.md, issue 3's acceptance),
//! computed through the scenario files in `scenarios/`.

mod common;

use common::{case, eta, run_all};

const MU: f64 = 0.2;
const H: f64 = 0.04;
const K_T: f64 = 0.6;

fn closed_form(x_c: f64, theta: f64) -> f64 {
    20.0 * (x_c + MU * H / 2.0) + 20.0 * (MU * H / 2.0 - x_c).max(0.0) - K_T * theta
}

#[test]
fn door_handle_matches_the_closed_form_at_every_pose() {
    let (_, results) = run_all("door_handle.toml");
    assert_eq!(results.len(), 5);
    for r in &results {
        let x_c = r.params["x_c"];
        assert_eq!(r.poses.len(), 61);
        for p in &r.poses {
            let want = closed_form(x_c, p.s);
            let got = p.solution.eta().unwrap();
            assert!((got - want).abs() < 1e-5, "{} pose {}: eta {got} vs closed form {want}", r.id, p.index);
        }
    }
}

#[test]
fn door_handle_eta_grows_with_x_c_and_falls_with_theta() {
    let (_, results) = run_all("door_handle.toml");
    let ids = ["x_c=0/turn", "x_c=0.05/turn", "x_c=0.1/turn", "x_c=0.15/turn", "x_c=0.2/turn"];
    for k in [0, 30, 60] {
        for w in ids.windows(2) {
            assert!(
                eta(case(&results, w[1]), k) > eta(case(&results, w[0]), k) + 0.5,
                "{} vs {} at pose {k}",
                w[1],
                w[0]
            );
        }
    }
    for id in ids {
        let r = case(&results, id);
        for k in 1..r.poses.len() {
            assert!(eta(r, k) < eta(r, k - 1), "{id}: eta must fall with theta at pose {k}");
        }
        assert_eq!(r.global.argmin, Some(60), "{id}: the minimum is at the end of the turn");
    }
}

#[test]
fn door_handle_c2_carries_no_normal_force_for_positive_x_c() {
    let (_, results) = run_all("door_handle.toml");
    for r in results.iter().filter(|r| r.params["x_c"] > 0.0) {
        for p in &r.poses {
            let c2 = p.solution.fingers.iter().find(|f| f.name == "c2").unwrap();
            let c1 = p.solution.fingers.iter().find(|f| f.name == "c1").unwrap();
            assert!(c2.wrench_contact[2].abs() < 1e-4, "{} pose {}: c2 f_n = {}", r.id, p.index, c2.wrench_contact[2]);
            assert!(
                (c1.wrench_contact[2] - 20.0).abs() < 1e-4,
                "{} pose {}: c1 f_n = {}",
                r.id,
                p.index,
                c1.wrench_contact[2]
            );
        }
    }
    // at x_c = 0 both fingers contribute equally (the door-knob case)
    let r = case(&results, "x_c=0/turn");
    let f = &r.poses[0].solution.fingers;
    assert!((f[0].wrench_contact[2] - 20.0).abs() < 1e-4 && (f[1].wrench_contact[2] - 20.0).abs() < 1e-4);
}

#[test]
fn door_handle_at_the_hinge_fails_early_near_15_3_degrees() {
    let (_, results) = run_all("door_handle.toml");
    let r = case(&results, "x_c=0/turn");
    let crossing = r.global.zero_crossing_s.expect("eta crosses zero").to_degrees();
    let exact = (20.0 * MU * H / K_T).to_degrees(); // 0.16 / 0.6 rad = 15.28 deg
    assert!((crossing - exact).abs() < 0.01, "crossing at {crossing} deg, closed form {exact} deg");
    assert!(eta(r, 15) > 0.0 && eta(r, 16) < 0.0);
    assert!(r.global.eta.unwrap() < 0.0);
    for other in results.iter().filter(|r| r.params["x_c"] > 0.0) {
        assert!(other.global.zero_crossing_s.is_none(), "{} never fails over 60 degrees", other.id);
    }
}

#[test]
fn pivot_lifting_eases_lowering_hardens_with_alpha_and_both_improve_with_x_e() {
    let (_, results) = run_all("cuboid_pivot.toml");
    assert_eq!(results.len(), 6);
    for x in ["0", "0.06", "0.12"] {
        let lift = case(&results, &format!("x_E={x}/lift"));
        let lower = case(&results, &format!("x_E={x}/lower"));
        assert_eq!(lift.poses.len(), 91);
        for (a, b) in [(0, 30), (30, 60), (60, 89)] {
            assert!(eta(lift, b) > eta(lift, a), "x_E={x}: lift {a}->{b}: {} -> {}", eta(lift, a), eta(lift, b));
            assert!(eta(lower, b) < eta(lower, a), "x_E={x}: lower {a}->{b}: {} -> {}", eta(lower, a), eta(lower, b));
        }
    }
    for task in ["lift", "lower"] {
        for k in [0, 45, 89] {
            let e: Vec<f64> =
                ["0", "0.06", "0.12"].iter().map(|x| eta(case(&results, &format!("x_E={x}/{task}")), k)).collect();
            assert!(e[1] > e[0] && e[2] > e[1], "{task} at alpha = {k} deg must improve with x_E: {e:?}");
        }
    }
}

#[test]
fn slide_at_50_degrees_and_0_4_l_minus_x_exceeds_plus_x() {
    let (_, results) = run_all("cuboid_slide.toml");
    let plus = eta(case(&results, "x_E=0.12/+X"), 50);
    let minus = eta(case(&results, "x_E=0.12/-X"), 50);
    println!("alpha = 50 deg, x_E = 0.12: +X {plus:.6} N, -X {minus:.6} N");
    assert!(minus > plus, "-X {minus} must exceed +X {plus}");
}
