//! The same library work as `register` and `Camera.project`, timed in Rust with no Python in the
//! loop: the baseline of `benches/python_overhead.py` (private names; for the benchmark only).

use std::time::Instant;

use georay::fusion::project_batch::project_points_f64;
use georay::geometry::Pose;
use georay::registration::register;
use glam::{DVec2, DVec3};
use pyo3::prelude::*;

use crate::arrays::points_arg;
use crate::camera::Camera;
use crate::device::resolve;
use crate::errors::IntoPy;

/// Seconds of each of `repeats` library `register` calls on the clouds, with `register()`'s
/// defaults (the clouds are converted once, before the clock starts).
#[pyfunction]
#[pyo3(signature = (source_xyz, target_xyz, repeats, backend = "cpu"))]
pub fn _rust_register_s(
    py: Python<'_>,
    source_xyz: &Bound<'_, PyAny>,
    target_xyz: &Bound<'_, PyAny>,
    repeats: usize,
    backend: &str,
) -> PyResult<Vec<f64>> {
    let source: Vec<DVec3> = points_arg(source_xyz, "source_xyz")?.as_slice().to_vec();
    let target: Vec<DVec3> = points_arg(target_xyz, "target_xyz")?.as_slice().to_vec();
    let resolved = resolve(backend)?;
    let config = crate::register::default_config()?;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                register(&source, &target, Pose::IDENTITY, &config, resolved).map(|_| start.elapsed().as_secs_f64())
            })
            .collect::<georay::Result<Vec<f64>>>()
    })
    .py_err()
}

/// Seconds of each of `repeats` library `project_points_f64` calls on `points` (camera frame),
/// output buffers allocated per call as a Rust caller would.
#[pyfunction]
pub fn _rust_project_s(
    py: Python<'_>,
    camera: &Camera,
    points: &Bound<'_, PyAny>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    let points: Vec<DVec3> = points_arg(points, "points")?.as_slice().to_vec();
    let camera = camera.inner;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                let mut pixels = vec![DVec2::ZERO; points.len()];
                let mut codes = vec![0u32; points.len()];
                project_points_f64(&camera, &Pose::IDENTITY, &points, &mut pixels, &mut codes)?;
                std::hint::black_box((&pixels, &codes));
                Ok(start.elapsed().as_secs_f64())
            })
            .collect::<georay::Result<Vec<f64>>>()
    })
    .py_err()
}
