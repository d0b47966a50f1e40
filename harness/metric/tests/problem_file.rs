//! Problem files (docs/problem-format.md): round trips, and bad input that must come
//! back as a typed error naming the field and the line.

mod common;

use common::*;
use grasp_metric::{
    parse_problem, problem_to_toml, solve, ContactMode, LocatedError, MetricError, MetricSettings, ProblemFormat,
};

const DOOR: &str = r#"
[task]
direction = [0.0, 0.0, -1.0]
point = [0.0, 0.0, 0.0]
pitch = "inf"

[[finger]]
name = "c1"
position = [0.05, 0.02, 0.0]
normal = [0.0, -1.0, 0.0]
tangent = [1.0, 0.0, 0.0]
model = "sfce"
mu = 0.2
e = [1.0, 1.0, 0.03]
fn_max = 20.0

[[finger]]
name = "c2"
position = [0.05, -0.02, 0.0]
normal = [0.0, 1.0, 0.0]
tangent = [1.0, 0.0, 0.0]
model = "sfce"
mu = 0.2
e = [1.0, 1.0, 0.03]
fn_max = 20.0

[[environment]]
name = "hinge"
model = "fixed"
position = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
tangent = [1.0, 0.0, 0.0]
fixed = { mz = 0.1047 }
"#;

fn parse(text: &str) -> Result<grasp_metric::GraspProblem, MetricError> {
    parse_problem(text, "p.toml", ProblemFormat::Toml)
}

/// Parses `text` and expects an error naming `field` on `line`.
fn expect_error(text: &str, field: &str, line: usize) -> String {
    match parse(text) {
        Ok(_) => panic!("accepted a bad file (expected an error at {field})"),
        Err(MetricError::File(LocatedError { file, line: l, column, field: f, message })) => {
            assert_eq!(file, std::path::Path::new("p.toml"));
            assert_eq!(f, field, "field of: {message}");
            assert_eq!(l, line, "line of {field}: {message}");
            assert!(column >= 1);
            message
        }
        Err(other) => panic!("wrong error kind: {other}"),
    }
}

#[test]
fn the_spec_example_solves_to_the_closed_form() {
    let p = parse(DOOR).unwrap();
    let s = solve(&p, &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - (1.08 - 0.1047)).abs() < 1e-6);
}

#[test]
fn json_with_the_same_fields_is_accepted() {
    let json = r#"{"task": {"direction": [0, 0, -1], "pitch": "inf"},
        "finger": [{"name": "c1", "position": [0.05, 0.02, 0], "normal": [0, -1, 0], "tangent": [1, 0, 0],
                    "model": "sfce", "mu": 0.2, "e": [1, 1, 0.03], "fn_max": 20}],
        "environment": [{"name": "hinge", "model": "fixed", "position": [0, 0, 0], "fixed": {"mz": 0.0}}]}"#;
    let p = parse_problem(json, "p.json", ProblemFormat::Json).unwrap();
    let s = solve(&p, &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - 1.08).abs() < 1e-6);
}

#[test]
fn written_problems_read_back_to_the_same_solution() {
    for p in [door(0.1, 0.4), cuboid(0.7, 0.06, CuboidTask::Lower), cuboid(0.3, 0.12, CuboidTask::MinusX)] {
        let text = problem_to_toml(&p);
        let q = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let a = solve(&p, &MetricSettings::default()).unwrap();
        let b = solve(&q, &MetricSettings::default()).unwrap();
        assert_eq!(a.status(), b.status());
        assert!((a.eta().unwrap() - b.eta().unwrap()).abs() < 1e-9, "{:?} vs {:?}", a.eta(), b.eta());
    }
}

#[test]
fn non_finite_numbers_are_rejected_with_their_field() {
    let m = expect_error(
        &DOOR.replace(
            "mu = 0.2\ne = [1.0, 1.0, 0.03]\nfn_max = 20.0\n\n[[finger]]\nname = \"c2\"",
            "mu = nan\ne = [1.0, 1.0, 0.03]\nfn_max = 20.0\n\n[[finger]]\nname = \"c2\"",
        ),
        "finger[0].mu",
        13,
    );
    assert!(m.contains("finite"), "{m}");
    expect_error(
        &DOOR.replace("position = [0.05, -0.02, 0.0]", "position = [0.05, inf, 0.0]"),
        "finger[1].position[1]",
        19,
    );
    expect_error(&DOOR.replace("fixed = { mz = 0.1047 }", "fixed = { mz = -inf }"), "environment[0].fixed.mz", 33);
}

