//! `georay.Trajectory`: time-indexed `world_from_body` poses read from any supported format
//! (SBET, TUM, KITTI, EuRoC, georay CSV), interpolated with `pose_at(times)`.

use std::path::PathBuf;

use georay::geometry::Pose;
use georay::trajectory::{
    detect_trajectory_format, read_trajectory, unrecognised_trajectory, ReadOptions, Trajectory as LibTrajectory,
    TrajectoryFormat,
};
use glam::{DQuat, DVec3};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::arrays::{f64_vec_arg, matrix_from_vec, points_arg, points_to_array};
use crate::errors::{raise, IntoPy};

/// Platform poses `world_from_body(t)`: position interpolated linearly, rotation by slerp; a time
/// outside the span (beyond 1 us) raises `georay.TimeOutOfRangeError`, never extrapolates.
#[pyclass(module = "georay", frozen)]
pub struct Trajectory {
    pub inner: LibTrajectory,
    pub format: Option<TrajectoryFormat>,
}

fn format_arg(name: &str) -> PyResult<TrajectoryFormat> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "sbet" => TrajectoryFormat::Sbet,
        "tum" => TrajectoryFormat::Tum,
        "kitti" => TrajectoryFormat::Kitti,
        "euroc" => TrajectoryFormat::Euroc,
        "csv" => TrajectoryFormat::Csv,
        _ => {
            return Err(raise(
                "InvalidInputError",
                format!("format must be one of sbet, tum, kitti, euroc, csv, got {name:?}"),
            ))
        }
    })
}

/// Rows of 4x4 row-major matrices of `poses`.
fn pose_rows(poses: &[Pose]) -> Vec<f64> {
    let mut out = Vec::with_capacity(16 * poses.len());
    for pose in poses {
        let m = pose.to_affine();
        let (r, t) = (m.matrix3, m.translation);
        out.extend_from_slice(&[r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x]);
        out.extend_from_slice(&[r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y]);
        out.extend_from_slice(&[r.x_axis.z, r.y_axis.z, r.z_axis.z, t.z]);
        out.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    }
    out
}

#[pymethods]
impl Trajectory {
    /// Reads a trajectory file; `format` (sbet, tum, kitti, euroc, csv) is detected from the
    /// extension and the first line when None. `times` is a KITTI poses file's times file (else
    /// a `times.txt` beside it is used; without one the pose index is the time).
    #[staticmethod]
    #[pyo3(signature = (path, format = None, times = None))]
    fn read(py: Python<'_>, path: PathBuf, format: Option<&str>, times: Option<PathBuf>) -> PyResult<Self> {
        let format = format.map(format_arg).transpose()?;
        let (inner, format) = py
            .detach(|| {
                let format = match format {
                    Some(f) => f,
                    None => detect_trajectory_format(&path)?.ok_or_else(|| unrecognised_trajectory(&path))?,
                };
                let options = ReadOptions { kitti_times_path: times, ..ReadOptions::default() };
                read_trajectory(&path, format, &options).map(|t| (t, format))
            })
            .py_err()?;
        Ok(Self { inner, format: Some(format) })
    }

    /// A trajectory from (N,) increasing times in seconds, (N, 3) positions in metres and (N, 4)
    /// unit quaternions `world_from_body` in (x, y, z, w) order.
    #[new]
    fn new(
        times_s: &Bound<'_, PyAny>,
        positions_m: &Bound<'_, PyAny>,
        quaternions_xyzw: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let times = f64_vec_arg(times_s, "times_s")?;
        let positions = points_arg(positions_m, "positions_m")?;
        let quats = crate::arrays::rows_arg(quaternions_xyzw, "quaternions_xyzw", 4)?;
        if positions.as_slice().len() != times.len() || quats.len() != 4 * times.len() {
            return Err(raise(
                "InvalidInputError",
                format!(
                    "{} times need as many positions and quaternions, got {} and {}",
                    times.len(),
                    positions.as_slice().len(),
                    quats.len() / 4
                ),
            ));
        }
        let poses = positions
            .as_slice()
            .iter()
            .zip(quats.chunks_exact(4))
            .map(|(&p, q)| Pose::new(DQuat::from_xyzw(q[0], q[1], q[2], q[3]).normalize(), p))
            .collect();
        Ok(Self { inner: LibTrajectory::new(times, poses).py_err()?, format: None })
    }

    /// `world_from_body` at each time: an (N, 4, 4) float64 array (a (4, 4) one for a scalar).
    fn pose_at<'py>(&self, py: Python<'py>, times: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let scalar = times.extract::<f64>().is_ok();
        let times = f64_vec_arg(times, "times")?;
        let traj = &self.inner;
        let poses: Vec<Pose> =
            py.detach(|| times.iter().map(|&t| traj.world_from_body_at(t)).collect::<georay::Result<_>>()).py_err()?;
        let n = poses.len();
        let array = Array3::from_shape_vec((n, 4, 4), pose_rows(&poses))
            .map_err(|e| raise("Error", format!("internal shape error: {e}")))?
            .into_pyarray(py);
        if scalar {
            return array.get_item(0);
        }
        Ok(array.into_any())
    }

    /// The pose times, seconds: (N,) float64.
    #[getter]
    fn times_s<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.inner.times_s().to_vec().into_pyarray(py)
    }

    /// The poses' positions (`world_from_body` translations): (N, 3) float64 metres.
    #[getter]
    fn positions_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p: Vec<DVec3> = self.inner.poses().iter().map(|p| p.translation).collect();
        points_to_array(py, &p)
    }

    /// The poses' rotations `world_from_body` as (N, 4) unit quaternions (x, y, z, w).
    #[getter]
    fn quaternions_xyzw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q: Vec<f64> = self.inner.poses().iter().flat_map(|p| p.rotation.to_array()).collect();
        matrix_from_vec(py, q, 4)
    }

    /// Every pose as (N, 4, 4) `world_from_body` matrices.
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let n = self.inner.len();
        Ok(Array3::from_shape_vec((n, 4, 4), pose_rows(self.inner.poses()))
            .map_err(|e| raise("Error", format!("internal shape error: {e}")))?
            .into_pyarray(py))
    }

    /// (start, end) of the time span, seconds.
    #[getter]
    fn span_s(&self) -> Option<(f64, f64)> {
        self.inner.span_s()
    }

    /// The format the file was read as (None when built from arrays).
    #[getter]
    fn format(&self) -> Option<&'static str> {
        self.format.map(TrajectoryFormat::name)
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        match self.inner.span_s() {
            Some((a, b)) => format!("Trajectory({} poses, {a:.3}..{b:.3} s)", self.inner.len()),
            None => "Trajectory(empty)".into(),
        }
    }
}
