//! `[validation]`: defaults, expectations per case and per pose
//! (`[[validation.known]]`), and the errors that name the field.

use grasp_scene::{Expectation, Scenario};

/// The tests' door lever (line 1 a comment, so fields keep their lines).
const BASE: &str = include_str!("../../../tests/fixtures/door_lever.toml");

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

/// Bad input (issue 15): each test is named after the defect it guards
/// against; every error is a located `SceneError::File` at the named field,
/// and bad input (exit 2).
mod bad_input {
    use grasp_scene::{limits, Scenario, SceneError};

    use super::BASE;

    fn load(text: &str) -> Result<Scenario, SceneError> {
        Scenario::parse(text, std::path::Path::new("v.toml"))
    }

    /// Expects a located error at `field` on `line`; returns the whole message.
    fn expect(text: &str, field: &str, line: usize) -> String {
        match load(text) {
            Ok(_) => panic!("accepted a bad scenario (expected an error at {field})"),
            Err(e) => {
                assert!(e.is_bad_input(), "{e}");
                let SceneError::File(l) = &e else { panic!("not a file error: {e}") };
                assert_eq!(l.field, field, "{e}");
                assert_eq!(l.line, line, "{e}");
                assert!(l.column >= 1, "{e}");
                let m = e.to_string();
                assert!(m.starts_with(&format!("v.toml:{line}:")), "{m}");
                m
            }
        }
    }

    fn with_name(name: &str) -> String {
        format!("name = {name}\n{BASE}")
    }

    #[test]
    fn a_name_that_is_not_a_plain_file_name_is_rejected() {
        for bad in ["\".\"", "\"..\"", "\"../x\"", "\"/abs\"", "\"a\\u0000b\"", "\"\"", "\"a b\""] {
            expect(&with_name(bad), "name", 1);
        }
        let m = expect(&with_name(&format!("\"{}\"", "n".repeat(300))), "name", 1);
        assert!(m.contains("at most 100 characters"), "{m}");
        assert_eq!(load(&with_name("\"door-handle_2.v1\"")).unwrap().name, "door-handle_2.v1");
        // a file stem that is not a plain name needs `name`
        let e = Scenario::parse(BASE, std::path::Path::new("my scenario.toml")).unwrap_err();
        assert!(e.is_bad_input() && e.to_string().contains("give `name`"), "{e}");
    }

    #[test]
    fn huge_directions_give_the_same_frames_as_unit_ones() {
        // `tangent` and motion `axis` components above 1e154 overflowed the norm (a panic on "unit axis")
        let unit = load(BASE).unwrap();
        let huge = load(
            &BASE
                .replace("tangent = [1.0, 0.0, 0.0]", "tangent = [1e160, 0.0, 0.0]")
                .replace("axis = [0.0, 0.0, -1.0]", "axis = [0.0, 0.0, -1e160]")
                .replace("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 1e300]"),
        )
        .unwrap();
        for (a, b) in unit.variants.iter().zip(&huge.variants) {
            assert_eq!(a.fingers[0].contact, b.fingers[0].contact);
            assert_eq!(a.segments[0].twist, b.segments[0].twist);
        }
        // the ground normal
        let pivot = std::fs::read_to_string(super::scenario_path()).unwrap();
        let a = Scenario::parse(&pivot, std::path::Path::new("p.toml")).unwrap();
        let b = Scenario::parse(
            &pivot.replace("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 1e160]"),
            std::path::Path::new("p.toml"),
        )
        .unwrap();
        let p =
            |s: &Scenario| grasp_scene::compile_pose(&s.variants[0], &s.variants[0].tasks[0], &s.poses(0)[5]).unwrap();
        assert_eq!(p(&a), p(&b));
    }

    #[test]
    fn zero_or_non_finite_directions_are_rejected_with_their_field() {
        let m =
            expect(&BASE.replace("tangent = [1.0, 0.0, 0.0]", "tangent = [0.0, 0.0, 0.0]"), "finger[0].tangent", 12);
        assert!(m.contains("non-zero"), "{m}");
        expect(&BASE.replace("tangent = [1.0, 0.0, 0.0]", "tangent = [nan, 0.0, 0.0]"), "finger[0].tangent[0]", 12);
        expect(&BASE.replace("axis = [0.0, 0.0, -1.0]", "axis = [0.0, 0.0, \"1e300*1e300\"]"), "motion[0].axis[2]", 23);
    }

