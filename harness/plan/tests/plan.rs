//! `harness plan`'s library: a candidate's `eta*` is `harness run`'s `eta*`
//! of the same placement (written as a scenario file and run), the door
//! handle's closed form (docs/paper-tasks.md) over sampled pinches, the box
//! pick-up's closed form, off-surface candidates, located errors, the
//! sampler's determinism, and `--refine` reaching the door handle's tip.

use std::path::{Path, PathBuf};

use grasp_metric::{MetricSettings, MetricSolver};
use grasp_plan::{
    parse_candidates, placement_scenario, sample_candidates, CandidateOutcome, CandidateStatus, PlanError, Planner,
};
use grasp_scene::{evaluate_case, Scenario};

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name);
    Scenario::load(&path).unwrap()
}

fn variant_of(s: &Scenario, label: &str) -> usize {
    (0..s.variants.len())
        .find(|&v| {
            let m = &s.variants[v];
            let l: Vec<String> = s.parameters.iter().map(|p| format!("{}={}", p.name, m.params[&p.name])).collect();
            l.join(",") == label
        })
        .unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grasp-plan-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn evaluate_all(planner: &Planner<'_>, cands: &[grasp_plan::Candidate]) -> Vec<CandidateOutcome> {
    let mut out = Vec::new();
    planner
        .evaluate_streamed(cands, |o| {
            out.push(o);
            Ok(())
        })
        .unwrap();
    out
}

/// Writes each outcome's placement as a scenario, runs it as `harness run`
/// does (grasp-scene's `evaluate_case` on the loaded file) and compares every
/// task's `eta*`, status and argmin.
fn assert_plan_equals_run(s: &Scenario, variant: usize, outcomes: &[CandidateOutcome], tag: &str) {
    let dir = temp_dir(tag);
    let mut compared = 0;
    for o in outcomes {
        if o.fingers.is_empty() {
            continue;
        }
        let name = format!("{}_check_{}", s.name, o.index);
        let file = placement_scenario(s, variant, &o.fingers, &name, "test").unwrap();
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, file.text).unwrap();
        for (rel, source) in &file.assets {
            std::fs::create_dir_all(dir.join(rel).parent().unwrap()).unwrap();
            std::fs::copy(source, dir.join(rel)).unwrap();
        }
        let run = Scenario::load(&path).unwrap();
        assert_eq!(run.cases.len(), o.tasks.len(), "{}: one case per task", o.id);
        for (case, t) in run.cases.iter().zip(&o.tasks) {
            let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
            let r = evaluate_case(&run, case, &mut solver).unwrap();
            assert_eq!(CandidateStatus::from_run(r.global.status), t.status, "{} {}", o.id, t.task);
            assert_eq!(r.global.argmin, t.argmin, "{} {}", o.id, t.task);
            match (r.global.eta, t.eta) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9, "{} {}: run {a} plan {b}", o.id, t.task),
                (None, None) => {}
                other => panic!("{} {}: {other:?}", o.id, t.task),
            }
            compared += 1;
        }
    }
    assert!(compared > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_candidate_file_gives_the_runs_eta_of_the_same_placement() {
    let s = scenario("door_handle.toml");
    let v = variant_of(&s, "x_c=0.05");
    let planner = Planner::new(&s, v, MetricSettings::default());
    let file = r#"[
      {"id": "tip", "fingers": {"c1": {"at": [0.2, 0.02, 0.0]}, "c2": {"at": [0.2, -0.02, 0.0]}}},
      {"id": "mid-off-centre", "fingers": {"c1": {"at": [0.11, 0.02, 0.01], "approach": [0, -1, 0]}, "c2": {"at": [0.11, -0.02, 0.01]}}},
      {"id": "one-finger-moved", "fingers": {"c1": {"at": [0.15, 0.02, -0.005]}}},
      {"id": "hinge", "fingers": {"c1": {"at": [0.0, 0.02, 0.0], "approach": [0, -1, 0]}, "c2": {"at": [0.0, -0.02, 0.0], "approach": [0, 1, 0]}}},
      {"id": "side-faces", "fingers": {"c1": {"at": [0.1, 0.0, 0.015]}, "c2": {"at": [0.1, 0.0, -0.015]}}}
    ]"#;
    let cands = parse_candidates(file, Path::new("c.json"), planner.model()).unwrap();
    let outcomes = evaluate_all(&planner, &cands);
    assert_eq!(
        outcomes.iter().map(|o| o.id.as_str()).collect::<Vec<_>>(),
        ["tip", "mid-off-centre", "one-finger-moved", "hinge", "side-faces"]
    );
    assert!(outcomes.iter().all(|o| o.tasks[0].status == CandidateStatus::OPTIMAL));
    assert_plan_equals_run(&s, v, &outcomes, "door");
}

