//! The calibration QC picture of one camera: its busiest image with true and backprojected check
//! points and magnified error vectors, above a bar chart of the mean error per image.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use georay_render::overlay::{draw_line, draw_marker, fill_rect, stroke_rect, Font, Marker, Rect};
use georay_render::RgbaImage;
use glam::{DVec2, Vec2};

use super::draw::{draw_label, font, load_image, overlay_px, paste, save_png, GREEN, MAGENTA, TEXT_PX, WHITE, YELLOW};
use super::snapshots::snapshot_name;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::qc::QcPair;
use crate::{Error, Result};

/// Width the camera's image is scaled to in the PNG, pixels (clamped to 1/4..3 times).
const PANEL_WIDTH_PX: f64 = 960.0;
/// Height of the bar chart under the image, pixels.
const CHART_HEIGHT_PX: u32 = 200;
/// Error vectors are drawn magnified so that the largest is about this long, pixels.
const VECTOR_TARGET_PX: f64 = 40.0;

/// What the two pixels of a [`QcPair`] are, for the picture's key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelKey {
    /// `true_px` (drawn as a green cross).
    pub reference: &'static str,
    /// `backprojected_px` (drawn as a magenta circle).
    pub compared: &'static str,
}

/// Truth mode: true pixel vs the delivered calibration's backprojection.
pub const TRUTH_KEY: PanelKey =
    PanelKey { reference: "true pixel (true calibration)", compared: "backprojected (delivered calibration)" };
/// Real data: the measured pixel vs the surveyed point projected with the delivered calibration.
pub const MEASURED_KEY: PanelKey =
    PanelKey { reference: "measured pixel", compared: "surveyed point projected (delivered calibration)" };

/// Writes `qc_<camera>.png` into `out_dir` for every camera of `catalog` with at least one pair
/// ([`camera_panel`]); returns the PNGs in camera order.
pub fn write_qc_pngs(catalog: &ImageCatalog, pairs: &[QcPair], out_dir: &Path) -> Result<Vec<PathBuf>> {
    write_keyed_qc_pngs(catalog, pairs, out_dir, &TRUTH_KEY)
}

/// [`write_qc_pngs`] with the key naming what the pixels are.
pub fn write_keyed_qc_pngs(
    catalog: &ImageCatalog,
    pairs: &[QcPair],
    out_dir: &Path,
    key: &PanelKey,
) -> Result<Vec<PathBuf>> {
    let font = font()?;
    let mut pngs = Vec::new();
    for (ci, camera) in catalog.cameras.iter().enumerate() {
        let mine: Vec<&QcPair> =
            pairs.iter().filter(|p| catalog.images.get(p.image_index).is_some_and(|i| i.camera_index == ci)).collect();
        if mine.is_empty() {
            continue;
        }
        let png = out_dir.join(format!("qc_{}", snapshot_name(&camera.name, "chart")).replace("_chart.png", ".png"));
        save_png(&png, &camera_panel(catalog, ci, &mine, &font, key)?)?;
        pngs.push(png);
    }
    Ok(pngs)
}

/// A magnification from 1, 2, 5 x 10^k that makes the largest error about VECTOR_TARGET_PX long.
fn magnification(max_error_px: f64) -> f64 {
    if max_error_px <= 0.0 || !max_error_px.is_finite() {
        return 1.0;
    }
    let want = (VECTOR_TARGET_PX / max_error_px).max(1.0);
    let decade = 10f64.powf(want.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).rfind(|m| *m <= want).unwrap_or(1.0)
}

