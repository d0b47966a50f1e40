//! One case through the pipeline: the metric along the motion, then, unless
//! turned off, the simulation check. What the scenario loop
//! ([`crate::evaluate_scenario`]) and the streamed sweep
//! ([`crate::evaluate_in_order`]) both call.

use grasp_metric::{MetricSettings, MetricSolver};
use grasp_scene::{evaluate_case, CaseResult, Scenario};

use crate::error::PipelineError;
use crate::simulate::{simulate_case, CaseSimulation, SimulationReport};

/// How to evaluate a scenario.
#[derive(Clone, Debug)]
pub struct EvaluateOptions {
    /// Run the simulation check after the metric (default true; a scenario
    /// with `validation.simulate = false` is never simulated).
    pub simulate: bool,
    /// The metric's settings (default [`MetricSettings::default`]).
    pub metric: MetricSettings,
    /// The derivatives of `eta` at every optimal pose and of `eta*`
    /// (`harness run --gradients`, docs/gradients.md; default false).
    pub gradients: bool,
}

impl Default for EvaluateOptions {
    fn default() -> Self {
        Self { simulate: true, metric: MetricSettings::default(), gradients: false }
    }
}

impl EvaluateOptions {
    /// The metric only, no simulation.
    #[must_use]
    pub fn metric_only() -> Self {
        Self { simulate: false, ..Self::default() }
    }
}

/// One case of a scenario: its metric results and its simulation check.
pub(crate) fn evaluate_one(
    scenario: &Scenario,
    case: usize,
    options: &EvaluateOptions,
) -> Result<(CaseResult, CaseSimulation), PipelineError> {
    let case = &scenario.cases[case];
    let mut solver = MetricSolver::new(options.metric.clone())?;
    solver.set_gradients(options.gradients);
    let result = evaluate_case(scenario, case, &mut solver)?;
    let simulation = if options.simulate && scenario.validation.simulate {
        simulate_case(scenario, case, &result)?
    } else {
        CaseSimulation {
            report: SimulationReport::not_run("simulation disabled (--no-sim or validation.simulate = false)", None),
            checks: Vec::new(),
        }
    };
    Ok((result, simulation))
}
