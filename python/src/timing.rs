//! The same library work as `register` and `Camera.project`, timed in Rust with no Python in the
//! loop: the baseline of `benches/python_overhead.py` (private names; for the benchmark only).

use std::time::Instant;

use georay::fusion::project_batch::project_points_f64;
use georay::geometry::Pose;
use georay::registration::register;
use glam::DVec2;
use pyo3::prelude::*;

use crate::arrays::points_arg;
use crate::camera::Camera;
use crate::device::resolve;
use crate::errors::IntoPy;

/// Seconds of each of `repeats` library `register` calls on the clouds, with `register()`'s
/// defaults (the clouds read as `register` reads them, before the clock starts).
#[pyfunction]
#[pyo3(signature = (source_xyz, target_xyz, repeats, backend = "cpu"))]
pub fn _rust_register_s(
    py: Python<'_>,
    source_xyz: &Bound<'_, PyAny>,
    target_xyz: &Bound<'_, PyAny>,
    repeats: usize,
    backend: &str,
) -> PyResult<Vec<f64>> {
    // Borrowed as `register` borrows them (a copy here would change the allocator's state).
    let (source, target) = (points_arg(source_xyz, "source_xyz")?, points_arg(target_xyz, "target_xyz")?);
    let (source, target) = (source.as_slice(), target.as_slice());
    let resolved = resolve(backend)?;
    let config = crate::register::default_config()?;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                register(source, target, Pose::IDENTITY, &config, resolved).map(|_| start.elapsed().as_secs_f64())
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
    let points = points_arg(points, "points")?;
    let points = points.as_slice();
    let camera = camera.inner;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                // Allocated as the binding does (zeroed f64, viewed as DVec2): `vec![DVec2::ZERO; n]`
                // writes every element, `vec![0.0; n]` gets zeroed pages from the allocator.
                let mut pixels = vec![0.0f64; 2 * points.len()];
                let mut codes = vec![0u32; points.len()];
                let pixels_px: &mut [DVec2] = bytemuck::cast_slice_mut(&mut pixels);
                project_points_f64(&camera, &Pose::IDENTITY, points, pixels_px, &mut codes)?;
                std::hint::black_box((&pixels, &codes));
                Ok(start.elapsed().as_secs_f64())
            })
            .collect::<georay::Result<Vec<f64>>>()
    })
    .py_err()
}
