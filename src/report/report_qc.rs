//! The report's calibration QC section: measured check points (QC on real data) when a
//! check-point file with observations is given or lies beside the project, else the simulator's
//! truth when `ground_truth/` is there; per-camera pictures and a gallery of check points.

use std::path::{Path, PathBuf};

use georay_render::overlay::{draw_marker, Font, Marker};
use georay_render::RgbaImage;
use glam::{DVec2, Vec2};
use serde::Serialize;

use super::draw::{draw_label, load_image, overlay_px, save_png, GREEN, MAGENTA, WHITE};
use super::qc_panel::{write_keyed_qc_pngs, PanelKey, MEASURED_KEY, TRUTH_KEY};
use super::report_figure::Figure;
use crate::fusion::check_point_file::read_check_point_file;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::qc::{calibration_qc, qc_pairs, sim_qc_inputs, QcOptions, QcPair, QcReport};
use crate::fusion::qc_observed::{observed_qc, ObservedQcOptions, ObservedQcReport};
use crate::Result;

/// Check points shown in the gallery, at most.
pub const GALLERY_ITEMS: usize = 8;
/// Half-size of a gallery crop around the point, image pixels; crops are drawn 2x.
const CROP_HALF_PX: i64 = 60;

/// One gallery picture: a check point in one image.
#[derive(Debug, Clone, Serialize)]
pub struct GalleryItem {
    pub point: String,
    /// `camera/image`.
    pub image: String,
    /// Measured (or true) pixel.
    pub reference_px: DVec2,
    /// Projected (or backprojected) pixel.
    pub compared_px: DVec2,
    pub distance_px: f64,
    pub figure: Figure,
}

/// Calibration QC of one project.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationSection {
    /// `check_points` (measured pixels, no truth read), `truth` (simulator) or `none`.
    pub mode: String,
    /// The check-point file or truth folder used.
    pub source: Option<PathBuf>,
    /// Why there is no QC (mode `none`).
    pub note: Option<String>,
    pub check_points: Option<ObservedQcReport>,
    pub truth: Option<QcReport>,
    pub figures: Vec<Figure>,
    pub gallery: Vec<GalleryItem>,
}

/// QC of `project_path` (its delivered `catalog`): the given or beside-the-project
/// `check_points.json` with observations, else the truth beside it, else none (with the reason).
pub fn calibration_section(
    project_path: &Path,
    catalog: &ImageCatalog,
    check_points: Option<&Path>,
    out: &Path,
    stem: &str,
    font: &Font,
) -> Result<CalibrationSection> {
    let beside = project_path.parent().unwrap_or(Path::new("."));
    let file = match check_points {
        Some(p) => Some(read_check_point_file(p)?),
        None if beside.join("check_points.json").is_file() => {
            Some(read_check_point_file(&beside.join("check_points.json"))?)
        }
        None => None,
    };
    let dir = out.join(format!("figures/{stem}_qc"));
    let mut section = CalibrationSection {
        mode: "none".into(),
        source: None,
        note: None,
        check_points: None,
        truth: None,
        figures: Vec::new(),
        gallery: Vec::new(),
    };
    let (pairs, names, key) = if let Some(file) = file.as_ref().filter(|f| f.has_observations) {
        let report = observed_qc(file, catalog, &ObservedQcOptions::default())?;
        let names: Vec<String> =
            report.residuals.iter().filter(|r| r.pixel_projected.is_some()).map(|r| r.point.clone()).collect();
        let pairs = report.pixel_pairs();
        section.mode = "check_points".into();
        section.source = Some(file.path.clone());
        section.check_points = Some(report);
        (pairs, names, MEASURED_KEY)
    } else if beside.join("ground_truth/calibration_true.json").is_file() {
        let (delivered, truth, lane_corners) = sim_qc_inputs(project_path)?;
        // A given file of 3D points only replaces the lane corners.
        let points = file.map_or(lane_corners, |f| f.check_points());
        if points.is_empty() {
            section.note = Some(
                "simulated dataset (ground_truth/) without check points: only the corridor scene paints the lane \
                 dashes used as truth check points; give a check-point file (--check-points)"
                    .into(),
            );
            return Ok(section);
        }
        let options = QcOptions::default();
        section.truth = Some(calibration_qc(&delivered, &truth, &points, &options)?);
        let mut pairs = Vec::new();
        let mut names = Vec::new();
        // Per point, so each pair keeps its point's name.
        for p in &points {
            let mine = qc_pairs(&delivered, &truth, std::slice::from_ref(p), &options)?.pairs;
            names.extend(std::iter::repeat_n(p.name.clone(), mine.len()));
            pairs.extend(mine);
        }
        section.mode = "truth".into();
        section.source = Some(beside.join("ground_truth"));
        (pairs, names, TRUTH_KEY)
    } else {
        section.note = Some("no check-point file with observations (--check-points, or check_points.json beside the project) and no ground_truth/ beside the project".into());
        return Ok(section);
    };
    for png in write_keyed_qc_pngs(catalog, &pairs, &dir, &key)? {
        let image = load_image(&png, 1.0)?;
        let rel = png.strip_prefix(out).unwrap_or(&png).to_string_lossy().into_owned();
        let camera =
            png.file_stem().map(|s| s.to_string_lossy().trim_start_matches("qc_").to_string()).unwrap_or_default();
        let caption = camera_caption(&section, &camera, &key);
        section.figures.push(Figure::new(&rel, caption, &image));
    }
    section.gallery = gallery(catalog, &pairs, &names, &key, out, stem, font)?;
    Ok(section)
}

