//! Simulated 2D detections with exact 3D truth: the true boxes of the corridor's trees, poles,
//! traffic lights and hydrants in every image that sees them, with box noise, misses and false
//! positives, written as `detections/detections.json` (georay's format) beside the images, and the
//! objects' true positions in `ground_truth/object_map_truth.json`. Its noise has its own seed
//! stream, so every other output of the simulation stays byte for byte what it was.

use std::path::Path;

use glam::DVec3;
use serde::Serialize;

use super::noise::{gaussian, uniform};
use super::outputs::write_json;
use super::plane_grid::PlaneGrid;
use super::primitives::{Ray, Shape};
use super::scene::ObjectKind;
use super::stretch::TimeWindow;
use super::world::World;
use crate::objects::classes::Anchor;
use crate::objects::detections::{Detection, DetectionFile, ImageDetections};
use crate::Result;

/// Seed offset of the detection noise (apart from LiDAR, IMU and exposure streams).
const DETECTIONS_SEED_XOR: u64 = 0xDE7E_C710_0000_0001;

/// How the simulated detector errs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectorModel {
    /// 1-sigma noise of each box edge as a fraction of the box's size along that axis.
    pub edge_sigma_fraction: f64,
    /// Smallest edge noise, pixels.
    pub edge_sigma_min_px: f64,
    /// Probability that a visible object is not detected.
    pub miss_probability: f64,
    /// Probability of one false positive per image.
    pub false_positive_probability: f64,
    /// Objects farther than this (camera z) are not detected, metres.
    pub max_depth_m: f64,
    /// Fewer visible surface samples than this fraction: occluded or truncated, not detected.
    pub min_visible_fraction: f64,
    /// Smallest box detected, pixels (width, height).
    pub min_box_px: [f64; 2],
}

impl Default for DetectorModel {
    fn default() -> Self {
        Self {
            edge_sigma_fraction: 0.04,
            edge_sigma_min_px: 0.3,
            miss_probability: 0.1,
            false_positive_probability: 0.3,
            max_depth_m: 40.0,
            min_visible_fraction: 0.5,
            min_box_px: [4.0, 10.0],
        }
    }
}

/// A true object of the map.
#[derive(Debug, Clone, Serialize)]
pub struct TruthObject {
    /// Scene object id (a tree: its trunk's).
    pub id: u32,
    pub class: &'static str,
    /// Trunk / pole / hydrant axis at ground level, or the traffic-light housing centre.
    pub position_m: DVec3,
    pub anchor: Anchor,
    /// Images whose detector saw it (after misses).
    pub detections_emitted: usize,
    /// Images where it was visible (before misses).
    pub images_visible: usize,
    #[serde(skip)]
    shapes: Vec<(u32, Shape)>,
}

/// The truth file.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectMapTruth {
    pub detector: DetectorModel,
    pub objects: Vec<TruthObject>,
    pub false_positives: usize,
}

/// The detectable objects of the scene: a tree is its trunk and crown (one object).
pub fn truth_objects(world: &World) -> Vec<TruthObject> {
    let objects = &world.scene.objects;
    let mut out = Vec::new();
    for (i, o) in objects.iter().enumerate() {
        let (class, position_m, anchor, mut shapes) = match (o.kind, o.shape) {
            (ObjectKind::TreeTrunk, Shape::Cylinder { base_center, .. }) => {
                ("tree", base_center, Anchor::VerticalAxis, vec![(o.id, o.shape)])
            }
            (ObjectKind::Pole, Shape::Cylinder { base_center, .. }) => {
                ("pole", base_center, Anchor::VerticalAxis, vec![(o.id, o.shape)])
            }
            (ObjectKind::Hydrant, Shape::Cylinder { base_center, .. }) => {
                ("hydrant", base_center, Anchor::VerticalAxis, vec![(o.id, o.shape)])
            }
            (ObjectKind::TrafficLight, Shape::Box { min, max }) => {
                ("traffic_light", 0.5 * (min + max), Anchor::Centre, vec![(o.id, o.shape)])
            }
            _ => continue,
        };
        if class == "tree" {
            // The crown stands on the trunk's axis (added right after it).
            if let Some(crown) = objects[i + 1..].iter().find(|c| {
                c.kind == ObjectKind::TreeCrown
                    && matches!(c.shape, Shape::Sphere { center, .. } if center.truncate().distance(position_m.truncate()) < 1e-6)
            }) {
                shapes.push((crown.id, crown.shape));
            }
        }
        out.push(TruthObject { id: o.id, class, position_m, anchor, detections_emitted: 0, images_visible: 0, shapes });
    }
    out
}

