//! `solve(problem)`: one problem (a file, its text, or a dict of the same
//! fields) through the metric exactly as `harness solve FILE` solves it, and
//! the `Solution`.

use std::path::PathBuf;

use grasp_metric::{parse_problem, read_problem, GraspProblem, MetricError, MetricSettings, ProblemFormat, Solution};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use super::{guard, json_loads, Failure};

/// The file name a dict's errors give.
pub(crate) const DICT_FILE: &str = "<dict>";
/// The file name the errors of text give.
pub(crate) const TEXT_FILE: &str = "<text>";

/// A Python value as TOML (a dict's fields as a problem file has them).
/// `None` leaves the field out; ints become floats (every number of a
/// problem file is one); numpy arrays and scalars are read through
/// `tolist()` and `float()`.
pub(crate) fn to_toml(value: &Bound<'_, PyAny>, path: &str) -> Result<Option<toml::Value>, Failure> {
    let bad = |what: String| Failure::Input {
        message: format!("{DICT_FILE}: {path}: {what}"),
        file: Some(DICT_FILE.into()),
        place: None,
        field: Some(path.to_string()),
    };
    if value.is_none() {
        return Ok(None);
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let Ok(key) = k.extract::<String>() else {
                return Err(bad(format!("keys must be strings, got {}", type_name(&k))));
            };
            let sub = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            if let Some(v) = to_toml(&v, &sub)? {
                table.insert(key, v);
            }
        }
        return Ok(Some(toml::Value::Table(table)));
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(value.extract().map_err(|_| bad("not a bool".into()))?)));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Some(toml::Value::String(value.extract().map_err(|_| bad("not a string".into()))?)));
    }
    if value.is_instance_of::<PyFloat>() || value.is_instance_of::<PyInt>() {
        let x: f64 = value.extract().map_err(|_| bad("a number out of range".into()))?;
        return Ok(Some(toml::Value::Float(x)));
    }
    let seq = if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        Some(value.clone())
    } else if value.hasattr("tolist").unwrap_or(false) {
        value.call_method0("tolist").ok()
    } else {
        None
    };
    if let Some(seq) = seq {
        if seq.is_instance_of::<PyList>() || seq.is_instance_of::<PyTuple>() {
            let mut items = Vec::new();
            for (i, item) in seq.try_iter().map_err(|_| bad("not iterable".into()))?.enumerate() {
                let item = item.map_err(|e| bad(e.to_string()))?;
                let sub = format!("{path}[{i}]");
                match to_toml(&item, &sub)? {
                    Some(v) => items.push(v),
                    None => return Err(bad(format!("element {i} is None"))),
                }
            }
            return Ok(Some(toml::Value::Array(items)));
        }
        // a numpy scalar's tolist() is a Python number
        return to_toml(&seq, path);
    }
    match value.extract::<f64>() {
        Ok(x) => Ok(Some(toml::Value::Float(x))),
        Err(_) => Err(bad(format!("a {} cannot be a field of a problem", type_name(value)))),
    }
}

pub(crate) fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// A problem from a dict: its TOML, read by the problem-file reader (the
/// errors name `<dict>` and the field, without the TOML's line and column).
pub(crate) fn problem_from_dict(d: &Bound<'_, PyDict>) -> Result<GraspProblem, Failure> {
    let Some(value) = to_toml(d.as_any(), "")? else { unreachable!("a dict is a table") };
    let text = toml::to_string(&value).map_err(|e| Failure::Internal(format!("a dict as TOML: {e}")))?;
    parse_problem(&text, DICT_FILE, ProblemFormat::Toml).map_err(|e| match e {
        MetricError::File(mut le) => {
            (le.line, le.column) = (0, 0);
            Failure::located(&le)
        }
        other => Failure::metric(&other),
    })
}

/// Whether a string is a problem's text rather than a path.
fn is_text(s: &str) -> bool {
    s.contains('\n') || s.contains('=') || s.trim_start().starts_with('{')
}

/// A problem from what `solve` accepts: a dict, an `os.PathLike`, TOML or
/// JSON text (a string with a newline, `=` or a leading `{`), or a path.
pub(crate) fn problem_from_any(obj: &Bound<'_, PyAny>, what: &str) -> Result<GraspProblem, Failure> {
    if let Ok(d) = obj.cast::<PyDict>() {
        return problem_from_dict(d);
    }
    if let Ok(s) = obj.extract::<String>() {
        if is_text(&s) {
            let format = if s.trim_start().starts_with('{') { ProblemFormat::Json } else { ProblemFormat::Toml };
            return parse_problem(&s, TEXT_FILE, format).map_err(|e| Failure::metric(&e));
        }
        return read_problem(&PathBuf::from(s)).map_err(|e| Failure::metric(&e));
    }
    if obj.hasattr("__fspath__").unwrap_or(false) {
        let path: PathBuf = obj.extract().map_err(|_| Failure::Internal("os.fspath".into()))?;
        return read_problem(&path).map_err(|e| Failure::metric(&e));
    }
    Err(Failure::Input {
        message: format!("{what}: expected a path, a problem's TOML or JSON text, or a dict, got {}", type_name(obj)),
        file: None,
        place: None,
        field: Some(what.to_string()),
    })
}

/// The outcome of one solve (what `harness solve --json` prints).
#[pyclass(frozen, name = "Solution", module = "grasp_harness")]
pub struct PySolution {
    pub(crate) solution: Solution,
    fingers: Vec<String>,
    environment: Vec<String>,
}

