//! `plan(scenario, candidates=None, ...)`: where to grasp, as `harness plan`
//! ranks it (the same planner, the same ranking), as arrays.

use std::path::PathBuf;

use grasp_metric::MetricSettings;
use grasp_plan::{
    parse_candidates, read_candidates, sample_candidates, CandidateOutcome, CandidateStatus, PlacedFinger, PlanError,
    Planner, Ranked, Ranking, RefineSettings, CHUNK_CANDIDATES,
};
use grasp_scene::{format_value, Scenario};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::scenario::PyScenario;
use super::{guard, input_error, on_pool, pool, Failure};

/// The variants of a scenario by label (`x_c=0.1,y=2`, as in case ids).
fn variant_label(s: &Scenario, v: usize) -> String {
    let m = &s.variants[v];
    s.parameters.iter().map(|p| format!("{}={}", p.name, format_value(m.params[&p.name]))).collect::<Vec<_>>().join(",")
}

/// The variant `harness plan --variant` would choose.
fn choose_variant(s: &Scenario, asked: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let labels: Vec<String> = (0..s.variants.len()).map(|v| variant_label(s, v)).collect();
    let Some(asked) = asked.filter(|a| !a.is_none()) else {
        if s.variants.len() == 1 {
            return Ok(0);
        }
        return Err(input_error(
            format!(
                "{}: the scenario sweeps parameters ({} variants); plan places the fingers of one: give variant, one of {:?}",
                s.path.display(),
                labels.len(),
                labels
            ),
            Some("variant"),
        ));
    };
    if let Ok(i) = asked.extract::<usize>() {
        return if i < labels.len() {
            Ok(i)
        } else {
            Err(input_error(
                format!("variant {i}: the scenario has {} variants {labels:?}", labels.len()),
                Some("variant"),
            ))
        };
    }
    let a: String = asked.extract()?;
    labels
        .iter()
        .position(|l| *l == a)
        .ok_or_else(|| input_error(format!("variant {a:?}: the scenario's variants are {labels:?}"), Some("variant")))
}

/// The planner's status names, the codes of `PlanResult.status`.
fn status_names() -> Vec<&'static str> {
    CandidateStatus::ALL.iter().map(|s| s.name()).collect()
}

fn status_index(s: CandidateStatus) -> u8 {
    CandidateStatus::ALL.iter().position(|k| *k == s).expect("every status is listed") as u8
}

/// What `plan` returns: every candidate's row, the ranking of each task.
#[pyclass(frozen, name = "PlanResult", module = "grasp_harness")]
pub struct PyPlanResult {
    tasks: Vec<String>,
    fingers: Vec<String>,
    outcomes: Vec<CandidateOutcome>,
    ranking: Ranking,
    refined: Option<Vec<Vec<grasp_plan::Refined>>>,
    variant: String,
    note: Option<String>,
}

fn task_index(tasks: &[String], task: Option<&str>) -> PyResult<usize> {
    match task {
        None if tasks.len() == 1 => Ok(0),
        None => {
            Err(input_error(format!("task: the scenario has {} tasks {tasks:?}: name one", tasks.len()), Some("task")))
        }
        Some(t) => tasks
            .iter()
            .position(|x| x == t)
            .ok_or_else(|| input_error(format!("task {t:?}: the tasks are {tasks:?}"), Some("task"))),
    }
}

fn points<'py>(
    py: Python<'py>,
    rows: &[&[PlacedFinger]],
    f: usize,
    of: impl Fn(&PlacedFinger) -> [f64; 3],
) -> PyResult<Bound<'py, PyAny>> {
    let mut v = vec![f64::NAN; rows.len() * f * 3];
    for (r, fingers) in rows.iter().enumerate() {
        for (k, p) in fingers.iter().enumerate().take(f) {
            v[(r * f + k) * 3..(r * f + k) * 3 + 3].copy_from_slice(&of(p));
        }
    }
    Ok(PyArray1::from_vec(py, v).reshape([rows.len(), f, 3])?.into_any())
}

fn option_index(v: Option<usize>) -> i64 {
    v.map_or(-1, |k| k as i64)
}

#[pymethods]
impl PyPlanResult {
    /// The tasks, in the scenario's order (the `T` axis).
    #[getter]
    fn tasks(&self) -> Vec<String> {
        self.tasks.clone()
    }

