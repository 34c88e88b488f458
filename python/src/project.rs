//! `georay.Project` (a project TOML with its trajectory and image catalogue) and the fusion calls
//! on it: `colorize`, `backproject`, `intersect`, as `georay colorize | backproject | intersect`.

use std::path::PathBuf;

use georay::fusion::backproject::{backproject_in, BackprojectOptions};
use georay::fusion::colorize::{colorize_file, ColorizeOptions};
use georay::fusion::colorize_blend::ColorPolicy;
use georay::fusion::depth_map::DepthTolerance;
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::intersect::{intersect as lib_intersect, IntersectOptions, Observation};
use georay::fusion::sensors::{camera_from_spec, project_trajectory};
use georay::project::Project as LibProject;
use glam::{DVec2, DVec3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::camera::Camera;
use crate::device::resolve;
use crate::errors::{raise, IntoPy};
use crate::trajectory::Trajectory;

/// A project file (TOML): trajectory, LiDAR files, cameras and their images, loaded once.
#[pyclass(module = "georay", frozen)]
pub struct Project {
    pub(crate) path: PathBuf,
    pub(crate) inner: LibProject,
    pub(crate) trajectory: Py<Trajectory>,
    catalog: ImageCatalog,
}

#[pymethods]
impl Project {
    /// Loads and validates a project TOML, its trajectory and its image lists (as every CLI
    /// command does on its PROJECT argument).
    #[staticmethod]
    fn open(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (inner, trajectory, catalog) = py
            .detach(|| -> georay::Result<_> {
                let project = LibProject::load(&path)?;
                let trajectory = project_trajectory(&project)?;
                let catalog = ImageCatalog::from_project(&project, &trajectory)?;
                Ok((project, trajectory, catalog))
            })
            .py_err()?;
        let trajectory = Py::new(py, Trajectory { inner: trajectory, format: None })?;
        Ok(Self { path, inner, trajectory, catalog })
    }

    /// The project file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The platform trajectory (`world_from_body`).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Py<Trajectory> {
        self.trajectory.clone_ref(py)
    }

    /// Every LiDAR file of the project, in order.
    #[getter]
    fn lidar_files(&self) -> Vec<PathBuf> {
        self.inner.lidars.iter().flat_map(|l| l.paths.clone()).collect()
    }

    /// The cameras by name.
    #[getter]
    fn cameras<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for spec in &self.inner.cameras {
            let camera = camera_from_spec(&spec.name, &spec.model).py_err()?;
            out.set_item(&spec.name, Camera { inner: camera })?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Project({}, {} cameras, {} LiDARs)",
            self.path.display(),
            self.inner.cameras.len(),
            self.inner.lidars.len()
        )
    }
}

fn policy_arg(name: &str) -> PyResult<ColorPolicy> {
    <ColorPolicy as clap::ValueEnum>::from_str(name, true).map_err(|_| {
        let names: Vec<String> = <ColorPolicy as clap::ValueEnum>::value_variants()
            .iter()
            .filter_map(|v| clap::ValueEnum::to_possible_value(v).map(|p| p.get_name().to_string()))
            .collect();
        raise("InvalidInputError", format!("policy must be one of {}, got {name:?}", names.join(", ")))
    })
}

