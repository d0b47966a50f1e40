//! Sweeps of any size: cases evaluated in parallel and handed over in order,
//! one chunk at a time, so that memory stays bounded whatever the number of
//! cases ([`evaluate_in_order`]); and the deterministic slices of
//! `--shard I/N` ([`shard_range`]). The files a sweep writes are
//! grasp-output's.

use std::ops::Range;

use grasp_scene::{CaseResult, Scenario};
use rayon::prelude::*;

use crate::case::{evaluate_one, EvaluateOptions};
use crate::error::PipelineError;
use crate::simulate::CaseSimulation;

/// Poses evaluated before a chunk is handed to the sink (memory per chunk is
/// what the caller keeps of this many poses).
pub const CHUNK_POSES: usize = 16_384;

/// Cases in a chunk at most (a chunk holds at least one case).
pub const CHUNK_CASES: usize = 512;

/// The number of poses of every case of `variant` (the motion's steps plus the start).
#[must_use]
pub fn pose_count(scenario: &Scenario, variant: usize) -> usize {
    1 + scenario.variants[variant].segments.iter().map(|s| s.steps).sum::<usize>()
}

/// Shard `index` of `count` (0-based) of `total` items: the contiguous range
/// `[index * total / count, (index + 1) * total / count)`. The shards of one
/// `count` tile `0..total` in order, sizes differing by at most one.
///
/// ```
/// use grasp_pipeline::shard_range;
/// assert_eq!(shard_range(10, 0, 3), 0..3);
/// assert_eq!(shard_range(10, 1, 3), 3..6);
/// assert_eq!(shard_range(10, 2, 3), 6..10);
/// assert_eq!(shard_range(2, 0, 3), 0..0); // more shards than cases: some are empty
/// ```
#[must_use]
pub fn shard_range(total: usize, index: usize, count: usize) -> Range<usize> {
    assert!(count > 0 && index < count, "shard {index}/{count}");
    let at = |i: usize| (i as u128 * total as u128 / count as u128) as usize;
    at(index)..at(index + 1)
}

/// Evaluates the cases `items` (a scenario and the index of one of its
/// cases each) on rayon's pool and hands them to `sink` in the order of
/// `items`. Each case is evaluated (metric, then the simulation check when
/// `options` and the scenario ask for it) and passed to `work` on the thread
/// that evaluated it; `work` keeps what the caller needs (formatted rows, a
/// summary) and the case's results are dropped. `sink` receives `work`'s
/// outputs one chunk at a time (at most [`CHUNK_POSES`] poses or
/// [`CHUNK_CASES`] cases) while the next chunk is evaluated, so a sweep
/// holds at most two chunks in memory. The outputs are identical whatever
/// the number of threads: each case has a solver of its own.
pub fn evaluate_in_order<'a, T, E>(
    items: &[(&'a Scenario, usize)],
    options: &EvaluateOptions,
    work: impl Fn(&'a Scenario, usize, CaseResult, CaseSimulation) -> Result<T, E> + Sync,
    mut sink: impl FnMut(T) -> Result<(), E> + Send,
) -> Result<(), E>
where
    T: Send,
    E: From<PipelineError> + Send,
{
    let evaluate = |&(scenario, case): &(&'a Scenario, usize)| -> Result<T, E> {
        let (result, simulation) = evaluate_one(scenario, case, options)?;
        work(scenario, case, result, simulation)
    };
    let mut pending: Vec<T> = Vec::new();
    let mut start = 0;
    while start < items.len() || !pending.is_empty() {
        let mut end = start;
        let mut poses = 0;
        while end < items.len() && (end == start || (poses < CHUNK_POSES && end - start < CHUNK_CASES)) {
            let (scenario, case) = items[end];
            poses += pose_count(scenario, scenario.cases[case].variant);
            end += 1;
        }
        let chunk = &items[start..end];
        let (computed, sunk) = rayon::join(
            || chunk.par_iter().map(evaluate).collect::<Result<Vec<T>, E>>(),
            || pending.drain(..).try_for_each(&mut sink),
        );
        sunk?;
        pending = computed?;
        start = end;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_cases_in_order() {
        for total in [0, 1, 2, 5, 10, 97] {
            for count in 1..=7 {
                let ranges: Vec<Range<usize>> = (0..count).map(|i| shard_range(total, i, count)).collect();
                assert_eq!(ranges[0].start, 0);
                assert_eq!(ranges[count - 1].end, total);
                for w in ranges.windows(2) {
                    assert_eq!(w[0].end, w[1].start);
                }
                let sizes: Vec<usize> = ranges.iter().map(ExactSizeIterator::len).collect();
                assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
            }
        }
    }
}
