//! `read_points(path) -> dict of arrays` and `write_points(path, dict)` over the library's readers
//! (LAS/LAZ, PLY, PCD, KITTI .bin) and writers (LAS/LAZ, PLY, KITTI .bin), chosen by extension.

use std::path::PathBuf;

use georay::io::{read_point_cloud, write_point_cloud, ExtraField, ExtraValues, PointChunk};
use numpy::{IntoPyArray, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{matrix_from_vec, points_arg, points_to_array};
use crate::errors::{raise, IntoPy};

/// Keys of the standard fields; any other key is an extra field (LAS extra bytes, PLY/PCD scalar
/// properties, KITTI reflectance).
const STANDARD: [&str; 7] =
    ["xyz", "intensity", "gps_time", "rgb", "classification", "return_number", "number_of_returns"];

fn extra_to_py<'py>(py: Python<'py>, field: &ExtraField) -> Bound<'py, PyAny> {
    // A scaled field is given as its physical value (raw * scale + offset, float64), as laspy does.
    if field.scale != 1.0 || field.offset != 0.0 {
        let n = field.values.len();
        let values: Vec<f64> =
            (0..n).map(|i| field.values.get_f64(i).unwrap_or(f64::NAN) * field.scale + field.offset).collect();
        return values.into_pyarray(py).into_any();
    }
    match &field.values {
        ExtraValues::U8(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::I8(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::U16(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::I16(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::U32(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::I32(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::U64(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::I64(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::F32(v) => v.clone().into_pyarray(py).into_any(),
        ExtraValues::F64(v) => v.clone().into_pyarray(py).into_any(),
        _ => py.None().into_bound(py),
    }
}

/// Reads a point cloud (.las .laz .ply .pcd .bin) into a dict of numpy arrays: `xyz` (N, 3)
/// float64 metres, and those the file has of `intensity` (uint16), `gps_time` (float64 s, as
/// stored), `rgb` (N, 3) uint16, `classification`, `return_number`, `number_of_returns` (uint8),
/// plus each extra field under its own name (raw dtype; physical float64 values when scaled).
#[pyfunction]
pub fn read_points(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyDict>> {
    let chunk = py.detach(|| read_point_cloud(&path)).py_err()?;
    let out = PyDict::new(py);
    out.set_item("xyz", points_to_array(py, &chunk.positions_m)?)?;
    if let Some(v) = chunk.intensity {
        out.set_item("intensity", v.into_pyarray(py))?;
    }
    if let Some(v) = chunk.gps_time_s {
        out.set_item("gps_time", v.into_pyarray(py))?;
    }
    if let Some(v) = chunk.rgb_u16 {
        out.set_item("rgb", matrix_from_vec(py, v.into_iter().flatten().collect(), 3)?)?;
    }
    if let Some(v) = chunk.classification {
        out.set_item("classification", v.into_pyarray(py))?;
    }
    if let Some(v) = chunk.return_number {
        out.set_item("return_number", v.into_pyarray(py))?;
    }
    if let Some(v) = chunk.number_of_returns {
        out.set_item("number_of_returns", v.into_pyarray(py))?;
    }
    for field in &chunk.extra {
        out.set_item(&field.name, extra_to_py(py, field))?;
    }
    Ok(out.unbind())
}

/// The 1-D column `key` as `T`, of `n` values; integer columns may come in any integer dtype
/// whose values fit.
fn column<'py, T>(value: &Bound<'py, PyAny>, key: &str, n: usize, dtype: &str) -> PyResult<Vec<T>>
where
    T: numpy::Element + Copy,
{
    let np = value.py().import("numpy")?;
    let array = np.call_method1("asarray", (value,))?.cast_into::<PyUntypedArray>()?;
    let kind = array.dtype().getattr("kind")?.extract::<String>()?;
    let want_int = !dtype.starts_with("float");
    if want_int && !(kind == "u" || kind == "i" || kind == "b") {
        return Err(PyTypeError::new_err(format!(
            "{key} must be an integer array ({dtype}), got dtype {}",
            array.dtype()
        )));
    }
    if !(want_int || kind == "f" || kind == "u" || kind == "i") {
        return Err(PyTypeError::new_err(format!("{key} must be a float array, got dtype {}", array.dtype())));
    }
    if want_int && array.len() > 0 {
        let info = np.call_method1("iinfo", (dtype,))?;
        let (lo, hi): (i128, i128) = (info.getattr("min")?.extract()?, info.getattr("max")?.extract()?);
        let (min, max): (i128, i128) = (array.call_method0("min")?.extract()?, array.call_method0("max")?.extract()?);
        if min < lo || max > hi {
            return Err(raise("InvalidInputError", format!("{key} has values {min}..{max}, outside {dtype}")));
        }
    }
    let converted = np.call_method1("ascontiguousarray", (array, dtype))?.cast_into::<numpy::PyArrayDyn<T>>()?;
    let values = converted.readonly().as_array().iter().copied().collect::<Vec<T>>();
    if values.len() != n {
        return Err(raise("InvalidInputError", format!("{key} has {} values for {n} points", values.len())));
    }
    Ok(values)
}

/// An extra column in its own dtype.
fn extra_column(value: &Bound<'_, PyAny>, key: &str, n: usize) -> PyResult<ExtraValues> {
    let array = value.py().import("numpy")?.call_method1("asarray", (value,))?.cast_into::<PyUntypedArray>()?;
    if array.ndim() != 1 {
        return Err(raise("InvalidInputError", format!("{key} must be 1-D, got shape {:?}", array.shape())));
    }
    let dtype = array.dtype().getattr("name")?.extract::<String>()?;
    Ok(match dtype.as_str() {
        "uint8" => ExtraValues::U8(column(value, key, n, "uint8")?),
        "int8" => ExtraValues::I8(column(value, key, n, "int8")?),
        "uint16" => ExtraValues::U16(column(value, key, n, "uint16")?),
        "int16" => ExtraValues::I16(column(value, key, n, "int16")?),
        "uint32" => ExtraValues::U32(column(value, key, n, "uint32")?),
        "int32" => ExtraValues::I32(column(value, key, n, "int32")?),
        "uint64" => ExtraValues::U64(column(value, key, n, "uint64")?),
        "int64" => ExtraValues::I64(column(value, key, n, "int64")?),
        "float32" => ExtraValues::F32(column(value, key, n, "float32")?),
        "float64" => ExtraValues::F64(column(value, key, n, "float64")?),
        _ => return Err(PyTypeError::new_err(format!("extra field {key}: unsupported dtype {dtype}"))),
    })
}

/// Writes a dict of arrays (the keys of `read_points`; `xyz` required) to `path`, atomically,
/// as LAS/LAZ, binary PLY or KITTI .bin by extension (PCD is read-only: an error). Extra keys
/// become extra fields in their own dtype (what the format can hold; see the README).
#[pyfunction]
pub fn write_points(py: Python<'_>, path: PathBuf, points: &Bound<'_, PyDict>) -> PyResult<()> {
    let xyz = points.get_item("xyz")?.ok_or_else(|| raise("InvalidInputError", "points has no \"xyz\" key"))?;
    let positions = points_arg(&xyz, "xyz")?.as_slice().to_vec();
    let n = positions.len();
    let get = |key: &str| points.get_item(key);
    let mut chunk = PointChunk { positions_m: positions, ..PointChunk::default() };
    if let Some(v) = get("intensity")? {
        chunk.intensity = Some(column::<u16>(&v, "intensity", n, "uint16")?);
    }
    if let Some(v) = get("gps_time")? {
        let t = column::<f64>(&v, "gps_time", n, "float64")?;
        if let Some(i) = t.iter().position(|t| !t.is_finite()) {
            return Err(raise("InvalidInputError", format!("gps_time[{i}] is not finite: {}", t[i])));
        }
        chunk.gps_time_s = Some(t);
    }
    if let Some(v) = get("rgb")? {
        let shape = v.getattr("shape")?.extract::<Vec<usize>>().unwrap_or_default();
        if shape != [n, 3] {
            return Err(raise("InvalidInputError", format!("rgb must have shape ({n}, 3), got {shape:?}")));
        }
        let flat = column::<u16>(&v, "rgb", 3 * n, "uint16")?;
        chunk.rgb_u16 = Some(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect());
    }
    if let Some(v) = get("classification")? {
        chunk.classification = Some(column::<u8>(&v, "classification", n, "uint8")?);
    }
    if let Some(v) = get("return_number")? {
        chunk.return_number = Some(column::<u8>(&v, "return_number", n, "uint8")?);
    }
    if let Some(v) = get("number_of_returns")? {
        chunk.number_of_returns = Some(column::<u8>(&v, "number_of_returns", n, "uint8")?);
    }
    for (key, value) in points.iter() {
        let key: String = key.extract().map_err(|_| PyTypeError::new_err("points keys must be strings"))?;
        if !STANDARD.contains(&key.as_str()) {
            chunk.extra.push(ExtraField::new(key.clone(), extra_column(&value, &key, n)?));
        }
    }
    py.detach(|| write_point_cloud(&path, &chunk)).py_err()
}