impl PySolution {
    pub(crate) fn new(problem: &GraspProblem, solution: Solution) -> Self {
        Self {
            solution,
            fingers: problem.fingers.iter().map(|c| c.name.clone()).collect(),
            environment: problem.environment.iter().map(|c| c.name.clone()).collect(),
        }
    }

    fn wrenches<'py>(&self, py: Python<'py>, body: bool) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = &self.solution;
        let n = self.fingers.len() + self.environment.len();
        let mut v = vec![f64::NAN; n * 6];
        for (c, w) in s.fingers.iter().chain(&s.environment).enumerate() {
            v[6 * c..6 * c + 6].copy_from_slice(if body { &w.wrench_body } else { &w.wrench_contact });
        }
        PyArray1::from_vec(py, v).reshape([n, 6])
    }
}

#[pymethods]
impl PySolution {
    /// `optimal`, `infeasible`, `unbounded`, `solver_failure`, `blocked` or `unreachable`.
    #[getter]
    fn status(&self) -> &'static str {
        self.solution.status().as_str()
    }

    /// The status's code: its index in `STATUS_NAMES`.
    #[getter]
    fn status_code(&self) -> u8 {
        crate::batch::status_code(self.solution.status().kind())
    }

    /// `eta` (N or N·m), `None` unless optimal.
    #[getter]
    fn eta(&self) -> Option<f64> {
        self.solution.eta()
    }

    /// The finger names, in the problem's order.
    #[getter]
    fn fingers(&self) -> Vec<String> {
        self.fingers.clone()
    }

    /// The environment contacts' names, in the problem's order.
    #[getter]
    fn environment(&self) -> Vec<String> {
        self.environment.clone()
    }

    /// Every contact's name: the fingers, then the environment contacts (the rows of the wrench arrays).
    #[getter]
    fn contacts(&self) -> Vec<String> {
        self.fingers.iter().chain(&self.environment).cloned().collect()
    }

    /// `(C, 6)`: each contact's wrench `[f_t, f_o, f_n, m_t, m_o, m_n]` in its own frame; NaN unless optimal.
    #[getter]
    fn wrenches_contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.wrenches(py, false)
    }

    /// `(C, 6)`: each contact's wrench `[f; tau]` in `{b}` (moment about its origin); NaN unless optimal.
    #[getter]
    fn wrenches_body<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.wrenches(py, true)
    }

    /// Per manipulator (by finger name): its joint torques `J^T f_c + g`, N·m (empty unless optimal).
    #[getter]
    fn joint_torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for jt in &self.solution.joint_torques {
            d.set_item(&jt.finger, PyArray1::from_slice(py, jt.torque_nm.as_slice()))?;
        }
        Ok(d)
    }

    /// Every environment contact's mode (not the `fixed` supports'), by name:
    /// `sticking`, `sliding`, `separating` or `blocked`.
    #[getter]
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for m in &self.solution.modes {
            d.set_item(&m.name, m.mode.as_str())?;
        }
        Ok(d)
    }

    /// Interior-point iterations over every solver call of the solve.
    #[getter]
    fn iterations(&self) -> u32 {
        self.solution.iterations
    }

    /// `dense_ipm`, `clarabel` or `none`.
    #[getter]
    fn solver(&self) -> &'static str {
        self.solution.solver.name()
    }

    /// Wall time of the solve, microseconds.
    #[getter]
    fn solve_us(&self) -> f64 {
        self.solution.solve_us
    }

    /// The status with its details (`supports`, `contacts`, `solver_status`, `finger`, `residual_m`).
    #[getter]
    fn details<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(self.solution.status())
            .map_err(|e| super::internal_error(format!("a status as JSON: {e}")))?;
        json_loads(py, &text)
    }

    /// The solution as `harness solve FILE --json` prints it.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.solution)
            .map_err(|e| super::internal_error(format!("a solution as JSON: {e}")))
    }

    fn __repr__(&self) -> String {
        match self.solution.eta() {
            Some(eta) => format!("Solution(status='optimal', eta={eta}, solver='{}')", self.solution.solver.name()),
            None => format!("Solution(status='{}', eta=None)", self.solution.status().as_str()),
        }
    }
}

/// Solves one problem with the default settings, the GIL released.
pub(crate) fn solve_problem(py: Python<'_>, problem: &GraspProblem) -> PyResult<PySolution> {
    let solution =
        py.detach(|| grasp_metric::solve(problem, &MetricSettings::default())).map_err(|e| Failure::metric(&e))?;
    Ok(PySolution::new(problem, solution))
}

/// `solve(problem)`.
#[pyfunction]
fn solve(py: Python<'_>, problem: &Bound<'_, PyAny>) -> PyResult<PySolution> {
    guard(|| {
        let problem = problem_from_any(problem, "problem")?;
        solve_problem(py, &problem)
    })
}

/// `problem_toml(problem)`: a problem (any form `solve` takes) as the TOML
/// problem file `harness run --dump-problems` would write for it.
#[pyfunction]
fn problem_toml(problem: &Bound<'_, PyAny>) -> PyResult<String> {
    guard(|| Ok(grasp_metric::problem_to_toml(&problem_from_any(problem, "problem")?)))
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySolution>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(problem_toml, m)?)?;
    Ok(())
}