/// Surface samples of a shape (silhouette-bounding rings and grids).
fn samples(shape: &Shape) -> Vec<DVec3> {
    let mut out = Vec::new();
    match *shape {
        Shape::Cylinder { base_center, radius_m, height_m } => {
            for k in 0..=8 {
                for a in 0..16 {
                    let phi = f64::from(a) * std::f64::consts::TAU / 16.0;
                    out.push(
                        base_center
                            + DVec3::new(radius_m * phi.cos(), radius_m * phi.sin(), height_m * f64::from(k) / 8.0),
                    );
                }
            }
        }
        Shape::Sphere { center, radius_m } => {
            for k in 0..=10 {
                let theta = std::f64::consts::PI * f64::from(k) / 10.0;
                for a in 0..16 {
                    let phi = f64::from(a) * std::f64::consts::TAU / 16.0;
                    out.push(
                        center + radius_m * DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()),
                    );
                }
            }
        }
        Shape::Box { min, max } => {
            for i in 0..=2 {
                for j in 0..=2 {
                    for k in 0..=2 {
                        if i == 1 && j == 1 && k == 1 {
                            continue;
                        }
                        let f = DVec3::new(f64::from(i), f64::from(j), f64::from(k)) * 0.5;
                        out.push(min + (max - min) * f);
                    }
                }
            }
        }
    }
    out
}