#[test]
fn plan_equals_run_on_the_pivoting_cuboid_and_its_timed_motion() {
    for (file, label) in [("cuboid_pivot.toml", "x_E=0.06"), ("cuboid_pivot_timed.toml", "")] {
        let s = scenario(file);
        let v = if label.is_empty() { 0 } else { variant_of(&s, label) };
        let planner = Planner::new(&s, v, MetricSettings::default());
        let text = r#"[
          {"id": "a", "fingers": {"c1": {"at": [0.1, 0.1, 0.02]}, "c2": {"at": [0.1, -0.1, 0.02]}}},
          {"id": "b", "fingers": {"c1": {"at": [-0.05, 0.1, -0.03]}, "c2": {"at": [0.12, -0.1, 0.0]}}},
          {"id": "c", "fingers": {"c1": {"at": [0.0, 0.1, 0.0]}}}
        ]"#;
        let names: Vec<&str> = planner.model().fingers.iter().map(|f| f.contact.name.as_str()).collect();
        let text = text.replace("\"c1\"", &format!("{:?}", names[0])).replace("\"c2\"", &format!("{:?}", names[1]));
        let cands = parse_candidates(&text, Path::new("c.json"), planner.model()).unwrap();
        let outcomes = evaluate_all(&planner, &cands);
        assert_plan_equals_run(&s, v, &outcomes, file.trim_end_matches(".toml"));
    }
}

#[test]
fn door_handle_pinches_follow_the_closed_form_and_the_best_is_at_the_tip() {
    // docs/paper-tasks.md: eta = 20 (x_c + mu H/2) + 20 max(0, mu H/2 - x_c) - k_t theta, lowest at theta = 60 deg
    let (mu, h, l, k_t) = (0.2, 0.04, 0.20, 0.6);
    let closed = |x: f64| 20.0 * (x + mu * h / 2.0) + 20.0 * (mu * h / 2.0 - x).max(0.0) - k_t * 60f64.to_radians();
    let s = scenario("door_handle.toml");
    let v = variant_of(&s, "x_c=0.2");
    let sampled = sample_candidates(&s, v).unwrap().expect("door_handle.toml has a [plan] table");
    assert!(sampled.candidates.len() > 100);
    let planner = Planner::new(&s, v, MetricSettings::default());
    let outcomes = evaluate_all(&planner, &sampled.candidates);
    let mut ranking = grasp_plan::Ranking::new(5, 1);
    let mut by_x: Vec<(f64, f64)> = Vec::new();
    for o in &outcomes {
        ranking.add(o);
        let c1 = &o.fingers[0];
        let c2 = &o.fingers[1];
        // c1 on the top face, c2 opposite it on the bottom face
        assert!((c1.contact_m.y - h / 2.0).abs() < 1e-9 && (c2.contact_m.y + h / 2.0).abs() < 1e-9, "{}", o.id);
        assert!((c1.contact_m.x - c2.contact_m.x).abs() < 1e-9 && (c1.contact_m.z - c2.contact_m.z).abs() < 1e-9);
        let eta = o.tasks[0].eta.unwrap();
        assert!(
            (eta - closed(c1.contact_m.x)).abs() < 1e-6,
            "{} at x = {}: {eta} vs {}",
            o.id,
            c1.contact_m.x,
            closed(c1.contact_m.x)
        );
        assert_eq!(o.tasks[0].argmin, Some(60), "the spring is strongest at 60 degrees");
        by_x.push((c1.contact_m.x, eta));
    }
    let positive = by_x.iter().filter(|(x, _)| closed(*x) > 0.0).count();
    assert_eq!(ranking.positive[0], positive, "candidates with eta* > 0 over the turn");
    assert!(positive > 0 && positive < by_x.len());
    let best = &ranking.best[0][0];
    assert!(
        (best.fingers[0].contact_m.x - l).abs() < 1e-12,
        "the best pinch is at the tip: {:?}",
        best.fingers[0].contact_m
    );
    // eta* grows with x_c (beyond mu H / 2, where the closed form's kink is)
    by_x.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    for w in by_x.windows(2) {
        if w[0].0 >= mu * h / 2.0 && w[1].0 > w[0].0 + 1e-9 {
            assert!(w[1].1 > w[0].1, "{:?}", w);
        }
    }
}

