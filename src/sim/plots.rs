//! The agricultural scene: crop rows in rectangular plots with known boundaries, plants that grow
//! between dates.

use glam::DVec3;
use serde::Serialize;

use super::materials::{self as mat, hash3};
use super::primitives::Shape;
use super::scene::{Ground, GroundPatch, ObjectKind, Scene, SceneObject};

/// Plot layout. Plots are laid out along x (columns) and y (ranges), rows run along x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlotsConfig {
    /// Field length along x, metres.
    pub length_m: f64,
    /// Number of plot ranges across y.
    pub ranges: u32,
    /// Plot length along x and width along y, metres.
    pub plot_size_m: [f64; 2],
    /// Alley between plots, metres.
    pub alley_m: f64,
    /// Crop row spacing, metres.
    pub row_spacing_m: f64,
    /// Days after planting: plant height grows ~2.5 cm/day up to 1.2 m.
    pub days_after_planting: f64,
    pub seed: u64,
}

impl Default for PlotsConfig {
    fn default() -> Self {
        Self {
            length_m: 60.0,
            ranges: 3,
            plot_size_m: [6.0, 3.0],
            alley_m: 1.5,
            row_spacing_m: 0.75,
            days_after_planting: 30.0,
            seed: 1,
        }
    }
}

/// One plot's boundary on the ground (ground truth for plot/row overlays).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlotBoundary {
    pub id: u32,
    pub min_xy_m: [f64; 2],
    pub max_xy_m: [f64; 2],
}

/// Plot boundaries of a layout.
pub fn plot_boundaries(cfg: &PlotsConfig) -> Vec<PlotBoundary> {
    let mut out = Vec::new();
    let [pl, pw] = cfg.plot_size_m;
    let columns = ((cfg.length_m + cfg.alley_m) / (pl + cfg.alley_m)).floor() as u32;
    for r in 0..cfg.ranges {
        for c in 0..columns {
            let x0 = f64::from(c) * (pl + cfg.alley_m);
            let y0 = f64::from(r) * (pw + cfg.alley_m);
            out.push(PlotBoundary { id: r * 1000 + c, min_xy_m: [x0, y0], max_xy_m: [x0 + pl, y0 + pw] });
        }
    }
    out
}

/// One crop row of a plot: a box of plants (ground truth of positions and heights per date).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlantRow {
    /// The plot it grows in.
    pub plot_id: u32,
    /// Row index within the plot, from the plot's low-y side.
    pub row: u32,
    /// Box corners, metres (mapping frame; the base on the ground z = 0, the top at the height).
    pub min_m: [f64; 3],
    pub max_m: [f64; 3],
}

impl PlantRow {
    /// Plant height above the ground, metres.
    pub fn height_m(&self) -> f64 {
        self.max_m[2] - self.min_m[2]
    }
}

/// The plant rows of a layout on `cfg.days_after_planting`: plants grow ~2.5 cm/day up to 1.2 m
/// (times the plot's vigour), rows widen with height; plots in `removed_plot_ids` were sampled
/// destructively (harvested) and have no plants.
pub fn plant_rows(cfg: &PlotsConfig, removed_plot_ids: &[u32]) -> Vec<PlantRow> {
    let height_m = (0.025 * cfg.days_after_planting).clamp(0.02, 1.2);
    let width_m = (0.3 * height_m / 1.2).max(0.05);
    let mut out = Vec::new();
    for p in plot_boundaries(cfg).iter().filter(|p| !removed_plot_ids.contains(&p.id)) {
        let rows = ((p.max_xy_m[1] - p.min_xy_m[1]) / cfg.row_spacing_m).floor() as u32;
        for k in 0..rows {
            let y = p.min_xy_m[1] + cfg.row_spacing_m * (f64::from(k) + 0.5);
            // Plant-to-plant vigour varies by plot (a phenotyping signal).
            let vigour = 0.8 + 0.4 * hash3(i64::from(p.id), 0, cfg.seed as i64);
            let h = height_m * vigour;
            out.push(PlantRow {
                plot_id: p.id,
                row: k,
                min_m: [p.min_xy_m[0] + 0.2, y - width_m * 0.5, 0.0],
                max_m: [p.max_xy_m[0] - 0.2, y + width_m * 0.5, h],
            });
        }
    }
    out
}

/// Build the plots scene: soil plots on grass, a row of plants (boxes) per crop row.
pub fn build_plots(cfg: &PlotsConfig) -> Scene {
    build_plots_sampled(cfg, &[])
}

/// [`build_plots`] with the plants of `removed_plot_ids` taken out (destructive sampling).
pub fn build_plots_sampled(cfg: &PlotsConfig, removed_plot_ids: &[u32]) -> Scene {
    let plots = plot_boundaries(cfg);
    let ground = Ground {
        base: mat::GRASS,
        patches: plots
            .iter()
            .map(|p| GroundPatch { min_xy: p.min_xy_m, max_xy: p.max_xy_m, material: mat::SOIL })
            .collect(),
        strips: Vec::new(),
        road: None,
    };
    let objects = plant_rows(cfg, removed_plot_ids)
        .iter()
        .enumerate()
        .map(|(i, row)| SceneObject {
            id: i as u32 + 1,
            kind: ObjectKind::Plant,
            shape: Shape::Box { min: DVec3::from_array(row.min_m), max: DVec3::from_array(row.max_m) },
            material: mat::CROP_GREEN,
        })
        .collect();
    Scene::new(ground, objects)
}