/// Write `detections/detections.json` and `ground_truth/object_map_truth.json` (corridor scenes);
/// `image_times[c]` are camera c's capture times, of which the images `keep` holds are detected.
pub fn write_simulated_detections(
    world: &World,
    seed: u64,
    out_dir: &Path,
    image_times: &[Vec<f64>],
    keep: TimeWindow,
) -> Result<ObjectMapTruth> {
    let model = DetectorModel::default();
    let seed = seed ^ DETECTIONS_SEED_XOR;
    let mut truth = truth_objects(world);
    let all_samples: Vec<Vec<DVec3>> =
        truth.iter().map(|t| t.shapes.iter().flat_map(|(_, s)| samples(s)).collect()).collect();
    // An object is detected only when every sample projects, so only when one (the first) is
    // within the camera's range: objects whose samples all lie beyond it are never looked at
    // (the grid holds positions; `reach_m` bounds a sample's distance from its object's position).
    let reach_m = truth
        .iter()
        .zip(&all_samples)
        .flat_map(|(t, s)| s.iter().map(move |p| p.distance(t.position_m)))
        .fold(0.0, f64::max);
    let max_range_m = world.cameras.iter().map(|c| c.camera.max_range_m).fold(0.0, f64::max);
    let radius_m = max_range_m + reach_m + 1e-3;
    let grid = radius_m.is_finite().then(|| PlaneGrid::new(radius_m, truth.iter().map(|t| t.position_m.truncate())));
    let (mut images, mut false_positives) = (Vec::new(), 0usize);
    for (ci, cam) in world.cameras.iter().enumerate() {
        let (w, h) = (f64::from(cam.camera.width_px), f64::from(cam.camera.height_px));
        let times = image_times.get(ci).map_or(&[][..], |v| v.as_slice());
        for (k, &t) in times.iter().enumerate().filter(|(_, &t)| keep.contains(t)) {
            let stream = ((ci as u64) << 32) | k as u64;
            let world_from_camera = world.motion.world_from_body(t) * cam.mounting.body_from_sensor();
            let camera_from_world = world_from_camera.inverse();
            let mut detections = Vec::new();
            let near = match &grid {
                Some(g) => g.near(world_from_camera.translation.truncate(), radius_m),
                None => (0..truth.len()).collect(),
            };
            for oi in near {
                let object = &mut truth[oi];
                let depth = camera_from_world.transform_point(object.position_m).z;
                if !(1.0..=model.max_depth_m).contains(&depth) {
                    continue;
                }
                let ids: Vec<u32> = object.shapes.iter().map(|(id, _)| *id).collect();
                let (mut lo, mut hi) = (glam::DVec2::splat(f64::INFINITY), glam::DVec2::splat(f64::NEG_INFINITY));
                // Visible samples of the whole object and of its first shape (a tree's trunk: the
                // part the map places, which must show).
                let (mut visible, mut anchor_visible, mut outside) = (0usize, 0usize, false);
                let anchor_samples = samples(&object.shapes[0].1).len();
                for (si, &p) in all_samples[oi].iter().enumerate() {
                    let Ok(px) = cam.camera.project(camera_from_world.transform_point(p)) else {
                        outside = true;
                        break;
                    };
                    lo = lo.min(px.pixel);
                    hi = hi.max(px.pixel);
                    let to = p - world_from_camera.translation;
                    let ray = Ray { origin: world_from_camera.translation, direction: to.normalize() };
                    if world.scene.cast(&ray, 1e-6, to.length() + 0.5).is_some_and(|hit| ids.contains(&hit.object_id)) {
                        visible += 1;
                        anchor_visible += usize::from(si < anchor_samples);
                    }
                }
                let box_px = [lo.x + 0.5, lo.y + 0.5, hi.x + 0.5, hi.y + 0.5];
                let (bw, bh) = (box_px[2] - box_px[0], box_px[3] - box_px[1]);
                // Truncated objects (partly outside the image) are not detected: their box centre
                // is not the object's.
                if outside
                    || (visible as f64) < model.min_visible_fraction * all_samples[oi].len() as f64
                    || (anchor_visible as f64) < model.min_visible_fraction * anchor_samples as f64
                    || bw < model.min_box_px[0]
                    || bh < model.min_box_px[1]
                {
                    continue;
                }
                object.images_visible += 1;
                let index = u64::from(object.id);
                if uniform(seed, stream, 8 * index) < model.miss_probability {
                    continue;
                }
                let noise = |e: u64, size: f64| {
                    (model.edge_sigma_fraction * size).max(model.edge_sigma_min_px)
                        * gaussian(seed, stream, 8 * index + 1 + e)
                };
                let noisy = [
                    box_px[0] + noise(0, bw),
                    box_px[1] + noise(1, bh),
                    box_px[2] + noise(2, bw),
                    box_px[3] + noise(3, bh),
                ];
                let clipped = [noisy[0].max(0.0), noisy[1].max(0.0), noisy[2].min(w), noisy[3].min(h)];
                let confidence = 0.55 + 0.4 * uniform(seed, stream, 8 * index + 6);
                detections.push(Detection {
                    class: object.class.into(),
                    confidence: round4(confidence),
                    box_px: clipped.map(round2),
                });
                object.detections_emitted += 1;
            }
            if uniform(seed, stream, 1) < model.false_positive_probability {
                let classes = ["tree", "pole", "traffic_light", "hydrant"];
                let class = classes[(uniform(seed, stream, 2) * 4.0) as usize % 4];
                let bw = 8.0 + 40.0 * uniform(seed, stream, 3);
                let bh = bw * (1.0 + 3.0 * uniform(seed, stream, 4));
                let x = (w - bw) * uniform(seed, stream, 5);
                let y = (h - bh).max(0.0) * uniform(seed, stream, 7);
                let confidence = 0.3 + 0.4 * uniform(seed, stream, 9);
                let box_px = [x, y, x + bw, (y + bh).min(h)].map(round2);
                detections.push(Detection { class: class.into(), confidence: round4(confidence), box_px });
                false_positives += 1;
            }
            images.push(ImageDetections {
                camera: Some(cam.name.clone()),
                image: Some(format!("{k:06}.png")),
                time_s: Some(t),
                width_px: Some(cam.camera.width_px),
                height_px: Some(cam.camera.height_px),
                detections,
                ..Default::default()
            });
        }
    }
    std::fs::create_dir_all(out_dir.join("detections")).map_err(|e| crate::Error::io(out_dir.join("detections"), e))?;
    DetectionFile::new(images).write(&out_dir.join("detections/detections.json"))?;
    let truth = ObjectMapTruth { detector: model, objects: truth, false_positives };
    write_json(&out_dir.join("ground_truth/object_map_truth.json"), &truth)?;
    Ok(truth)
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}