#[test]
fn a_zero_task_direction_is_rejected() {
    let m =
        expect_error(&DOOR.replace("direction = [0.0, 0.0, -1.0]", "direction = [0.0, 0.0, 0.0]"), "task.direction", 3);
    assert!(m.contains("non-zero"), "{m}");
}

#[test]
fn a_zero_normal_is_rejected() {
    expect_error(&DOOR.replace("normal = [0.0, -1.0, 0.0]", "normal = [0.0, 0.0, 0.0]"), "finger[0].normal", 10);
}

#[test]
fn a_tangent_parallel_to_the_normal_is_rejected() {
    expect_error(
        &DOOR.replace(
            "normal = [0.0, -1.0, 0.0]\ntangent = [1.0, 0.0, 0.0]",
            "normal = [0.0, -1.0, 0.0]\ntangent = [0.0, 2.0, 0.0]",
        ),
        "finger[0].tangent",
        11,
    );
}

#[test]
fn non_positive_friction_parameters_are_rejected() {
    let m = expect_error(&DOOR.replacen("mu = 0.2", "mu = 0.0", 1), "finger[0].mu", 13);
    assert!(m.contains("> 0"), "{m}");
    expect_error(&DOOR.replacen("mu = 0.2", "mu = -1.0", 2).replacen("mu = -1.0", "mu = 0.2", 1), "finger[1].mu", 23);
    expect_error(&DOOR.replacen("e = [1.0, 1.0, 0.03]", "e = [1.0, 0.0, 0.03]", 1), "finger[0].e[1]", 14);
    expect_error(&DOOR.replacen("e = [1.0, 1.0, 0.03]", "e = [1.0, 1.0]", 1), "finger[0].e", 14);
}

#[test]
fn fn_min_above_fn_max_is_rejected() {
    let m = expect_error(&DOOR.replacen("fn_max = 20.0", "fn_max = 20.0\nfn_min = 25.0", 1), "finger[0].fn_min", 16);
    assert!(m.contains("exceed"), "{m}");
}

#[test]
fn unknown_fields_and_models_are_rejected_with_their_line() {
    let m = expect_error(&DOOR.replacen("fn_max = 20.0", "fn_max = 20.0\nfriction = 0.3", 1), "finger[0].friction", 16);
    assert!(m.contains("unknown field"), "{m}");
    let m = expect_error(&DOOR.replacen("model = \"sfce\"", "model = \"soft\"", 1), "finger[0].model", 12);
    assert!(m.contains("sfce") && m.contains("frictionless"), "names the valid models: {m}");
}

