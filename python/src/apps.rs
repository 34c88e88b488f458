//! The applications over fusion: `lanes(...)` (lane markings, widths and ROIs, as `georay lanes
//! extract`) and `plots(...)` (per-plot statistics of every dataset, as `georay plots`' stats).

use std::path::PathBuf;

use georay::apps::lanes::extract::extract_lanes;
use georay::apps::lanes::LaneOptions;
use georay::apps::plots::datasets::load_datasets;
use georay::apps::plots::layout::{Layout, LayoutCrs};
use georay::apps::plots::stats::{plot_stats, PlotStatsOptions};
use georay::apps::plots::stats_output::{write_stats, DatasetStats};
use georay::project::Project as LibProject;
use pyo3::prelude::*;

use crate::errors::{raise, IntoPy};

/// Extracts lane markings, widths every 20 cm and narrow / ambiguous ROIs from the project's LiDAR
/// intensity, writing `rois.json`, `rois.geojson`, `lanes.json`, `marking_points.laz` and
/// `summary.json` into `out`, as `georay lanes extract` does with the same options. Returns a dict
/// `{"summary": ..., "rois": [...]}`; with no lane found `summary["lane_samples"]` is 0 (the CLI
/// exits 4 for it).
#[pyfunction]
#[pyo3(signature = (project, out, *, lidar = None, narrow_ft = 11.0, chunk_points = 1 << 20, max_range_m = 30.0, marking_threshold = 2.0))]
#[allow(clippy::too_many_arguments)]
pub fn lanes<'py>(
    py: Python<'py>,
    project: PathBuf,
    out: PathBuf,
    lidar: Option<String>,
    narrow_ft: f64,
    chunk_points: usize,
    max_range_m: f64,
    marking_threshold: f64,
) -> PyResult<Bound<'py, PyAny>> {
    if !(narrow_ft.is_finite() && narrow_ft > 0.0) {
        return Err(raise("InvalidInputError", format!("narrow_ft must be positive, got {narrow_ft}")));
    }
    let options = LaneOptions {
        chunk_points,
        max_range_m,
        marking_threshold,
        narrow_threshold_m: narrow_ft * 0.3048,
        ..LaneOptions::default()
    };
    let found = py
        .detach(|| -> georay::Result<_> {
            georay::io::check_output_dir(&out)?;
            let project = LibProject::load(&project)?;
            extract_lanes(&project, lidar.as_deref(), &out, &options, &mut |_, _| {})
        })
        .py_err()?;
    let value = serde_json::json!({ "summary": found.summary, "rois": found.rois });
    crate::json::to_py(py, &value)
}

/// Statistics of every plot of `layout` (GeoJSON or corners CSV) in every project (one per date
/// and platform, one mapping frame): points, density, canopy cover, ground height and canopy
/// height percentiles. `layout_epsg` or `layout_frame` ("wgs84" | "mapping") give its CRS as
/// `georay plots` does (a corners CSV needs one). Writes `stats.csv` and `stats.json` into `out`
/// when given. Returns the list of per-dataset dicts of `stats.json`.
#[pyfunction]
#[pyo3(signature = (projects, layout, *, layout_epsg = None, layout_frame = None, canopy_min_height_m = 0.05, ground_cell_m = 1.0, out = None))]
#[allow(clippy::too_many_arguments)]
pub fn plots<'py>(
    py: Python<'py>,
    projects: Vec<PathBuf>,
    layout: PathBuf,
    layout_epsg: Option<u16>,
    layout_frame: Option<&str>,
    canopy_min_height_m: f64,
    ground_cell_m: f64,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    if projects.is_empty() {
        return Err(raise("InvalidInputError", "plots needs at least one project"));
    }
    if !(ground_cell_m.is_finite() && ground_cell_m > 0.0 && canopy_min_height_m.is_finite()) {
        return Err(raise("InvalidInputError", "ground_cell_m must be positive and canopy_min_height_m finite"));
    }
    let is_csv = layout.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let crs = match (layout_epsg, layout_frame) {
        (Some(_), Some(_)) => return Err(raise("InvalidInputError", "give layout_epsg or layout_frame, not both")),
        (Some(4326), None) | (None, Some("wgs84")) => LayoutCrs::Wgs84,
        (Some(code), None) => LayoutCrs::Epsg(code),
        (None, Some("mapping")) => LayoutCrs::Mapping,
        (None, Some(other)) => {
            return Err(raise(
                "InvalidInputError",
                format!("layout_frame must be \"wgs84\" or \"mapping\", got {other:?}"),
            ))
        }
        (None, None) if is_csv => {
            return Err(raise(
                "ConfigError",
                format!(
                    "{}: a corners CSV says nothing of its CRS: give layout_epsg=CODE, layout_frame=\"wgs84\" or \
                     layout_frame=\"mapping\"",
                    layout.display()
                ),
            ))
        }
        (None, None) => LayoutCrs::Wgs84,
    };
    let options = PlotStatsOptions { ground_cell_m, canopy_min_height_m, ..Default::default() };
    let stats = py
        .detach(|| -> georay::Result<Vec<DatasetStats>> {
            if let Some(dir) = &out {
                georay::io::check_output_dir(dir)?;
            }
            let (datasets, frame) = load_datasets(&projects)?;
            let layout = Layout::load(&layout, crs, frame)?;
            let mut stats = Vec::with_capacity(datasets.len());
            for d in &datasets {
                let plots = plot_stats(&layout, &d.lidar_files(), &options)?;
                stats.push(DatasetStats {
                    dataset: d.name.clone(),
                    date: d.date.clone(),
                    platform: d.platform.clone(),
                    plots,
                });
            }
            if let Some(dir) = &out {
                std::fs::create_dir_all(dir).map_err(|e| georay::Error::io(dir, e))?;
                write_stats(dir, &stats)?;
            }
            Ok(stats)
        })
        .py_err()?;
    crate::json::serialize(py, &stats)
}