/// The camera's picture: title, its image with the most pairs (true pixel green, backprojected
/// magenta, magnified error vector yellow, a key), and a bar chart of the mean error per image.
pub fn camera_panel(
    catalog: &ImageCatalog,
    ci: usize,
    pairs: &[&QcPair],
    font: &Font,
    key: &PanelKey,
) -> Result<RgbaImage> {
    let mut per_image: BTreeMap<usize, (usize, f64, f64)> = BTreeMap::new();
    for p in pairs {
        let e = per_image.entry(p.image_index).or_default();
        let error_px = p.true_px.distance(p.backprojected_px);
        *e = (e.0 + 1, e.1 + error_px, e.2.max(error_px));
    }
    // The image with the largest summed disagreement (ties: the first) shows the error best.
    let busiest = per_image.iter().rev().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map(|(i, _)| *i).unwrap_or(0);
    let camera =
        catalog.cameras.get(ci).ok_or_else(|| Error::InvalidInput(format!("no camera {ci} in the catalogue")))?;
    let file = &catalog
        .images
        .get(busiest)
        .ok_or_else(|| Error::InvalidInput(format!("image index {busiest} is not in the catalogue")))?
        .image;
    let width_px = f64::from(camera.camera.width_px.max(1));
    let scale = (PANEL_WIDTH_PX / width_px).clamp(0.25, 3.0);
    let photo = load_image(&camera.images_dir.join(file), scale)?;
    let title_h = 2 * TEXT_PX as u32 + 16;
    let canvas_w = photo.width.max(640);
    let mut canvas = RgbaImage::new(canvas_w, title_h + photo.height + CHART_HEIGHT_PX, [24, 24, 28, 255]);
    let x0 = (canvas_w - photo.width) / 2;
    paste(&mut canvas, &photo, x0, title_h);
    let (count, sum, max) = per_image.values().fold((0, 0.0, 0.0f64), |a, v| (a.0 + v.0, a.1 + v.1, a.2.max(v.2)));
    let title = format!(
        "camera {}: {count} check-point observations in {} images, mean {:.3} px, max {:.3} px",
        camera.name,
        per_image.len(),
        sum / count.max(1) as f64,
        max
    );
    draw_label(&mut canvas, font, &title, Vec2::new(6.0, 6.0), WHITE);
    let mine: Vec<_> = pairs.iter().filter(|p| p.image_index == busiest).collect();
    let worst = mine.iter().map(|p| p.true_px.distance(p.backprojected_px)).fold(0.0, f64::max);
    let k = magnification(worst * scale);
    let subtitle = format!("image {file} ({} points, worst {worst:.2} px); error vectors x{k}", mine.len());
    draw_label(&mut canvas, font, &subtitle, Vec2::new(6.0, TEXT_PX + 12.0), WHITE);
    let at = |px: DVec2| overlay_px(px * scale) + Vec2::new(x0 as f32, title_h as f32);
    for p in &mine {
        let (t, b) = (at(p.true_px), at(p.backprojected_px));
        draw_marker(&mut canvas, b, Marker::Circle, 12.0, MAGENTA);
        draw_marker(&mut canvas, t, Marker::Cross, 12.0, GREEN);
        draw_line(&mut canvas, t, t + (b - t) * k as f32, 2.0, YELLOW);
    }
    let key_x = x0 as f32 + 6.0;
    let key_y = (title_h + photo.height) as f32 - 3.0 * (TEXT_PX + 6.0) - 4.0;
    draw_label(&mut canvas, font, &format!("+ {}", key.reference), Vec2::new(key_x, key_y), GREEN);
    let bp_key = &format!("o {}", key.compared);
    draw_label(&mut canvas, font, bp_key, Vec2::new(key_x, key_y + TEXT_PX + 6.0), MAGENTA);
    let vec_key = format!("- error vector, magnified x{k}");
    draw_label(&mut canvas, font, &vec_key, Vec2::new(key_x, key_y + 2.0 * (TEXT_PX + 6.0)), YELLOW);
    bar_chart(&mut canvas, font, catalog, &per_image, title_h + photo.height, busiest);
    Ok(canvas)
}

/// Mean error per image (bars, in catalogue order; the pictured image highlighted) under `top`.
fn bar_chart(
    canvas: &mut RgbaImage,
    font: &Font,
    catalog: &ImageCatalog,
    per_image: &BTreeMap<usize, (usize, f64, f64)>,
    top: u32,
    highlighted: usize,
) {
    let (left, right, top_px, bottom) =
        (70i32, canvas.width as i32 - 20, top as i32 + 34, (top + CHART_HEIGHT_PX) as i32 - 30);
    let plot_h = (bottom - top_px).max(1);
    let y_max = per_image.values().map(|v| v.1 / v.0.max(1) as f64).fold(0.0, f64::max).max(1e-3) * 1.1;
    let heading = "mean pixel distance per image, px";
    draw_label(canvas, font, heading, Vec2::new(left as f32, top as f32 + 8.0), WHITE);
    stroke_rect(canvas, Rect::new(left, top_px, (right - left) as u32, plot_h as u32), 1, [160, 160, 160, 255]);
    let n = per_image.len().max(1) as i32;
    let slot = ((right - left) / n).max(1);
    for (j, (&index, v)) in per_image.iter().enumerate() {
        let mean = v.1 / v.0.max(1) as f64;
        let h = ((mean / y_max) * f64::from(plot_h)).round().max(1.0) as i32;
        let x = left + j as i32 * slot + slot / 6;
        let color = if index == highlighted { MAGENTA } else { [90, 170, 255, 255] };
        fill_rect(canvas, Rect::new(x, bottom - h, (slot * 2 / 3).max(1) as u32, h as u32), color);
        if slot >= 40 {
            let value = format!("{mean:.3}");
            draw_label(canvas, font, &value, Vec2::new(x as f32 + 2.0, (bottom - h) as f32 - TEXT_PX - 4.0), WHITE);
        }
    }
    let ymax_label = format!("{y_max:.3}");
    draw_label(canvas, font, &ymax_label, Vec2::new(4.0, top_px as f32), WHITE);
    draw_label(canvas, font, "0", Vec2::new(40.0, bottom as f32 - TEXT_PX), WHITE);
    let name = |i: Option<(&usize, &(usize, f64, f64))>| {
        i.and_then(|(i, _)| catalog.images.get(*i)).map_or(String::new(), |image| image.image.clone())
    };
    draw_label(canvas, font, &name(per_image.iter().next()), Vec2::new(left as f32, bottom as f32 + 6.0), WHITE);
    let last = name(per_image.iter().next_back());
    let (w, _) = font.measure(&last, TEXT_PX);
    draw_label(canvas, font, &last, Vec2::new(right as f32 - w, bottom as f32 + 6.0), WHITE);
}
