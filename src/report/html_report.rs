//! `georay report`: one self-contained folder (index.html, figures/*.png, report.json) over one or
//! more projects: dataset summary and maps, trajectory quality, calibration QC with a gallery, and
//! the outputs of long jobs given as files (colorized cloud, trajectory evaluation, lane ROIs, a plot
//! layout).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::draw::font;
use super::html_sections::report_html;
use super::report_accuracy::{sbet_accuracy, SbetAccuracy};
use super::report_dataset::{dataset_summary, trajectory_quality, DatasetSummary, TrajectoryQuality};
use super::report_figure::Figure;
use super::report_lanes::{lanes_section, LanesSection};
use super::report_maps::{write_maps, MapNumbers};
use super::report_odometry::{odometry_section, OdometrySection};
use super::report_outputs::{colorization_coverage, evaluation_section, ColorizationCoverage, EvaluationSection};
use super::report_plots::{plots_section, PlotsSection};
use super::report_qc::{calibration_section, CalibrationSection};
use crate::apps::plots::layout::LayoutCrs;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::sensors::project_trajectory;
use crate::gpu::GpuContext;
use crate::project::Project;
use crate::{Error, Result};

/// What to report on.
#[derive(Debug, Clone, Default)]
pub struct ReportInputs {
    /// Project files, one section each.
    pub projects: Vec<PathBuf>,
    /// Check-point file for every project (default: `check_points.json` beside each project).
    pub check_points: Option<PathBuf>,
    /// A `georay colorize` output.
    pub colorized: Option<PathBuf>,
    /// A `georay eval --json` output.
    pub eval_json: Option<PathBuf>,
    /// Lane ROIs (`georay lanes extract`'s rois.json or a hand-edited file) over the first project.
    pub rois: Option<PathBuf>,
    /// A plot layout (GeoJSON or corners CSV): the projects are the trial's datasets.
    pub layout: Option<PathBuf>,
    /// The layout's CRS (GeoJSON: WGS84 unless told).
    pub layout_crs: Option<LayoutCrs>,
    /// A `georay odometry` output folder.
    pub odometry: Option<PathBuf>,
}

/// Report settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportOptions {
    /// Points drawn in a top view at most (every k-th point; the density map counts all).
    pub max_points_drawn: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self { max_points_drawn: 2_000_000 }
    }
}

/// One project's sections.
#[derive(Debug, Clone, Serialize)]
pub struct ProjectSection {
    pub summary: DatasetSummary,
    pub maps: MapNumbers,
    pub map_figures: Vec<Figure>,
    pub trajectory: TrajectoryQuality,
    pub trajectory_figures: Vec<Figure>,
    /// The trajectory's accuracy file (smrmsg), when it has one.
    pub sbet_accuracy: Option<SbetAccuracy>,
    pub sbet_accuracy_note: Option<String>,
    pub calibration: CalibrationSection,
}

/// report.json: everything the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub georay_version: String,
    /// Why pictures that need a device are missing (no wgpu adapter), when they are.
    pub device_note: Option<String>,
    pub projects: Vec<ProjectSection>,
    pub colorization: Option<ColorizationCoverage>,
    pub evaluation: Option<EvaluationSection>,
    pub lanes: Option<LanesSection>,
    pub plots: Option<PlotsSection>,
    pub odometry: Option<OdometrySection>,
}

impl Report {
    /// The overall QC verdict: every project whose QC has a verdict passed (None: no verdict).
    pub fn qc_passed(&self) -> Option<bool> {
        let verdicts: Vec<bool> =
            self.projects.iter().filter_map(|p| p.calibration.check_points.as_ref().map(|c| c.passed)).collect();
        (!verdicts.is_empty()).then(|| verdicts.iter().all(|v| *v))
    }
}

/// What [`write_report`] wrote.
#[derive(Debug, Clone, Serialize)]
pub struct ReportFiles {
    pub index_html: PathBuf,
    pub report_json: PathBuf,
    pub figures: usize,
}

fn stem_of(path: &Path, k: usize) -> String {
    let stem = path
        .parent()
        .and_then(|p| p.file_name())
        .map_or_else(|| "project".into(), |s| s.to_string_lossy().into_owned());
    let clean: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    format!("p{k}_{clean}")
}

