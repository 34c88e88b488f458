//! `objects(project, detections, out, ...)`: 3D positions of 2D detections from the synchronised
//! LiDAR and the merged object map, as `georay objects PROJECT.toml --detections DIR --out DIR
//! --no-views` (the views need the renderer; `render_points` draws from the returned map).

use std::path::PathBuf;

use georay::geometry::geodesy::{Geodetic, MappingFrame};
use georay::objects::associate::AssociationOptions;
use georay::objects::detections_load::{load_detections, LoadOptions};
use georay::objects::object_map::{merge_observations, MergeOptions};
use georay::objects::project_run::{observe_project, ObserveOptions};
use georay::objects::summary::{write_map_files, write_summary, RunReport};
use pyo3::prelude::*;

use crate::device::resolve;
use crate::errors::{raise, IntoPy};
use crate::project::Project;

fn check_options(central_fraction: f64, tau_min_m: f64, tau_relative: f64, sync_window_s: f64) -> PyResult<()> {
    // The CLI's bounds on the same values.
    if !(central_fraction > 0.0 && central_fraction <= 1.0) {
        return Err(raise("InvalidInputError", format!("central_fraction must be in (0, 1], got {central_fraction}")));
    }
    if !(tau_min_m >= 0.0 && tau_relative >= 0.0 && tau_min_m.is_finite() && tau_relative.is_finite()) {
        return Err(raise("InvalidInputError", "tau_min_m and tau_relative must be finite and >= 0"));
    }
    if !(sync_window_s > 0.0 && sync_window_s.is_finite()) {
        return Err(raise("InvalidInputError", format!("sync_window_s must be > 0, got {sync_window_s}")));
    }
    Ok(())
}

/// Places every detection of `detections` (georay JSON, YOLO txt with `names`, or COCO results
/// with `coco_annotations`; a folder or one file) with the project's synchronised LiDAR: median
/// depth of the points in the box's central region, points within tau = max(tau_min_m,
/// tau_relative * depth), coordinate-wise median; repeated observations merged per class. Writes
/// objects.csv, objects.geojson (when the mapping frame is known: the project's, or
/// `frame_origin` = (lat, lon, h) for local ENU), observations.csv and summary.json into `out`.
/// A detection the synchronised scan (+-`sync_window_s`) leaves without support is placed from
/// the points within `support_window_s` (0 = off), as the CLI does.
/// Returns the summary (the CLI's `--json` object) with `"map"`: the merged objects (id, class,
/// position_world, observations, spread_m, first/last time, confirmed, ...). With no detection
/// placed `summary["with_lidar_support"]` is 0 (the CLI exits 4 for it).
#[pyfunction]
#[pyo3(signature = (
    project, detections, out, *, names = None, coco_annotations = None, central_fraction = 0.5, tau_min_m = 0.5,
    tau_relative = 0.1, min_points = 3, size_correction = true, sync_window_s = 0.05, support_window_s = 0.25,
    min_confidence = 0.0,
    min_observations = 2, frame_origin = None, backend = "auto"
))]
#[allow(clippy::too_many_arguments)]
pub fn objects<'py>(
    py: Python<'py>,
    project: &Project,
    detections: PathBuf,
    out: PathBuf,
    names: Option<PathBuf>,
    coco_annotations: Option<PathBuf>,
    central_fraction: f64,
    tau_min_m: f64,
    tau_relative: f64,
    min_points: usize,
    size_correction: bool,
    sync_window_s: f64,
    support_window_s: f64,
    min_confidence: f64,
    min_observations: usize,
    frame_origin: Option<(f64, f64, f64)>,
    backend: &str,
) -> PyResult<Bound<'py, PyAny>> {
    check_options(central_fraction, tau_min_m, tau_relative, sync_window_s)?;
    if !(support_window_s >= 0.0 && support_window_s.is_finite()) {
        return Err(raise(
            "InvalidInputError",
            format!("support_window_s must be >= 0 (0 = off), got {support_window_s}"),
        ));
    }
    if let Some((lat, lon, h)) = frame_origin {
        if !(lat.is_finite() && lon.is_finite() && h.is_finite()) {
            return Err(raise("InvalidInputError", format!("frame_origin must be finite, got {frame_origin:?}")));
        }
    }
    let options = ObserveOptions {
        association: AssociationOptions { central_fraction, tau_min_m, tau_relative, min_points, size_correction },
        sync_half_window_s: sync_window_s,
        min_confidence,
        support_half_window_s: support_window_s,
    };
    let merge = MergeOptions { min_observations, ..MergeOptions::default() };
    let load = LoadOptions { names, coco_annotations };
    let lib_project = &project.inner;
    let trajectory = project.trajectory.get().inner.clone();
    let (summary, map) = py.detach(|| -> PyResult<_> {
        let resolved = resolve(backend)?;
        let run = || -> georay::Result<_> {
            georay::io::check_output_dir(&out)?;
            std::fs::create_dir_all(&out).map_err(|e| georay::Error::io(&out, e))?;
            let loaded = load_detections(&detections, &load)?;
            let run = observe_project(lib_project, &trajectory, &loaded, resolved, &options)?;
            let objects = merge_observations(&run.observations, &merge);
            let frame = lib_project.trajectory.frame.mapping_frame().or_else(|| {
                frame_origin.map(|(lat, lon, h)| MappingFrame::LocalEnu { origin: Geodetic::from_degrees(lat, lon, h) })
            });
            let (files, mut extra) = write_map_files(&out, &objects, frame)?;
            extra["sync"] = serde_json::json!(run.sync);
            let report = RunReport {
                observations: &run.observations,
                objects: &objects,
                warnings: &run.warnings,
                backend: format!("{:?}", resolved.compute()),
                options: &options,
            };
            let summary = write_summary(&out, &report, files, &extra)?;
            Ok((summary, objects))
        };
        run().py_err()
    })?;
    let mut summary = summary;
    summary["map"] = serde_json::to_value(&map).map_err(|e| raise("Error", format!("cannot convert the map: {e}")))?;
    crate::json::to_py(py, &summary)
}
