//! Detections meet the project's images: matched by camera + file name, frame id (file stem,
//! numeric-aware) or timestamp; boxes scaled (YOLO), checked against the image and clipped. Every
//! problem is a counted warning, listed in the summary.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::classes::builtin_class;
use super::detections::Detection;
use super::detections_load::LoadedDetections;
use crate::fusion::image_catalog::ImageCatalog;
use crate::{Error, Result};

/// A detection entry's time matches an image within this, seconds.
pub const TIME_MATCH_TOLERANCE_S: f64 = 1e-3;

/// Counted problems with the input (none is fatal; each is reported).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Warnings {
    /// Boxes entirely outside the image (skipped).
    pub boxes_outside_image: u64,
    /// Boxes of zero (or negative) width or height, before or after clipping (skipped).
    pub zero_area_boxes: u64,
    /// Boxes partly outside the image (clipped to it and kept).
    pub boxes_clipped: u64,
    /// Boxes below the confidence threshold (skipped).
    pub below_min_confidence: u64,
    /// Classes no class table knows (skipped), with counts.
    pub unknown_classes: BTreeMap<String, u64>,
    /// Class ids no names file names (YOLO / COCO; skipped), with counts.
    pub unknown_class_ids: BTreeMap<u64, u64>,
    /// Detection entries that name no image of the project (skipped).
    pub images_not_in_project: Vec<String>,
    /// Images with detections but no LiDAR point within the synchronisation window: their
    /// detections are "no LiDAR support".
    pub images_without_scan: Vec<String>,
}

impl Warnings {
    /// Total count of warned items.
    pub fn total(&self) -> u64 {
        self.boxes_outside_image
            + self.zero_area_boxes
            + self.boxes_clipped
            + self.below_min_confidence
            + self.unknown_classes.values().sum::<u64>()
            + self.unknown_class_ids.values().sum::<u64>()
            + self.images_not_in_project.len() as u64
            + self.images_without_scan.len() as u64
    }
}

/// Clip `d` to a `width x height` image: None (and counted) when outside or of zero area.
pub fn checked_box(d: &Detection, width_px: u32, height_px: u32, warnings: &mut Warnings) -> Option<Detection> {
    let [x1, y1, x2, y2] = d.box_px;
    if x2 <= x1 || y2 <= y1 {
        warnings.zero_area_boxes += 1;
        return None;
    }
    let (w, h) = (f64::from(width_px), f64::from(height_px));
    let clipped = [x1.max(0.0), y1.max(0.0), x2.min(w), y2.min(h)];
    if clipped[0] >= w || clipped[1] >= h || clipped[2] <= 0.0 || clipped[3] <= 0.0 {
        warnings.boxes_outside_image += 1;
        return None;
    }
    if clipped[2] <= clipped[0] || clipped[3] <= clipped[1] {
        warnings.zero_area_boxes += 1;
        return None;
    }
    if clipped != d.box_px {
        warnings.boxes_clipped += 1;
    }
    Some(Detection { box_px: clipped, ..d.clone() })
}

fn stem(name: &str) -> &str {
    Path::new(name).file_stem().and_then(|s| s.to_str()).unwrap_or(name)
}

/// Frame ids equal as text, or as integers when both are (7 == "000007").
pub fn same_frame(a: &str, b: &str) -> bool {
    a == b || matches!((a.parse::<u64>(), b.parse::<u64>()), (Ok(x), Ok(y)) if x == y)
}

/// Detections per catalogue image index (ascending), checked and clipped; classes outside the
/// class table and boxes below `min_confidence` skipped and counted.
pub fn match_detections(
    catalog: &ImageCatalog,
    loaded: &LoadedDetections,
    min_confidence: f64,
    warnings: &mut Warnings,
) -> Result<BTreeMap<usize, Vec<Detection>>> {
    warnings.unknown_class_ids.clone_from(&loaded.unknown_class_ids);
    let mut out: BTreeMap<usize, Vec<Detection>> = BTreeMap::new();
    for raw in &loaded.images {
        let e = &raw.entry;
        if let Some(c) = &e.camera {
            if !catalog.cameras.iter().any(|cam| &cam.name == c) {
                return Err(Error::format(
                    &raw.source,
                    None,
                    format!("{}: camera {c:?} is not in the project ({})", e.label(), camera_names(catalog)),
                ));
            }
        }
        let candidates: Vec<usize> = (0..catalog.images.len())
            .filter(|&i| e.camera.as_ref().is_none_or(|c| *c == catalog.cameras[catalog.images[i].camera_index].name))
            .filter(|&i| {
                let im = &catalog.images[i];
                match (&e.image, &e.frame, e.time_s) {
                    (Some(name), _, _) => im.image == *name,
                    (None, Some(frame), _) => same_frame(stem(&im.image), frame),
                    (None, None, Some(t)) => (im.trajectory_time_s - t).abs() <= TIME_MATCH_TOLERANCE_S,
                    _ => false,
                }
            })
            .collect();
        let index = match candidates.as_slice() {
            [] => {
                warnings.images_not_in_project.push(e.label());
                continue;
            }
            [one] => *one,
            many => {
                let names: Vec<String> = many
                    .iter()
                    .map(|&i| {
                        format!("{}/{}", catalog.cameras[catalog.images[i].camera_index].name, catalog.images[i].image)
                    })
                    .collect();
                return Err(Error::format(
                    &raw.source,
                    None,
                    format!(
                        "{} matches {} images ({}): name the camera (a sub-folder per camera, or \"camera\")",
                        e.label(),
                        many.len(),
                        names.join(", ")
                    ),
                ));
            }
        };
        let camera = &catalog.cameras[catalog.images[index].camera_index].camera;
        let (w, h) = (camera.width_px, camera.height_px);
        if let (Some(ew), Some(eh)) = (e.width_px, e.height_px) {
            if (ew, eh) != (w, h) {
                return Err(Error::format(
                    &raw.source,
                    None,
                    format!("{}: boxes refer to a {ew} x {eh} image, the camera's is {w} x {h}", e.label()),
                ));
            }
        }
        let list = out.entry(index).or_default();
        for d in &e.detections {
            let mut d = d.clone();
            if raw.normalized {
                let (fw, fh) = (f64::from(w), f64::from(h));
                d.box_px = [d.box_px[0] * fw, d.box_px[1] * fh, d.box_px[2] * fw, d.box_px[3] * fh];
            }
            if d.confidence < min_confidence {
                warnings.below_min_confidence += 1;
                continue;
            }
            if builtin_class(&d.class).is_none() {
                *warnings.unknown_classes.entry(d.class.clone()).or_default() += 1;
                continue;
            }
            if let Some(d) = checked_box(&d, w, h, warnings) {
                list.push(d);
            }
        }
    }
    Ok(out)
}

fn camera_names(catalog: &ImageCatalog) -> String {
    catalog.cameras.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
}
