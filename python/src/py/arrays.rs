//! numpy arrays in and out: a float64 array (or anything `numpy.asarray`
//! makes one of), refused by name when it has another dtype.

use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::problem::type_name;
use super::Failure;

fn bad(name: &str, message: String) -> Failure {
    Failure::Input { message: format!("{name}: {message}"), file: None, place: None, field: Some(name.to_string()) }
}

/// The shape and values (row-major) of a float64 array argument. A numpy
/// array of any other dtype is refused (no silent conversion of ints,
/// float32 or objects); a list or tuple goes through `numpy.asarray`.
pub(crate) fn float_array(name: &str, obj: &Bound<'_, PyAny>) -> Result<(Vec<usize>, Vec<f64>), Failure> {
    let py = obj.py();
    let array = if let Ok(untyped) = obj.cast::<PyUntypedArray>() {
        let dtype = untyped.dtype();
        if !dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
            let shown = dtype.str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
            return Err(bad(name, format!("dtype {shown}, expected float64 (convert it with .astype(float))")));
        }
        obj.clone()
    } else if obj.is_instance_of::<pyo3::types::PyFloat>()
        || obj.is_instance_of::<pyo3::types::PyInt>()
        || obj.is_instance_of::<pyo3::types::PyList>()
        || obj.is_instance_of::<pyo3::types::PyTuple>()
    {
        let np = py.import("numpy").map_err(|e| Failure::Internal(e.to_string()))?;
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("dtype", "float64").map_err(|e| Failure::Internal(e.to_string()))?;
        np.call_method("asarray", (obj,), Some(&kwargs))
            .map_err(|e| bad(name, format!("not an array of numbers ({e})")))?
    } else {
        return Err(bad(name, format!("expected a float64 numpy array, got {}", type_name(obj))));
    };
    let typed = array.cast::<PyArrayDyn<f64>>().map_err(|_| bad(name, "expected a float64 numpy array".into()))?;
    let readonly = typed.try_readonly().map_err(|e| bad(name, format!("cannot be read: {e}")))?;
    let view = readonly.as_array();
    Ok((view.shape().to_vec(), view.iter().copied().collect()))
}