    #[test]
    fn too_many_steps_or_poses_are_rejected() {
        let m = expect(&BASE.replace("steps = 10", "steps = 100001"), "motion[0].steps", 25);
        assert!(m.contains("100000"), "{m}");
        let two = BASE.replace(
            "steps = 10",
            "steps = 60000\n[[motion]]\naxis = [0.0, 0.0, -1.0]\nangle_deg = 1.0\nsteps = 60000",
        );
        let m = expect(&two, "motion", 22);
        assert!(m.contains(&limits::MAX_POSES.to_string()), "{m}");
    }

    #[test]
    fn a_horizon_out_of_range_is_rejected_not_reported_as_a_failed_check() {
        for h in ["0.0005", "11.0", "0.0", "-1.0"] {
            let m = expect(&format!("{BASE}[validation]\nhorizon_s = {h}\n"), "validation.horizon_s", 29);
            assert!(m.contains("one simulation step") || m.contains("> 0"), "{m}");
        }
        load(&format!("{BASE}[validation]\nhorizon_s = 0.001\n")).unwrap();
    }

    #[test]
    fn too_many_cases_are_rejected_with_what_to_do() {
        let values: Vec<String> = (0..10_001).map(|i| format!("{}", 0.05 + i as f64 * 1e-6)).collect();
        let m =
            expect(&BASE.replace("x_c = [0.05, 0.10]", &format!("x_c = [{}]", values.join(", "))), "parameters.x_c", 3);
        assert!(m.contains("10001 values") && m.contains("split"), "{m}");
        let list = |n: usize| (0..n).map(|i| format!("{}", i as f64)).collect::<Vec<_>>().join(", ");
        let m = expect(
            &BASE.replace("[parameters]\n", &format!("[parameters]\na = [{}]\nb = [{}]\n", list(200), list(100))),
            "parameters",
            2,
        );
        assert!(m.contains("40000 cases") && m.contains("more than 10000") && m.contains("split"), "{m}");
    }

    #[test]
    fn deeply_nested_expressions_are_an_error_not_a_stack_overflow() {
        let minus = format!("\"{}0.02\"", "-".repeat(40_000));
        let m = expect(
            &BASE.replace("at = [\"x_c\", 0.02, 0.0]", &format!("at = [\"x_c\", {minus}, 0.0]")),
            "finger[0].at[1]",
            10,
        );
        assert!(m.contains("64 deep"), "{m}");
        let parens = format!("\"{}0.02{}\"", "(".repeat(50_000), ")".repeat(50_000));
        expect(
            &BASE.replace("at = [\"x_c\", 0.02, 0.0]", &format!("at = [\"x_c\", {parens}, 0.0]")),
            "finger[0].at[1]",
            10,
        );
    }

    #[test]
    fn geometry_outside_the_safe_range_is_rejected() {
        // a 1e308-long cylinder panicked inside parry's EPA
        let cyl = "shape = { type = \"cylinder\", radius = 0.02, length = 1e308, axis = \"x\" }";
        let box_line = "shape = { type = \"box\", size = [0.2, 0.04, 0.03], center = [0.1, 0.0, 0.0] }";
        let m = expect(&BASE.replace(box_line, cyl), "object.shape.length", 7);
        assert!(m.contains("1000 m"), "{m}");
        expect(&BASE.replace("size = [0.2, 0.04, 0.03]", "size = [0.2, 1e-9, 0.03]"), "object.shape.size[1]", 7);
        expect(&BASE.replace("center = [0.1, 0.0, 0.0]", "center = [0.1, 0.0, 1e5]"), "object.shape.center[2]", 7);
        expect(&BASE.replace("at = [\"x_c\", 0.02, 0.0]", "at = [\"x_c\", 0.02, -2e3]"), "finger[0].at[2]", 10);
    }

