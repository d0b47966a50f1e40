//! `[validation]`: defaults, expectations per case and per pose
//! (`[[validation.known]]`), and the errors that name the field.

use grasp_scene::{Expectation, Scenario};

const BASE: &str = r#"
[parameters]
x_c = [0.05, 0.10]
[object]
mass = 0.3
weight_neglected = true
shape = { type = "box", size = [0.2, 0.04, 0.03], center = [0.1, 0.0, 0.0] }
[[finger]]
name = "c1"
at = ["x_c", 0.02, 0.0]
approach = [0.0, -1.0, 0.0]
tangent = [1.0, 0.0, 0.0]
model = "sfce"
mu = 0.2
e = [1.0, 1.0, 0.03]
fn_max = 20.0
[[support]]
name = "hinge"
type = "hinge"
axis = [0.0, 0.0, 1.0]
stiffness = 0.6
[[motion]]
axis = [0.0, 0.0, -1.0]
angle_deg = 10.0
steps = 10
[[task]]
name = "turn"
"#;

fn parse(validation: &str) -> Result<Scenario, String> {
    Scenario::parse(&format!("{BASE}{validation}"), std::path::Path::new("v.toml")).map_err(|e| e.to_string())
}

#[test]
fn defaults_check_every_pose_and_expect_a_pass_at_five_percent() {
    let s = parse("").unwrap();
    let v = &s.validation;
    assert_eq!(v.poses_to_check(11), (0..11).collect::<Vec<_>>());
    assert_eq!(v.expectation("x_c=0.05/turn"), Expectation::Pass);
    assert_eq!(v.acceleration_tolerance, 0.05);
    assert!(v.known.is_empty() && v.rollout && v.simulate);
}

#[test]
fn known_outcomes_override_the_case_expectation_at_their_poses_only() {
    let s = parse(
        r#"
[validation]
expect = "pass"
expect_cases = { "x_c=0.1/turn" = "model_disagrees" }
[[validation.known]]
cases = ["x_c=0.05/turn"]
poses = [9, 10]
expect = "fail"
why = "the stop at the end of the travel"
[[validation.known]]
poses = [10]
expect = "skip"
why = "not simulated"
"#,
    )
    .unwrap();
    let v = &s.validation;
    assert_eq!(v.expectation_at("x_c=0.05/turn", 0), (Expectation::Pass, None));
    assert_eq!(v.expectation_at("x_c=0.05/turn", 9), (Expectation::Fail, Some("the stop at the end of the travel")));
    // the first entry that applies wins
    assert_eq!(v.expectation_at("x_c=0.05/turn", 10).0, Expectation::Fail);
    assert_eq!(v.expectation_at("x_c=0.1/turn", 10), (Expectation::Skip, Some("not simulated")));
    assert_eq!(v.expectation_at("x_c=0.1/turn", 3), (Expectation::ModelDisagrees, None));
    assert_eq!(Expectation::ModelDisagrees.as_str(), "model_disagrees");
}

#[test]
fn bad_known_outcomes_name_their_field() {
    let e = parse("[validation]\n[[validation.known]]\nposes = [11]\nexpect = \"fail\"\nwhy = \"x\"\n").unwrap_err();
    assert!(e.contains("validation.known[0].poses[0]") && e.contains("does not exist"), "{e}");
    let e =
        parse("[validation]\n[[validation.known]]\ncases = [\"nope\"]\nexpect = \"fail\"\nwhy = \"x\"\n").unwrap_err();
    assert!(e.contains("validation.known[0].cases[0]"), "{e}");
    let e = parse("[validation]\n[[validation.known]]\nexpect = \"fail\"\nwhy = \" \"\n").unwrap_err();
    assert!(e.contains("validation.known[0].why"), "{e}");
    let e = parse("[validation]\nexpect = \"disagree\"\n").unwrap_err();
    assert!(e.contains("validation.expect") && e.contains("model_disagrees"), "{e}");
}