#[test]
fn box_pickup_pinches_follow_the_closed_form() {
    // two soft fingers on the +-y faces at x = d from the centre of mass, lifted along +z:
    // eta = 2 mu fn_max / sqrt(1 + (d / e_n)^2) - m g
    let s = scenario("box_pickup.toml");
    let m = &s.variants[0];
    let (mu, fn_max, e_n, mass) = (0.8, 10.0, 0.02, 0.4);
    let closed = |d: f64| 2.0 * mu * fn_max / (1.0 + (d / e_n).powi(2)).sqrt() - mass * 9.81;
    let sampled = sample_candidates(&s, 0).unwrap().unwrap();
    let planner = Planner::new(&s, 0, MetricSettings::default());
    let outcomes = evaluate_all(&planner, &sampled.candidates);
    assert_eq!(outcomes.len(), sampled.candidates.len());
    let com = m.object.center_of_mass_m;
    for o in &outcomes {
        let d = o.fingers[0].contact_m.x - com.x;
        let eta = o.tasks[0].eta.unwrap();
        assert!((eta - closed(d.abs())).abs() < 1e-6, "{}: d = {d}: {eta} vs {}", o.id, closed(d.abs()));
    }
}

#[test]
fn a_fingertip_off_the_surface_is_reported_not_solved() {
    let s = scenario("door_handle.toml");
    let planner = Planner::new(&s, 0, MetricSettings::default());
    let file = r#"[{"id": "above", "fingers": {"c1": {"at": [0.1, 0.03, 0.0], "approach": [0, -1, 0]}}},
                  {"id": "inside", "fingers": {"c1": {"at": [0.1, 0.0, 0.0], "approach": [0, -1, 0]}}},
                  {"id": "fine", "fingers": {"c1": {"at": [0.1, 0.02, 0.0]}}}]"#;
    let cands = parse_candidates(file, Path::new("c.json"), planner.model()).unwrap();
    let outcomes = evaluate_all(&planner, &cands);
    assert_eq!(outcomes[0].tasks[0].status, CandidateStatus::OffSurface);
    assert_eq!(outcomes[0].tasks[0].eta, None);
    assert!(outcomes[0].message.as_deref().unwrap().contains("off the surface"), "{:?}", outcomes[0].message);
    assert_eq!(outcomes[1].tasks[0].status, CandidateStatus::OffSurface);
    assert_eq!(outcomes[2].tasks[0].status, CandidateStatus::OPTIMAL);
}

