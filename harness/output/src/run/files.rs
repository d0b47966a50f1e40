//! A scenario's output files while the run streams into its staged folder:
//! one [`CaseFile`] per file, each taking its part of every [`CaseOut`] in
//! order and closed after the scenario's last case. A new per-case output
//! file is a new `CaseFile` added in [`ScenarioFiles::create`] (and, for
//! sharded runs, combined by [`crate::merge`]).

use std::path::{Path, PathBuf};

use grasp_io::AtomicFile;
use grasp_pipeline::{CaseSimulation, ScenarioEvaluation};
use grasp_scene::CaseResult;

use super::case::CaseOut;
use super::layout::ScenarioLayout;
use super::FinishedScenario;
use crate::error::OutputError;
use crate::eta_csv::{ETA_CSV_FILE_NAME, ETA_CSV_HEADER};
use crate::plot::{self, Curve};
use crate::poses::{poses_header, PosesWriter, POSES_FILE_NAME};
use crate::results::{report_header, ResultsJsonWriter, RESULTS_FILE_NAME};
use crate::shard::{sha256_file, CurveInfo, ShardManifest};

/// One output file of a scenario's folder.
pub(crate) trait CaseFile<'a> {
    /// Takes its part of the next case.
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError>;
    /// Closes the file into `dir`, after the scenario's last case.
    fn finish(self: Box<Self>, layout: &ScenarioLayout<'a>, dir: &Path) -> Result<(), OutputError>;
}

/// `results.json`, case by case.
struct ResultsFile(ResultsJsonWriter<AtomicFile>);

impl<'a> CaseFile<'a> for ResultsFile {
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError> {
        self.0.case_json(&case.json)
    }

    fn finish(self: Box<Self>, _: &ScenarioLayout<'a>, _: &Path) -> Result<(), OutputError> {
        self.0.finish()?.commit()?;
        Ok(())
    }
}

/// `poses.csv.gz`, case by case.
struct PosesFile(PosesWriter);

impl<'a> CaseFile<'a> for PosesFile {
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError> {
        self.0.write_rows(&case.pose_rows)
    }

    fn finish(self: Box<Self>, _: &ScenarioLayout<'a>, _: &Path) -> Result<(), OutputError> {
        self.0.finish()
    }
}

/// `eta.csv`, case by case (not with `--compact`).
struct EtaCsvFile(AtomicFile);

impl<'a> CaseFile<'a> for EtaCsvFile {
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError> {
        use std::io::Write;
        if let Some(rows) = &case.eta_rows {
            let path = self.0.path().to_path_buf();
            self.0.write_all(rows.as_bytes()).map_err(|e| grasp_io::IoError::from_io(e, &path))?;
        }
        Ok(())
    }

    fn finish(self: Box<Self>, _: &ScenarioLayout<'a>, _: &Path) -> Result<(), OutputError> {
        self.0.commit()?;
        Ok(())
    }
}

/// `eta.svg` and `eta.png` from the plotted cases' curves (a shard leaves
/// them to `harness merge`, which draws them from every shard).
struct PlotFiles(Vec<Curve>);

impl<'a> CaseFile<'a> for PlotFiles {
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError> {
        self.0.extend(case.curve.take());
        Ok(())
    }

    fn finish(self: Box<Self>, layout: &ScenarioLayout<'a>, dir: &Path) -> Result<(), OutputError> {
        if layout.options.plots && layout.shard.is_none() {
            plot::write_plots(dir, &plot::plot_spec(layout.scenario, layout.degrees()), &self.0)?;
        }
        Ok(())
    }
}

/// `run.mcap` and `run.rrd` of the recorded cases (a shard writes its
/// `run.mcap` for the merge whatever the scenario's switches, and no `run.rrd`).
struct RecordingFiles(Vec<(CaseResult, CaseSimulation)>);

impl<'a> CaseFile<'a> for RecordingFiles {
    fn add(&mut self, case: &mut CaseOut) -> Result<(), OutputError> {
        self.0.extend(case.record.take());
        Ok(())
    }

    fn finish(self: Box<Self>, layout: &ScenarioLayout<'a>, dir: &Path) -> Result<(), OutputError> {
        if self.0.is_empty() {
            return Ok(());
        }
        let (results, simulations) = self.0.into_iter().unzip();
        let recorded = ScenarioEvaluation { scenario: layout.scenario, results, simulations };
        let record = recorded.run_record();
        if layout.options.mcap || layout.shard.is_some() {
            grasp_record::write_run(dir, &record)?;
        }
        #[cfg(feature = "rerun")]
        if layout.options.rrd && layout.shard.is_none() {
            grasp_rerun::write_rrd(&dir.join(grasp_rerun::RRD_FILE_NAME), &record)?;
        }
        Ok(())
    }
}

