//! The placement map: `map.png`, and the [`grasp_record::PlanMap`] that
//! `map.mcap` (grasp-record) and `map.rrd` (grasp-rerun) draw.

use std::path::Path;

use grasp_plan::{Candidate, CandidateOutcome, Ranking};
use grasp_scene::Scenario;
use nalgebra::Vector3;

use super::variant_label;
use crate::error::OutputError;
use crate::plot;

/// The surface points the map draws, at most.
pub const MAP_POINTS: usize = 200_000;

/// Whether this build writes the Rerun recordings the scenario asks for.
pub(super) fn log_rerun(scenario: &Scenario) -> bool {
    crate::run::RERUN && scenario.output.rerun
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// What the map keeps of the streamed candidates.
#[derive(Default)]
pub(super) struct MapPoints {
    /// `map.png`: the first moved finger's contact and the candidate's `eta*` per task.
    png: Vec<(Vector3<f64>, Vec<Option<f64>>)>,
    /// The recordings' candidates.
    recorded: Vec<grasp_record::PlanMapCandidate>,
}

impl MapPoints {
    pub(super) fn add(&mut self, o: &CandidateOutcome, c: &Candidate, logging: bool) {
        if self.png.len() < MAP_POINTS {
            if let Some(f) = o.fingers.iter().find(|f| f.moved) {
                self.png.push((f.contact_m, o.tasks.iter().map(|t| t.eta).collect()));
            }
        }
        if logging && self.recorded.len() < MAP_POINTS {
            self.recorded.push(map_candidate(o, c));
        }
    }

    /// Writes `map.png` and, when logging, `map.mcap` and `map.rrd`.
    pub(super) fn write(
        self,
        dir: &Path,
        scenario: &Scenario,
        variant: usize,
        tasks: &[String],
        ranking: &Ranking,
        logging: bool,
    ) -> Result<(), OutputError> {
        plot::write_map_png(&dir.join("map.png"), scenario, variant, tasks, &self.png, ranking)?;
        if logging {
            let map = plan_map(scenario, variant, tasks, self.recorded, ranking);
            if scenario.output.mcap {
                grasp_record::write_plan_mcap(dir, &map)?;
            }
            #[cfg(feature = "rerun")]
            if scenario.output.rerun {
                grasp_rerun::write_plan_rrd(dir, &map)?;
            }
        }
        Ok(())
    }
}

/// A candidate on the recorded map: the fingertips it moved (where the contact was found, or
/// where it asked for them when its placement failed) and its `eta*` per task.
fn map_candidate(o: &CandidateOutcome, c: &Candidate) -> grasp_record::PlanMapCandidate {
    let found: Vec<[f64; 3]> = o.fingers.iter().filter(|f| f.moved).map(|f| v3(&f.contact_m)).collect();
    let points_m = if o.fingers.is_empty() { c.fingers.iter().map(|f| v3(&f.at_m)).collect() } else { found };
    grasp_record::PlanMapCandidate { id: o.id.clone(), points_m, etas: o.tasks.iter().map(|t| t.eta).collect() }
}

/// The map `map.mcap` and `map.rrd` draw.
fn plan_map(
    scenario: &Scenario,
    variant: usize,
    tasks: &[String],
    candidates: Vec<grasp_record::PlanMapCandidate>,
    ranking: &Ranking,
) -> grasp_record::PlanMap {
    let units = plot::task_units(scenario, tasks);
    let tasks = tasks
        .iter()
        .enumerate()
        .map(|(t, name)| {
            let range = candidates.iter().filter_map(|c| c.etas.get(t).copied().flatten()).fold(None, |r, e| {
                Some(match r {
                    None => (e, e),
                    Some((lo, hi)) => (f64::min(lo, e), f64::max(hi, e)),
                })
            });
            grasp_record::PlanMapTask {
                name: name.clone(),
                unit: units[t].clone(),
                eta_range: range,
                best: ranking.best[t]
                    .iter()
                    .enumerate()
                    .map(|(k, r)| {
                        let moved: Vec<_> = r.fingers.iter().filter(|f| f.moved).collect();
                        grasp_record::PlanMapBest {
                            rank: k + 1,
                            id: r.id.clone(),
                            eta: r.eta,
                            contacts_m: moved.iter().map(|f| v3(&f.contact_m)).collect(),
                            approaches: moved.iter().map(|f| v3(&f.approach)).collect(),
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    grasp_record::PlanMap {
        scenario: scenario.name.clone(),
        variant: variant_label(scenario, variant),
        shapes: grasp_record::scene_record(&scenario.variants[variant]).object.shapes,
        tasks,
        candidates,
    }
}