#[test]
fn a_bad_candidates_file_names_the_candidate_and_the_field() {
    let s = scenario("door_handle.toml");
    let planner = Planner::new(&s, 0, MetricSettings::default());
    let cases = [
        (r#"{"id": "x"}"#, "", "a list of candidates"),
        (r#"[{"id": "a", "fingers": {"c9": {"at": [0, 0, 0]}}}]"#, "[0].fingers.c9", "no finger \"c9\""),
        (
            r#"[{"id": "a", "fingers": {}}, {"id": "b", "fingers": {"c1": {"at": [0, 1]}}}]"#,
            "[1].fingers.c1.at",
            "exactly 3",
        ),
        (r#"[{"id": "a", "fingers": {}}, {"id": "a", "fingers": {}}]"#, "[1].id", "earlier candidate"),
        (
            r#"[{"id": "a", "fingers": {"c1": {"at": [0, 0, 0], "approach": [0, 0, 0]}}}]"#,
            "[0].fingers.c1.approach",
            "nonzero",
        ),
        (
            r#"[{"id": "a", "fingers": {"c1": {"at": [0, 0, 0], "normal": [0, 0, 1]}}}]"#,
            "[0].fingers.c1.normal",
            "unknown field",
        ),
        (r#"[{"fingers": {}}]"#, "[0]", "needs an `id`"),
    ];
    for (text, field, says) in cases {
        let e = parse_candidates(text, Path::new("cands.json"), planner.model()).unwrap_err();
        let PlanError::File(located) = &e else { panic!("{e}") };
        assert_eq!(located.field, field, "{text}: {e}");
        let shown = e.to_string();
        assert!(shown.contains("cands.json") && shown.contains(says), "{text}: {shown}");
        assert!(e.is_bad_input());
    }
    let e =
        parse_candidates("[{\"id\": \"a\",\n \"fingers\": 3}]", Path::new("cands.json"), planner.model()).unwrap_err();
    assert!(e.to_string().contains(":2:"), "located at line 2: {e}");
}

/// A 5 cm ball turned 10 degrees by finger c1 (the sampler's and the
/// `[plan]` reader's tests add to it).
const BALL: &str = r#"
[object]
mass = 1.0
shape = { type = "sphere", radius = 0.05 }
[[finger]]
name = "c1"
at = [0.05, 0.0, 0.0]
model = "pcwf"
mu = 0.5
[[motion]]
axis = [0.0, 0.0, 1.0]
angle_deg = 10.0
steps = 1
[[task]]
name = "turn"
"#;

#[test]
fn sampling_is_reproducible_from_its_seed() {
    let s = scenario("box_pickup.toml");
    let a = sample_candidates(&s, 0).unwrap().unwrap();
    let b = sample_candidates(&s, 0).unwrap().unwrap();
    assert_eq!(a.candidates, b.candidates);
    // a count on the whole surface of a sphere: points on it, normals through its centre
    let load = |seed: u64| {
        let text = format!("{BALL}[plan]\nseed = {seed}\n[plan.finger.c1]\ncount = 200\n");
        Scenario::parse(&text, Path::new("ball.toml")).unwrap()
    };
    let (s1, s2) = (load(3), load(4));
    let c1 = sample_candidates(&s1, 0).unwrap().unwrap().candidates;
    let c2 = sample_candidates(&s2, 0).unwrap().unwrap().candidates;
    assert_eq!(c1.len(), 200);
    assert_ne!(c1, c2, "another seed, other points");
    for c in &c1 {
        let p = &c.fingers[0];
        assert!((p.at_m.norm() - 0.05).abs() < 1e-9, "on the sphere: {:?}", p.at_m);
        let inward = p.approach.unwrap();
        assert!((inward.into_inner() + p.at_m / 0.05).norm() < 1e-4, "inward normal {inward:?} at {:?}", p.at_m);
    }
    // the mean of uniform points on a sphere is near its centre
    let mean: nalgebra::Vector3<f64> = c1.iter().map(|c| c.fingers[0].at_m).sum::<nalgebra::Vector3<f64>>() / 200.0;
    assert!(mean.norm() < 0.01, "{mean:?}");
}

#[test]
fn a_bad_plan_table_is_a_located_error() {
    let base = format!("{BALL}[[finger]]\nname = \"c2\"\nat = [-0.05, 0.0, 0.0]\nmodel = \"pcwf\"\nmu = 0.5\n");
    let cases = [
        ("[plan.finger.c3]\ncount = 3\n", "plan.finger.c3", "no finger"),
        ("[plan.finger.c1]\nface = \"+y\"\ncount = 3\n", "plan.finger.c1.face", "not a box"),
        ("[plan.finger.c1]\n", "plan.finger.c1", "needs `count`"),
        ("[plan.finger.c1]\ncount = 3\nspacing_m = 0.01\n", "plan.finger.c1.spacing_m", "not both"),
        ("[plan]\npair = [\"c1\", \"c1\"]\n[plan.finger.c1]\ncount = 3\n", "plan.pair", "two different"),
        (
            "[plan]\npair = [\"c1\", \"c2\"]\n[plan.finger.c1]\ncount = 3\n[plan.finger.c2]\ncount = 3\n",
            "plan.finger.c2",
            "second finger",
        ),
        ("[plan.finger.c1]\npart = 1\ncount = 3\n", "plan.finger.c1.part", "not a compound"),
    ];
    for (plan, field, says) in cases {
        let e = Scenario::parse(&format!("{base}{plan}"), Path::new("s.toml")).unwrap_err();
        let shown = e.to_string();
        assert!(shown.contains(field) && shown.contains(says), "{plan}: {shown}");
    }
}

/// `--refine`: from three pinches short of the tip (x = 0.05, 0.10, 0.15 m),
/// the gradient ascent (the default) and the compass search both move the
/// finger that matters (c1) to the tip x = L and every one reaches
/// docs/paper-tasks.md's largest `eta*`, `20 N (L + mu H / 2) - k_t 60 deg` =
/// 3.451681 N·m (+1, +2, +3 N·m over the samples); the gradient in far fewer
/// whole-motion evaluations; the refined placement is what `harness run`
/// gives for it; the search is the same on one thread and on several.
#[test]
fn refining_the_door_handle_s_pinches_reaches_the_tip_and_its_closed_form() {
    let (mu, h, l, k_t) = (0.2, 0.04, 0.20, 0.6);
    let closed_max = 20.0 * (l + mu * h / 2.0) - k_t * 60f64.to_radians();
    let s = scenario("door_handle.toml");
    let v = variant_of(&s, "x_c=0.2");
    let planner = Planner::new(&s, v, MetricSettings::default());
    let file = r#"[
      {"id": "x05", "fingers": {"c1": {"at": [0.05, 0.02, 0.0]}, "c2": {"at": [0.05, -0.02, 0.0]}}},
      {"id": "x10", "fingers": {"c1": {"at": [0.10, 0.02, 0.0]}, "c2": {"at": [0.10, -0.02, 0.0]}}},
      {"id": "x15", "fingers": {"c1": {"at": [0.15, 0.02, 0.005]}, "c2": {"at": [0.15, -0.02, -0.005]}}}]"#;
    let cands = parse_candidates(file, Path::new("c.json"), planner.model()).unwrap();
    let outcomes = evaluate_all(&planner, &cands);
    let mut ranking = grasp_plan::Ranking::new(3, 1);
    for o in &outcomes {
        ranking.add(o);
    }
    let mut spent = Vec::new();
    for method in [grasp_plan::RefineMethod::Gradient, grasp_plan::RefineMethod::Compass] {
        let settings = grasp_plan::RefineSettings { method, ..Default::default() };
        let refined = planner.refine_all(&ranking.best, &settings).unwrap();
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| planner.refine_all(&ranking.best, &settings).unwrap());
        assert_eq!(refined[0].len(), 3);
        for (r, single) in refined[0].iter().zip(&one_thread[0]) {
            assert_eq!(
                (r.eta, r.evaluations, r.moves),
                (single.eta, single.evaluations, single.moves),
                "{}",
                r.from.id
            );
            assert!((r.eta - closed_max).abs() < 1e-6, "{}: {} vs {closed_max}", r.from.id, r.eta);
            assert!((r.fingers[0].contact_m.x - l).abs() < 1e-12, "{}: c1 at {:?}", r.from.id, r.fingers[0].contact_m);
            let x0: f64 = r.from.fingers[0].contact_m.x;
            assert!((r.gain() - 20.0 * (l - x0)).abs() < 1e-6, "{}: gain {}", r.from.id, r.gain());
            assert!(r.evaluations <= settings.max_evaluations && r.final_step_m < settings.min_step_m);
            assert_eq!(r.stopped, "step below min_step_m", "{method:?} {}", r.from.id);
            // the refined placement, written as a scenario and run
            let again = planner
                .evaluate(
                    0,
                    &grasp_plan::Candidate {
                        id: "again".into(),
                        fingers: r
                            .fingers
                            .iter()
                            .filter(|f| f.moved)
                            .map(|f| grasp_plan::FingerPlacement {
                                finger: f.finger,
                                at_m: f.at_m,
                                approach: Some(f.approach),
                            })
                            .collect(),
                    },
                    &mut planner.solver().unwrap(),
                )
                .unwrap();
            assert_plan_equals_run(&s, v, &[again], "refined");
        }
        spent.push(refined[0].iter().map(|r| r.evaluations).sum::<usize>());
    }
    assert!(spent[0] * 2 < spent[1], "gradient ascent {} evaluations, compass {}", spent[0], spent[1]);
}

/// Issue 31: `count` with `within` drew `count` points over the whole surface
/// and then kept those in the box (200 asked, a dozen kept); it means that
/// many points of the region, on a face and on a whole surface alike.
#[test]
fn count_with_within_gives_that_many_points_of_the_region() {
    let text = std::fs::read_to_string(scenarios().join("door_handle.toml")).unwrap();
    let plan = text.find("[plan]").unwrap();
    for (region, k) in [("face = \"+y\"\n", 0), ("", 1)] {
        let table = format!(
            "[plan]\nseed = 3\n\n[plan.finger.c1]\n{region}within = {{ min = [0.0, 0.0, -1.0], max = [0.01, 1.0, 1.0] }}\ncount = 200\n"
        );
        let s = Scenario::parse(&format!("{}{table}", &text[..plan]), &scenarios().join("count.toml")).unwrap();
        let sampled = sample_candidates(&s, 0).unwrap().unwrap();
        assert_eq!(sampled.candidates.len(), 200, "case {k}");
        let x_max =
            sampled.candidates.iter().filter_map(|c| c.fingers.first()).map(|f| f.at_m.x).fold(f64::MIN, f64::max);
        assert!(x_max <= 0.01 + 1e-12, "case {k}: every point in the box ({x_max})");
    }
    // a box that catches a point now and then but far too few: an error naming count
    let table = "[plan]\nseed = 3\n\n[plan.finger.c1]\nwithin = { min = [0.1, -1.0, -1.0], max = [0.1001, 1.0, 1.0] }\ncount = 50\n";
    let s = Scenario::parse(&format!("{}{table}", &text[..plan]), &scenarios().join("count.toml")).unwrap();
    match sample_candidates(&s, 0) {
        Err(e) => assert!(e.to_string().contains("plan.finger.c1.count"), "{e}"),
        Ok(_) => panic!("a sliver of the surface sampled 50 times"),
    }
}
