//! The ranking kept while a plan streams: the best `K` candidates per task
//! (by `eta*`, ties by candidate order) and a counter per status, never the
//! whole table.

use std::collections::BTreeMap;

use crate::planner::{CandidateOutcome, CandidateStatus, PlacedFinger};

/// One ranked candidate of one task.
#[derive(Clone, Debug)]
pub struct Ranked {
    /// Its position in the candidate list.
    pub index: usize,
    /// Its id.
    pub id: String,
    /// `eta*`.
    pub eta: f64,
    /// The pose of the minimum and its motion coordinate.
    pub argmin: Option<usize>,
    /// Its motion coordinate.
    pub argmin_s: Option<f64>,
    /// Where its fingers are.
    pub fingers: Vec<PlacedFinger>,
}

/// The best `k` candidates of each task and the count of each status.
#[derive(Clone, Debug)]
pub struct Ranking {
    k: usize,
    /// Per task (scenario order): the best, best first.
    pub best: Vec<Vec<Ranked>>,
    /// Per task: how many candidates had each status.
    pub counts: Vec<BTreeMap<&'static str, usize>>,
    /// Per task: how many candidates keep `eta* > 0` over the whole motion.
    pub positive: Vec<usize>,
    /// Candidates seen.
    pub candidates: usize,
}

impl Ranking {
    /// Empty, keeping `k` per task of `tasks` tasks.
    #[must_use]
    pub fn new(k: usize, tasks: usize) -> Self {
        let zero: BTreeMap<&'static str, usize> = CandidateStatus::ALL.iter().map(|s| (s.name(), 0)).collect();
        Ranking { k, best: vec![Vec::new(); tasks], counts: vec![zero; tasks], positive: vec![0; tasks], candidates: 0 }
    }

    /// Counts a candidate and keeps it where it is among the best.
    pub fn add(&mut self, o: &CandidateOutcome) {
        self.candidates += 1;
        for (t, task) in o.tasks.iter().enumerate() {
            *self.counts[t].entry(task.status.name()).or_default() += 1;
            let Some(eta) = task.eta else { continue };
            if eta > 0.0 {
                self.positive[t] += 1;
            }
            let best = &mut self.best[t];
            // descending eta; an equal eta goes after the earlier candidates
            let at = best.partition_point(|r| r.eta >= eta);
            if at >= self.k {
                continue;
            }
            best.insert(
                at,
                Ranked {
                    index: o.index,
                    id: o.id.clone(),
                    eta,
                    argmin: task.argmin,
                    argmin_s: task.argmin_s,
                    fingers: o.fingers.clone(),
                },
            );
            best.truncate(self.k);
        }
    }
}