/// Build the report into `out` (created; existing files of the same names replaced, each
/// written atomically). `ctx`: the device for the pictures drawn with georay-render (top view,
/// colorized view); without one they are left out and `device_note` says why.
pub fn write_report(
    ctx: std::result::Result<&GpuContext, String>,
    inputs: &ReportInputs,
    options: &ReportOptions,
    out: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<(Report, ReportFiles)> {
    if inputs.projects.is_empty() {
        return Err(Error::InvalidInput("report: no project given".into()));
    }
    std::fs::create_dir_all(out.join("figures")).map_err(|e| Error::io(out, e))?;
    let font = font()?;
    let (ctx, device_note) = match ctx {
        Ok(c) => (Some(c), None),
        Err(why) => (None, Some(format!("top view and colorized picture left out: no wgpu device ({why})"))),
    };
    let mut projects = Vec::new();
    let mut first = None;
    for (k, path) in inputs.projects.iter().enumerate() {
        let stem = stem_of(path, k);
        progress(&format!("{}: reading the project", path.display()));
        let project = Project::load(path)?;
        let trajectory = project_trajectory(&project)?;
        let catalog = ImageCatalog::from_project(&project, &trajectory)?;
        let summary = dataset_summary(path, &project, &trajectory, &catalog)?;
        progress(&format!("{}: maps of {} points", path.display(), summary.points));
        let files: Vec<PathBuf> = project.lidars.iter().flat_map(|l| l.paths.iter().cloned()).collect();
        let (maps, map_figures) = write_maps(ctx, &files, &trajectory, out, &stem, options.max_points_drawn)?;
        progress(&format!("{}: trajectory quality", path.display()));
        let (quality, trajectory_figures) = trajectory_quality(&trajectory, out, &stem)?;
        let accuracy = sbet_accuracy(&project, out, &stem)?;
        let accuracy_note = accuracy.is_none().then(|| {
            "no accuracy file: name it with [trajectory] accuracy_path, or put the Applanix smrmsg*.out beside the \
             trajectory file"
                .to_string()
        });
        progress(&format!("{}: calibration QC", path.display()));
        let calibration = calibration_section(path, &catalog, inputs.check_points.as_deref(), out, &stem, &font)?;
        projects.push(ProjectSection {
            summary,
            maps,
            map_figures,
            trajectory: quality,
            trajectory_figures,
            sbet_accuracy: accuracy,
            sbet_accuracy_note: accuracy_note,
            calibration,
        });
        if first.is_none() {
            first = Some((project, trajectory, catalog));
        }
    }
    let colorization = match &inputs.colorized {
        Some(p) => {
            progress("colorization coverage");
            Some(colorization_coverage(ctx, p, first.as_ref().map(|f| &f.2), out)?)
        }
        None => None,
    };
    let evaluation = inputs.eval_json.as_deref().map(evaluation_section).transpose()?;
    let lanes = match (&inputs.rois, &first) {
        (Some(rois), Some((project, trajectory, catalog))) => {
            progress("lane ROIs");
            Some(lanes_section(ctx, project, trajectory, catalog, rois, out)?)
        }
        _ => None,
    };
    let plots = match &inputs.layout {
        Some(layout) => {
            let crs = match inputs.layout_crs {
                Some(crs) => crs,
                None if layout.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) => {
                    return Err(Error::InvalidInput(format!(
                        "{}: a corners CSV says nothing of its CRS: give its EPSG code (--layout-epsg)",
                        layout.display()
                    )))
                }
                None => LayoutCrs::Wgs84,
            };
            Some(plots_section(ctx, &inputs.projects, layout, crs, out, progress)?)
        }
        None => None,
    };
    let odometry = match &inputs.odometry {
        Some(dir) => {
            progress("odometry run");
            Some(odometry_section(dir, out)?)
        }
        None => None,
    };
    let report = Report {
        georay_version: env!("CARGO_PKG_VERSION").into(),
        device_note,
        projects,
        colorization,
        evaluation,
        lanes,
        plots,
        odometry,
    };
    let value = serde_json::to_value(&report).map_err(|e| Error::InvalidInput(format!("report.json: {e}")))?;
    let json_text =
        serde_json::to_string_pretty(&value).map_err(|e| Error::InvalidInput(format!("report.json: {e}")))?;
    let report_json = out.join("report.json");
    crate::io::write_bytes_atomically(&report_json, json_text.as_bytes())?;
    let index_html = out.join("index.html");
    crate::io::write_bytes_atomically(&index_html, report_html(&value).as_bytes())?;
    let figures = count_figures(&value);
    Ok((report, ReportFiles { index_html, report_json, figures }))
}

fn count_figures(value: &serde_json::Value) -> usize {
    match value {
        serde_json::Value::Object(map) => {
            usize::from(map.contains_key("caption") && map.contains_key("file"))
                + map.values().map(count_figures).sum::<usize>()
        }
        serde_json::Value::Array(list) => list.iter().map(count_figures).sum(),
        _ => 0,
    }
}
