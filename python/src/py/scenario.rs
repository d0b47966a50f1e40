//! `Scenario`: a scenario file read as `harness run` reads it, its cases and
//! swept parameters, and `evaluate`: every case through the pipeline's own
//! case loop (the metric along the motion, and with `simulate=True` the
//! simulation check), per case numpy arrays of what `results.json` holds.

use std::path::PathBuf;
use std::sync::Arc;

use grasp_metric::{problem_to_toml, MetricSolver};
use grasp_pipeline::{
    evaluate_scenario_cases_with, pose_count, CaseReport, CaseSimulation, EvaluateOptions, RecordingReport,
    ScenarioEvaluation, TaskScrewReport,
};
use grasp_scene::{CaseResult, Scenario};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{guard, internal_error, json_loads, on_pool, pool, threads, Failure};
use crate::batch::status_code;

/// Poses per thread in a chunk of cases (between two checks for Ctrl-C).
const CHUNK_POSES_PER_THREAD: usize = 2048;

/// A scenario file, read and checked as `harness run` reads it.
#[pyclass(frozen, name = "Scenario", module = "grasp_harness")]
pub struct PyScenario {
    pub(crate) inner: Arc<Scenario>,
}

/// One case of a scenario: one value of every swept parameter and one task.
#[pyclass(frozen, name = "Case", module = "grasp_harness", get_all)]
pub struct PyCase {
    /// `x_c=0.05/turn`.
    id: String,
    /// Its position in `Scenario.cases`.
    index: usize,
    /// The swept parameters' values.
    params: std::collections::BTreeMap<String, f64>,
    /// The task's name.
    task: String,
    /// The number of poses along its motion.
    poses: usize,
}

#[pymethods]
impl PyCase {
    fn __repr__(&self) -> String {
        format!("Case({:?}, poses={})", self.id, self.poses)
    }
}

fn scenario_error(e: &grasp_scene::SceneError) -> PyErr {
    Failure::scene(e).into_err()
}

#[pymethods]
impl PyScenario {
    /// Reads a scenario file (TOML).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| Ok(Self { inner: Arc::new(Scenario::load(&path).map_err(|e| scenario_error(&e))?) }))
    }

    /// Reads a scenario from its text; `path` names it in errors and is
    /// where relative asset paths (meshes, URDFs) are found from (default
    /// `scenario.toml` in the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_text(text: &str, path: Option<PathBuf>) -> PyResult<Self> {
        let path = path.unwrap_or_else(|| PathBuf::from("scenario.toml"));
        guard(|| Ok(Self { inner: Arc::new(Scenario::parse(text, &path).map_err(|e| scenario_error(&e))?) }))
    }

    /// Its name (the output folder's).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }

    /// Its description.
    #[getter]
    fn description(&self) -> Option<String> {
        self.inner.description.clone()
    }

    /// The cases, in `results.json`'s order (variants outer, tasks inner).
    #[getter]
    fn cases(&self) -> Vec<PyCase> {
        let s = &self.inner;
        s.cases
            .iter()
            .enumerate()
            .map(|(index, c)| {
                let model = s.model(c);
                PyCase {
                    id: c.id.clone(),
                    index,
                    params: s.parameters.iter().map(|p| (p.name.clone(), model.params[&p.name])).collect(),
                    task: model.tasks[c.task].name.clone(),
                    poses: pose_count(s, c.variant),
                }
            })
            .collect()
    }

    /// The swept parameters: name -> their values in file order (constants are not listed).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner.parameters {
            d.set_item(&p.name, PyArray1::from_slice(py, &p.values))?;
        }
        Ok(d)
    }

    /// Every case along its motion, as `harness run` evaluates it (the same
    /// case loop, the same numbers as `results.json`). `simulate=True` adds
    /// the simulation check (`validation.simulate = false` in the file
    /// still turns it off); `jobs` threads (default every core); the GIL is
    /// released and Ctrl-C is checked between chunks of cases.
    #[pyo3(signature = (simulate = false, jobs = None))]
    fn evaluate(&self, py: Python<'_>, simulate: bool, jobs: Option<usize>) -> PyResult<PyEvaluation> {
        guard(|| {
            let pool = pool(jobs)?;
            let scenario = &*self.inner;
            let options = EvaluateOptions { simulate, ..EvaluateOptions::default() };
            // the settings are checked once, as the CLI's first case does
            MetricSolver::new(options.metric.clone()).map_err(|e| Failure::metric(&e))?;
            let budget = CHUNK_POSES_PER_THREAD * threads(pool.as_ref());
            let (mut results, mut simulations) = (Vec::new(), Vec::new());
            let mut start = 0;
            while start < scenario.cases.len() {
                let mut end = start;
                let mut poses = 0;
                while end < scenario.cases.len() && (end == start || poses < budget) {
                    poses += pose_count(scenario, scenario.cases[end].variant);
                    end += 1;
                }
                let evaluated = py.detach(|| {
                    on_pool(pool.as_ref(), || evaluate_scenario_cases_with(scenario, start..end, &options, |_| {}))
                });
                let evaluated = evaluated.map_err(|e| Failure::pipeline(&e))?;
                results.extend(evaluated.results);
                simulations.extend(evaluated.simulations);
                py.check_signals()?;
                start = end;
            }
            Ok(PyEvaluation { data: Arc::new(Evaluated { scenario: self.inner.clone(), results, simulations }) })
        })
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, {} cases)", self.inner.name, self.inner.cases.len())
    }
}

