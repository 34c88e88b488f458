//! A plot trial surveyed on several dates by both platforms (UAV and tractor): one dataset and
//! project per date and platform, all in one mapping frame (the same local ENU), plants growing
//! between dates and some plots sampled destructively; the truth (plot polygons, also as the
//! `layout.geojson` a user would bring, and the plant rows of every date) beside them.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use super::config::{PlotsPlatform, SimConfig};
use super::generate::generate;
use super::materials::hash3;
use super::outputs::{local_enu, write_json};
use super::plots::{plant_rows, plot_boundaries, PlantRow, PlotBoundary};
use crate::io::write_bytes_atomically;
use crate::project::{FrameSpec, Project};
use crate::{Error, Result};

/// Planting date of the simulated trial (days after planting count from it): 2026-05-01.
pub const PLANTING_DATE: (i64, u32, u32) = (2026, 5, 1);
/// Both platforms, in the order their datasets are written.
pub const PLATFORMS: [PlotsPlatform; 2] = [PlotsPlatform::Uav, PlotsPlatform::Tractor];
/// Default survey dates for `--dates N`: the first this many days after planting, then every
/// [`DEFAULT_DATE_STEP_DAYS`].
pub const DEFAULT_FIRST_DAY: f64 = 16.0;
/// Days between default survey dates.
pub const DEFAULT_DATE_STEP_DAYS: f64 = 14.0;
/// Every this-many-th plot (by a hash of its id) is sampled destructively.
const SAMPLED_ONE_IN: f64 = 4.0;

/// The default list of days after planting for `dates` surveys.
pub fn default_days_after_planting(dates: usize) -> Vec<f64> {
    (0..dates).map(|k| DEFAULT_FIRST_DAY + DEFAULT_DATE_STEP_DAYS * k as f64).collect()
}

/// One dataset of the series.
#[derive(Debug, Clone, Serialize)]
pub struct SeriesDataset {
    /// Dataset name in its project (`plots_<date>_<platform>`).
    pub name: String,
    /// Survey date, ISO 8601.
    pub date: String,
    pub days_after_planting: f64,
    pub platform: &'static str,
    /// Its project file.
    pub project: PathBuf,
    pub lidar_points: u64,
    pub images: u64,
}

/// One survey date of the truth: every plant row standing then and the plots sampled before it.
#[derive(Debug, Clone, Serialize)]
pub struct DateTruth {
    pub date: String,
    pub days_after_planting: f64,
    /// Plots whose plants were removed before this date.
    pub sampled_plot_ids: Vec<u32>,
    pub plant_rows: Vec<PlantRow>,
}

/// The truth of a series (`truth/plots.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SeriesTruth {
    /// Plot boundaries, mapping frame (local ENU about `origin_lat_lon_h`), metres.
    pub plots: Vec<PlotBoundary>,
    /// Geodetic origin of the mapping frame, degrees and metres.
    pub origin_lat_lon_h: [f64; 3],
    /// Index of the first date whose survey comes after the destructive sampling.
    pub sampled_from_date_index: Option<usize>,
    pub dates: Vec<DateTruth>,
}

/// What [`generate_plot_series`] wrote (also `series.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SeriesSummary {
    pub out_dir: PathBuf,
    /// The plot layout, GeoJSON in WGS84 longitude/latitude.
    pub layout: PathBuf,
    /// `truth/plots.json` and `truth/plant_rows.csv`.
    pub truth: Vec<PathBuf>,
    /// Date by date, UAV then tractor.
    pub datasets: Vec<SeriesDataset>,
}