    #[test]
    fn a_center_of_mass_out_of_range_names_object_center_of_mass() {
        // it used to say only `external: must be finite`
        let text = BASE.replace("weight_neglected = true", "center_of_mass = [1e300, 0.0, 0.0]");
        let m = expect(&text, "object.center_of_mass[0]", 6);
        assert!(m.contains("1000 m"), "{m}");
        let m = expect(&BASE.replace("mass = 0.3\nweight_neglected = true", "mass = 1e308"), "object.mass", 5);
        assert!(m.contains("overflows"), "{m}");
    }

    #[test]
    fn extra_array_entries_are_rejected_not_dropped() {
        let m = expect(&format!("{BASE}direction = [0, 0, -1, 5.0]\npitch = \"inf\"\n"), "task[0].direction", 28);
        assert!(m.contains("exactly 3 entries") && m.contains("got 4"), "{m}");
        let m =
            expect(&BASE.replace("stiffness = 0.6", "stiffness = 0.6\nlimits = [0, 0.35, 5]"), "support[0].limits", 22);
        assert!(m.contains("exactly 2 entries"), "{m}");
        let m = expect(
            &BASE.replace("at = [\"x_c\", 0.02, 0.0]", "at = [\"x_c\", \"H/2\", 0.0, \"nonsense\"]"),
            "finger[0].at",
            10,
        );
        assert!(m.contains("exactly 3 entries"), "{m}");
    }