/// What `evaluate` computed, shared by its cases.
struct Evaluated {
    scenario: Arc<Scenario>,
    results: Vec<CaseResult>,
    simulations: Vec<CaseSimulation>,
}

impl Evaluated {
    fn report(&self, k: usize) -> PyResult<CaseReport> {
        let r = &self.results[k];
        let case = &self.scenario.cases[k];
        let screw = TaskScrewReport::of_case(&self.scenario, case)
            .ok_or_else(|| internal_error(format!("case {}: no task screw at its first pose", case.id)))?;
        Ok(CaseReport::new(r, screw, self.simulations[k].report.clone()))
    }
}

/// The evaluated cases of a scenario (a sequence of `CaseEvaluation`).
#[pyclass(frozen, name = "Evaluation", module = "grasp_harness", sequence)]
pub struct PyEvaluation {
    data: Arc<Evaluated>,
}

#[pymethods]
impl PyEvaluation {
    fn __len__(&self) -> usize {
        self.data.results.len()
    }

    /// A case by position or by id.
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<PyCaseEvaluation> {
        let n = self.data.results.len();
        let index = if let Ok(i) = key.extract::<isize>() {
            let i = if i < 0 { i + n as isize } else { i };
            usize::try_from(i).ok().filter(|i| *i < n).ok_or_else(|| {
                pyo3::exceptions::PyIndexError::new_err(format!("case index {i} out of range ({n} cases)"))
            })?
        } else {
            let id: String = key.extract()?;
            self.data.results.iter().position(|r| r.id == id).ok_or_else(|| {
                let ids: Vec<&str> = self.data.results.iter().map(|r| r.id.as_str()).collect();
                pyo3::exceptions::PyKeyError::new_err(format!("no case {id:?}; the cases are {ids:?}"))
            })?
        };
        Ok(PyCaseEvaluation { data: self.data.clone(), index })
    }

    /// The cases' ids, in order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.data.results.iter().map(|r| r.id.clone()).collect()
    }

    /// The whole `results.json` of these cases, as `harness run` writes it
    /// (with `recording` disabled), as text.
    fn results_json(&self) -> PyResult<String> {
        let evaluation = ScenarioEvaluation {
            scenario: &self.data.scenario,
            results: self.data.results.clone(),
            simulations: self.data.simulations.clone(),
        };
        evaluation.report(RecordingReport::disabled()).to_json().map_err(|e| Failure::pipeline(&e).into_err())
    }

    fn __repr__(&self) -> String {
        format!("Evaluation({:?}, {} cases)", self.data.scenario.name, self.data.results.len())
    }
}

/// One evaluated case: per pose arrays, the global result, the simulation verdict.
#[pyclass(frozen, name = "CaseEvaluation", module = "grasp_harness")]
pub struct PyCaseEvaluation {
    data: Arc<Evaluated>,
    index: usize,
}

impl PyCaseEvaluation {
    fn result(&self) -> &CaseResult {
        &self.data.results[self.index]
    }

    fn per_pose<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        f: impl Fn(&grasp_scene::PoseResult) -> T,
    ) -> Bound<'py, PyArray1<T>> {
        PyArray1::from_vec(py, self.result().poses.iter().map(f).collect())
    }

    fn wrenches<'py>(&self, py: Python<'py>, body: bool) -> PyResult<Bound<'py, PyAny>> {
        let poses = &self.result().poses;
        let c = poses.first().map_or(0, |p| p.problem.fingers.len() + p.problem.environment.len());
        let mut v = vec![f64::NAN; poses.len() * c * 6];
        for (k, p) in poses.iter().enumerate() {
            let s = &p.solution;
            for (j, w) in s.fingers.iter().chain(&s.environment).enumerate().take(c) {
                let at = (k * c + j) * 6;
                v[at..at + 6].copy_from_slice(if body { &w.wrench_body } else { &w.wrench_contact });
            }
        }
        Ok(PyArray1::from_vec(py, v).reshape([poses.len(), c, 6])?.into_any())
    }
}

