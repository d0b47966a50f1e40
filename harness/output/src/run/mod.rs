//! What `harness run` writes for each scenario, in `OUT/<name>/`:
//! `results.json`, `poses.csv.gz`, `eta.csv`, `eta.svg` / `eta.png`, the
//! recordings (`run.mcap`, `run.rrd`), with `--dump-problems` every pose's
//! problem file, and a shard's `shard.json`.
//!
//! The cases are streamed: [`RunLayout::format`] turns a case into its rows
//! on the thread that evaluated it ([`CaseOut`]), [`RunWriter::write`] hands
//! them in order to the scenario's files ([`CaseFile`]: one per output file),
//! which keep only what they draw or record (the caps in [`crate::shard`]).
//! Every scenario's folder is staged under `OUT/.<name>.partial-<pid>` with
//! its lock held from the start (a second writer of the same folder fails at
//! once) and swapped into place only once every scenario of the run is
//! complete ([`RunWriter::commit`]); a failed or killed run leaves every
//! earlier output whole ([`grasp_io::StagedDir`]).

mod case;
mod files;
mod layout;

use std::path::{Path, PathBuf};

use grasp_io::StagedDir;
use grasp_pipeline::ScenarioEvaluation;
use grasp_scene::Scenario;

pub use case::CaseOut;
pub use layout::{degrees, recording, RunLayout, RunOptions, ScenarioLayout, RERUN};

use crate::error::OutputError;
use files::ScenarioFiles;

/// A scenario whose outputs are all written (in its staged folder).
pub struct FinishedScenario<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The cases this run wrote (all, or the shard's slice).
    pub cases: std::ops::Range<usize>,
    /// The cases the summary table prints (the first ones of a sweep), with their simulations.
    pub table: ScenarioEvaluation<'a>,
    /// A check that was expected to pass failed.
    pub fails_run: bool,
    /// One line per case with an unbounded pose, naming the supports.
    pub unbounded: Vec<String>,
}

/// The run's output folders as the cases come in, in order: one scenario's
/// files open at a time (a run over many scenario files holds few files
/// open), each finished once its last case is written.
pub struct RunWriter<'a> {
    layout: &'a RunLayout<'a>,
    staged: Vec<StagedDir>,
    current: Option<ScenarioFiles<'a>>,
    /// The next scenario to open.
    next: usize,
    out_existed: bool,
}

impl<'a> RunWriter<'a> {
    /// Creates `OUT` and stages every scenario's folder (locked, empty)
    /// before any case is evaluated.
    pub fn create(layout: &'a RunLayout<'a>) -> Result<Self, OutputError> {
        let out = &layout.options.out;
        let out_existed = out.exists();
        std::fs::create_dir_all(out).map_err(grasp_io::writing(out))?;
        let mut staged = Vec::with_capacity(layout.scenarios.len());
        for s in &layout.scenarios {
            match StagedDir::create(&out.join(&s.scenario.name)) {
                Ok(d) => staged.push(d),
                Err(e) => {
                    drop(staged);
                    if !out_existed {
                        let _ = std::fs::remove_dir(out);
                    }
                    return Err(e.into());
                }
            }
        }
        Ok(Self { layout, staged, current: None, next: 0, out_existed })
    }

    /// Where scenario `k` is being written (`--dump-problems` writes there from the workers).
    #[must_use]
    pub fn staging(&self, k: usize) -> &Path {
        self.staged[k].path()
    }

    /// The staging folders, for [`RunLayout::format`].
    #[must_use]
    pub fn staging_dirs(&self) -> Vec<PathBuf> {
        self.staged.iter().map(|d| d.path().to_path_buf()).collect()
    }

    /// Writes one case (in the run's order); returns the scenarios this
    /// finished (the ones before the case's, including those without a case).
    pub fn write(&mut self, case: CaseOut) -> Result<Vec<FinishedScenario<'a>>, OutputError> {
        let done = self.advance_to(case.scenario)?;
        if self.current.is_none() {
            let k = case.scenario;
            self.current = Some(ScenarioFiles::create(&self.layout.scenarios[k], self.staged[k].path())?);
            self.next = k + 1;
        }
        if let Some(c) = self.current.as_mut() {
            c.add(case)?;
        }
        Ok(done)
    }

    /// Finishes every scenario still open or not yet begun; returns them.
    pub fn finish(&mut self) -> Result<Vec<FinishedScenario<'a>>, OutputError> {
        self.advance_to(self.layout.scenarios.len())
    }

    /// Swaps every scenario's folder into place (call after [`RunWriter::finish`]).
    pub fn commit(self) -> Result<(), OutputError> {
        for d in self.staged {
            d.commit()?;
        }
        Ok(())
    }

    /// Drops every staged folder (the earlier outputs stay) and, when the
    /// run created `OUT`, removes it again if it is empty.
    pub fn abandon(self) {
        let out = self.layout.options.out.clone();
        drop(self.current);
        drop(self.staged);
        if !self.out_existed {
            let _ = std::fs::remove_dir(out);
        }
    }

    fn advance_to(&mut self, k: usize) -> Result<Vec<FinishedScenario<'a>>, OutputError> {
        let mut done = Vec::new();
        if self.current.as_ref().is_some_and(|c| c.layout.index < k) {
            if let Some(c) = self.current.take() {
                done.push(c.finish()?);
            }
        }
        while self.next < k {
            let j = self.next;
            let empty = ScenarioFiles::create(&self.layout.scenarios[j], self.staged[j].path())?;
            self.next += 1;
            done.push(empty.finish()?);
        }
        Ok(done)
    }
}
