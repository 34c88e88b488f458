//! `register(source_xyz, target_xyz, **options) -> RegistrationResult`: the library's multi-scale
//! ICP with the CLI's options and defaults (`georay register`).

use georay::geometry::Pose;
use georay::registration::{
    register as lib_register, IcpConfig, IcpMethod, MultiScaleConfig, OutlierConfig, RegistrationResult as Lib,
    RegistrationTimings, COARSE_CORRESPONDENCE_PER_VOXEL,
};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::arrays::{points_arg, pose_arg, pose_to_array};
use crate::device::resolve;
use crate::errors::{raise, IntoPy};

/// The outcome of `register`, as small_gicp's and Open3D's results give it.
#[pyclass(module = "georay", frozen)]
pub struct RegistrationResult {
    inner: Lib,
    timings: RegistrationTimings,
    backend: &'static str,
}

#[pymethods]
impl RegistrationResult {
    /// 4x4 float64 `target_from_source`: maps source points into the target frame.
    #[getter]
    fn target_from_source<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_array(py, &self.inner.target_from_source)
    }

    /// Fraction of (downsampled) source points with a correspondence at the final pose.
    #[getter]
    fn fitness(&self) -> f64 {
        self.inner.fitness
    }

    /// RMS point-to-point distance of those correspondences, metres.
    #[getter]
    fn inlier_rmse(&self) -> f64 {
        self.inner.inlier_rmse_m
    }

    /// True when the last scale's step fell below both convergence thresholds.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// True when the geometry leaves a direction unconstrained (a corridor's axis, one plane).
    #[getter]
    fn degenerate(&self) -> bool {
        self.inner.degenerate
    }

    /// ICP iterations, summed over the scales.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Correspondences at the final pose.
    #[getter]
    fn correspondences(&self) -> usize {
        self.inner.correspondences
    }

    /// `"cpu"` or `"gpu"`: where the ICP iterations ran.
    #[getter]
    fn backend(&self) -> &'static str {
        self.backend
    }

    /// Everything, as the CLI's `register --json` `result` and `timings` objects (plain types).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = serde_json::json!({
            "result": self.inner, "timings": self.timings, "backend": self.backend,
        });
        crate::json::to_py(py, &value)
    }

    fn __repr__(&self) -> String {
        format!(
            "RegistrationResult(fitness={:.4}, inlier_rmse={:.4} m, iterations={}, converged={}, degenerate={})",
            self.inner.fitness,
            self.inner.inlier_rmse_m,
            self.inner.iterations,
            self.inner.converged,
            self.inner.degenerate
        )
    }
}

/// Registers `source_xyz` onto `target_xyz` ((N, 3) float64 arrays, borrowed without a copy when
/// C-contiguous) by multi-scale ICP (voxel edges 2.5, 1.5, 1.0 x `voxel_m`), as `georay register`
/// does with the same options and defaults. `init` is a 4x4 initial `target_from_source`.
/// `coarse_correspondence_per_voxel` None = the CLI's default (the coarser stages' reach).
/// `backend` "cpu" | "gpu" | "auto". The GIL is released while it runs. A run that did not
/// converge is returned with `converged=False` (the CLI exits 4 for it).
#[pyfunction]
#[pyo3(signature = (
    source_xyz, target_xyz, *, init = None, method = "plane", voxel_m = 0.25, correspondence_per_voxel = 3.0,
    coarse_correspondence_per_voxel = None, max_iterations = 50, huber_m = None,
    outlier_std = 3.0, backend = "auto"
))]
#[allow(clippy::too_many_arguments)]
pub fn register(
    py: Python<'_>,
    source_xyz: &Bound<'_, PyAny>,
    target_xyz: &Bound<'_, PyAny>,
    init: Option<&Bound<'_, PyAny>>,
    method: &str,
    voxel_m: f64,
    correspondence_per_voxel: f64,
    coarse_correspondence_per_voxel: Option<f64>,
    max_iterations: usize,
    huber_m: Option<f64>,
    outlier_std: f64,
    backend: &str,
) -> PyResult<RegistrationResult> {
    let source = points_arg(source_xyz, "source_xyz")?;
    let target = points_arg(target_xyz, "target_xyz")?;
    let init = init.map(|m| pose_arg(m, "init")).transpose()?.unwrap_or(Pose::IDENTITY);
    let config = config(
        method,
        voxel_m,
        correspondence_per_voxel,
        coarse_correspondence_per_voxel.unwrap_or(COARSE_CORRESPONDENCE_PER_VOXEL),
        max_iterations,
        huber_m,
        outlier_std,
    )?;
    let (source, target) = (source.as_slice(), target.as_slice());
    let (registration, backend) = py.detach(|| {
        let resolved = resolve(backend)?;
        let name = if resolved.kernel_device().is_some() { "gpu" } else { "cpu" };
        lib_register(source, target, init, &config, resolved).py_err().map(|r| (r, name))
    })?;
    Ok(RegistrationResult { inner: registration.result, timings: registration.timings, backend })
}

/// The multi-scale configuration of `georay register`'s flags (the CLI's mapping).
pub fn config(
    method: &str,
    voxel_m: f64,
    correspondence_per_voxel: f64,
    coarse_correspondence_per_voxel: f64,
    max_iterations: usize,
    huber_m: Option<f64>,
    outlier_std: f64,
) -> PyResult<MultiScaleConfig> {
    let method = match method {
        "plane" => IcpMethod::PointToPlane,
        "point" => IcpMethod::PointToPoint,
        _ => return Err(raise("InvalidInputError", format!("method must be \"plane\" or \"point\", got {method:?}"))),
    };
    Ok(MultiScaleConfig {
        voxel_m,
        correspondence_per_voxel,
        coarse_correspondence_per_voxel,
        icp: IcpConfig { method, huber_delta_m: huber_m, max_iterations, ..IcpConfig::default() },
        outliers: (outlier_std > 0.0).then_some(OutlierConfig { std_ratio: outlier_std, ..OutlierConfig::default() }),
        ..MultiScaleConfig::default()
    })
}

/// `register()`'s defaults.
pub fn default_config() -> PyResult<MultiScaleConfig> {
    config("plane", 0.25, 3.0, COARSE_CORRESPONDENCE_PER_VOXEL, 50, None, 3.0)
}
