//! The render job file (TOML): the project to draw and the list of view kinds to render
//! (README "Batch rendering" documents every field).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::{Error, Result};

/// A render job.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderJob {
    /// Project file (relative paths are relative to the job file).
    pub project: PathBuf,
    /// Views to render, in order (their expansion order is the job's fixed view order).
    pub views: Vec<ViewSpec>,
}

fn default_size() -> [u32; 2] {
    [1920, 1080]
}

fn default_range() -> f64 {
    80.0
}

/// One kind of view and its settings.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ViewSpec {
    /// Orthographic top views of square tiles (edge `tile_m`) covering the trajectory's extent
    /// plus `margin_m`, row by row from the south-west.
    TopTiles {
        tile_m: f64,
        #[serde(default)]
        margin_m: f64,
        #[serde(default = "default_size")]
        size_px: [u32; 2],
    },
    /// Perspective views from trajectory poses every `every_m` along the path: eye `height_m`
    /// above the pose, looking along the driving direction, points within `range_m`.
    Perspective {
        every_m: f64,
        #[serde(default = "default_height")]
        height_m: f64,
        #[serde(default = "default_range")]
        range_m: f64,
        #[serde(default = "default_size")]
        size_px: [u32; 2],
    },
    /// `frames` frames evenly spaced in time along the trajectory, eye behind and above the
    /// platform (`behind_m`, `height_m`), points within `range_m`.
    Flythrough {
        frames: u32,
        #[serde(default = "default_behind")]
        behind_m: f64,
        #[serde(default = "default_fly_height")]
        height_m: f64,
        #[serde(default = "default_range")]
        range_m: f64,
        #[serde(default = "default_size")]
        size_px: [u32; 2],
    },
    /// The LiDAR near each listed image's time projected into it, coloured by depth
    /// (`camera/image` names as in the project).
    ImageOverlay {
        images: Vec<String>,
        #[serde(default = "default_window")]
        window_s: f64,
    },
}

fn default_height() -> f64 {
    2.5
}
fn default_behind() -> f64 {
    15.0
}
fn default_fly_height() -> f64 {
    8.0
}
fn default_window() -> f64 {
    1.0
}

impl RenderJob {
    /// Read and check a job file; errors name the file (TOML errors their line and column; an
    /// unknown view kind lists the known ones).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut job: RenderJob =
            toml::from_str(&text).map_err(|e| Error::Config { path: path.to_path_buf(), message: e.to_string() })?;
        if job.project.is_relative() {
            job.project = path.parent().unwrap_or(Path::new(".")).join(&job.project);
        }
        let bad = |m: String| Error::Config { path: path.to_path_buf(), message: m };
        if job.views.is_empty() {
            return Err(bad("no [[views]]".into()));
        }
        for (k, v) in job.views.iter().enumerate() {
            let positive = match v {
                ViewSpec::TopTiles { tile_m, margin_m, .. } => tile_m.is_finite() && *tile_m > 0.0 && *margin_m >= 0.0,
                ViewSpec::Perspective { every_m, range_m, .. } => *every_m > 0.0 && *range_m > 0.0,
                ViewSpec::Flythrough { frames, range_m, .. } => *frames > 0 && *range_m > 0.0,
                ViewSpec::ImageOverlay { images, window_s } => !images.is_empty() && *window_s > 0.0,
            };
            let size_ok = match v {
                ViewSpec::TopTiles { size_px, .. }
                | ViewSpec::Perspective { size_px, .. }
                | ViewSpec::Flythrough { size_px, .. } => size_px.iter().all(|&s| (1..=16384).contains(&s)),
                ViewSpec::ImageOverlay { .. } => true,
            };
            if !positive || !size_ok {
                return Err(bad(format!("views[{k}]: sizes, distances and counts must be positive: {v:?}")));
            }
        }
        Ok(job)
    }
}