    #[test]
    fn a_flat_convex_mesh_is_rejected() {
        let dir = std::env::temp_dir().join(format!("grasp-scene-flat-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n").unwrap();
        std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nv 0.05 0.05 0\nf 1 2 3 4\n")
            .unwrap();
        let box_line = "shape = { type = \"box\", size = [0.2, 0.04, 0.03], center = [0.1, 0.0, 0.0] }";
        for mesh in ["tri.obj", "flat.obj"] {
            let text = BASE.replace(box_line, &format!("shape = {{ type = \"convex_mesh\", file = \"{mesh}\" }}"));
            let e = Scenario::parse(&text, &dir.join("m.toml")).unwrap_err();
            let SceneError::File(l) = &e else { panic!("{e}") };
            assert_eq!((l.field.as_str(), l.line), ("object.shape.file", 7), "{e}");
            assert!(l.message.contains("degenerate"), "{e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn duplicate_swept_values_are_rejected() {
        let m = expect(&BASE.replace("x_c = [0.05, 0.10]", "x_c = [0.05, 0.10, 0.050]"), "parameters.x_c[2]", 3);
        assert!(m.contains("already value 0"), "{m}");
    }

    #[test]
    fn a_missing_field_names_the_table_it_is_missing_from() {
        let m = expect(&BASE.replace("model = \"sfce\"\n", ""), "finger[0].model", 8);
        assert!(m.contains("missing") && m.contains("finger[0]"), "{m}");
        // a semantic requirement is located at its table too
        let m = expect(&BASE.replace("mu = 0.2\n", ""), "finger[0].mu", 8);
        assert!(m.contains("required"), "{m}");
        // a required top-level table: named, with no place to point at
        let e = load("[[task]]\nname = \"t\"\n").unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert!(e.to_string().starts_with("v.toml:") && e.to_string().contains("object"), "{e}");
    }

    /// BASE with `lines` added under `[parameters]` (from line 4) and `fn_max` replaced.
    fn with_parameters(lines: &str, fn_max: &str) -> String {
        BASE.replacen("x_c = [0.05, 0.10]\n", &format!("x_c = [0.05, 0.10]\n{lines}"), 1).replacen(
            "fn_max = 20.0",
            &format!("fn_max = {fn_max}"),
            1,
        )
    }

    #[test]
    fn derived_parameters_are_evaluated_per_case_after_the_swept_values() {
        // written before what they read, and reading each other
        let s = load(&with_parameters("f = \"2*x_c*100 + g\"\ng = \"max(x_c, 1)\"\n", "\"f\"")).unwrap();
        let fn_max: Vec<f64> = s.variants.iter().map(|m| m.fingers[0].contact.fn_max_n.unwrap()).collect();
        assert!((fn_max[0] - 11.0).abs() < 1e-12 && (fn_max[1] - 21.0).abs() < 1e-12, "{fn_max:?}");
        // not swept: the case ids are those of the swept parameters only
        let ids: Vec<&str> = s.cases.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["x_c=0.05/turn", "x_c=0.1/turn"]);
        assert_eq!(s.parameters.len(), 1);
        // over constants only, with functions and pi
        let s = load(&with_parameters("a = 30.0\nf = \"40*sin(deg(a)) + 0*pi\"\n", "\"f\"")).unwrap();
        assert!((s.variants[0].fingers[0].contact.fn_max_n.unwrap() - 20.0).abs() < 1e-12);
    }

    #[test]
    fn a_cycle_of_derived_parameters_names_them() {
        let m = expect(&with_parameters("a = \"b + 1\"\nb = \"2*a\"\n", "\"a\""), "parameters.a", 4);
        assert!(m.contains("cycle: a -> b -> a"), "{m}");
        let m = expect(&with_parameters("z = 1.0\nr = \"r + z\"\n", "\"r\""), "parameters.r", 5);
        assert!(m.contains("cycle: r -> r"), "{m}");
        let m = expect(&with_parameters("p = \"q\"\nq = \"s\"\ns = \"x_c + q\"\n", "\"p\""), "parameters.q", 5);
        assert!(m.contains("cycle: q -> s -> q"), "{m}"); // p reads the cycle, is not in it
    }

    #[test]
    fn a_derived_parameter_reading_an_unknown_name_or_function_is_located_at_it() {
        let m = expect(&with_parameters("r = \"x_d + 1\"\n", "\"r\""), "parameters.r", 4);
        assert!(m.contains("unknown parameter \"x_d\"; parameters are [\"r\", \"x_c\"]"), "{m}");
        let m = expect(&with_parameters("r = \"coz(x_c)\"\n", "\"r\""), "parameters.r", 4);
        assert!(m.contains("unknown function \"coz\"; functions are sin, cos,"), "{m}");
        let m = expect(&with_parameters("r = \"x_c +\"\n", "\"r\""), "parameters.r", 4);
        assert!(m.contains("unexpected end"), "{m}");
        // a value that is not finite names the swept values it came from
        let m = expect(&with_parameters("r = \"ln(x_c - 0.05)\"\n", "\"r\""), "parameters.r", 4);
        assert!(m.contains("must be a finite number, got -inf (with x_c=0.05)"), "{m}");
        // an error in a field that reads a derived parameter stays at the field
        let m = expect(&with_parameters("r = \"-x_c\"\n", "\"r\""), "finger[0].fn_max", 17);
        assert!(m.contains("(with x_c=0.05)"), "{m}");
    }

    #[test]
    fn expression_errors_in_fields_are_located_and_told_apart() {
        let m = expect(&with_parameters("", "\"coz(x_c)\""), "finger[0].fn_max", 16);
        assert!(m.contains("unknown function \"coz\"") && !m.contains("unknown parameter"), "{m}");
        let m = expect(&with_parameters("", "\"cos_x\""), "finger[0].fn_max", 16);
        assert!(m.contains("unknown parameter \"cos_x\"") && !m.contains("unknown function"), "{m}");
        let m = expect(&with_parameters("", "\"20*min(x_c)\""), "finger[0].fn_max", 16);
        assert!(m.contains("min takes 2 arguments, got 1"), "{m}");
    }

    #[test]
    fn an_unreadable_scenario_file_is_bad_input() {
        let e = Scenario::load(std::path::Path::new("/nonexistent/scenario.toml")).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert!(e.to_string().starts_with("/nonexistent/scenario.toml: "), "{e}");
    }
}

/// The bundled cuboid pivot (a ground support with an explicit normal).
fn scenario_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/cuboid_pivot.toml")
}

#[test]
fn every_shipped_scenario_reads_within_the_limits() {
    let dir = scenario_path().parent().unwrap().to_path_buf();
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 6, "found {n} scenarios in {}", dir.display());
}

mod schema {
    //! The published JSON Schema of the scenario file
    //! (`harness/scene/schema/scenario.schema.json`): generated from the
    //! reader's types, committed, every shipped scenario valid against it and
    //! broken ones not. Regenerate with
    //! `HARNESS_BLESS_SCHEMA=1 cargo test --release -p grasp-scene --test validation_settings schema`.

    use std::path::PathBuf;

