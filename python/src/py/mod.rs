//! The Python module `grasp_harness._native` (the package `grasp_harness`
//! wraps it): errors as Python exceptions, no panic across the boundary, the
//! GIL released around every solve, Ctrl-C checked between chunks.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

mod arrays;
mod batch;
mod errors;
mod plan;
mod problem;
mod scenario;

pub(crate) use errors::{input_error, internal_error, Failure};

/// Runs `f` with a panic caught: a panic becomes
/// `grasp_harness.InternalError` (a bug), never an abort or a
/// `PanicException`.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            Err(internal_error(format!("internal error (a bug in grasp_harness, please report it): panic: {what}")))
        }
    }
}

/// A rayon pool of `jobs` threads, or `None` for the global pool (every core).
pub(crate) fn pool(jobs: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match jobs {
        None => Ok(None),
        Some(0) => Err(input_error("jobs: give at least 1 thread (or None for every core)", Some("jobs"))),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Some)
            .map_err(|e| internal_error(format!("a thread pool of {n} threads: {e}"))),
    }
}

/// Runs `f` on `pool` (or the global pool).
pub(crate) fn on_pool<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// The number of threads `pool` runs.
pub(crate) fn threads(pool: Option<&rayon::ThreadPool>) -> usize {
    pool.map_or_else(rayon::current_num_threads, rayon::ThreadPool::current_num_threads)
}

/// `json.loads(text)`.
pub(crate) fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Panics, for the test that a panic reaches Python as `InternalError`.
#[pyfunction]
fn _panic_for_tests() -> PyResult<()> {
    guard(|| -> PyResult<()> { panic!("a panic on purpose (grasp_harness's tests)") })
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STATUS_NAMES", grasp_metric::StatusKind::ALL.map(|k| k.as_str()).to_vec())?;
    problem::register(m)?;
    scenario::register(m)?;
    plan::register(m)?;
    batch::register(m)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
