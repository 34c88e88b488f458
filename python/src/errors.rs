//! georay errors as Python exceptions: each `georay::Error` kind is a class of the `georay.Error`
//! hierarchy (defined in `georay/_errors.py`, so each can also derive from the matching builtin),
//! carrying the library's message, the one the CLI prints after `error: `.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// The exception class `name` of `georay._errors`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    Ok(py.import("georay._errors")?.getattr(name)?.cast_into::<PyType>()?)
}

/// A Python exception of class `name` (a `georay.Error` subclass) with `message`.
pub fn raise(name: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match class(py, name) {
        Ok(cls) => PyErr::from_type(cls, message),
        Err(e) => PyRuntimeError::new_err(format!("{message} (and georay._errors.{name} is missing: {e})")),
    })
}

/// The exception class of a library error.
fn class_name(e: &georay::Error) -> &'static str {
    use georay::Error as E;
    match e {
        E::Io { .. } => "IoError",
        E::Format { .. } => "FormatError",
        E::Unsupported { .. } => "UnsupportedError",
        E::Output { .. } => "OutputError",
        E::Config { .. } => "ConfigError",
        E::TimeOutOfRange { .. } => "TimeOutOfRangeError",
        E::Degenerate(_) => "DegenerateError",
        E::InvalidInput(_) => "InvalidInputError",
        E::NoAdapter(_) => "NoAdapterError",
        E::Gpu(_) => "GpuError",
        _ => "Error",
    }
}

/// A library error as its Python exception.
pub fn to_py(e: georay::Error) -> PyErr {
    raise(class_name(&e), e.to_string())
}

/// `Result` of the library into `PyResult`.
pub trait IntoPy<T> {
    /// The library error, if any, as its Python exception.
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for georay::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