#[pymethods]
impl PyCaseEvaluation {
    /// The case id.
    #[getter]
    fn id(&self) -> String {
        self.result().id.clone()
    }

    /// The swept parameters' values.
    #[getter]
    fn params(&self) -> std::collections::BTreeMap<String, f64> {
        self.result().params.clone()
    }

    /// The task's name.
    #[getter]
    fn task(&self) -> String {
        self.result().task.clone()
    }

    /// `(P,)`: the motion coordinate of each pose, rad or m, cumulative.
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_pose(py, |p| p.s)
    }

    /// `(P,)`: `eta` at each pose, NaN where not optimal.
    #[getter]
    fn eta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_pose(py, |p| p.solution.eta().unwrap_or(f64::NAN))
    }

    /// `(P,)` uint8: each pose's status code (an index into `STATUS_NAMES`).
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        self.per_pose(py, |p| status_code(p.solution.status().kind()))
    }

    /// `(P,)` uint32: interior-point iterations at each pose.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.per_pose(py, |p| p.solution.iterations)
    }

    /// `eta* = min eta` over the motion (`None` unless every pose is optimal).
    #[getter]
    fn eta_star(&self) -> Option<f64> {
        self.result().global.eta
    }

    /// The global status: `optimal`, or that of the first pose that is not.
    #[getter]
    fn global_status(&self) -> &'static str {
        self.result().global.status.as_str()
    }

    /// The pose of the minimum (`None` unless optimal).
    #[getter]
    fn argmin(&self) -> Option<usize> {
        self.result().global.argmin
    }

    /// The first pose that decides a non-optimal global status.
    #[getter]
    fn first_not_optimal(&self) -> Option<usize> {
        self.result().global.first_not_optimal
    }

    /// Where `eta` first crosses zero from above (motion coordinate), if it does.
    #[getter]
    fn zero_crossing_s(&self) -> Option<f64> {
        self.result().global.zero_crossing_s
    }

    /// The contacts' names (fingers, then environment), the `C` axis of the wrench arrays.
    #[getter]
    fn contacts(&self) -> Vec<String> {
        self.result()
            .poses
            .first()
            .map(|p| p.problem.fingers.iter().chain(&p.problem.environment).map(|c| c.name.clone()).collect())
            .unwrap_or_default()
    }

    /// `(P, C, 6)`: every contact's wrench in its own frame at every pose, NaN where not optimal.
    fn wrenches_contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.wrenches(py, false)
    }

    /// `(P, C, 6)`: every contact's wrench in `{b}` at every pose, NaN where not optimal.
    fn wrenches_body<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.wrenches(py, true)
    }

    /// The simulation verdict: `passed`, `failed`, `as_documented` or `not_run`.
    #[getter]
    fn verdict(&self) -> &'static str {
        self.data.simulations[self.index].report.status.as_str()
    }

    /// The simulation check as `results.json` has it (`status` and `details`: every check and its figures).
    #[getter]
    fn simulation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.data.simulations[self.index].report)
            .map_err(|e| internal_error(format!("a simulation report as JSON: {e}")))?;
        json_loads(py, &text)
    }

    /// The case exactly as `results.json` holds it (a dict).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // the serde form results.json is written from (grasp_output::results::case_json indents it)
        let text = serde_json::to_string(&self.data.report(self.index)?)
            .map_err(|e| internal_error(format!("a case report as JSON: {e}")))?;
        json_loads(py, &text)
    }

    /// The problem at every pose as a TOML problem file (what `harness run --dump-problems` writes).
    fn problems(&self) -> Vec<String> {
        self.result().poses.iter().map(|p| problem_to_toml(&p.problem)).collect()
    }

    fn __repr__(&self) -> String {
        let r = self.result();
        format!("CaseEvaluation({:?}, eta_star={:?}, verdict={:?})", r.id, r.global.eta, self.verdict())
    }
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyCase>()?;
    m.add_class::<PyEvaluation>()?;
    m.add_class::<PyCaseEvaluation>()?;
    Ok(())
}
