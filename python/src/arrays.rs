//! numpy arguments in and out: (N, 3) float64 points borrowed without a copy when C-contiguous,
//! converted otherwise; wrong dtype -> TypeError, wrong shape, empty or non-finite ->
//! `georay.InvalidInputError` (a ValueError), each naming the argument.

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::errors::raise;

/// Points of an argument: a borrowed view of the caller's array, or a converted copy.
pub enum Points<'py> {
    /// The caller's C-contiguous float64 array, not copied.
    Borrowed(PyReadonlyArray2<'py, f64>),
    /// A copy (float32 input, a strided view, a list).
    Owned(Vec<DVec3>),
}

impl Points<'_> {
    /// The points.
    pub fn as_slice(&self) -> &[DVec3] {
        match self {
            // The shape was checked to be (N, 3) and the layout C-contiguous when borrowed.
            Self::Borrowed(a) => a.as_slice().ok().and_then(|s| bytemuck::try_cast_slice(s).ok()).unwrap_or_default(),
            Self::Owned(v) => v,
        }
    }

    /// True when the caller's memory is used as is.
    pub fn is_borrowed(&self) -> bool {
        matches!(self, Self::Borrowed(_))
    }
}

/// Whether `points` would be borrowed without a copy (tests and curious users; private name).
#[pyfunction]
pub fn _borrows_points(points: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(points_arg(points, "points")?.is_borrowed())
}

/// The argument as an ndarray: numpy arrays as they are, anything else through `numpy.asarray`.
fn as_ndarray<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let converted = py
        .import("numpy")?
        .call_method1("asarray", (obj,))
        .map_err(|e| PyTypeError::new_err(format!("{name} must be a numpy array, got {}: {e}", type_name(obj))))?;
    Ok(converted.cast_into::<PyUntypedArray>()?)
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

/// `(N, columns)` or an InvalidInputError naming the argument.
fn check_shape(a: &Bound<'_, PyUntypedArray>, name: &str, columns: usize) -> PyResult<usize> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != columns {
        return Err(raise("InvalidInputError", format!("{name} must have shape (N, {columns}), got {shape:?}")));
    }
    if shape[0] == 0 {
        return Err(raise("InvalidInputError", format!("{name} is empty (shape {shape:?}): give at least one point")));
    }
    Ok(shape[0])
}

/// The first non-finite point, as an error naming the argument and the row.
pub fn check_finite(points: &[DVec3], name: &str) -> PyResult<()> {
    match points.iter().position(|p| !p.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let p = points[i];
            Err(raise("InvalidInputError", format!("{name}[{i}] is not finite: ({}, {}, {})", p.x, p.y, p.z)))
        }
    }
}

/// An (N, 3) float64 or float32 array (or anything `numpy.asarray` turns into one) of finite
/// points; float64 C-contiguous input is borrowed, not copied.
pub fn points_arg<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Points<'py>> {
    let points = points_arg_unchecked(obj, name)?;
    check_finite(points.as_slice(), name)?;
    Ok(points)
}

/// [`points_arg`] without the finiteness scan, for callers whose library call reports a
/// non-finite point itself (projection's `NonFinite` reject), so the points are read once.
pub fn points_arg_unchecked<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Points<'py>> {
    let array = as_ndarray(obj, name)?;
    check_shape(&array, name, 3)?;
    let points = if let Ok(a) = array.cast::<PyArray2<f64>>() {
        let view = a.try_readonly().map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
        // as_slice() also accepts Fortran order, whose memory is column-major: C order only.
        if a.is_c_contiguous() && view.as_slice().is_ok() {
            Points::Borrowed(view)
        } else {
            Points::Owned(view.as_array().rows().into_iter().map(|r| DVec3::new(r[0], r[1], r[2])).collect())
        }
    } else if let Ok(a) = array.cast::<PyArray2<f32>>() {
        let view = a.try_readonly().map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
        let rows = view.as_array();
        Points::Owned(rows.rows().into_iter().map(|r| DVec3::new(r[0].into(), r[1].into(), r[2].into())).collect())
    } else {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a float64 (or float32) array of shape (N, 3), got dtype {}",
            dtype_name(&array)
        )));
    };
    Ok(points)
}

