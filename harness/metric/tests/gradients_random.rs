//! Every derivative of `eta` against finite differences of the solver on
//! seeded random problems with every kind of datum (see
//! `gradient_support::problem`).

mod gradient_support;

use gradient_support::*;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngSeed, TestRunner};

#[test]
fn random_problems_agree_with_finite_differences() {
    let mut runner = TestRunner::new(Config { rng_seed: RngSeed::Fixed(0x6a7d_2029), ..Config::default() });
    let problems: Vec<_> = (0..80).map(|_| problem().new_tree(&mut runner).unwrap().current()).collect();
    for (i, p) in problems.iter().enumerate() {
        let mut s = grasp_metric::MetricSolver::new(grasp_metric::MetricSettings::default()).unwrap();
        if let (_, Ok(g)) = s.solve_with_gradients(p).unwrap() {
            if g.degenerate.is_degenerate() {
                eprintln!("{i}: {}", g.degenerate.reasons.join(" | "));
            }
        }
    }
    let tally = assert_all_agree(problems.iter().enumerate().map(|(i, p)| (format!("random {i}"), p)));
    eprintln!("{} problems: {tally:?}", problems.len());
    // about two in five random problems have an optimum (the rest are infeasible or unbounded)
    assert!(tally.optimal >= 30, "{tally:?}");
    // every kind of datum was exercised with derivatives that are not zero
    for kind in [
        "position",
        "normal",
        "tangent",
        "mu",
        "e",
        "sigma",
        "fn_max",
        "fn_min",
        "held",
        "bounds",
        "task.direction",
        "task.point",
        "task.pitch",
        "external",
        "torque_max",
        "torque_min",
        "gravity_torque",
        "jacobian",
    ] {
        assert!(tally.nonzero.get(kind).is_some_and(|n| *n >= 2), "{kind}: {tally:?}");
    }
    // derivatives that neither estimate resolves
    assert!(tally.unresolved * 100 <= tally.derivatives, "{tally:?}");
}