    /// The fingers (the `F` axis of the point arrays).
    #[getter]
    fn fingers(&self) -> Vec<String> {
        self.fingers.clone()
    }

    /// The variant planned (`x_c=0.2`; empty without swept parameters).
    #[getter]
    fn variant(&self) -> String {
        self.variant.clone()
    }

    /// How the candidates were sampled (`None` when they came from a file or a list).
    #[getter]
    fn note(&self) -> Option<String> {
        self.note.clone()
    }

    /// The status names, indexed by the codes of `candidates()["status"]`.
    #[getter]
    fn status_names(&self) -> Vec<&'static str> {
        status_names()
    }

    /// Every candidate in input order (`candidates.csv.gz` of `harness plan`):
    /// `id` (N), `eta` (N, T; NaN unless optimal), `status` (N, T; codes into
    /// `status_names`), `argmin` (N, T; -1 for none), `argmin_s` (N, T),
    /// `contact_points` and `normals` (N, F, 3; where parry put each finger),
    /// `message` (N; why a candidate could not be placed, or None).
    fn candidates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (n, t) = (self.outcomes.len(), self.tasks.len());
        let d = PyDict::new(py);
        d.set_item("id", self.outcomes.iter().map(|o| o.id.clone()).collect::<Vec<_>>())?;
        let mut eta = vec![f64::NAN; n * t];
        let mut status = vec![0u8; n * t];
        let mut argmin = vec![-1i64; n * t];
        let mut argmin_s = vec![f64::NAN; n * t];
        for (r, o) in self.outcomes.iter().enumerate() {
            for (k, task) in o.tasks.iter().enumerate().take(t) {
                eta[r * t + k] = task.eta.unwrap_or(f64::NAN);
                status[r * t + k] = status_index(task.status);
                argmin[r * t + k] = option_index(task.argmin);
                argmin_s[r * t + k] = task.argmin_s.unwrap_or(f64::NAN);
            }
        }
        d.set_item("eta", PyArray1::from_vec(py, eta).reshape([n, t])?)?;
        d.set_item("status", PyArray1::from_vec(py, status).reshape([n, t])?)?;
        d.set_item("argmin", PyArray1::from_vec(py, argmin).reshape([n, t])?)?;
        d.set_item("argmin_s", PyArray1::from_vec(py, argmin_s).reshape([n, t])?)?;
        let rows: Vec<&[PlacedFinger]> = self.outcomes.iter().map(|o| o.fingers.as_slice()).collect();
        let f = self.fingers.len();
        d.set_item("contact_points", points(py, &rows, f, |p| p.contact_m.into())?)?;
        d.set_item("normals", points(py, &rows, f, |p| p.normal.into())?)?;
        d.set_item("message", self.outcomes.iter().map(|o| o.message.clone()).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The best `top` of one task (`ranking.json`'s `best`), best first:
    /// `rank`, `id`, `index` (into `candidates()`), `eta`, `argmin` (-1 for
    /// none), `argmin_s`, `contact_points` and `normals` (K, F, 3). `task`
    /// may be left out when the scenario has one.
    #[pyo3(signature = (task = None))]
    fn ranking<'py>(&self, py: Python<'py>, task: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let t = task_index(&self.tasks, task)?;
        ranked_dict(py, &self.ranking.best[t], &self.fingers, |r| (r.eta, r.argmin, r.argmin_s, &r.fingers))
    }

    /// With `refine=True`: the refined best of one task (`ranking.json`'s
    /// `refined`), best first: the same columns as `ranking`, and
    /// `eta_sample`, `gain`, `evaluations`, `from` (the sample's id).
    #[pyo3(signature = (task = None))]
    fn refined<'py>(&self, py: Python<'py>, task: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let t = task_index(&self.tasks, task)?;
        let Some(refined) = &self.refined else {
            return Err(input_error("refined: the plan was not refined: plan(..., refine=True)", Some("refine")));
        };
        let list = &refined[t];
        let d = ranked_dict(py, list, &self.fingers, |r| (r.eta, r.argmin, r.argmin_s, &r.fingers))?;
        d.set_item("id", list.iter().map(|r| format!("{}~refined", r.from.id)).collect::<Vec<_>>())?;
        d.set_item("index", PyArray1::from_vec(py, list.iter().map(|r| r.from.index as i64).collect()))?;
        d.set_item("from", list.iter().map(|r| r.from.id.clone()).collect::<Vec<_>>())?;
        d.set_item("eta_sample", PyArray1::from_vec(py, list.iter().map(|r| r.from.eta).collect()))?;
        d.set_item("gain", PyArray1::from_vec(py, list.iter().map(grasp_plan::Refined::gain).collect()))?;
        d.set_item("evaluations", PyArray1::from_vec(py, list.iter().map(|r| r.evaluations as i64).collect()))?;
        Ok(d)
    }

    /// Per task: how many candidates had each status, and `eta_positive`.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (t, task) in self.tasks.iter().enumerate() {
            let c = PyDict::new(py);
            for (k, v) in &self.ranking.counts[t] {
                c.set_item(*k, *v)?;
            }
            c.set_item("eta_positive", self.ranking.positive[t])?;
            d.set_item(task, c)?;
        }
        Ok(d)
    }

    /// A table as a pandas DataFrame (pandas is not a dependency: an
    /// `ImportError` without it): `table="ranking"` (default) or
    /// `"refined"` for one task, `"candidates"` for every candidate.
    #[pyo3(signature = (task = None, table = "ranking"))]
    fn dataframe<'py>(&self, py: Python<'py>, task: Option<&str>, table: &str) -> PyResult<Bound<'py, PyAny>> {
        let dict = match table {
            "ranking" => self.ranking(py, task)?,
            "refined" => self.refined(py, task)?,
            "candidates" => self.candidates(py)?,
            other => {
                return Err(input_error(
                    format!("table {other:?}: one of \"ranking\", \"refined\", \"candidates\""),
                    Some("table"),
                ))
            }
        };
        py.import("grasp_harness._frames")?.getattr("to_dataframe")?.call1((
            dict,
            self.fingers.clone(),
            self.tasks.clone(),
        ))
    }

    fn __len__(&self) -> usize {
        self.outcomes.len()
    }

    fn __repr__(&self) -> String {
        format!("PlanResult({} candidates, tasks={:?})", self.outcomes.len(), self.tasks)
    }
}