/// Colours `input` (default: the project's first LiDAR file) from the project's images with
/// occlusion testing and writes `output` (LAS/LAZ with RGB, `image_id`, `view_count`), as
/// `georay colorize` does with the same options and defaults. Returns the summary (the CLI's
/// `--json` object, `diagnosis` included when under half the points were coloured).
/// `backface_test=False` is `--no-backface-test`; `solve_exposure` reads the input twice.
#[pyfunction]
#[pyo3(signature = (
    project, input, output, *, policy = "medoid", chunk_points = None, time_window_s = 4.0, occluder_window_s = 2.0,
    splat_radius_px = 3, max_incidence_deg = None, depth_tolerance_m = None, depth_tolerance_relative = None,
    depth_test = true, normalize_exposure = false, solve_exposure = false, backface_test = true,
    backface_min_cos = 0.0, uncolored_rgb = (0, 0, 0), backend = "auto"
))]
#[allow(clippy::too_many_arguments)]
pub fn colorize<'py>(
    py: Python<'py>,
    project: &Project,
    input: Option<PathBuf>,
    output: PathBuf,
    policy: &str,
    chunk_points: Option<usize>,
    time_window_s: f64,
    occluder_window_s: f64,
    splat_radius_px: u32,
    max_incidence_deg: Option<f64>,
    depth_tolerance_m: Option<f64>,
    depth_tolerance_relative: Option<f64>,
    depth_test: bool,
    normalize_exposure: bool,
    solve_exposure: bool,
    backface_test: bool,
    backface_min_cos: f64,
    uncolored_rgb: (u8, u8, u8),
    backend: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let defaults = ColorizeOptions::default();
    let options = ColorizeOptions {
        policy: policy_arg(policy)?,
        chunk_points: chunk_points.unwrap_or(defaults.chunk_points),
        time_window_s,
        occluder_window_s,
        splat_radius_px,
        max_incidence_deg: max_incidence_deg.unwrap_or(defaults.max_incidence_deg),
        depth_tolerance: DepthTolerance {
            absolute_m: depth_tolerance_m.unwrap_or(defaults.depth_tolerance.absolute_m),
            relative: depth_tolerance_relative.unwrap_or(defaults.depth_tolerance.relative),
        },
        depth_test,
        normalize_exposure,
        solve_exposure,
        backface_min_cos: backface_test.then_some(backface_min_cos),
        uncolored_rgb: [uncolored_rgb.0, uncolored_rgb.1, uncolored_rgb.2],
    };
    let lib_project = &project.inner;
    let summary = py.detach(|| -> PyResult<_> {
        let input = match input {
            Some(p) => p,
            None => lib_project.lidars.first().and_then(|l| l.paths.first()).cloned().ok_or_else(|| {
                raise("ConfigError", format!("{}: no LiDAR file in the project; pass input", project.path.display()))
            })?,
        };
        georay::io::check_output(&output, &[&project.path, &input]).py_err()?;
        let resolved = resolve(backend)?;
        colorize_file(lib_project, &input, &output, &options, resolved, &mut |_, _| {}).py_err()
    })?;
    crate::json::serialize(py, &summary)
}

/// Every image of the project that sees `point` (mapping frame, 3 floats), nearest first: a list
/// of dicts `{camera, image, time_s, pixel, distance_m, depth_m, image_index}` (the CLI's
/// `backproject --json` hits).
#[pyfunction]
#[pyo3(signature = (project, point, *, max_range_m = 100.0))]
pub fn backproject<'py>(
    py: Python<'py>,
    project: &Project,
    point: (f64, f64, f64),
    max_range_m: f64,
) -> PyResult<Bound<'py, PyList>> {
    let p = DVec3::new(point.0, point.1, point.2);
    if !p.is_finite() {
        return Err(raise("InvalidInputError", format!("point must be finite, got {point:?}")));
    }
    let options = BackprojectOptions { max_range_m, ..Default::default() };
    let catalog = &project.catalog;
    let result = py.detach(|| backproject_in(catalog, p, &options)).py_err()?;
    let list = PyList::empty(py);
    for hit in &result.hits {
        list.append(crate::json::serialize(py, hit)?)?;
    }
    Ok(list)
}

/// One observation: `"CAMERA/IMAGE:U,V"` (the CLI's `--obs`) or `(camera, image, (u, v))`.
fn observation_arg(obj: &Bound<'_, PyAny>) -> PyResult<Observation> {
    if let Ok(text) = obj.extract::<String>() {
        return Observation::parse(&text).py_err();
    }
    let (camera, image, (u, v)): (String, String, (f64, f64)) = obj.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "an observation is \"CAMERA/IMAGE:U,V\" or a tuple (camera, image, (u, v))",
        )
    })?;
    if !(u.is_finite() && v.is_finite()) || camera.is_empty() || image.is_empty() {
        return Err(raise("InvalidInputError", format!("observation ({camera:?}, {image:?}, ({u}, {v})) is invalid")));
    }
    Ok(Observation { camera, image, pixel: DVec2::new(u, v) })
}

/// Least-squares intersection of pixel observations in two or more images: a `georay.Result` with
/// `point_in_world`, per-ray residuals (`rays`), `std_dev_m` and `covariance_m2` (when
/// `pixel_sigma_px` is given), `intersection_angle_rad`, `degenerate`... (the CLI's
/// `intersect --json`).
#[pyfunction]
#[pyo3(signature = (project, observations, *, pixel_sigma_px = None))]
pub fn intersect(
    py: Python<'_>,
    project: &Project,
    observations: &Bound<'_, PyAny>,
    pixel_sigma_px: Option<f64>,
) -> PyResult<crate::result::Result> {
    let observations =
        observations.try_iter()?.map(|o| observation_arg(&o?)).collect::<PyResult<Vec<Observation>>>()?;
    let options = IntersectOptions { pixel_sigma_px, ..Default::default() };
    let catalog = &project.catalog;
    let result = py.detach(|| lib_intersect(catalog, &observations, &options)).py_err()?;
    crate::result::Result::from_serialize(py, "intersect", &result)
}
