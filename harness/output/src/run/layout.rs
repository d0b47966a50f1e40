//! What a run writes for each scenario, decided before it starts: the cases
//! (all, or the shard's slice), the recorded cases (the first ones, capped),
//! the cases the summary table prints, the plotted cases, the options.

use std::ops::Range;
use std::path::PathBuf;

use grasp_pipeline::{RecordingReport, RecordingStatus};
use grasp_scene::Scenario;

use crate::plot;
use crate::shard::{self, OutputOptions, Shard};

/// The options of `harness run` that shape its outputs.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// The output folder (`OUT`).
    pub out: PathBuf,
    /// The simulation check runs (`--no-sim` not given).
    pub simulate: bool,
    /// The recorders run (`--no-log` not given).
    pub log: bool,
    /// The plots are drawn (`--no-plots` not given).
    pub plots: bool,
    /// Write each pose's problem file (`--dump-problems`).
    pub dump_problems: bool,
    /// Only this shard's slice of the cases (`--shard I/N`).
    pub shard: Option<Shard>,
    /// Every pose in `poses.csv.gz` only: `results.json` without its poses, no `eta.csv` (`--compact`).
    pub compact: bool,
    /// Timing fields written as 0, so that runs compare byte for byte (`--zero-timings`).
    pub zero_timings: bool,
    /// The fingers' wrenches in `poses.csv.gz` (`--wrenches`).
    pub wrenches: bool,
}

/// Whether this build writes Rerun recordings.
pub const RERUN: bool = cfg!(feature = "rerun");

/// What the run records for a scenario.
#[must_use]
pub fn recording(scenario: &Scenario, log: bool) -> RecordingReport {
    if !log || !scenario.output.record {
        RecordingReport::disabled()
    } else if RERUN || !scenario.output.rerun {
        RecordingReport::written()
    } else {
        RecordingReport {
            status: RecordingStatus::McapOnly,
            reason: Some("this harness was built without the rerun feature".into()),
        }
    }
}

/// The layout of a whole run: every scenario's.
pub struct RunLayout<'a> {
    /// The run's options.
    pub options: &'a RunOptions,
    /// One per scenario, in the run's order.
    pub scenarios: Vec<ScenarioLayout<'a>>,
}

impl<'a> RunLayout<'a> {
    /// The layout of `scenarios`, with `slices[k]` the cases of scenario `k` this run evaluates.
    #[must_use]
    pub fn new(scenarios: &'a [Scenario], slices: &[Range<usize>], options: &'a RunOptions) -> Self {
        let scenarios = scenarios
            .iter()
            .zip(slices)
            .enumerate()
            .map(|(i, (s, r))| ScenarioLayout::new(i, s, r.clone(), options))
            .collect();
        Self { options, scenarios }
    }

    /// The position of `scenario` among the run's scenarios.
    #[must_use]
    pub fn index_of(&self, scenario: &Scenario) -> usize {
        self.scenarios.iter().position(|l| std::ptr::eq(l.scenario, scenario)).unwrap_or(0)
    }
}

/// What a run writes for one scenario.
pub struct ScenarioLayout<'a> {
    /// The scenario's position among the run's scenarios.
    pub index: usize,
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The cases this run evaluates.
    pub cases: Range<usize>,
    /// What `results.json` says of the recordings.
    pub recording: RecordingReport,
    /// The recorded cases in this run's slice (all of a small run, the first of a sweep).
    pub record: Range<usize>,
    /// The cases the summary table prints.
    pub table: Range<usize>,
    /// The plotted cases (every shard keeps the same list, for the merge).
    pub plotted: Vec<usize>,
    /// The options that shape the outputs (a shard's manifest keeps them).
    pub options: OutputOptions,
    /// The shard, if any.
    pub shard: Option<Shard>,
    /// The fingers whose wrenches `poses.csv.gz` carries (`--wrenches`).
    pub wrench_fingers: Vec<String>,
}

impl<'a> ScenarioLayout<'a> {
    fn new(index: usize, scenario: &'a Scenario, cases: Range<usize>, opts: &RunOptions) -> Self {
        let mut recording = recording(scenario, opts.log);
        let recorded = recording.status != RecordingStatus::Disabled;
        let n = scenario.cases.len();
        let record_all =
            if recorded { shard::head(scenario, 0..n, shard::RECORD_MAX_CASES, shard::RECORD_MAX_POSES) } else { 0..0 };
        if recorded && record_all.len() < n {
            let why = format!(
                "the recordings hold the first {} of the {n} cases (capped for a sweep; every case is in results.json)",
                record_all.len()
            );
            recording.reason = Some(match recording.reason {
                Some(r) => format!("{r}; {why}"),
                None => why,
            });
        }
        let record = record_all.start.max(cases.start)..record_all.end.min(cases.end).max(cases.start);
        let table = shard::head(scenario, cases.clone(), shard::TABLE_MAX_CASES, shard::TABLE_MAX_POSES);
        let options = OutputOptions {
            compact: opts.compact,
            zero_timings: opts.zero_timings,
            wrenches: opts.wrenches,
            simulate: opts.simulate && scenario.validation.simulate,
            plots: scenario.output.plots && opts.plots,
            mcap: recorded && scenario.output.mcap,
            rrd: recorded && scenario.output.rerun && RERUN,
            dump_problems: opts.dump_problems || scenario.output.dump_problems,
        };
        let plotted = if options.plots || opts.shard.is_some() { plot::plotted_cases(scenario) } else { Vec::new() };
        let wrench_fingers = if opts.wrenches {
            scenario.variants[0].fingers.iter().map(|f| f.contact.name.clone()).collect()
        } else {
            Vec::new()
        };
        Self { wrench_fingers, index, scenario, cases, recording, record, table, plotted, options, shard: opts.shard }
    }

    /// True when the motion coordinate is an angle (every segment turns).
    #[must_use]
    pub fn degrees(&self) -> bool {
        degrees(self.scenario)
    }
}

/// True when the motion coordinate of `s` is an angle (every segment turns).
#[must_use]
pub fn degrees(s: &Scenario) -> bool {
    s.variants[0].segments.iter().all(|g| g.twist.pitch != grasp_metric::Pitch::Infinite)
}