    fn committed_path() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("schema/scenario.schema.json")
    }

    fn validator() -> jsonschema::Validator {
        let text = std::fs::read_to_string(committed_path()).unwrap_or_else(|_| grasp_scene::scenario_schema());
        jsonschema::validator_for(&serde_json::from_str(&text).unwrap()).expect("a valid JSON Schema")
    }

    /// A TOML scenario as the JSON document the schema describes.
    fn as_json(toml_text: &str) -> serde_json::Value {
        serde_json::to_value(toml::from_str::<toml::Value>(toml_text).unwrap()).unwrap()
    }

    fn shipped() -> Vec<(PathBuf, String)> {
        let dir = super::scenario_path().parent().unwrap().to_path_buf();
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        assert!(files.len() >= 6, "found {} scenarios in {}", files.len(), dir.display());
        files.into_iter().map(|p| (p.clone(), std::fs::read_to_string(&p).unwrap())).collect()
    }

    #[test]
    fn the_committed_scenario_schema_is_the_one_the_reader_types_generate() {
        let generated = grasp_scene::scenario_schema();
        if std::env::var_os("HARNESS_BLESS_SCHEMA").is_some() {
            std::fs::create_dir_all(committed_path().parent().unwrap()).unwrap();
            std::fs::write(committed_path(), &generated).unwrap();
        }
        let committed = std::fs::read_to_string(committed_path()).unwrap_or_default();
        assert!(
            committed == generated,
            "harness/scene/schema/scenario.schema.json is stale: regenerate it (see the module doc)"
        );
    }

    #[test]
    fn every_shipped_scenario_is_valid_against_the_schema() {
        let v = validator();
        for (path, text) in shipped() {
            let doc = as_json(&text);
            let errors: Vec<String> = v.iter_errors(&doc).map(|e| format!("{}: {e}", e.instance_path)).collect();
            assert!(errors.is_empty(), "{}: {errors:#?}", path.display());
        }
        assert!(v.is_valid(&as_json(super::BASE)));
        // expressions, derived parameters and functions are strings where numbers go
        let derived = super::BASE.replacen("x_c = [0.05, 0.10]", "x_c = [0.05, 0.10]\nr = \"x_c + 0.002\"", 1);
        assert!(v.is_valid(&as_json(&derived.replacen("fn_max = 20.0", "fn_max = \"20*cos(deg(r))\"", 1))));
    }

    #[test]
    fn every_shipped_scenario_names_the_schema_on_its_first_line_and_reads_the_same_without_it() {
        let directive = "#:schema ../harness/scene/schema/scenario.schema.json";
        for (path, text) in shipped() {
            assert_eq!(text.lines().next(), Some(directive), "{}", path.display());
            // the directive is a TOML comment: the document is the same without it
            let rest = text.split_once('\n').unwrap().1;
            assert_eq!(toml::from_str::<toml::Value>(&text).unwrap(), toml::from_str::<toml::Value>(rest).unwrap());
        }
        // and the path it names is the committed schema, relative to scenarios/
        let dir = super::scenario_path().parent().unwrap().to_path_buf();
        assert!(dir.join(directive.trim_start_matches("#:schema ")).is_file());
    }

    #[test]
    fn broken_scenarios_are_invalid_against_the_schema() {
        let v = validator();
        let base = as_json(super::BASE);
        type Break = fn(&mut serde_json::Value);
        let broken: [(&str, Break); 8] = [
            ("an unknown top-level field", |d| d["colour"] = "red".into()),
            ("an unknown finger field", |d| d["finger"][0]["mu_s"] = 0.3.into()),
            ("a contact model that does not exist", |d| d["finger"][0]["model"] = "sticky".into()),
            ("a shape type that does not exist", |d| d["object"]["shape"]["type"] = "cone".into()),
            ("a point of four coordinates", |d| d["finger"][0]["at"] = serde_json::json!([0.1, 0.0, 0.0, 1.0])),
            ("a number that is a boolean", |d| d["object"]["mass"] = true.into()),
            ("steps that are not an integer", |d| d["motion"][0]["steps"] = 2.5.into()),
            ("no object", |d| {
                d.as_object_mut().unwrap().remove("object");
            }),
        ];
        for (what, breaks) in broken {
            let mut d = base.clone();
            breaks(&mut d);
            assert!(!v.is_valid(&d), "{what} passed the schema");
        }
    }
}