#[test]
fn wrong_types_and_missing_fields_are_rejected() {
    let m = expect_error(&DOOR.replacen("fn_max = 20.0", "fn_max = \"lots\"", 1), "finger[0].fn_max", 15);
    assert!(!m.is_empty());
    match parse(&DOOR.replacen("name = \"c1\"\n", "", 1)) {
        Err(MetricError::File(e)) => {
            // the missing field with its path, at the table it is missing from
            assert_eq!(e.field, "finger[0].name", "{e}");
            assert_eq!(e.line, 7, "the [[finger]] header: {e}");
            assert!(e.message.contains("missing"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn manipulators_are_checked() {
    let manip = |finger: &str, rows: usize, cols: usize, extra: &str| {
        let row = format!("[{}]", vec!["0.0"; cols].join(", "));
        let jac = vec![row; rows].join(", ");
        format!("{DOOR}\n[[manipulator]]\nfinger = \"{finger}\"\njacobian = [{jac}]\n{extra}")
    };
    let ok = manip("c1", 6, 2, "torque_max = [1.0, 2.0]\ntorque_min = [-1.0, -2.0]");
    parse(&ok).unwrap();
    let m = expect_error(&manip("c9", 6, 2, ""), "manipulator[0].finger", 36);
    assert!(m.contains("c1"), "lists the fingers: {m}");
    let m = expect_error(&manip("c1", 5, 2, ""), "manipulator[0].jacobian", 37);
    assert!(m.contains("6 rows"), "{m}");
    expect_error(&manip("c1", 6, 2, "torque_max = [1.0]"), "manipulator[0].torque_max", 38);
    expect_error(
        &manip("c1", 6, 2, "torque_max = [1.0, 1.0]\ntorque_min = [2.0, 0.0]"),
        "manipulator[0].torque_min",
        39,
    );
}

#[test]
fn syntax_errors_name_the_line() {
    match parse("[task]\ndirection = [0.0, 0.0,\n") {
        Err(MetricError::File(e)) => assert!(e.line >= 2, "{e}"),
        other => panic!("{other:?}"),
    }
}

/// Parses JSON and expects an error naming `field` on `line`.
fn expect_json_error(text: &str, field: &str, line: usize) -> String {
    match parse_problem(text, "p.json", ProblemFormat::Json) {
        Ok(_) => panic!("accepted a bad file (expected an error at {field})"),
        Err(MetricError::File(e)) => {
            assert_eq!(e.field, field, "{e}");
            assert_eq!(e.line, line, "{e}");
            assert!(e.column >= 1, "{e}");
            assert!(e.to_string().starts_with(&format!("p.json:{line}:")), "{e}");
            e.message
        }
        Err(other) => panic!("wrong error kind: {other}"),
    }
}

const DOOR_JSON: &str = r#"{"task": {"direction": [0, 0, -1], "pitch": "inf"},
 "finger": [
  {"name": "c1", "position": [0.05, 0.02, 0], "normal": [0, -1, 0], "tangent": [1, 0, 0],
   "model": "sfce", "mu": 0.2, "e": [1, 1, 0.03], "fn_max": 20}],
 "environment": [{"name": "hinge", "model": "fixed", "position": [0, 0, 0], "fixed": {"mz": 0.0}}]}"#;

#[test]
fn json_semantic_errors_name_their_line_and_column() {
    let m = expect_json_error(&DOOR_JSON.replace("\"mu\": 0.2", "\"mu\": -0.2"), "finger[0].mu", 4);
    assert!(m.contains("> 0"), "{m}");
    expect_json_error(&DOOR_JSON.replace("\"normal\": [0, -1, 0]", "\"normal\": [0, 0, 0]"), "finger[0].normal", 3);
    expect_json_error(
        &DOOR_JSON.replace("\"fixed\": {\"mz\": 0.0}", "\"fixed\": {\"mz\": 0.0}, \"name\": \"c1\""),
        "environment[0].name",
        5,
    );
    // a missing field: named by its path, at the object it is missing from
    let m = expect_json_error(&DOOR_JSON.replace("\"mu\": 0.2, ", ""), "finger[0].mu", 3);
    assert!(m.contains("required"), "{m}");
    // a duplicate name is found by validate(): still located
    expect_json_error(&DOOR_JSON.replace("\"name\": \"hinge\"", "\"name\": \"c1\""), "environment[0].name", 5);
}

#[test]
fn json_syntax_and_type_errors_name_the_field() {
    let m = expect_json_error(&DOOR_JSON.replace("\"fn_max\": 20", "\"fn_max\": \"lots\""), "finger[0].fn_max", 4);
    assert!(!m.contains(" at line "), "the place is in front, not repeated: {m}");
}

#[test]
fn extra_array_entries_are_rejected_in_toml_as_in_json() {
    let m = expect_error(
        &DOOR.replace("direction = [0.0, 0.0, -1.0]", "direction = [0.0, 0.0, -1.0, 5.0]"),
        "task.direction",
        3,
    );
    assert!(m.contains("exactly 3 entries") && m.contains("got 4"), "{m}");
    let m = expect_error(
        &DOOR.replacen("position = [0.05, 0.02, 0.0]", "position = [0.05, 0.02]", 1),
        "finger[0].position",
        9,
    );
    assert!(m.contains("exactly 3 entries") && m.contains("got 2"), "{m}");
    let m = expect_error(
        &DOOR.replace("fixed = { mz = 0.1047 }", "bounds = { fx = [-1.0, 0.0, 1.0] }"),
        "environment[0].bounds.fx",
        33,
    );
    assert!(m.contains("exactly 2 entries"), "{m}");
    match parse_problem(
        &DOOR_JSON.replace("\"direction\": [0, 0, -1]", "\"direction\": [0, 0, -1, 5]"),
        "p.json",
        ProblemFormat::Json,
    ) {
        Err(MetricError::File(e)) => assert!(e.line == 1 && e.field == "task.direction", "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn huge_directions_normalise_like_unit_ones() {
    let unit = parse(DOOR).unwrap();
    let huge = parse(
        &DOOR
            .replace("direction = [0.0, 0.0, -1.0]", "direction = [0.0, 0.0, -1e160]")
            .replacen("normal = [0.0, -1.0, 0.0]", "normal = [0.0, -1e300, 0.0]", 1)
            .replacen("tangent = [1.0, 0.0, 0.0]", "tangent = [1e160, 0.0, 0.0]", 1)
            .replacen("tangent = [1.0, 0.0, 0.0]", "tangent = [1e-300, 0.0, 0.0]", 1),
    )
    .unwrap();
    assert_eq!(unit.task, huge.task);
    assert_eq!(unit.fingers, huge.fingers);
    let a = solve(&unit, &MetricSettings::default()).unwrap();
    let b = solve(&huge, &MetricSettings::default()).unwrap();
    assert_eq!(a.eta(), b.eta());
}

#[test]
fn zero_and_non_finite_tangent_hints_are_rejected_with_their_field() {
    let m = expect_error(
        &DOOR.replacen("tangent = [1.0, 0.0, 0.0]", "tangent = [0.0, 0.0, 0.0]", 1),
        "finger[0].tangent",
        11,
    );
    assert!(m.contains("non-zero"), "{m}");
    expect_error(
        &DOOR.replacen("tangent = [1.0, 0.0, 0.0]", "tangent = [nan, 0.0, 0.0]", 1),
        "finger[0].tangent[0]",
        11,
    );
}

#[test]
fn every_message_names_the_file_line_and_column() {
    let m = parse(&DOOR.replacen("mu = 0.2", "mu = 0.0", 1)).unwrap_err().to_string();
    assert!(m.starts_with("p.toml:13:1: finger[0].mu: "), "{m}");
}

/// The block of `tests/problems/block_sliding.toml`, without its separating contact.
const BLOCK: &str = r#"
[task]
direction = [1.0, 0.0, 0.0]
pitch = 0.0

[[finger]]
name = "push"
position = [-0.1, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
model = "frictionless"
fn_max = 20.0

[[environment]]
name = "g1"
position = [-0.1, 0.0, -0.05]
normal = [0.0, 0.0, 1.0]
tangent = [1.0, 0.0, 0.0]
model = "pcwf"
mu = 0.3
mode = "sliding"
slip = [1.0, 0.0]

[[environment]]
name = "g2"
position = [0.1, 0.0, -0.05]
normal = [0.0, 0.0, 1.0]
tangent = [1.0, 0.0, 0.0]
model = "pcwf"
mu = 0.3
mode = "sliding"
slip = [1.0, 0.0]

[external]
force = [0.0, 0.0, -9.81]
"#;

fn eta_of(text: &str) -> f64 {
    let p = parse(text).unwrap_or_else(|e| panic!("{e}"));
    solve(&p, &MetricSettings::default()).unwrap().eta().unwrap()
}

#[test]
fn explicit_and_derived_modes_give_the_closed_form() {
    let sliding = 20.0 - 0.3 * 9.81;
    assert!((eta_of(BLOCK) - sliding).abs() < 1e-6, "{}", eta_of(BLOCK));
    let sticking = BLOCK.replace("mode = \"sliding\"\nslip = [1.0, 0.0]\n", "");
    assert!((eta_of(&sticking) - (20.0 + 0.3 * 9.81)).abs() < 1e-6);
    // the same modes from the task's twist: its default (a translation along l for h = 0), or given
    let derived = sticking.replace("pitch = 0.0\n", "pitch = 0.0\nmodes = \"from_twist\"\n");
    assert!((eta_of(&derived) - sliding).abs() < 1e-6);
    let given = derived.replace("modes = ", "twist = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nmodes = ");
    assert!((eta_of(&given) - sliding).abs() < 1e-6);
    let p = parse(&given).unwrap();
    assert!(p
        .environment
        .iter()
        .all(|c| matches!(c.mode, ContactMode::Sliding { slip } if (slip[0] - 2.0).abs() < 1e-12)));
    // slipping backwards, the friction helps the push; a tolerance above the slip keeps the contacts sticking
    let backwards = derived.replace("modes = ", "twist = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nmodes = ");
    assert!((eta_of(&backwards) - (20.0 + 0.3 * 9.81)).abs() < 1e-6);
    let tolerant = derived.replace("modes = ", "mode_tolerance = 2.0\nmodes = ");
    assert!(parse(&tolerant).unwrap().environment.iter().all(|c| c.mode == ContactMode::Sticking));
    // lifting it: every ground contact separates
    let lifted = derived.replace("modes = ", "twist = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]\nmodes = ");
    assert!(parse(&lifted).unwrap().environment.iter().all(|c| c.mode == ContactMode::Separating));
}

#[test]
fn the_shipped_mode_files_solve_to_their_closed_forms() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/problems");
    let block = grasp_metric::read_problem(&dir.join("block_sliding.toml")).unwrap();
    let s = solve(&block, &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - (20.0 - 0.3 * 9.81)).abs() < 1e-6, "{:?}", s.eta());
    let modes: Vec<&str> = s.modes.iter().map(|m| m.mode.as_str()).collect();
    assert_eq!(modes, ["sliding", "sliding", "separating"]);
    assert_eq!(s.environment[2].wrench_contact, [0.0; 6]);
    let face = grasp_metric::read_problem(&dir.join("cuboid_face_from_twist.toml")).unwrap();
    let modes: Vec<ContactMode> = face.environment.iter().map(|c| c.mode).collect();
    use ContactMode::{Separating, Sticking};
    assert_eq!(modes, [Sticking, Sticking, Separating, Separating]);
    // equal to the paper's two-vertex model of the pivot edge
    let edge = solve(&cuboid(0.0, 0.06, CuboidTask::Lift), &MetricSettings::default()).unwrap().eta().unwrap();
    let s = solve(&face, &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - edge).abs() < 1e-6 * (1.0 + edge.abs()), "{:?} vs {edge}", s.eta());
    let text = std::fs::read_to_string(dir.join("cuboid_face_from_twist.toml")).unwrap();
    let lower = parse(&text.replace("direction = [0.0, -1.0, 0.0]", "direction = [0.0, 1.0, 0.0]")).unwrap();
    let s = solve(&lower, &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), grasp_metric::MetricStatus::Blocked { contacts: vec!["f1".into(), "f2".into()] });
}

#[test]
fn written_problems_keep_their_modes_and_torsion_caps() {
    let text = std::fs::read_to_string(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/problems/block_sliding.toml"),
    )
    .unwrap();
    let p = parse(&text).unwrap();
    let mut blocked = p.clone();
    blocked.environment[0].mode = ContactMode::Blocked;
    for p in [p, blocked] {
        let written = problem_to_toml(&p);
        let q = parse(&written).unwrap_or_else(|e| panic!("{e}\n{written}"));
        for (a, b) in p.environment.iter().zip(&q.environment) {
            assert_eq!(a.mode, b.mode, "{written}");
            assert_eq!(a.model, b.model, "{written}");
        }
        let (a, b) = (solve(&p, &MetricSettings::default()).unwrap(), solve(&q, &MetricSettings::default()).unwrap());
        assert_eq!(a.status(), b.status());
        assert_eq!(a.eta().is_some(), b.eta().is_some());
        if let (Some(x), Some(y)) = (a.eta(), b.eta()) {
            assert!((x - y).abs() < 1e-9);
        }
    }
}

#[test]
fn mode_fields_are_checked_with_their_place() {
    let m = expect_error(&BLOCK.replacen("slip = [1.0, 0.0]\n", "", 1), "environment[0].mode", 20);
    assert!(m.contains("needs slip = [s_t, s_o] or [s_t, s_o, w_n]"), "{m}");
    let m = expect_error(&BLOCK.replacen("mode = \"sliding\"\n", "", 1), "environment[0].slip", 20);
    assert!(m.contains("is read only with mode = \"sliding\""), "{m}");
    let m =
        expect_error(&BLOCK.replacen("slip = [1.0, 0.0]", "slip = [1.0, 0.0, 0.0, 1.0]", 1), "environment[0].slip", 21);
    assert!(m.contains("must be [s_t, s_o] or [s_t, s_o, w_n]"), "{m}");
    let m = expect_error(&BLOCK.replacen("slip = [1.0, 0.0]", "slip = [0.0, 0.0, 1.0]", 1), "environment[0].slip", 21);
    assert!(m.contains("must not be zero"), "{m}");
    let m = expect_error(&BLOCK.replacen("mode = \"sliding\"", "mode = \"rolling\"", 1), "environment[0].mode", 20);
    assert!(m.contains("sticking") && m.contains("separating"), "{m}");
    let m =
        expect_error(&BLOCK.replace("fn_max = 20.0\n", "fn_max = 20.0\nmode = \"separating\"\n"), "finger[0].mode", 12);
    assert!(m.contains("a finger moves with the object"), "{m}");
    let m = expect_error(&BLOCK.replacen("mu = 0.3\n", "mu = 0.3\nsigma = 0.01\n", 1), "environment[0].sigma", 20);
    assert!(m.contains("not read by the Pcwf model"), "{m}");
    let with_twist = BLOCK.replace("pitch = 0.0\n", "pitch = 0.0\ntwist = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n");
    let m = expect_error(&with_twist, "task.twist", 5);
    assert!(m.contains("is read only with modes = \"from_twist\""), "{m}");
    let derived = BLOCK.replace("pitch = 0.0\n", "pitch = 0.0\nmodes = \"from_twist\"\n");
    let m = expect_error(&derived, "environment[0].mode", 21);
    assert!(m.contains("the modes come from the task's twist"), "{m}");
    let sticking = BLOCK.replace("mode = \"sliding\"\nslip = [1.0, 0.0]\n", "");
    let screw = sticking.replace("pitch = 0.0\n", "pitch = 0.02\nmodes = \"from_twist\"\n");
    let m = expect_error(&screw, "task.twist", 2);
    assert!(m.contains("is required with modes = \"from_twist\" for a finite wrench pitch"), "{m}");
    let m = expect_error(&sticking.replace("pitch = 0.0\n", "pitch = 0.0\nmodes = \"sometimes\"\n"), "task.modes", 5);
    assert!(m.contains("from_twist"), "{m}");
    let bad_tol = sticking.replace("pitch = 0.0\n", "pitch = 0.0\nmodes = \"from_twist\"\nmode_tolerance = -1.0\n");
    expect_error(&bad_tol, "task.mode_tolerance", 6);
    let bad_twist = sticking
        .replace("pitch = 0.0\n", "pitch = 0.0\nmodes = \"from_twist\"\ntwist = [1.0, 0.0, nan, 0.0, 0.0, 0.0]\n");
    expect_error(&bad_twist, "task.twist[2]", 6);
}

mod schema {
    //! The published JSON Schema of the problem file
    //! (`harness/metric/schema/problem.schema.json`): generated from the
    //! reader's types, committed, and every shipped problem file valid
    //! against it. Regenerate with
    //! `HARNESS_BLESS_SCHEMA=1 cargo test --release -p grasp-metric --test problem_file schema`.

    use std::path::PathBuf;

    fn committed_path() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("schema/problem.schema.json")
    }

    fn validator() -> jsonschema::Validator {
        let text = std::fs::read_to_string(committed_path()).unwrap_or_else(|_| grasp_metric::problem_schema());
        jsonschema::validator_for(&serde_json::from_str(&text).unwrap()).expect("a valid JSON Schema")
    }

    /// A TOML problem file as the JSON document the schema describes.
    fn as_json(toml_text: &str) -> serde_json::Value {
        serde_json::to_value(toml::from_str::<toml::Value>(toml_text).unwrap()).unwrap()
    }

    #[test]
    fn the_committed_problem_schema_is_the_one_the_reader_types_generate() {
        let generated = grasp_metric::problem_schema();
        if std::env::var_os("HARNESS_BLESS_SCHEMA").is_some() {
            std::fs::write(committed_path(), &generated).unwrap();
        }
        let committed = std::fs::read_to_string(committed_path()).unwrap_or_default();
        assert!(
            committed == generated,
            "harness/metric/schema/problem.schema.json is stale: regenerate it (see the module doc)"
        );
    }

    #[test]
    fn shipped_and_written_problem_files_are_valid_and_broken_ones_are_not() {
        let v = validator();
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/problems");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap() {
            let text = std::fs::read_to_string(e.unwrap().path()).unwrap();
            assert!(v.is_valid(&as_json(&text)), "{text}");
            n += 1;
        }
        assert!(n >= 1);
        let door = as_json(super::DOOR);
        assert!(v.is_valid(&door));
        let written = grasp_metric::problem_to_toml(&super::parse(super::DOOR).unwrap());
        assert!(v.is_valid(&as_json(&written)), "{written}");
        let mut bad = door.clone();
        bad["finger"][0]["model"] = "sticky".into();
        assert!(!v.is_valid(&bad));
        let mut bad = door;
        bad["task"]["direction"] = serde_json::json!([0.0, 0.0, -1.0, 5.0]);
        assert!(!v.is_valid(&bad));
    }
}