type RankedRow<'a> = (f64, Option<usize>, Option<f64>, &'a Vec<PlacedFinger>);

fn ranked_dict<'py, R>(
    py: Python<'py>,
    list: &[R],
    fingers: &[String],
    row: impl Fn(&R) -> RankedRow<'_>,
) -> PyResult<Bound<'py, PyDict>>
where
    R: HasRank,
{
    let d = PyDict::new(py);
    d.set_item("rank", PyArray1::from_vec(py, (1..=list.len() as i64).collect()))?;
    d.set_item("id", list.iter().map(|r| r.id()).collect::<Vec<_>>())?;
    d.set_item("index", PyArray1::from_vec(py, list.iter().map(|r| r.index() as i64).collect()))?;
    d.set_item("eta", PyArray1::from_vec(py, list.iter().map(|r| row(r).0).collect()))?;
    d.set_item("argmin", PyArray1::from_vec(py, list.iter().map(|r| option_index(row(r).1)).collect()))?;
    d.set_item("argmin_s", PyArray1::from_vec(py, list.iter().map(|r| row(r).2.unwrap_or(f64::NAN)).collect()))?;
    let rows: Vec<&[PlacedFinger]> = list.iter().map(|r| row(r).3.as_slice()).collect();
    d.set_item("contact_points", points(py, &rows, fingers.len(), |p| p.contact_m.into())?)?;
    d.set_item("normals", points(py, &rows, fingers.len(), |p| p.normal.into())?)?;
    Ok(d)
}

/// What a row of a ranking table is named by.
trait HasRank {
    fn id(&self) -> String;
    fn index(&self) -> usize;
}

impl HasRank for Ranked {
    fn id(&self) -> String {
        self.id.clone()
    }
    fn index(&self) -> usize {
        self.index
    }
}

impl HasRank for grasp_plan::Refined {
    fn id(&self) -> String {
        self.from.id.clone()
    }
    fn index(&self) -> usize {
        self.from.index
    }
}

