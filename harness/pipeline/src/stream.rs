//! Sweeps of any size: cases evaluated in parallel and handed over in order,
//! one chunk at a time, so that memory stays bounded whatever the number of
//! cases ([`evaluate_in_order`]); `results.json` written case by case
//! ([`ResultsJsonWriter`], byte for byte what [`ScenarioReport::to_json`]
//! writes); and the deterministic slices of `--shard I/N` ([`shard_range`]).

use std::io::Write;
use std::ops::Range;

use grasp_metric::MetricSolver;
use grasp_scene::{evaluate_case, CaseResult, Scenario};
use rayon::prelude::*;

use crate::error::PipelineError;
use crate::evaluate::EvaluateOptions;
use crate::report::{CaseReport, RecordingReport, ScenarioReport};
use crate::simulate::{simulate_case, CaseSimulation, SimulationReport};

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

/// One case of a scenario: its metric results and its simulation check.
pub(crate) fn evaluate_one(
    scenario: &Scenario,
    case: usize,
    options: &EvaluateOptions,
) -> Result<(CaseResult, CaseSimulation), PipelineError> {
    let case = &scenario.cases[case];
    let mut solver = MetricSolver::new(options.metric.clone())?;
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

/// `results.json` written one case at a time: the same bytes as
/// [`ScenarioReport::to_json`] of the whole report, without holding it.
/// Call [`ResultsJsonWriter::case`] (or [`ResultsJsonWriter::case_json`]) per
/// case in order, then [`ResultsJsonWriter::finish`].
pub struct ResultsJsonWriter<W: Write> {
    out: W,
    cases: usize,
}

impl<W: Write> ResultsJsonWriter<W> {
    /// Writes the head of the file: everything of `header` but its cases
    /// (which are ignored).
    pub fn new(mut out: W, header: &ScenarioReport) -> Result<Self, PipelineError> {
        let empty = ScenarioReport { cases: Vec::new(), ..header.clone() };
        let text = empty.to_json()?;
        // the pretty form of an empty report ends with `  "cases": []\n}`
        let head = text
            .strip_suffix("[]\n}")
            .or_else(|| text.strip_suffix("[]}"))
            .filter(|h| h.ends_with("\"cases\": "))
            .ok_or_else(|| json_bug("the head of results.json"))?;
        out.write_all(head.as_bytes()).map_err(io)?;
        out.write_all(b"[").map_err(io)?;
        Ok(Self { out, cases: 0 })
    }

    /// Appends one case.
    pub fn case(&mut self, case: &CaseReport) -> Result<(), PipelineError> {
        let text = case_json(case)?;
        self.case_json(&text)
    }

    /// Appends one case already serialised by [`case_json`] (on another thread, say).
    pub fn case_json(&mut self, text: &str) -> Result<(), PipelineError> {
        self.out.write_all(if self.cases == 0 { b"\n" } else { b",\n" }).map_err(io)?;
        self.out.write_all(text.as_bytes()).map_err(io)?;
        self.cases += 1;
        Ok(())
    }

    /// Closes the array and the object; returns the writer.
    pub fn finish(mut self) -> Result<W, PipelineError> {
        self.out.write_all(if self.cases == 0 { b"]\n}" } else { b"\n  ]\n}" }).map_err(io)?;
        Ok(self.out)
    }
}

/// One case as it appears inside `results.json`'s `cases` array (pretty
/// printed, indented by four spaces, no separator).
pub fn case_json(case: &CaseReport) -> Result<String, PipelineError> {
    let text = serde_json::to_string_pretty(case)
        .map_err(|source| PipelineError::Json { what: "a case of results.json", source })?;
    Ok(indent(&text))
}

/// [`case_json`] of a case already turned into a JSON value (a caller that
/// edits fields first, as `--zero-timings` does).
pub fn case_value_json(case: &serde_json::Value) -> Result<String, PipelineError> {
    let text = serde_json::to_string_pretty(case)
        .map_err(|source| PipelineError::Json { what: "a case of results.json", source })?;
    Ok(indent(&text))
}

/// Indents every line by four spaces (JSON strings hold no raw newlines).
fn indent(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str("    ");
        out.push_str(line);
    }
    out
}

fn io(source: std::io::Error) -> PipelineError {
    PipelineError::Io { path: crate::RESULTS_FILE_NAME.into(), source }
}

fn json_bug(what: &'static str) -> PipelineError {
    PipelineError::Json { what, source: <serde_json::Error as serde::de::Error>::custom("unexpected layout") }
}

/// Every timing field of a case (`solve_us`, and the simulation's
/// `wall_ms`, `wall_us`, `max_pose_wall_us`) set to 0, so that two runs
/// compare byte for byte (`harness run --zero-timings`).
pub fn zero_timings(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(m) => {
            for (k, v) in m.iter_mut() {
                if (k == "solve_us" || k.contains("wall")) && v.is_number() {
                    *v = serde_json::json!(0.0);
                } else {
                    zero_timings(v);
                }
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(zero_timings),
        _ => {}
    }
}

/// The head of a `results.json` with no cases: what [`ResultsJsonWriter::new`] takes.
#[must_use]
pub fn report_header(scenario: &Scenario, recording: RecordingReport, poses_file: Option<String>) -> ScenarioReport {
    ScenarioReport {
        scenario: scenario.name.clone(),
        file: scenario.path.display().to_string(),
        recording,
        poses_file,
        cases: Vec::new(),
    }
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

    fn scenario(name: &str) -> Scenario {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name);
        Scenario::load(&path).unwrap()
    }

    /// The streamed file is the whole report's `to_json`, byte for byte,
    /// whatever the chunking (here: the door handle and the pivot, with and
    /// without cases).
    #[test]
    fn results_json_streamed_case_by_case_equals_the_whole_report() {
        for name in ["door_handle.toml", "cuboid_pivot.toml"] {
            let s = scenario(name);
            let items: Vec<(&Scenario, usize)> = (0..s.cases.len()).map(|c| (&s, c)).collect();
            let mut streamed =
                ResultsJsonWriter::new(Vec::new(), &report_header(&s, RecordingReport::disabled(), None)).unwrap();
            let mut reports = Vec::new();
            evaluate_in_order(
                &items,
                &EvaluateOptions::metric_only(),
                |sc, c, r, sim| {
                    let screw = crate::report::TaskScrewReport::of_case(sc, &sc.cases[c]).unwrap();
                    Ok::<_, PipelineError>(CaseReport::new(&r, screw, sim.report))
                },
                |case| {
                    streamed.case(&case)?;
                    reports.push(case);
                    Ok(())
                },
            )
            .unwrap();
            let streamed = String::from_utf8(streamed.finish().unwrap()).unwrap();
            let whole = ScenarioReport { cases: reports, ..report_header(&s, RecordingReport::disabled(), None) };
            assert_eq!(streamed, whole.to_json().unwrap(), "{name}");
            let empty = ResultsJsonWriter::new(Vec::new(), &whole).unwrap().finish().unwrap();
            let header = report_header(&s, RecordingReport::disabled(), None);
            assert_eq!(String::from_utf8(empty).unwrap(), header.to_json().unwrap());
        }
    }
}
