//! `georay lanes show`: for each ROI in driving order, the images that see it drawn with its
//! pairs, points and scale bars, a 3D view of the LiDAR around it, an index (JSON) and a
//! contact sheet (PNG) to step through them.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use georay_render::PointCloudRenderer;
use glam::DVec3;
use serde::Serialize;

use super::draw::save_png;
use super::lanes_snapshots::{contact_sheet, draw_roi_in_image, render_roi_view, roi_caption};
use super::snapshots::snapshot_name;
use super::solution_view::NearPoints;
use crate::apps::lanes::rois::Roi;
use crate::apps::lanes::visibility::{images_seeing, RoiView, ViewOptions};
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::GpuContext;
use crate::io::{open_point_cloud, write_bytes_atomically};
use crate::{Error, Result};

/// LiDAR points within this horizontal distance of an ROI point go into its 3D view, metres.
pub const VIEW_RADIUS_M: f64 = 8.0;
/// Points this far above the ROI's lowest point and within the image range are occluders, metres.
const OCCLUDER_HEIGHT_M: f64 = 0.3;
/// Voxel sizes that bound the points kept per ROI (3D view, occluders), metres.
const VIEW_VOXEL_M: f64 = 0.05;
const OCCLUDER_VOXEL_M: f64 = 0.1;

/// One image drawn: which image and how much of the ROI it sees, and the PNG.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageEntry {
    #[serde(flatten)]
    pub view: RoiView,
    pub png: PathBuf,
}

/// One ROI of the index.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoiEntry {
    pub id: u32,
    pub kind: &'static str,
    pub lane: Option<i32>,
    pub station_m: [f64; 2],
    pub view_3d_png: PathBuf,
    pub images: Vec<ImageEntry>,
    /// Why there is no image (an ROI no image sees is reported, not an error).
    pub note: Option<String>,
}

/// `index.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShowIndex {
    /// In driving order (by start station).
    pub rois: Vec<RoiEntry>,
    pub contact_sheet: PathBuf,
    pub pngs_written: usize,
    pub rois_seen_by_no_image: usize,
}

/// What the LiDAR stream keeps for one ROI.
#[derive(Default)]
struct RoiPoints {
    near: Vec<DVec3>,
    intensity: Vec<f32>,
    near_voxels: HashSet<(i64, i64, i64)>,
    occluders: Vec<DVec3>,
    occluder_voxels: HashSet<(i64, i64, i64)>,
}

fn voxel(p: DVec3, size: f64) -> (i64, i64, i64) {
    ((p.x / size).floor() as i64, (p.y / size).floor() as i64, (p.z / size).floor() as i64)
}

fn cell(x: f64, y: f64, size: f64) -> (i64, i64) {
    ((x / size).floor() as i64, (y / size).floor() as i64)
}

/// Stream the LiDAR once, keeping per ROI the (voxel-thinned) points near it and the occluders
/// that stand within `range_m` of it.
fn gather(paths: &[PathBuf], rois: &[Roi], range_m: f64) -> Result<Vec<RoiPoints>> {
    const NEAR_CELL_M: f64 = 2.0;
    const OCC_CELL_M: f64 = 5.0;
    let mut near_cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
    let mut occ_cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
    let mut lowest = vec![f64::INFINITY; rois.len()];
    for (r, roi) in rois.iter().enumerate() {
        let dn = (VIEW_RADIUS_M / NEAR_CELL_M).ceil() as i64;
        let dc = (range_m / OCC_CELL_M).ceil() as i64;
        for p in roi.points() {
            lowest[r] = lowest[r].min(p[2]);
            for (cells, size, d) in [(&mut near_cells, NEAR_CELL_M, dn), (&mut occ_cells, OCC_CELL_M, dc)] {
                let (cx, cy) = cell(p[0], p[1], size);
                for x in cx - d..=cx + d {
                    for y in cy - d..=cy + d {
                        let list = cells.entry((x, y)).or_default();
                        if list.last() != Some(&(r as u32)) {
                            list.push(r as u32);
                        }
                    }
                }
            }
        }
    }
    for list in near_cells.values_mut().chain(occ_cells.values_mut()) {
        list.sort_unstable();
        list.dedup();
    }
    let mut kept: Vec<RoiPoints> = (0..rois.len()).map(|_| RoiPoints::default()).collect();
    for path in paths {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(1 << 20)? {
            for (i, p) in chunk.positions_m.iter().enumerate() {
                if let Some(list) = near_cells.get(&cell(p.x, p.y, NEAR_CELL_M)) {
                    for &r in list {
                        let k = &mut kept[r as usize];
                        if k.near_voxels.insert(voxel(*p, VIEW_VOXEL_M)) {
                            k.near.push(*p);
                            k.intensity.push(chunk.intensity.as_ref().map_or(0.0, |v| f32::from(v[i])));
                        }
                    }
                }
                if let Some(list) = occ_cells.get(&cell(p.x, p.y, OCC_CELL_M)) {
                    for &r in list {
                        let k = &mut kept[r as usize];
                        if p.z > lowest[r as usize] + OCCLUDER_HEIGHT_M
                            && k.occluder_voxels.insert(voxel(*p, OCCLUDER_VOXEL_M))
                        {
                            k.occluders.push(*p);
                        }
                    }
                }
            }
        }
    }
    Ok(kept)
}