/// A 1-D float64 array (or sequence) of finite values, copied.
pub fn f64_vec_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let array = as_ndarray(obj, name)?;
    let values: Vec<f64> = if let Ok(a) = array.cast::<PyArray1<f64>>() {
        a.try_readonly().map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?.as_array().to_vec()
    } else if array.ndim() == 0 {
        vec![obj.extract::<f64>()?]
    } else if array.ndim() != 1 {
        return Err(raise("InvalidInputError", format!("{name} must be 1-D, got shape {:?}", array.shape())));
    } else {
        let converted = obj.py().import("numpy")?.call_method1("asarray", (obj, "float64")).map_err(|_| {
            PyTypeError::new_err(format!("{name} must be a float64 array, got dtype {}", dtype_name(&array)))
        })?;
        converted.cast_into::<PyArray1<f64>>()?.readonly().as_array().to_vec()
    };
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(raise("InvalidInputError", format!("{name}[{i}] is not finite: {}", values[i])));
    }
    Ok(values)
}

/// A rigid 4x4 (or 3x4) float matrix `a_from_b`, validated as the CLI validates `--init` files.
pub fn pose_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<georay::geometry::Pose> {
    let array = as_ndarray(obj, name)?;
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != 4 || !(shape[0] == 3 || shape[0] == 4) {
        return Err(raise("InvalidInputError", format!("{name} must be a 4x4 (or 3x4) matrix, got shape {shape:?}")));
    }
    let converted = obj.py().import("numpy")?.call_method1("asarray", (obj, "float64")).map_err(|_| {
        PyTypeError::new_err(format!("{name} must be a float matrix, got dtype {}", dtype_name(&array)))
    })?;
    let values = converted.cast_into::<PyArray2<f64>>()?.readonly().as_array().iter().copied().collect::<Vec<_>>();
    // The shortest round-trip text of each value: the library's parser validates it exactly as it
    // validates a matrix file (finite, a rotation block).
    let text = values.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(" ");
    georay::geometry::pose_from_matrix_text(&text).map_err(|e| raise("InvalidInputError", format!("{name}: {e}")))
}

/// A pose as a 4x4 float64 row-major array.
pub fn pose_to_array<'py>(py: Python<'py>, pose: &georay::geometry::Pose) -> Bound<'py, PyArray2<f64>> {
    let m = pose.to_affine();
    let r = m.matrix3;
    let t = m.translation;
    let rows = [
        [r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x],
        [r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y],
        [r.x_axis.z, r.y_axis.z, r.z_axis.z, t.z],
        [0.0, 0.0, 0.0, 1.0],
    ];
    Array2::from_shape_fn((4, 4), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// An (N, columns) array that takes `values` (row-major) without copying them.
pub fn matrix_from_vec<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    columns: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = values.len() / columns.max(1);
    Array2::from_shape_vec((rows, columns), values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| raise("Error", format!("internal shape error: {e}")))
}

/// Points as an (N, 3) float64 array.
pub fn points_to_array<'py>(py: Python<'py>, points: &[DVec3]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    matrix_from_vec(py, bytemuck::cast_slice::<DVec3, f64>(points).to_vec(), 3)
}

/// An (N, 2) float array of finite pixels, copied.
pub fn pixels_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<glam::DVec2>> {
    let array = as_ndarray(obj, name)?;
    check_shape(&array, name, 2)?;
    let converted = obj.py().import("numpy")?.call_method1("asarray", (obj, "float64")).map_err(|_| {
        PyTypeError::new_err(format!("{name} must be a float array of shape (N, 2), got dtype {}", dtype_name(&array)))
    })?;
    let a = converted.cast_into::<PyArray2<f64>>()?;
    let view = a.readonly();
    let pixels: Vec<glam::DVec2> = view.as_array().rows().into_iter().map(|r| glam::DVec2::new(r[0], r[1])).collect();
    if let Some(i) = pixels.iter().position(|p| !p.is_finite()) {
        return Err(raise(
            "InvalidInputError",
            format!("{name}[{i}] is not finite: ({}, {})", pixels[i].x, pixels[i].y),
        ));
    }
    Ok(pixels)
}

/// An (N, columns) float array of finite values as one row-major Vec, copied.
pub fn rows_arg(obj: &Bound<'_, PyAny>, name: &str, columns: usize) -> PyResult<Vec<f64>> {
    let array = as_ndarray(obj, name)?;
    check_shape(&array, name, columns)?;
    let converted = obj.py().import("numpy")?.call_method1("asarray", (obj, "float64")).map_err(|_| {
        PyTypeError::new_err(format!(
            "{name} must be a float array of shape (N, {columns}), got dtype {}",
            dtype_name(&array)
        ))
    })?;
    let a = converted.cast_into::<PyArray2<f64>>()?;
    let values: Vec<f64> = a.readonly().as_array().iter().copied().collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(raise("InvalidInputError", format!("{name}[{}] is not finite: {}", i / columns, values[i])));
    }
    Ok(values)
}