/// A shard's `shard.json`.
struct ManifestFile;

impl<'a> CaseFile<'a> for ManifestFile {
    fn add(&mut self, _: &mut CaseOut) -> Result<(), OutputError> {
        Ok(())
    }

    fn finish(self: Box<Self>, layout: &ScenarioLayout<'a>, dir: &Path) -> Result<(), OutputError> {
        let (scenario, Some(shard)) = (layout.scenario, layout.shard) else { return Ok(()) };
        let curves = layout
            .plotted
            .iter()
            .map(|&c| {
                let case = &scenario.cases[c];
                let model = scenario.model(case);
                let task = model.tasks[case.task].name.clone();
                let label = plot::curve_label(&task, &model.params);
                CurveInfo { case: c, task, label }
            })
            .collect();
        ShardManifest {
            format: 1,
            shard,
            scenario: scenario.name.clone(),
            file: scenario.path.display().to_string(),
            sha256: sha256_file(&scenario.path)?,
            cases_total: scenario.cases.len(),
            cases: layout.cases.clone(),
            recorded: layout.record.clone(),
            options: layout.options.clone(),
            plot: plot::plot_spec(scenario, layout.degrees()),
            curves,
        }
        .write(dir)
    }
}

/// A scenario's folder while the run streams into it.
pub(crate) struct ScenarioFiles<'a> {
    pub(crate) layout: &'a ScenarioLayout<'a>,
    dir: PathBuf,
    files: Vec<Box<dyn CaseFile<'a> + Send + 'a>>,
    table: Vec<(CaseResult, CaseSimulation)>,
    fails_run: bool,
    unbounded: Vec<String>,
}

impl<'a> ScenarioFiles<'a> {
    /// The files of `layout` opened in `dir` (its staged folder).
    pub(crate) fn create(layout: &'a ScenarioLayout<'a>, dir: &Path) -> Result<Self, OutputError> {
        let poses_file = layout.options.compact.then(|| POSES_FILE_NAME.to_string());
        let header = report_header(layout.scenario, layout.recording.clone(), poses_file);
        let results = ResultsJsonWriter::new(AtomicFile::create(&dir.join(RESULTS_FILE_NAME))?, &header)?;
        let poses = PosesWriter::create(&dir.join(POSES_FILE_NAME), &poses_header(&layout.wrench_fingers))?;
        let mut files: Vec<Box<dyn CaseFile<'a> + Send + 'a>> =
            vec![Box::new(ResultsFile(results)), Box::new(PosesFile(poses))];
        if !layout.options.compact {
            use std::io::Write;
            let path = dir.join(ETA_CSV_FILE_NAME);
            let mut w = AtomicFile::create(&path)?;
            w.write_all(ETA_CSV_HEADER.as_bytes()).map_err(|e| grasp_io::IoError::from_io(e, &path))?;
            files.push(Box::new(EtaCsvFile(w)));
        }
        files.push(Box::new(PlotFiles(Vec::new())));
        files.push(Box::new(RecordingFiles(Vec::new())));
        files.push(Box::new(ManifestFile));
        Ok(Self { layout, dir: dir.to_path_buf(), files, table: Vec::new(), fails_run: false, unbounded: Vec::new() })
    }

    pub(crate) fn add(&mut self, mut case: CaseOut) -> Result<(), OutputError> {
        for f in &mut self.files {
            f.add(&mut case)?;
        }
        self.table.extend(case.table);
        self.fails_run |= case.fails_run;
        self.unbounded.extend(case.unbounded);
        Ok(())
    }

    /// Closes every file (in the order they were opened: results.json,
    /// poses.csv.gz and eta.csv first, then the plots, the recordings and a
    /// shard's manifest).
    pub(crate) fn finish(self) -> Result<FinishedScenario<'a>, OutputError> {
        for f in self.files {
            f.finish(self.layout, &self.dir)?;
        }
        let scenario = self.layout.scenario;
        let (results, simulations) = self.table.into_iter().unzip();
        Ok(FinishedScenario {
            scenario,
            cases: self.layout.cases.clone(),
            table: ScenarioEvaluation { scenario, results, simulations },
            fails_run: self.fails_run,
            unbounded: self.unbounded,
        })
    }
}
