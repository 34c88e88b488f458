//! KITTI 3D-object frames (image_2 + velodyne + calib + label_2) as an objects job: each frame is its
//! own scene (no poses: the "world" frame is the frame's Velodyne frame), label_2 boxes can serve as
//! detections, and the labels' 3D box centres are the truth.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use super::associate::{median, AssociationOptions};
use super::detections::{Detection, ImageDetections};
use super::detections_foreign::RawImageDetections;
use super::detections_load::LoadedDetections;
use super::matching::{match_detections, Warnings};
use super::observe::{observe_image, ImageContext, Observation};
use crate::camera::{BrownConrady, Camera, Intrinsics};
use crate::fusion::image_catalog::{CatalogCamera, CatalogImage, ImageCatalog};
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::io::{read_image_info, read_kitti_bin};
use crate::kernels::project_points::ProjectPointsPipeline;
use crate::project::KittiCalib;
use crate::{Error, Result};

/// The camera KITTI labels refer to (left colour, rectified).
pub const KITTI_CAMERA: &str = "image_2";

/// One line of a label_2 file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KittiLabel {
    pub class: String,
    /// `[x1, y1, x2, y2]`, pixels.
    pub box_px: [f64; 4],
    /// Height, width, length, metres.
    pub hwl_m: [f64; 3],
    /// Bottom centre of the 3D box, rectified camera 0 frame (y down), metres.
    pub location_m: DVec3,
    pub rotation_y_rad: f64,
}

impl KittiLabel {
    /// The 3D box centre in rectified camera 0: `h / 2` above the bottom centre (y points down).
    pub fn centre_in_camera0(&self) -> DVec3 {
        self.location_m - DVec3::new(0.0, 0.5 * self.hwl_m[0], 0.0)
    }
}

/// Read a label_2 file (15 fields per line; DontCare lines are kept, with their class).
pub fn read_labels(path: &Path) -> Result<Vec<KittiLabel>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 15 {
            return Err(Error::format(path, Some(i as u64 + 1), format!("expected 15 label fields, got {}", f.len())));
        }
        let mut v = [0.0f64; 14];
        for (k, s) in f[1..15].iter().enumerate() {
            v[k] = s.parse().map_err(|_| Error::format(path, Some(i as u64 + 1), format!("{s:?} is not a number")))?;
        }
        out.push(KittiLabel {
            class: f[0].to_string(),
            box_px: [v[3], v[4], v[5], v[6]],
            hwl_m: [v[7], v[8], v[9]],
            location_m: DVec3::new(v[10], v[11], v[12]),
            rotation_y_rad: v[13],
        });
    }
    Ok(out)
}

/// The frames of a KITTI object folder: ids of image_2/*.png with a velodyne .bin and calib .txt.
pub fn kitti_frame_ids(dir: &Path) -> Result<Vec<String>> {
    let images = dir.join(KITTI_CAMERA);
    let mut ids: Vec<String> = std::fs::read_dir(&images)
        .map_err(|e| Error::io(&images, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_string))
        .collect();
    ids.sort();
    for id in &ids {
        for p in [dir.join("velodyne").join(format!("{id}.bin")), dir.join("calib").join(format!("{id}.txt"))] {
            if !p.is_file() {
                return Err(Error::InvalidInput(format!("KITTI frame {id}: {} is missing", p.display())));
            }
        }
    }
    if ids.is_empty() {
        return Err(Error::InvalidInput(format!("no KITTI frame: {} holds no .png", images.display())));
    }
    Ok(ids)
}

/// label_2 boxes as detections (confidence 1), one entry per frame that has a label file.
pub fn label_detections(dir: &Path, ids: &[String]) -> Result<LoadedDetections> {
    let mut out = LoadedDetections::default();
    for id in ids {
        let path = dir.join("label_2").join(format!("{id}.txt"));
        if !path.is_file() {
            continue;
        }
        let detections = read_labels(&path)?
            .into_iter()
            .map(|l| Detection { class: l.class, confidence: 1.0, box_px: l.box_px })
            .collect();
        let entry = ImageDetections {
            camera: Some(KITTI_CAMERA.into()),
            frame: Some(id.clone()),
            detections,
            ..Default::default()
        };
        out.images.push(RawImageDetections { entry, normalized: false, source: path });
        out.files_read += 1;
    }
    Ok(out)
}

struct Frame {
    calib: KittiCalib,
    velodyne: PathBuf,
}

