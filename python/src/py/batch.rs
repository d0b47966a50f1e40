//! `solve_batch(template, positions=..., ...)`: many problems of one
//! structure from numpy arrays on every core, the GIL released, Ctrl-C
//! checked between chunks; and `batch_arrays(problems)`, the arrays of a list
//! of problems of one structure.

use grasp_metric::{problem_to_toml, MetricSettings};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::problem::problem_from_any;
use super::{guard, on_pool, pool, threads, Failure};
use crate::batch::{arrays_of, Batch, Field, FieldArray, Outputs};

/// Problems per thread in a chunk (between two checks for Ctrl-C): about
/// 25 ms of door-handle solves.
const CHUNK_PER_THREAD: usize = 2048;

/// What `solve_batch` returns.
#[pyclass(frozen, name = "BatchResult", module = "grasp_harness")]
pub struct PyBatchResult {
    /// `(B,)` float64: `eta` per problem, NaN unless optimal.
    #[pyo3(get)]
    eta: Py<PyAny>,
    /// `(B,)` uint8: the status code per problem (an index into `STATUS_NAMES`).
    #[pyo3(get)]
    status: Py<PyAny>,
    /// `(B,)` uint32: interior-point iterations per problem.
    #[pyo3(get)]
    iterations: Py<PyAny>,
    /// `(B, C, 6)` float64 with `wrenches=True`: each contact's wrench in its own frame, NaN unless optimal.
    #[pyo3(get)]
    wrenches: Option<Py<PyAny>>,
    /// The contacts' names (fingers, then environment), the `C` axis.
    #[pyo3(get)]
    contacts: Vec<String>,
}

#[pymethods]
impl PyBatchResult {
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.eta.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("BatchResult({} problems, contacts={:?})", self.eta.bind(py).len()?, self.contacts))
    }
}

fn collect_arrays(arrays: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<FieldArray>> {
    let mut out = Vec::new();
    let Some(arrays) = arrays else { return Ok(out) };
    for (k, v) in arrays.iter() {
        let name: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let Some(field) = Field::from_name(&name) else {
            let names: Vec<&str> = Field::ALL.iter().map(|f| f.name()).collect();
            return Err(super::input_error(
                format!("solve_batch: unknown array {name:?}; the arrays are {}", names.join(", ")),
                Some(&name),
            ));
        };
        let (shape, data) = super::arrays::float_array(&name, &v)?;
        out.push((field, shape, data));
    }
    Ok(out)
}

/// `solve_batch(template, *, jobs=None, wrenches=False, **arrays)`.
#[pyfunction]
#[pyo3(signature = (template, *, jobs = None, wrenches = false, **arrays))]
fn solve_batch(
    py: Python<'_>,
    template: &Bound<'_, PyAny>,
    jobs: Option<usize>,
    wrenches: bool,
    arrays: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyBatchResult> {
    guard(|| {
        let template = problem_from_any(template, "template")?;
        let owned = collect_arrays(arrays)?;
        let borrowed: Vec<(Field, Vec<usize>, &[f64])> =
            owned.iter().map(|(f, s, d)| (*f, s.clone(), d.as_slice())).collect();
        let contacts: Vec<String> =
            template.fingers.iter().chain(&template.environment).map(|c| c.name.clone()).collect();
        let batch = Batch::new(template, &borrowed).map_err(|e| Failure::batch(&e))?;
        let pool = pool(jobs)?;
        let n = batch.len();
        let c = contacts.len();
        let (mut eta, mut status, mut iterations) = (vec![0.0; n], vec![0u8; n], vec![0u32; n]);
        let mut wrench = wrenches.then(|| vec![0.0; n * c * 6]);
        let chunk = CHUNK_PER_THREAD * threads(pool.as_ref());
        let settings = MetricSettings::default();
        let mut start = 0;
        while start < n {
            let end = (start + chunk).min(n);
            let out = Outputs {
                eta: &mut eta[start..end],
                status: &mut status[start..end],
                iterations: &mut iterations[start..end],
                wrenches: wrench.as_mut().map(|w| &mut w[start * c * 6..end * c * 6]),
            };
            py.detach(|| on_pool(pool.as_ref(), || batch.solve_range(start..end, &settings, out)))
                .map_err(|e| Failure::batch(&e))?;
            py.check_signals()?;
            start = end;
        }
        let wrenches = match wrench {
            Some(w) => Some(PyArray1::from_vec(py, w).reshape([n, c, 6])?.into_any().unbind()),
            None => None,
        };
        Ok(PyBatchResult {
            eta: PyArray1::from_vec(py, eta).into_any().unbind(),
            status: PyArray1::from_vec(py, status).into_any().unbind(),
            iterations: PyArray1::from_vec(py, iterations).into_any().unbind(),
            wrenches,
            contacts,
        })
    })
}

/// `batch_arrays(problems)`: `(template_toml, arrays)` for `solve_batch`.
#[pyfunction]
fn batch_arrays<'py>(py: Python<'py>, problems: &Bound<'py, PyAny>) -> PyResult<(String, Bound<'py, PyDict>)> {
    guard(|| {
        let mut parsed = Vec::new();
        for (i, p) in problems.try_iter()?.enumerate() {
            parsed.push(problem_from_any(&p?, &format!("problems[{i}]"))?);
        }
        let arrays = arrays_of(&parsed).map_err(|e| Failure::batch(&e))?;
        let d = PyDict::new(py);
        for (field, shape, data) in arrays {
            d.set_item(field.name(), PyArray1::from_vec(py, data).reshape(shape)?)?;
        }
        Ok((problem_to_toml(&parsed[0]), d))
    })
}

/// The names of the arrays `solve_batch` reads, in order.
#[pyfunction]
fn batch_fields(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, Field::ALL.iter().map(|f| f.name()))
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBatchResult>()?;
    m.add_function(wrap_pyfunction!(solve_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(batch_fields, m)?)?;
    Ok(())
}
