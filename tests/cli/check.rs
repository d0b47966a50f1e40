//! End-to-end tests of `harness check`: a slightly changed scenario (a
//! friction coefficient, a force bound, a sign) fails, names the case and the
//! pose and exits 1; blessing makes it pass again; JUnit and Markdown outputs
//! agree; a scenario without a golden is reported (and fails under --strict).

use super::common::root;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn harness(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_harness")).args(args).current_dir(dir).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A scratch copy of the door handle scenario (and the assets it needs).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-check-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("scenarios")).unwrap();
    std::fs::copy(root().join("scenarios/door_handle.toml"), d.join("scenarios/door_handle.toml")).unwrap();
    d
}

fn edit(dir: &Path, from: &str, to: &str) {
    let f = dir.join("scenarios/door_handle.toml");
    let t = std::fs::read_to_string(&f).unwrap();
    assert!(t.contains(from), "{from:?} not in the scenario");
    std::fs::write(&f, t.replacen(from, to, 1)).unwrap();
}

#[test]
fn a_changed_scenario_fails_the_check_and_blessing_accepts_it() {
    let d = scratch("cycle");
    let bless = harness(&["check", "--bless", "scenarios/door_handle.toml"], &d);
    assert_eq!(bless.status.code(), Some(0), "{}", text(&bless));
    let golden = d.join("scenarios/golden/door_handle.golden");
    assert!(golden.exists());
    let ok = harness(&["check", "scenarios/door_handle.toml"], &d);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok));

    for (label, from, to) in
        [("friction", "mu = 0.2\n", "mu = 0.21\n"), ("force bound", "fn_max = 20.0", "fn_max = 19.5")]
    {
        let original = std::fs::read_to_string(d.join("scenarios/door_handle.toml")).unwrap();
        edit(&d, from, to);
        let o = harness(&["check", "scenarios/door_handle.toml"], &d);
        let out = text(&o);
        assert_eq!(o.status.code(), Some(1), "{label}: {out}");
        assert!(out.contains("REGRESSIONS"), "{label}: {out}");
        assert!(out.contains("x_c=0.05/turn"), "{label}: names the case: {out}");
        assert!(out.contains("pose 1 (s = 0.01745329252)"), "{label}: names the pose: {out}");
        assert!(out.contains("±"), "{label}: states the tolerance: {out}");
        std::fs::write(d.join("scenarios/door_handle.toml"), original).unwrap();
    }

    // A sign: gravity flipped in the pivot scenario.
    std::fs::copy(root().join("scenarios/cuboid_pivot.toml"), d.join("scenarios/cuboid_pivot.toml")).unwrap();
    assert_eq!(harness(&["check", "--bless", "scenarios/cuboid_pivot.toml"], &d).status.code(), Some(0));
    let f = d.join("scenarios/cuboid_pivot.toml");
    let t = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, t.replacen("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, 9.81]", 1)).unwrap();
    let o = harness(&["check", "scenarios/cuboid_pivot.toml"], &d);
    assert_eq!(o.status.code(), Some(1), "sign: {}", text(&o));
    assert!(text(&o).contains("x_E=0/lift") && text(&o).contains("pose 0 (s = 0)"), "sign: {}", text(&o));

    // Bless a change, see it pass, and see the golden's diff name the pose.
    edit(&d, "fn_max = 20.0", "fn_max = 19.5");
    let before = std::fs::read_to_string(&golden).unwrap();
    let b = harness(&["check", "--bless", "scenarios/door_handle.toml"], &d);
    assert_eq!(b.status.code(), Some(0));
    assert!(text(&b).contains("changes"), "{}", text(&b));
    let after = std::fs::read_to_string(&golden).unwrap();
    let changed: Vec<&str> = after.lines().filter(|l| !before.lines().any(|m| m == *l)).collect();
    assert!(
        !changed.is_empty() && changed.iter().all(|l| l.starts_with("pose ") || l.starts_with("case ")),
        "{changed:?}"
    );
    let ok = harness(&["check", "scenarios/door_handle.toml"], &d);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok));
}

