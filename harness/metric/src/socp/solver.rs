//! The solver dispatch: [`MetricSolver`] assembles a task, tries the dense
//! interior-point method, hands what it declines to clarabel (on a cached
//! solver when the structure repeats), and classifies clarabel's status into
//! an [`Outcome`] (phase one and a longer retry for its inconclusive
//! statuses).

use std::time::Instant;

use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::ipm::{self, DenseOutcome};
use crate::modes::ModeReport;
use crate::problem::GraspProblem;
use crate::settings::MetricSettings;
use crate::solution::{NoOptimum, Solution, SolverUsed};
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus};

use super::assembly::{assemble, dense_problem, objective, zero_p, Assembled, Unbounded};
use super::duals::{Duals, Optimum};
use super::layout::Layout;
use super::phase_one::phase_one;
use super::recovery::{empty, recover};
use super::span::FreeSpan;
use super::{Outcome, TaskSpec};

/// Solves the metric SOCP. Between calls it keeps clarabel's solver of the
/// last problem and the free components' span: when the next problem has
/// the same structure (contacts, models, bounded components, projected row
/// count), only the values of `A`, `b` and the objective are updated.
pub struct MetricSolver {
    settings: MetricSettings,
    span: Option<FreeSpan>,
    cached: Option<(Layout, DefaultSolver<f64>)>,
    reuse: bool,
    /// Whether callers that solve many problems (the motion's pose loop)
    /// should ask for gradients too ([`MetricSolver::set_gradients`]).
    gradients: bool,
}

impl MetricSolver {
    /// A solver that reuses structure between calls.
    pub fn new(settings: MetricSettings) -> Result<Self, MetricError> {
        settings.validate()?;
        Ok(Self { settings, span: None, cached: None, reuse: true, gradients: false })
    }

    /// A solver that builds every problem from scratch (for comparisons).
    pub fn without_reuse(settings: MetricSettings) -> Result<Self, MetricError> {
        Ok(Self { reuse: false, ..Self::new(settings)? })
    }

    /// Asks callers that solve through this solver for many problems (the
    /// motion's pose loop, `grasp_scene::evaluate_case`) to use
    /// [`MetricSolver::solve_with_gradients`]; [`MetricSolver::solve`]
    /// itself is unchanged.
    pub fn set_gradients(&mut self, on: bool) {
        self.gradients = on;
    }

    /// Whether gradients are asked for ([`MetricSolver::set_gradients`]).
    #[must_use]
    pub fn gradients(&self) -> bool {
        self.gradients
    }

    /// The settings in use.
    #[must_use]
    pub fn settings(&self) -> &MetricSettings {
        &self.settings
    }

    /// Solves one problem. `Err` only for an invalid problem; every solver
    /// outcome is a [`crate::MetricStatus`]. A problem with a `blocked` environment
    /// contact is [`crate::MetricStatus::Blocked`] (naming them) without a solver.
    /// The solution reports every environment contact's mode.
    pub fn solve(&mut self, problem: &GraspProblem) -> Result<Solution, MetricError> {
        Ok(self.solve_keeping(problem)?.0)
    }

    /// [`MetricSolver::solve`], and at an optimum the point, its dual and
    /// the instance it solves (what the gradients of `eta` read).
    pub(crate) fn solve_keeping(&mut self, problem: &GraspProblem) -> Result<(Solution, Option<Optimum>), MetricError> {
        problem.validate()?;
        let start = Instant::now();
        let blocked = blocked_contacts(problem);
        let mut kept = None;
        let mut solution = if blocked.is_empty() {
            let (outcome, iterations, solver) = self.run_task(problem, &TaskSpec::metric(problem))?;
            let mut solution = match outcome {
                Outcome::Optimal(x, asm, duals) => {
                    let solution = recover(problem, &asm, &x, iterations, start);
                    kept = Some(Optimum { x, asm, duals });
                    solution
                }
                Outcome::Infeasible => empty(NoOptimum::Infeasible, iterations, start),
                Outcome::Unbounded(supports) => empty(NoOptimum::Unbounded { supports }, iterations, start),
                Outcome::Failure(solver_status) => empty(NoOptimum::SolverFailure { solver_status }, iterations, start),
            };
            solution.solver = solver;
            solution
        } else {
            empty(NoOptimum::Blocked { contacts: blocked }, 0, start)
        };
        solution.modes = ModeReport::of_problem(problem);
        Ok((solution, kept))
    }

