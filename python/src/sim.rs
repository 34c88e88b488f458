//! `simulate(out, ...)`: a synthetic dataset with exact ground truth (`georay sim`), e.g. the demo
//! corridor, to try everything on.

use std::path::PathBuf;

use georay::sim::{generate, SceneKind, SimConfig};
use pyo3::prelude::*;

use crate::errors::{raise, IntoPy};

/// Writes a synthetic mobile-mapping dataset into `out` (project.toml, LiDAR, images, trajectory,
/// KITTI scans, ground_truth/) as `georay sim` does; the defaults are the demo corridor's (120 m,
/// seed 1). `scene` "corridor" | "plots" | "lanes". Returns the summary (`project` is the
/// project file's path).
#[pyfunction]
#[pyo3(signature = (out, *, scene = "corridor", length_m = 120.0, seed = 1, lidar_noise_m = 0.0, boresight_error_deg = 0.0, exposure_sigma = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    out: PathBuf,
    scene: &str,
    length_m: f64,
    seed: u64,
    lidar_noise_m: f64,
    boresight_error_deg: f64,
    exposure_sigma: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let scene = match scene {
        "corridor" => SceneKind::Corridor,
        "plots" => SceneKind::Plots,
        "lanes" => SceneKind::Lanes,
        _ => return Err(raise("InvalidInputError", format!("scene must be corridor, plots or lanes, got {scene:?}"))),
    };
    // The CLI's own bounds on the same values (`georay sim`).
    if !(length_m.is_finite() && length_m >= 20.0) {
        return Err(raise("InvalidInputError", format!("length_m must be at least 20 m, got {length_m}")));
    }
    if !(exposure_sigma.is_finite() && (0.0..=2.0).contains(&exposure_sigma)) {
        return Err(raise("InvalidInputError", format!("exposure_sigma must be 0..2, got {exposure_sigma}")));
    }
    let config = SimConfig {
        scene,
        length_m,
        seed,
        lidar_range_sigma_m: lidar_noise_m,
        camera_boresight_error_deg: boresight_error_deg,
        image_exposure_sigma: exposure_sigma,
        ..SimConfig::default()
    };
    let summary = py
        .detach(|| -> georay::Result<_> {
            georay::io::check_output_dir(&out)?;
            generate(&config, &out, &mut |_| {})
        })
        .py_err()?;
    crate::json::serialize(py, &summary)
}