/// The candidates `plan` is given: a file, a list of dicts (the file's JSON),
/// or `None` for the scenario's `[plan]` table.
fn candidates(
    py: Python<'_>,
    scenario: &Scenario,
    variant: usize,
    given: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<grasp_plan::Candidate>, Option<String>)> {
    let model = &scenario.variants[variant];
    let plan_err = |e: PlanError| Failure::plan(&e).into_err();
    match given.filter(|g| !g.is_none()) {
        None => match sample_candidates(scenario, variant).map_err(plan_err)? {
            Some(s) => {
                let note = format!(
                    "{} candidates sampled from [plan] (seed {}); {} pairs outside the aperture range dropped",
                    s.candidates.len(),
                    model.plan.as_ref().map_or(0, |p| p.seed),
                    s.outside_aperture
                );
                Ok((s.candidates, Some(note)))
            }
            None => Err(input_error(
                format!(
                    "{}: no [plan] table to sample candidates from: add one (docs/plan.md) or give candidates",
                    scenario.path.display()
                ),
                Some("candidates"),
            )),
        },
        Some(g) if g.is_instance_of::<PyList>() || g.is_instance_of::<pyo3::types::PyTuple>() => {
            let text: String = py.import("json")?.call_method1("dumps", (g,))?.extract()?;
            Ok((parse_candidates(&text, "<candidates>".as_ref(), model).map_err(plan_err)?, None))
        }
        Some(g) => {
            let path: PathBuf = g.extract()?;
            Ok((read_candidates(&path, model).map_err(plan_err)?, None))
        }
    }
}

/// `plan(scenario, candidates=None, *, variant=None, top=10, refine=False, jobs=None)`.
#[pyfunction]
#[pyo3(signature = (scenario, candidates = None, *, variant = None, top = 10, refine = false, jobs = None))]
fn plan(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    candidates: Option<&Bound<'_, PyAny>>,
    variant: Option<&Bound<'_, PyAny>>,
    top: usize,
    refine: bool,
    jobs: Option<usize>,
) -> PyResult<PyPlanResult> {
    guard(|| {
        let scenario = match scenario.cast::<PyScenario>() {
            Ok(s) => s.get().inner.clone(),
            Err(_) => {
                let path: PathBuf = scenario.extract().map_err(|_| {
                    input_error("scenario: expected a Scenario or a scenario file's path", Some("scenario"))
                })?;
                std::sync::Arc::new(Scenario::load(&path).map_err(|e| Failure::scene(&e).into_err())?)
            }
        };
        if top == 0 {
            return Err(input_error("top: give at least 1", Some("top")));
        }
        let variant = choose_variant(&scenario, variant)?;
        let (cands, note) = self::candidates(py, &scenario, variant, candidates)?;
        let pool = pool(jobs)?;
        let planner = Planner::new(&scenario, variant, MetricSettings::default());
        let tasks = planner.tasks();
        let fingers: Vec<String> = planner.model().fingers.iter().map(|f| f.contact.name.clone()).collect();
        let mut ranking = Ranking::new(top, tasks.len());
        let mut outcomes = Vec::with_capacity(cands.len());
        // chunk by chunk, Ctrl-C checked between them on this (the main) thread
        for (c, chunk) in cands.chunks(CHUNK_CANDIDATES).enumerate() {
            let start = c * CHUNK_CANDIDATES;
            py.detach(|| {
                on_pool(pool.as_ref(), || {
                    planner.evaluate_streamed(chunk, |mut o| {
                        o.index += start;
                        ranking.add(&o);
                        outcomes.push(o);
                        Ok(())
                    })
                })
            })
            .map_err(|e| Failure::plan(&e).into_err())?;
            py.check_signals()?;
        }
        let refined = if refine {
            let settings = RefineSettings::default();
            let best = &ranking.best;
            Some(
                py.detach(|| on_pool(pool.as_ref(), || planner.refine_all(best, &settings)))
                    .map_err(|e| Failure::plan(&e).into_err())?,
            )
        } else {
            None
        };
        Ok(PyPlanResult {
            tasks,
            fingers,
            outcomes,
            ranking,
            refined,
            variant: variant_label(&scenario, variant),
            note,
        })
    })
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlanResult>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add("PLAN_STATUS_NAMES", status_names())?;
    Ok(())
}
