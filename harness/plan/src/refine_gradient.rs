//! `harness plan --refine` by projected gradient ascent (docs/plan.md): from a
//! ranked placement, `d eta / d position` of every moved finger at the pose
//! of the minimum (the metric's gradients, `grasp_metric::gradient`) is
//! projected onto each contact's tangent plane; all moved fingers step along
//! that direction by `h` (a step of length `h` in the fingers' joint space),
//! each point projected back onto the object's surface with parry and its
//! approach kept inward, and kept in its `[plan]` region where the plan was
//! sampled from one (`Planner::moved_in_region`). A step whose whole-motion `eta*` is
//! higher is kept (and the next is twice as long, up to the first step);
//! one that is not halves `h`. It stops when `h` falls below
//! [`RefineSettings::min_step_m`], when the projected gradient vanishes
//! (below [`STATIONARY_PER_M`]), at the evaluation budget, or where the pose
//! of the minimum has no gradient (a degenerate optimum), and says which;
//! where the start itself has none, the compass search refines it instead.
//! `eta*` is a minimum over poses, so the gradient is the argmin pose's; the
//! whole-motion evaluation of every step keeps the result what `harness run`
//! gives for that placement.

use grasp_metric::MetricSolver;
use nalgebra::Vector3;

use crate::candidate::{Candidate, FingerPlacement};
use crate::error::PlanError;
use crate::planner::Planner;
use crate::rank::Ranked;
use crate::refine::{project_onto_surface, RefineSettings, Refined};

/// A projected gradient below this (`eta` units per m, over all moved
/// fingers) is stationary: the placement is a local optimum of `eta*`.
pub const STATIONARY_PER_M: f64 = 1e-9;

impl Planner<'_> {
    /// The moved fingers' `d eta / d position` at pose `k` of `task` for the
    /// placement `fingers`, projected onto each contact's tangent plane (`{b}`,
    /// per m), or why there is none.
    fn projected_gradient(
        &self,
        fingers: &[FingerPlacement],
        task: usize,
        k: usize,
        solver: &mut MetricSolver,
    ) -> Result<Result<Vec<Vector3<f64>>, String>, PlanError> {
        let candidate = Candidate { id: "gradient".into(), fingers: fingers.to_vec() };
        let Ok((model, _)) = self.place(&candidate) else {
            return Ok(Err("the placement is not on the object".into()));
        };
        let (Some(case), Some(pose)) = (self.case(task), self.pose(k)) else {
            return Ok(Err(format!("no pose {k} of task {task}")));
        };
        let problem = match grasp_scene::compile_pose(&model, &model.tasks[case.task], pose) {
            Ok(p) => p,
            Err(e) => return Ok(Err(format!("pose {k} does not compile: {}: {}", e.field, e.message))),
        };
        let (_, gradients) = solver.solve_with_gradients(&problem)?;
        let g = match gradients {
            Ok(g) => g,
            Err(why) => return Ok(Err(format!("no gradient at pose {k} ({why})"))),
        };
        let mut out = Vec::with_capacity(fingers.len());
        for f in fingers {
            let Some(d) = g.fingers.get(f.finger).and_then(|c| c.position) else {
                let why = if g.degenerate.is_degenerate() { g.degenerate.reasons.join("; ") } else { String::new() };
                return Ok(Err(format!("no gradient at pose {k} (a degenerate optimum: {why})")));
            };
            let d = Vector3::from(d);
            let n = f.approach.map_or(Vector3::zeros(), |a| a.into_inner());
            out.push(d - n * n.dot(&d));
        }
        Ok(Ok(out))
    }

    /// Refines `start` by projected gradient ascent (the module doc).
    pub(crate) fn refine_gradient(
        &self,
        start: &Ranked,
        task: usize,
        settings: &RefineSettings,
        solver: &mut MetricSolver,
    ) -> Result<Refined, PlanError> {
        let object = &self.model().object;
        let (mut current, mut refined) = Self::refine_start(start, task, settings);
        let mut h = settings.initial_step_m;
        let mut direction: Option<Vec<Vector3<f64>>> = None;
        while h >= settings.min_step_m {
            if refined.evaluations >= settings.max_evaluations {
                refined.stopped = "budget".into();
                break;
            }
            // the gradient at the current placement's pose of the minimum
            let d = match direction.take() {
                Some(d) => d,
                None => {
                    let Some(k) = refined.argmin else {
                        refined.stopped = "no pose of the minimum".into();
                        break;
                    };
                    match self.projected_gradient(&current, task, k, solver)? {
                        Ok(g) => g,
                        Err(why) if refined.moves == 0 => {
                            // nothing to ascend from: the compass search, which needs no derivative
                            let mut compass = self.refine_compass(start, task, settings, solver)?;
                            compass.evaluations += refined.evaluations;
                            compass.stopped = format!("{why}: compass search instead, {}", compass.stopped);
                            return Ok(compass);
                        }
                        Err(why) => {
                            refined.stopped = why;
                            break;
                        }
                    }
                }
            };
            let norm = d.iter().map(Vector3::norm_squared).sum::<f64>().sqrt();
            if norm < STATIONARY_PER_M {
                refined.stopped = "stationary".into();
                break;
            }
            let trial: Vec<FingerPlacement> = current
                .iter()
                .zip(&d)
                .map(|(f, g)| {
                    self.moved_in_region(f, project_onto_surface(object, &(f.at_m + g * (h / norm))), settings)
                })
                .collect();
            let moved = trial.iter().zip(&current).any(|(a, b)| (a.at_m - b.at_m).norm() >= 1e-3 * h);
            if !moved {
                // the surface (or the finger's [plan] region) ends there
                h *= 0.5;
                direction = Some(d);
                continue;
            }
            if self.try_move(start, &trial, &mut refined, solver)? {
                current = trial;
                h = (2.0 * h).min(settings.initial_step_m);
            } else {
                h *= 0.5;
                direction = Some(d);
            }
        }
        refined.final_step_m = h;
        Ok(refined)
    }
}
