//! The scenarios of issue 17 (scenario authoring), each against the closed
//! form in its header comment, and the scenario loads (`[[load]]`, a
//! hinge's `moment` and `friction`) in the metric.

mod common;

use common::{run_all, scenario_path};
use grasp_metric::MetricSettings;
use grasp_scene::{evaluate_cases, CaseResult, Scenario};

const G: f64 = 9.81;

/// Every pose's eta of every case against `closed_form(case params, s)`, to 1e-6.
fn matches(results: &[CaseResult], closed_form: impl Fn(&std::collections::BTreeMap<String, f64>, f64) -> f64) {
    for r in results {
        for p in &r.poses {
            let want = closed_form(&r.params, p.s);
            let got =
                p.solution.eta().unwrap_or_else(|| panic!("{} pose {}: {:?}", r.id, p.index, p.solution.status()));
            assert!((got - want).abs() <= 1e-6, "{} pose {}: eta {got} vs closed form {want}", r.id, p.index);
        }
    }
}

fn load_text(text: &str) -> Vec<CaseResult> {
    let dir = std::env::temp_dir().join(format!("grasp-authoring-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("s{}.toml", text.len()));
    std::fs::write(&path, text).unwrap();
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    evaluate_cases(&scenario, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn jar_lid_is_three_mu_fn_r_minus_k_theta_minus_thread_friction() {
    let (_, results) = run_all("jar_lid.toml");
    assert_eq!(results.len(), 2);
    matches(&results, |p, theta| 3.0 * p["mu"] * 10.0 * 0.04 - 0.1 * theta - 0.1);
}

#[test]
fn book_push_with_modes_from_the_motion_is_fn_max_minus_mu_m_g() {
    let (_, results) = run_all("book_push.toml");
    assert_eq!(results.len(), 2);
    matches(&results, |p, _| p["fn"] - 0.3 * 1.0 * G);
}

#[test]
fn book_push_with_the_papers_sticking_cones_is_fn_max_plus_mu_m_g() {
    let text = std::fs::read_to_string(scenario_path("book_push.toml")).unwrap();
    let sticking = text.replace("model = \"from_motion\"", "model = \"sticking\"");
    assert_ne!(sticking, text);
    matches(&load_text(&sticking), |p, _| p["fn"] + 0.3 * 1.0 * G);
}

#[test]
fn book_tip_is_the_fingers_moment_about_the_edge_minus_the_weights() {
    let (_, results) = run_all("book_tip.toml");
    assert_eq!(results.len(), 2);
    let (l, h, z_f, m) = (0.24, 0.03, 0.01, 0.8);
    matches(&results, |p, alpha| p["fn"] * (z_f + h / 2.0) - m * G * (l / 2.0 * alpha.cos() - h / 2.0 * alpha.sin()));
    // the rising zero crossing of fn = 5 N: 0.12 cos(a) - 0.015 sin(a) = 0.125 / (m g)
    let r = results.iter().find(|r| r.id == "fn=5/tip").unwrap();
    let up = grasp_scene::zero_crossings(&r.poses)
        .into_iter()
        .find(|c| c.direction == grasp_scene::Crossing::Up)
        .expect("a rising crossing");
    assert!((up.s.to_degrees() - 75.3).abs() < 0.05, "{}", up.s.to_degrees());
}

#[test]
fn mug_lift_is_the_soft_fingers_grip_over_the_handles_offset_minus_the_weight() {
    let (_, results) = run_all("mug_lift.toml");
    assert_eq!(results.len(), 2);
    let (mu, d, e_n, m): (f64, f64, f64, f64) = (0.8, 0.05, 0.01, 0.3);
    matches(&results, |p, _| 2.0 * mu * p["fn"] / (1.0 + (d / e_n) * (d / e_n)).sqrt() - m * G);
}

/// The tests' door lever (`tests/fixtures/door_lever.toml`).
const LEVER: &str = include_str!("../../../tests/fixtures/door_lever.toml");

/// The door handle of docs/paper-tasks.md at `x_c = 0.1` (the lever with a
/// second finger opposite the first, turned 30 degrees), with `extra_support`
/// added to the hinge and `extra` at the end.
fn door(extra_support: &str, extra: &str) -> String {
    let c2 = "[[finger]]\nname = \"c2\"\nat = [\"x_c\", -0.02, 0.0]\napproach = [0.0, 1.0, 0.0]\ntangent = [1.0, 0.0, 0.0]\n\
              model = \"sfce\"\nmu = 0.2\ne = [1.0, 1.0, 0.03]\nfn_max = 20.0\n";
    let text = LEVER
        .replacen("x_c = [0.05, 0.10]\n", "x_c = 0.1\n", 1)
        .replacen("[[support]]\n", &format!("{c2}[[support]]\n"), 1)
        .replacen("stiffness = 0.6\n", &format!("stiffness = 0.6\n{extra_support}\n"), 1)
        .replacen("angle_deg = 10.0\n", "angle_deg = 30.0\n", 1);
    format!("{text}{extra}\n")
}

/// Issue 17: scenarios could not state an external wrench, a constant moment
/// or Coulomb friction on a hinge, although problem files could. Each of
/// these resists the turn about -z by 0.1 N·m: eta falls by exactly that.
#[test]
fn scenarios_could_not_state_an_external_wrench_a_hinge_moment_or_hinge_friction() {
    let base = load_text(&door("", ""));
    let eta0: Vec<f64> = base[0].poses.iter().map(|p| p.solution.eta().unwrap()).collect();
    for (what, support, extra) in [
        ("hinge moment", "moment = 0.1", ""),
        ("hinge friction", "friction = 0.1", ""),
        ("world moment", "", "[[load]]\nname = \"m\"\nmoment = [0.0, 0.0, 0.1]"),
        ("body moment", "", "[[load]]\nname = \"m\"\nmoment = [0.0, 0.0, 0.1]\nframe = \"body\""),
        // a force along +y on the line x = 0.1 m fixed in the world: 0.1 N·m about +z at every pose
        ("world force", "", "[[load]]\nname = \"f\"\nforce = [0.0, 1.0, 0.0]\npoint = [0.1, 0.0, 0.0]"),
    ] {
        let r = load_text(&door(support, extra));
        for (p, e0) in r[0].poses.iter().zip(&eta0) {
            let eta = p.solution.eta().unwrap();
            assert!((eta - (e0 - 0.1)).abs() < 1e-7, "{what} at pose {}: {eta} vs {}", p.index, e0 - 0.1);
        }
    }
    // turned the other way, friction resists the other way: the turn about +z gains nothing from it
    let reversed = door("friction = 0.1", "").replace("axis = [0.0, 0.0, -1.0]", "axis = [0.0, 0.0, 1.0]");
    let plain = door("", "").replace("axis = [0.0, 0.0, -1.0]", "axis = [0.0, 0.0, 1.0]");
    let (r, p) = (load_text(&reversed), load_text(&plain));
    for (a, b) in r[0].poses.iter().zip(&p[0].poses) {
        assert!((a.solution.eta().unwrap() - (b.solution.eta().unwrap() - 0.1)).abs() < 1e-7);
    }
}

#[test]
fn bad_loads_name_the_field_and_the_valid_choices() {
    let dir = std::env::temp_dir().join(format!("grasp-authoring-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (extra_support, extra, want) in [
        (
            "",
            "[[load]]\nname = \"x\"\nframe = \"hand\"\nforce = [1.0, 0.0, 0.0]",
            "load[0].frame: must be \"world\" or \"body\"",
        ),
        ("", "[[load]]\nname = \"x\"", "load[0]: needs `force` (N) or `moment` (N·m)"),
        ("", "[[load]]\nname = \"x\"\nmoment = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]", "load[0].point"),
        ("", "[[load]]\nname = \"hinge\"\nmoment = [0.0, 0.0, 1.0]", "load[0].name: duplicate name \"hinge\""),
        ("", "[[load]]\nname = \"x\"\nforce = [2e9, 0.0, 0.0]", "load[0].force[0]: must be within"),
        ("friction = -1.0", "", "support[0].friction"),
        ("", "[[load]]\nname = \"x\"\nforce = [1.0, 0.0]", "load"),
    ] {
        let path = dir.join("s.toml");
        std::fs::write(&path, door(extra_support, extra)).unwrap();
        let e = Scenario::load(&path).err().unwrap_or_else(|| panic!("{want}: accepted")).to_string();
        assert!(e.contains("s.toml:") && e.contains(want), "{want}: {e}");
    }
}

fn door_handle_text() -> String {
    std::fs::read_to_string(scenario_path("door_handle.toml")).unwrap()
}

fn warnings_of(text: &str) -> Vec<String> {
    let s = Scenario::parse(text, &scenario_path("door_handle.toml")).unwrap_or_else(|e| panic!("{e}"));
    grasp_scene::semantic_warnings(&s).iter().map(ToString::to_string).collect()
}

/// Issue 31: a scenario with no `[[motion]]` was refused; it is a static
/// hold, one pose (the start), whose `eta` is the pose-0 `eta` of the same
/// scenario with its motion.
#[test]
fn no_motion_is_one_pose_the_static_hold() {
    let text = door_handle_text();
    let start = text.find("[[motion]]").unwrap();
    let end = start + text[start..].find("\n[[task]]").unwrap();
    let hold = format!("{}{}", &text[..start], &text[end + 1..]);
    assert!(!hold.contains("[[motion]]"));
    // the task took its screw from the motion: without one it must say its own
    let path = scenario_path("door_handle.toml");
    let err = Scenario::parse(&hold, &path).unwrap_err().to_string();
    assert!(err.contains("task[0].direction") && err.contains("no [[motion]]"), "{err}");
    let task = "name = \"turn\"";
    let at = hold.find(task).unwrap() + task.len();
    let hold = format!(
        "{}\ndirection = [0.0, 0.0, -1.0]\npoint = [0.0, 0.0, 0.0]\npitch = \"inf\"{}",
        &hold[..at],
        &hold[at..]
    );
    let held = load_text(&hold);
    let moving = load_text(&text);
    assert_eq!(held.len(), moving.len());
    for (h, m) in held.iter().zip(&moving) {
        assert_eq!(h.poses.len(), 1, "{}", h.id);
        assert_eq!(h.poses[0].s, 0.0);
        assert_eq!(h.poses[0].solution.eta(), m.poses[0].solution.eta(), "{}", h.id);
        assert_eq!(h.global.eta, m.poses[0].solution.eta(), "{}: eta* of one pose is its eta", h.id);
    }
}

/// Issue 31: what the format accepts but no hand-sized task means is a
/// warning: an angle in degrees written with `pi` (a 1.57 deg motion), a
/// 150 kg lever of 20 x 4 x 1.2 cm (a density of 1.6e6 kg/m^3), a hinge
/// 10 m from a 20 cm handle. The shipped scenario has none of them.
#[test]
fn implausible_angles_densities_and_joints_are_warned_about() {
    let text = door_handle_text();
    assert!(warnings_of(&text).is_empty(), "{:?}", warnings_of(&text));
    let angle = text.find("angle_deg = ").unwrap();
    let line_end = angle + text[angle..].find('\n').unwrap();
    let pi = format!("{}angle_deg = \"pi/2\"{}", &text[..angle], &text[line_end..]);
    let w = warnings_of(&pi);
    assert!(
        w.iter().any(|w| w.contains("motion[0].angle_deg") && w.contains("uses `pi`") && w.contains("1.5707")),
        "{w:?}"
    );
    let mass = text.find("mass = ").unwrap();
    let line_end = mass + text[mass..].find('\n').unwrap();
    let heavy = format!("{}mass = 150.0{}", &text[..mass], &text[line_end..]);
    let w = warnings_of(&heavy);
    assert!(w.iter().any(|w| w.contains("object.mass") && w.contains("kg/m^3, outside 10 to 25000")), "{w:?}");
    let point = text.find("point = [0.0, 0.0, 0.0]").expect("the hinge's point");
    let far = format!("{}point = [0.0, 10.0, 0.0]{}", &text[..point], &text[point + "point = [0.0, 0.0, 0.0]".len()..]);
    let w = warnings_of(&far);
    assert!(w.iter().any(|w| w.contains(".point") && w.contains("more than 10 times")), "{w:?}");
}