/// Draw every ROI of `rois` into `out_dir` (roi_NNN/ folders, index.json, contact_sheet.png).
/// `progress(rois done, total)`.
pub fn show_rois(
    ctx: &GpuContext,
    catalog: &ImageCatalog,
    lidar_paths: &[PathBuf],
    rois: &[Roi],
    out_dir: &Path,
    options: &ViewOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShowIndex> {
    let mut order: Vec<&Roi> = rois.iter().collect();
    order.sort_by(|a, b| a.station_m[0].total_cmp(&b.station_m[0]).then(a.id.cmp(&b.id)));
    let sorted: Vec<Roi> = order.into_iter().cloned().collect();
    let points = gather(lidar_paths, &sorted, options.max_range_m + 10.0)?;
    let renderer = PointCloudRenderer::new(&ctx.device);
    let mut entries = Vec::new();
    let mut tiles = Vec::new();
    let mut pngs = 0usize;
    for (n, (roi, kept)) in sorted.iter().zip(&points).enumerate() {
        let dir = out_dir.join(format!("roi_{:03}", roi.id));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let origin = DVec3::from_array(roi.start_pair[0]);
        let near = NearPoints {
            positions_local: kept.near.iter().map(|p| (*p - origin).as_vec3().to_array()).collect(),
            intensity: Some(kept.intensity.clone()),
        };
        let view_png = dir.join("view_3d.png");
        let view_image = render_roi_view(ctx, &renderer, roi, &near, origin)?;
        save_png(&view_png, &view_image)?;
        pngs += 1;
        let views = images_seeing(catalog, roi, &kept.occluders, options)?;
        let mut images = Vec::new();
        let mut nearest: Option<(f64, georay_render::RgbaImage)> = None;
        for v in &views {
            let drawn = draw_roi_in_image(catalog, roi, v)?;
            let png = dir.join(snapshot_name(&v.camera, &v.image));
            save_png(&png, &drawn)?;
            pngs += 1;
            if nearest.as_ref().is_none_or(|(d, _)| v.distance_m < *d) {
                nearest = Some((v.distance_m, drawn));
            }
            images.push(ImageEntry { view: v.clone(), png });
        }
        let note =
            images.is_empty().then(|| "no image sees this ROI (none within range, in view and unoccluded)".to_string());
        let caption = format!("{}, {} images", roi_caption(roi), images.len());
        tiles.push((nearest.map_or(view_image, |(_, img)| img), caption));
        entries.push(RoiEntry {
            id: roi.id,
            kind: roi.kind.name(),
            lane: roi.lane,
            station_m: roi.station_m,
            view_3d_png: view_png,
            images,
            note,
        });
        progress(n + 1, sorted.len());
    }
    let sheet_png = out_dir.join("contact_sheet.png");
    save_png(&sheet_png, &contact_sheet(&tiles, 4, 320)?)?;
    pngs += 1;
    let index = ShowIndex {
        rois_seen_by_no_image: entries.iter().filter(|e| e.images.is_empty()).count(),
        rois: entries,
        contact_sheet: sheet_png,
        pngs_written: pngs,
    };
    let text = serde_json::to_string_pretty(&index).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(&out_dir.join("index.json"), text.as_bytes())?;
    Ok(index)
}