/// Observe `loaded` in the KITTI frames of `dir`: camera 2's rectified pinhole, the frame's scan.
pub fn observe_kitti(
    dir: &Path,
    loaded: &LoadedDetections,
    backend: ResolvedBackend<'_>,
    options: &AssociationOptions,
    min_confidence: f64,
) -> Result<(Vec<Observation>, Warnings)> {
    let ids = kitti_frame_ids(dir)?;
    let (mut cameras, mut images, mut frames) = (Vec::new(), Vec::new(), Vec::new());
    for (k, id) in ids.iter().enumerate() {
        let calib = KittiCalib::read(&dir.join("calib").join(format!("{id}.txt")))?;
        let image_name = format!("{id}.png");
        let info = read_image_info(&dir.join(KITTI_CAMERA).join(&image_name))?;
        let i = calib.intrinsics(2);
        let intrinsics = Intrinsics { fx: i.fx_px, fy: i.fy_px, cx: i.cx_px, cy: i.cy_px };
        let camera = Camera::pinhole(info.width_px, info.height_px, intrinsics, BrownConrady::default());
        let a = calib.camera_i_from_velodyne(2);
        let camera_from_world = Pose::from_mat3_translation(a.matrix3, a.translation);
        cameras.push(CatalogCamera {
            name: KITTI_CAMERA.into(),
            camera,
            images_dir: dir.join(KITTI_CAMERA),
            mask: None,
        });
        images.push(CatalogImage {
            camera_index: k,
            image: image_name,
            camera_time_s: k as f64,
            trajectory_time_s: k as f64,
            camera_from_world,
            center_in_world: camera_from_world.inverse().translation,
        });
        frames.push(Frame { calib, velodyne: dir.join("velodyne").join(format!("{id}.bin")) });
    }
    let catalog = ImageCatalog::new(cameras, images, 0)?;
    let mut warnings = Warnings::default();
    let matched = match_detections(&catalog, loaded, min_confidence, &mut warnings)?;
    let pipeline = match backend.kernel_device() {
        Some(ctx) => Some((ctx, ProjectPointsPipeline::new(ctx)?)),
        None => None,
    };
    let gpu = pipeline.as_ref().map(|(ctx, p)| (*ctx, p));
    let mut observations = Vec::new();
    for (index, detections) in &matched {
        let image = &catalog.images[*index];
        let frame = &frames[*index];
        let (chunk, _) = read_kitti_bin(&frame.velodyne)?;
        let ctx = ImageContext {
            camera_name: KITTI_CAMERA,
            image: &image.image,
            time_s: image.trajectory_time_s,
            camera: &catalog.cameras[image.camera_index].camera,
            camera_from_world: image.camera_from_world,
            lidar_from_world: Pose::IDENTITY,
        };
        let _ = &frame.calib;
        observations.extend(observe_image(gpu, &ctx, &chunk.positions_m, detections, options)?);
    }
    Ok((observations, warnings))
}

/// Errors of positions against the labels' 3D centres, per class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KittiClassErrors {
    pub class: String,
    pub count: usize,
    pub without_support: usize,
    /// Corrected-position error, metres: median and 90th percentile (nearest rank).
    pub median_m: f64,
    pub p90_m: f64,
    /// The same for the raw (visible-surface) positions.
    pub raw_median_m: f64,
    pub raw_p90_m: f64,
}

/// Nearest-rank percentile of an unsorted list (q in 0..1); NaN when empty.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

/// Compare observations (made from label_2 boxes) with the labels' centres, in camera 2's frame.
pub fn kitti_errors(dir: &Path, observations: &[Observation]) -> Result<Vec<KittiClassErrors>> {
    let mut per_class: std::collections::BTreeMap<String, (Vec<f64>, Vec<f64>, usize)> = Default::default();
    let mut cache: std::collections::HashMap<String, (Vec<KittiLabel>, DVec3)> = Default::default();
    for o in observations {
        if !cache.contains_key(&o.frame) {
            let labels = read_labels(&dir.join("label_2").join(format!("{}.txt", o.frame)))?;
            let calib = KittiCalib::read(&dir.join("calib").join(format!("{}.txt", o.frame)))?;
            cache.insert(o.frame.clone(), (labels, calib.camera_offset_m(2)));
        }
        let (labels, offset) = &cache[&o.frame];
        let Some(label) = labels.iter().find(|l| l.box_px == o.box_px) else { continue };
        let truth = label.centre_in_camera0() + *offset;
        let entry = per_class.entry(o.class.clone()).or_default();
        match (o.corrected, o.raw) {
            (Some(c), Some(r)) => {
                entry.0.push(c.camera.distance(truth));
                entry.1.push(r.camera.distance(truth));
            }
            _ => entry.2 += 1,
        }
    }
    Ok(per_class
        .into_iter()
        .map(|(class, (corrected, raw, without_support))| KittiClassErrors {
            count: corrected.len(),
            without_support,
            median_m: median(&mut corrected.clone()).unwrap_or(f64::NAN),
            p90_m: percentile(&corrected, 0.9),
            raw_median_m: median(&mut raw.clone()).unwrap_or(f64::NAN),
            raw_p90_m: percentile(&raw, 0.9),
            class,
        })
        .collect())
}