    /// Assembles and solves one task, classifying the outcome (the dense
    /// method's certified optimum, else clarabel's status, with phase one
    /// and a longer retry behind an inconclusive one): the outcome, the
    /// iterations of every solver that ran and the solver that decided it.
    /// The problem must be valid.
    pub(crate) fn run_task(
        &mut self,
        problem: &GraspProblem,
        task: &TaskSpec,
    ) -> Result<(Outcome, u32, SolverUsed), MetricError> {
        debug_assert!(blocked_contacts(problem).is_empty(), "a blocked problem has no SOCP");
        let assembled = match assemble(problem, &self.settings, task, &mut self.span) {
            Ok(a) => a,
            Err(Unbounded { supports }) => return Ok((Outcome::Unbounded(supports), 0, SolverUsed::None)),
        };
        self.span.clone_from(&assembled.span);
        let mut declined_after = 0;
        if self.settings.dense_ipm {
            let program = dense_problem(&assembled);
            match ipm::solve(&program, self.settings.tolerance, DENSE_MAX_ITER) {
                DenseOutcome::Certified(c) => {
                    let duals = Some(Box::new(Duals { y: c.y, z: c.z, s: c.s, program: Some(program) }));
                    return Ok((Outcome::Optimal(c.x, Box::new(assembled), duals), c.iterations, SolverUsed::DenseIpm));
                }
                // Whatever the reason, clarabel decides; the iterations spent count.
                DenseOutcome::Declined { iterations, .. } => declined_after = iterations,
            }
        }
        let (status, x, duals, mut iterations) = self.run_main(&assembled)?;
        iterations += declined_after;
        let outcome = match status {
            SolverStatus::Solved => Outcome::Optimal(x, Box::new(assembled), Some(Box::new(duals))),
            SolverStatus::PrimalInfeasible => Outcome::Infeasible,
            SolverStatus::DualInfeasible => Outcome::Unbounded(ray_supports(problem, &assembled.layout, &x)),
            other => {
                // Never pass a slow-progress or reduced-accuracy status through:
                // decide feasibility first.
                let (feasible, it) = phase_one(&assembled, &self.settings)?;
                iterations += it;
                if !feasible {
                    return Ok((Outcome::Infeasible, iterations, SolverUsed::Clarabel));
                }
                let retry = self.settings.clarabel(self.settings.max_iter.max(100) * 4);
                let mut solver = DefaultSolver::new(
                    &zero_p(&assembled),
                    &objective(&assembled),
                    assembled.a(),
                    &assembled.b,
                    &assembled.layout.cones(),
                    retry,
                )?;
                solver.solve();
                iterations += solver.solution.iterations;
                match solver.solution.status {
                    // reduced accuracy: no dual point for the gradients
                    SolverStatus::Solved | SolverStatus::AlmostSolved => {
                        let duals = (solver.solution.status == SolverStatus::Solved)
                            .then(|| Box::new(Duals::of_clarabel(&solver.solution, assembled.layout.n_eq)));
                        Outcome::Optimal(solver.solution.x.clone(), Box::new(assembled), duals)
                    }
                    SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                        Outcome::Unbounded(ray_supports(problem, &assembled.layout, &solver.solution.x))
                    }
                    _ => Outcome::Failure(format!("{other:?}")),
                }
            }
        };
        Ok((outcome, iterations, SolverUsed::Clarabel))
    }

    /// The main clarabel solve, on the cached solver when the layout is unchanged.
    fn run_main(&mut self, asm: &Assembled) -> Result<(SolverStatus, Vec<f64>, Duals, u32), MetricError> {
        let reusable = self.reuse && matches!(&self.cached, Some((layout, _)) if *layout == asm.layout);
        if reusable {
            let (_, solver) = self.cached.as_mut().expect("cached solver");
            solver.update_A(asm.a()).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.update_b(&asm.b).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.update_q(&objective(asm)).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.solve();
            let s = &solver.solution;
            return Ok((s.status, s.x.clone(), Duals::of_clarabel(s, asm.layout.n_eq), s.iterations));
        }
        let mut solver = DefaultSolver::new(
            &zero_p(asm),
            &objective(asm),
            asm.a(),
            &asm.b,
            &asm.layout.cones(),
            self.settings.clarabel(self.settings.max_iter),
        )?;
        solver.solve();
        let s = &solver.solution;
        let out = (s.status, s.x.clone(), Duals::of_clarabel(s, asm.layout.n_eq), s.iterations);
        if self.reuse {
            self.cached = Some((asm.layout.clone(), solver));
        }
        Ok(out)
    }
}

/// Iterations the dense method gets before the problem goes to clarabel.
const DENSE_MAX_ITER: u32 = 40;

/// Solves one problem from scratch with the given settings.
pub fn solve(problem: &GraspProblem, settings: &MetricSettings) -> Result<Solution, MetricError> {
    MetricSolver::without_reuse(settings.clone())?.solve(problem)
}

/// The environment contacts whose mode is blocked, in order.
pub(crate) fn blocked_contacts(problem: &GraspProblem) -> Vec<String> {
    problem.environment.iter().filter(|c| c.mode == ContactMode::Blocked).map(|c| c.name.clone()).collect()
}

/// Contacts whose variables move along clarabel's certificate of unboundedness.
fn ray_supports(problem: &GraspProblem, layout: &Layout, ray: &[f64]) -> Vec<String> {
    let scale = ray.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let names: Vec<&str> = problem.contacts().map(|(_, _, c)| c.name.as_str()).collect();
    let mut out = Vec::new();
    for (ci, s) in layout.slots.iter().enumerate() {
        let moves = s.iter().any(|slot| slot.column().is_some_and(|col| ray[col].abs() > 1e-6 * scale));
        if moves {
            out.push(names[ci].to_string());
        }
    }
    out
}