fn camera_caption(section: &CalibrationSection, camera: &str, key: &PanelKey) -> String {
    let what = format!("green +: {}, magenta o: {}", key.reference, key.compared);
    if let Some(c) = section.check_points.as_ref().and_then(|r| r.cameras.iter().find(|c| c.camera == camera)) {
        return format!(
            "Camera {camera}: {} observations in {} images, mean {:.3} px, RMS {:.3} px, max {:.3} px ({what}).",
            c.stats.observations, c.images, c.stats.mean_px, c.stats.rms_px, c.stats.max_px
        );
    }
    if let Some(c) = section.truth.as_ref().and_then(|r| r.cameras.iter().find(|c| c.camera == camera)) {
        return format!(
            "Camera {camera}: {} observations in {} images, mean {:.3} px, max {:.3} px ({what}).",
            c.observations, c.images, c.mean_error_px, c.max_error_px
        );
    }
    format!("Camera {camera} ({what}).")
}

/// Up to [`GALLERY_ITEMS`] distinct points, the one with the largest distance first, each in its
/// image where it is farthest off: a 2x crop with both pixels marked.
fn gallery(
    catalog: &ImageCatalog,
    pairs: &[QcPair],
    names: &[String],
    key: &PanelKey,
    out: &Path,
    stem: &str,
    font: &Font,
) -> Result<Vec<GalleryItem>> {
    let mut order: Vec<usize> = (0..pairs.len()).collect();
    let distance = |i: usize| pairs[i].true_px.distance(pairs[i].backprojected_px);
    order.sort_by(|&a, &b| distance(b).total_cmp(&distance(a)).then(a.cmp(&b)));
    let mut seen = std::collections::HashSet::new();
    let mut items = Vec::new();
    for i in order {
        if items.len() == GALLERY_ITEMS {
            break;
        }
        if !seen.insert(names[i].as_str()) {
            continue;
        }
        let pair = &pairs[i];
        let Some(path) = catalog.image_path(pair.image_index) else { continue };
        let photo = load_image(&path, 1.0)?;
        let mut tile = crop_2x(&photo, pair.true_px);
        let origin = pair.true_px.round() - DVec2::splat(CROP_HALF_PX as f64);
        let at = |px: DVec2| overlay_px((px - origin) * 2.0) + Vec2::splat(0.5);
        draw_marker(&mut tile, at(pair.backprojected_px), Marker::Circle, 16.0, MAGENTA);
        draw_marker(&mut tile, at(pair.true_px), Marker::Cross, 16.0, GREEN);
        let image = format!(
            "{}/{}",
            catalog.cameras[catalog.images[pair.image_index].camera_index].name, catalog.images[pair.image_index].image
        );
        draw_label(&mut tile, font, &format!("{:.2} px", distance(i)), Vec2::new(4.0, 4.0), WHITE);
        let file = format!("figures/{stem}_gallery_{}.png", items.len());
        save_png(&out.join(&file), &tile)?;
        let caption = format!(
            "{} in {image}: {} ({:.1}, {:.1}), {} ({:.1}, {:.1}), {:.2} px apart (2x crop).",
            names[i],
            key.reference,
            pair.true_px.x,
            pair.true_px.y,
            key.compared,
            pair.backprojected_px.x,
            pair.backprojected_px.y,
            distance(i)
        );
        items.push(GalleryItem {
            point: names[i].clone(),
            image,
            reference_px: pair.true_px,
            compared_px: pair.backprojected_px,
            distance_px: distance(i),
            figure: Figure::new(&file, caption, &tile),
        });
    }
    Ok(items)
}

/// A (2 * CROP_HALF_PX)^2 crop centred on `center`, scaled 2x (nearest); outside the photo is dark.
fn crop_2x(photo: &RgbaImage, center: DVec2) -> RgbaImage {
    let side = (2 * CROP_HALF_PX) as u32;
    let (cx, cy) = (center.x.round() as i64, center.y.round() as i64);
    let mut tile = RgbaImage::new(2 * side, 2 * side, [30, 30, 30, 255]);
    for y in 0..2 * side {
        for x in 0..2 * side {
            let (sx, sy) = (cx - CROP_HALF_PX + i64::from(x / 2), cy - CROP_HALF_PX + i64::from(y / 2));
            if let (Ok(sx), Ok(sy)) = (u32::try_from(sx), u32::try_from(sy)) {
                if let Some(p) = photo.pixel(sx, sy) {
                    tile.set_pixel(x, y, p);
                }
            }
        }
    }
    tile
}
