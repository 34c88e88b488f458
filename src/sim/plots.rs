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

/// Build the plots scene: soil plots on grass, a row of plants (boxes) per crop row.
pub fn build_plots(cfg: &PlotsConfig) -> Scene {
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
    let height_m = (0.025 * cfg.days_after_planting).clamp(0.02, 1.2);
    let width_m = (0.3 * height_m / 1.2).max(0.05);
    let mut objects = Vec::new();
    for p in &plots {
        let rows = ((p.max_xy_m[1] - p.min_xy_m[1]) / cfg.row_spacing_m).floor() as u32;
        for k in 0..rows {
            let y = p.min_xy_m[1] + cfg.row_spacing_m * (f64::from(k) + 0.5);
            // Plant-to-plant vigour varies by plot (a phenotyping signal).
            let vigour = 0.8 + 0.4 * hash3(i64::from(p.id), 0, cfg.seed as i64);
            let h = height_m * vigour;
            let id = objects.len() as u32 + 1;
            objects.push(SceneObject {
                id,
                kind: ObjectKind::Plant,
                shape: Shape::Box {
                    min: DVec3::new(p.min_xy_m[0] + 0.2, y - width_m * 0.5, 0.0),
                    max: DVec3::new(p.max_xy_m[0] - 0.2, y + width_m * 0.5, h),
                },
                material: mat::CROP_GREEN,
            });
        }
    }
    Scene::new(ground, objects)
}