/// ISO date `days` after `(year, month, day)` (proleptic Gregorian; civil-from-days arithmetic).
pub fn iso_date_after(start: (i64, u32, u32), days: i64) -> String {
    let days_from_civil = |y: i64, m: u32, d: u32| {
        let y = if m <= 2 { y - 1 } else { y };
        let era = y.div_euclid(400);
        let yoe = y - era * 400;
        let mp = (i64::from(m) + 9) % 12;
        let doy = (153 * mp + 2) / 5 + i64::from(d) - 1;
        let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        era * 146_097 + doe - 719_468
    };
    let z = days_from_civil(start.0, start.1, start.2) + days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The plots sampled destructively in a layout (about one in [`SAMPLED_ONE_IN`], chosen by a hash
/// of the id and the seed, at least one).
pub fn sampled_plot_ids(cfg: &SimConfig) -> Vec<u32> {
    let plots = plot_boundaries(&cfg.plots_config());
    let mut ids: Vec<u32> = plots
        .iter()
        .filter(|p| hash3(i64::from(p.id), 7, cfg.seed as i64) < 1.0 / SAMPLED_ONE_IN)
        .map(|p| p.id)
        .collect();
    if ids.is_empty() {
        ids.extend(plots.get(plots.len() / 2).map(|p| p.id));
    }
    ids
}

/// The simulation of date `k` (of `days_after_planting`) by `platform` in a series on `base`.
pub fn dataset_config(base: &SimConfig, days_after_planting: &[f64], k: usize, platform: PlotsPlatform) -> SimConfig {
    let n = days_after_planting.len();
    let sampled = if n >= 2 && k >= (n / 2).max(1) { sampled_plot_ids(base) } else { Vec::new() };
    let pi = PLATFORMS.iter().position(|p| *p == platform).unwrap_or(0);
    SimConfig {
        days_after_planting: days_after_planting.get(k).copied().unwrap_or(base.days_after_planting),
        plots_platform: platform,
        plots_removed_plot_ids: sampled,
        // Distinct survey times (two hours per date, one per platform) within the GPS week.
        start_time_s: base.start_time_s + 7200.0 * k as f64 + 3600.0 * pi as f64,
        ..base.clone()
    }
}

/// Write the series under `out_dir`: `<date>_<platform>/` (a full `georay sim` dataset with its
/// `project.toml`), `layout.geojson`, `truth/`, `series.json`. `days_after_planting` must be
/// finite, non-negative and increasing; the sampling happens before the middle date (from the
/// second date on), so with one date nothing is sampled.
pub fn generate_plot_series(
    base: &SimConfig,
    days_after_planting: &[f64],
    out_dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<SeriesSummary> {
    if days_after_planting.is_empty() {
        return Err(Error::InvalidInput("a plot series needs at least one date".into()));
    }
    if days_after_planting.iter().any(|d| !d.is_finite() || *d < 0.0) {
        return Err(Error::InvalidInput(format!("days after planting must be >= 0, got {days_after_planting:?}")));
    }
    if days_after_planting.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidInput(format!("days after planting must increase, got {days_after_planting:?}")));
    }
    let n = days_after_planting.len();
    let sampled_from = (n >= 2).then(|| (n / 2).max(1));
    let sampled = sampled_plot_ids(base);
    let mut datasets = Vec::new();
    let mut dates = Vec::new();
    for (k, &dap) in days_after_planting.iter().enumerate() {
        let date = iso_date_after(PLANTING_DATE, dap.floor() as i64);
        let removed = if sampled_from.is_some_and(|s| k >= s) { sampled.clone() } else { Vec::new() };
        for platform in PLATFORMS {
            let cfg = dataset_config(base, days_after_planting, k, platform);
            let name = format!("plots_{date}_{}", platform.name());
            let dir = out_dir.join(format!("{date}_{}", platform.name()));
            progress(&format!("date {}/{n} ({date}), {}", k + 1, platform.name()));
            let summary = generate(&cfg, &dir, &mut |_| {})?;
            restate_project(&summary.project, &name, platform, &date, base.origin_lat_lon_h)?;
            datasets.push(SeriesDataset {
                name,
                date: date.clone(),
                days_after_planting: dap,
                platform: platform.name(),
                project: summary.project,
                lidar_points: summary.lidar_points,
                images: summary.images,
            });
        }
        let cfg = SimConfig { days_after_planting: dap, ..base.clone() };
        dates.push(DateTruth {
            date,
            days_after_planting: dap,
            sampled_plot_ids: removed.clone(),
            plant_rows: plant_rows(&cfg.plots_config(), &removed),
        });
    }
    let truth = SeriesTruth {
        plots: plot_boundaries(&base.plots_config()),
        origin_lat_lon_h: base.origin_lat_lon_h,
        sampled_from_date_index: sampled_from,
        dates,
    };
    let truth_dir = out_dir.join("truth");
    std::fs::create_dir_all(&truth_dir).map_err(|e| Error::io(&truth_dir, e))?;
    let truth_json = truth_dir.join("plots.json");
    write_json(&truth_json, &truth)?;
    let rows_csv = truth_dir.join("plant_rows.csv");
    write_bytes_atomically(&rows_csv, plant_rows_csv(&truth).as_bytes())?;
    let layout = out_dir.join("layout.geojson");
    write_bytes_atomically(&layout, layout_geojson(&truth.plots, base.origin_lat_lon_h).as_bytes())?;
    let summary = SeriesSummary { out_dir: out_dir.to_path_buf(), layout, truth: vec![truth_json, rows_csv], datasets };
    write_json(&out_dir.join("series.json"), &summary)?;
    Ok(summary)
}

/// Names the dataset (name, platform, date) and states the mapping frame (the local ENU the
/// trajectory is written in) in a generated project file.
fn restate_project(path: &Path, name: &str, platform: PlotsPlatform, date: &str, origin: [f64; 3]) -> Result<()> {
    let mut project = Project::load(path)?;
    for dataset in &mut project.datasets {
        dataset.name = name.into();
        dataset.platform = platform.name().into();
        dataset.date = date.into();
    }
    project.trajectory.frame =
        FrameSpec::LocalEnu { origin_lat_deg: origin[0], origin_lon_deg: origin[1], origin_height_m: origin[2] };
    project.save(path)
}

/// `date,days_after_planting,plot_id,row,x_min_m,y_min_m,x_max_m,y_max_m,height_m`, one line per
/// standing plant row per date.
fn plant_rows_csv(truth: &SeriesTruth) -> String {
    let mut out = String::from("date,days_after_planting,plot_id,row,x_min_m,y_min_m,x_max_m,y_max_m,height_m\n");
    for d in &truth.dates {
        for r in &d.plant_rows {
            out.push_str(&format!(
                "{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
                d.date,
                d.days_after_planting,
                r.plot_id,
                r.row,
                r.min_m[0],
                r.min_m[1],
                r.max_m[0],
                r.max_m[1],
                r.height_m()
            ));
        }
    }
    out
}

/// RFC 7946 GeoJSON of the plots: WGS84 longitude, latitude (degrees, 11 decimals: ~1 um),
/// counter-clockwise closed rings, the id in `plot_id`.
pub fn layout_geojson(plots: &[PlotBoundary], origin_lat_lon_h: [f64; 3]) -> String {
    let enu = local_enu(origin_lat_lon_h);
    let features: Vec<String> = plots
        .iter()
        .map(|p| {
            let [x0, y0] = p.min_xy_m;
            let [x1, y1] = p.max_xy_m;
            let ring: Vec<String> = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
                .iter()
                .map(|&(x, y)| {
                    let g = enu.geodetic_from_enu(DVec3::new(x, y, 0.0));
                    format!("[{:.11},{:.11}]", g.longitude_rad.to_degrees(), g.latitude_rad.to_degrees())
                })
                .collect();
            format!(
                "{{\"type\":\"Feature\",\"properties\":{{\"plot_id\":\"{}\"}},\"geometry\":{{\"type\":\"Polygon\",\"coordinates\":[[{}]]}}}}",
                p.id,
                ring.join(",")
            )
        })
        .collect();
    format!("{{\"type\":\"FeatureCollection\",\"features\":[\n{}\n]}}\n", features.join(",\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_count_from_planting() {
        assert_eq!(iso_date_after(PLANTING_DATE, 0), "2026-05-01");
        assert_eq!(iso_date_after(PLANTING_DATE, 31), "2026-06-01");
        assert_eq!(iso_date_after(PLANTING_DATE, 245), "2027-01-01");
        assert_eq!(iso_date_after((2024, 2, 28), 1), "2024-02-29");
    }
}
