//! `georay.Result`: a library result as attributes and as a dict (the keys of the CLI's `--json`
//! output), for the queries whose results are plain records (intersect, evaluate).

use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A result record: `r.key` or `r["key"]`; `r.as_dict()` for the whole (a copy).
#[pyclass(module = "georay", frozen)]
pub struct Result {
    fields: Py<PyDict>,
    kind: &'static str,
}

impl Result {
    /// A record of `kind` (shown by `repr`) from a serialisable library result.
    pub fn from_serialize(py: Python<'_>, kind: &'static str, value: &impl serde::Serialize) -> PyResult<Self> {
        let object = crate::json::serialize(py, value)?;
        let fields =
            object.cast_into::<PyDict>().map_err(|_| crate::errors::raise("Error", "result is not a record"))?;
        Ok(Self { fields: fields.unbind(), kind })
    }
}

#[pymethods]
impl Result {
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.fields
            .bind(py)
            .get_item(name)?
            .ok_or_else(|| PyAttributeError::new_err(format!("{} result has no field {name:?}", self.kind)))
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.fields.bind(py).get_item(key)?.ok_or_else(|| PyKeyError::new_err(key.to_string()))
    }

    fn __contains__(&self, py: Python<'_>, key: &str) -> PyResult<bool> {
        self.fields.bind(py).contains(key)
    }

    /// The field names.
    fn keys<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyList> {
        self.fields.bind(py).keys()
    }

    /// The whole record as a dict (a deep copy through `copy.deepcopy`).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("copy")?.call_method1("deepcopy", (self.fields.bind(py),))
    }

    fn __dir__(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = self.fields.bind(py).keys().extract()?;
        names.extend(["as_dict".to_string(), "keys".to_string()]);
        Ok(names)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let keys: Vec<String> = self.fields.bind(py).keys().extract()?;
        Ok(format!("georay.Result[{}]({})", self.kind, keys.join(", ")))
    }
}