#[test]
fn junit_and_summary_count_the_same_cases() {
    let d = scratch("junit");
    assert_eq!(harness(&["check", "--bless", "scenarios"], &d).status.code(), Some(0));
    edit(&d, "mu = 0.2\n", "mu = 0.25\n");
    let o = harness(&["check", "scenarios", "--junit", "j.xml", "--summary", "s.md"], &d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let xml = std::fs::read_to_string(d.join("j.xml")).unwrap();
    let doc = roxmltree::Document::parse(&xml).expect("valid XML");
    let cases: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("testcase")).collect();
    let failures = doc.descendants().filter(|n| n.has_tag_name("failure")).count();
    assert_eq!(cases.len(), 5, "one test case per scenario case");
    assert_eq!(doc.root_element().attribute("tests"), Some("5"));
    assert_eq!(doc.root_element().attribute("failures"), Some(failures.to_string().as_str()));
    assert!(failures >= 4, "every x_c > 0 case changes with mu: {failures}");
    let md = std::fs::read_to_string(d.join("s.md")).unwrap();
    assert!(md.contains(&format!("**FAIL**: 5 cases, {} passed, {failures} failed", 5 - failures)), "{md}");
    assert!(md.contains("| door_handle | 5 |"), "{md}");
}

#[test]
fn a_scenario_without_a_golden_is_reported_and_fails_under_strict() {
    let d = scratch("missing");
    let o = harness(&["check", "scenarios/door_handle.toml"], &d);
    assert_eq!(o.status.code(), Some(0));
    assert!(text(&o).contains("NO GOLDEN"), "{}", text(&o));
    let o = harness(&["check", "--strict", "scenarios/door_handle.toml", "--junit", "j.xml"], &d);
    assert_eq!(o.status.code(), Some(1));
    let xml = std::fs::read_to_string(d.join("j.xml")).unwrap();
    assert!(roxmltree::Document::parse(&xml).unwrap().descendants().any(|n| n.has_tag_name("failure")));
}

#[test]
fn the_bundled_goldens_pass() {
    let o = harness(&["check", "--strict"], &root());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

/// Issue 27: a case whose simulation is not `passed` says which check decides
/// it and why, where people look: the run's summary line, and a check's
/// regression in stdout, JUnit and the Markdown summary (the book tip's
/// `fn = 2` case, documented: eta < 0 from the start, so the book must not
/// tip; its golden edited to say `passed`).
#[test]
fn a_non_passing_simulation_names_its_check_and_reason_everywhere() {
    let d = scratch("why");
    std::fs::copy(root().join("scenarios/book_tip.toml"), d.join("scenarios/book_tip.toml")).unwrap();
    assert_eq!(harness(&["check", "--bless", "scenarios/book_tip.toml"], &d).status.code(), Some(0));
    let golden = d.join("scenarios/golden/book_tip.golden");
    let g = std::fs::read_to_string(&golden).unwrap();
    let line = "case \"fn=2/tip\" status optimal eta -0.89176 argmin 0 sim as_documented";
    assert!(g.contains(line), "{g}");
    std::fs::write(&golden, g.replacen(line, &line.replace("as_documented", "passed"), 1)).unwrap();
    let o = harness(&["check", "scenarios/book_tip.toml", "--junit", "j.xml", "--summary", "s.md"], &d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let why = "(documented): ";
    for (what, t) in [
        ("stdout", text(&o)),
        ("junit", std::fs::read_to_string(d.join("j.xml")).unwrap()),
        ("summary", std::fs::read_to_string(d.join("s.md")).unwrap()),
    ] {
        assert!(t.contains("as_documented (") && t.contains(why) && t.contains("model_disagrees"), "{what}: {t}");
    }
    let run = harness(&["run", "scenarios/book_tip.toml", "--no-log", "--no-plots", "--out", "o"], &d);
    let out = text(&run);
    let row = out.lines().position(|l| l.trim_start().starts_with("fn=2/tip")).expect("the case's row");
    let next = out.lines().nth(row + 1).unwrap_or_default();
    assert!(next.trim_start().starts_with("simulation: ") && next.contains(why), "{out}");
}
