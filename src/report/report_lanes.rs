//! The report's lane-ROI section (`georay report --rois FILE`): the ROIs of `georay lanes extract`
//! (or a hand-edited file) as a table in driving order, drawn as `georay lanes show` draws them: the
//! contact sheet and, for the first ROIs, the 3D view and the nearest image with its scale bars.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::lanes_show::show_rois;
use super::report_figure::Figure;
use crate::apps::lanes::extract::pick_lidar;
use crate::apps::lanes::roi_file::read_roi_file;
use crate::apps::lanes::rois::{Roi, RoiKind};
use crate::apps::lanes::station::StationLine;
use crate::apps::lanes::visibility::ViewOptions;
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::GpuContext;
use crate::project::Project;
use crate::trajectory::Trajectory;
use crate::Result;

/// ROIs whose 3D view and nearest image are shown as figures (all are in the table and the sheet).
pub const ROIS_DRAWN: usize = 6;
/// ROI points farther than this from the trajectory are refused (as `georay lanes show` does), m.
const ROAD_REACH_M: f64 = 15.0;

/// One ROI's row.
#[derive(Debug, Clone, Serialize)]
pub struct RoiRow {
    pub id: u32,
    pub kind: &'static str,
    pub lane: Option<i32>,
    pub station_start_m: f64,
    pub station_end_m: f64,
    pub length_m: f64,
    /// Narrowest and mean measured width, metres (None when the ROI has no width).
    pub min_width_m: Option<f64>,
    pub mean_width_m: Option<f64>,
    /// Images that see it (None when nothing was drawn: no device).
    pub images: Option<usize>,
}

/// The section.
#[derive(Debug, Clone, Serialize)]
pub struct LanesSection {
    pub file: PathBuf,
    pub rois: usize,
    pub narrow_lane_rois: usize,
    pub ambiguous_marking_rois: usize,
    pub narrow_lane_length_m: f64,
    pub ambiguous_marking_length_m: f64,
    /// Narrowest measured width over every ROI, metres.
    pub min_width_m: Option<f64>,
    /// ROIs no image sees (reported, not an error; None when nothing was drawn).
    pub rois_seen_by_no_image: Option<usize>,
    /// In driving order.
    pub list: Vec<RoiRow>,
    pub figures: Vec<Figure>,
    /// Why there are no pictures, when there are none.
    pub note: Option<String>,
}

fn row(roi: &Roi) -> RoiRow {
    let widths: Vec<f64> = roi.widths_m.iter().copied().filter(|w| w.is_finite()).collect();
    let min = widths.iter().copied().reduce(f64::min);
    let mean = (!widths.is_empty()).then(|| widths.iter().sum::<f64>() / widths.len() as f64);
    RoiRow {
        id: roi.id,
        kind: roi.kind.name(),
        lane: roi.lane,
        station_start_m: roi.station_m[0],
        station_end_m: roi.station_m[1],
        length_m: roi.station_m[1] - roi.station_m[0],
        min_width_m: min,
        mean_width_m: mean,
        images: None,
    }
}

/// The lane section of the report from `rois_path`, over the first project's LiDAR and images;
/// pictures go under `out/figures/lanes/` when there is a device.
pub fn lanes_section(
    ctx: Option<&GpuContext>,
    project: &Project,
    trajectory: &Trajectory,
    catalog: &ImageCatalog,
    rois_path: &Path,
    out: &Path,
) -> Result<LanesSection> {
    let station = StationLine::from_trajectory(trajectory, ROAD_REACH_M + 1.0)?;
    let mut rois = read_roi_file(rois_path, &station, ROAD_REACH_M)?;
    rois.sort_by(|a, b| a.station_m[0].total_cmp(&b.station_m[0]).then(a.id.cmp(&b.id)));
    let mut list: Vec<RoiRow> = rois.iter().map(row).collect();
    let length = |kind: RoiKind| -> f64 {
        rois.iter().filter(|r| r.kind == kind).map(|r| r.station_m[1] - r.station_m[0]).sum()
    };
    let count = |kind: RoiKind| rois.iter().filter(|r| r.kind == kind).count();
    let mut section = LanesSection {
        file: rois_path.to_path_buf(),
        rois: rois.len(),
        narrow_lane_rois: count(RoiKind::NarrowLane),
        ambiguous_marking_rois: count(RoiKind::AmbiguousMarking),
        narrow_lane_length_m: length(RoiKind::NarrowLane),
        ambiguous_marking_length_m: length(RoiKind::AmbiguousMarking),
        min_width_m: list.iter().filter_map(|r| r.min_width_m).reduce(f64::min),
        rois_seen_by_no_image: None,
        list: Vec::new(),
        figures: Vec::new(),
        note: None,
    };
    let Some(ctx) = ctx else {
        section.note = Some("ROI pictures left out: no wgpu device".into());
        section.list = list;
        return Ok(section);
    };
    if rois.is_empty() {
        section.note = Some(format!("{} holds no ROI: nothing flagged, nothing drawn", rois_path.display()));
        return Ok(section);
    }
    let lidar = pick_lidar(project, None)?;
    let dir = out.join("figures").join("lanes");
    std::fs::create_dir_all(&dir).map_err(|e| crate::Error::io(&dir, e))?;
    let index = show_rois(ctx, catalog, &lidar.paths, &rois, &dir, &ViewOptions::default(), &mut |_, _| {})?;
    for (r, entry) in list.iter_mut().zip(&index.rois) {
        r.images = Some(entry.images.len());
    }
    section.rois_seen_by_no_image = Some(index.rois_seen_by_no_image);
    let sheet_caption = format!(
        "Lane ROIs in driving order, each in the nearest image that sees it (else its 3D view): {} narrow-lane \
         ({:.1} m) and {} ambiguous-marking ({:.1} m); narrowest {}; {} seen by no image.",
        section.narrow_lane_rois,
        section.narrow_lane_length_m,
        section.ambiguous_marking_rois,
        section.ambiguous_marking_length_m,
        section.min_width_m.map_or("-".into(), |w| format!("{w:.3} m")),
        index.rois_seen_by_no_image
    );
    section.figures.push(Figure::from_png(out, &index.contact_sheet, sheet_caption)?);
    for (entry, r) in index.rois.iter().zip(&list).take(ROIS_DRAWN) {
        let what = format!(
            "ROI {} ({}, station {:.1}-{:.1} m, narrowest {})",
            r.id,
            r.kind,
            r.station_start_m,
            r.station_end_m,
            r.min_width_m.map_or("-".into(), |w| format!("{w:.3} m"))
        );
        let caption = format!("{what}: 3D view, ROI in red over the marking points.");
        section.figures.push(Figure::from_png(out, &entry.view_3d_png, caption)?);
        if let Some(nearest) = entry.images.iter().min_by(|a, b| a.view.distance_m.total_cmp(&b.view.distance_m)) {
            let caption = format!(
                "{what} in {}/{} at {:.1} m: start pair yellow, end pair green, scale bars coloured by width.",
                nearest.view.camera, nearest.view.image, nearest.view.distance_m
            );
            section.figures.push(Figure::from_png(out, &nearest.png, caption)?);
        }
    }
    section.list = list;
    Ok(section)
}
