//! PLAN.json: the tiles of a corridor job, their point sources, images and costs, the tasks, and
//! the hashes of every input, so a worker refuses inputs that changed since planning.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::fingerprint::{file_sha256, range_sha256, sha256_hex};
use crate::fusion::colorize::ColorizeOptions;
use crate::fusion::image_catalog::ImageCatalog;
use crate::{Error, Result};

/// The `format` of plans this version writes and reads.
pub const PLAN_FORMAT: &str = "georay-plan/1";

/// A corridor job: tiles along the trajectory and their assignment to tasks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    /// The project (absolute: workers on a shared volume see the same paths).
    pub project: PathBuf,
    /// The LAS/LAZ colorized (the project's first LiDAR file unless planned with another).
    pub input: PathBuf,
    pub tile_m: f64,
    pub buffer_m: f64,
    /// Colorize settings every task uses (those of `georay colorize` by default).
    pub colorize: ColorizeOptions,
    /// Every input with its size and SHA-256 (the LiDAR's header and tail; tiles hash their bytes).
    pub inputs: Vec<InputHash>,
    /// Points in the input.
    pub point_count: u64,
    /// Trajectory length, metres.
    pub length_m: f64,
    pub tiles: Vec<Tile>,
    /// Tile ids per task, 0-based task index (`sbatch --array=0-(N-1)`, Indexed Job completions N).
    pub tasks: Vec<Vec<u32>>,
    /// Sums over the tiles.
    pub totals: Cost,
    /// The render job whose views run-shard renders with the tiles (`georay plan --views`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub views: Option<PlanViews>,
}

/// The render job a plan carries (`georay plan --views`): its file (absolute) and the SHA-256 of
/// its bytes when planned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanViews {
    pub job: PathBuf,
    pub sha256: String,
    /// Views in the job (every one is in exactly one tile's `views`).
    pub count: usize,
}

/// One input file (or image listing) as planned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputHash {
    /// What it is: project, trajectory, timestamps, mask, images (names and sizes), lidar.
    pub what: String,
    pub path: PathBuf,
    pub bytes: u64,
    pub sha256: String,
}

/// One tile: the points it owns (a contiguous run of the time-ordered input) and what it reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tile {
    pub id: u32,
    /// Along-trajectory stations it owns, metres: `[start, end)`.
    pub station_m: [f64; 2],
    /// Owned GPS times `[start, end)` (open ends at the corridor's ends are the span's ends).
    pub time_s: [f64; 2],
    /// Owned points `[first, end)`: the tiles partition the input.
    pub points: [u64; 2],
    /// Points read `[first, end)`: the owned ones plus the buffer (occluders and image choice).
    pub context_points: [u64; 2],
    /// LAZ chunks (or LAS runs of 50,000 records) read `[first, end)`, and their bytes.
    pub chunks: [usize; 2],
    pub bytes: [u64; 2],
    /// SHA-256 of those bytes (checked by the worker before it decodes them).
    pub bytes_sha256: String,
    /// Mapping-frame box of the trajectory over the owned stretch, grown by the buffer.
    pub bbox_min_m: [f64; 3],
    pub bbox_max_m: [f64; 3],
    /// Catalogue ids of the images whose time window and frustum touch the tile.
    pub images: Vec<u32>,
    pub cost: Cost,
    /// Names of the render job's views this tile renders (`georay plan --views`), in job order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<String>,
}

/// A cost estimate: points coloured and read, images and pixels decoded, predicted CPU seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    pub points: u64,
    pub points_read: u64,
    pub images: u64,
    pub pixels: u64,
    pub predicted_cpu_s: f64,
}

impl Cost {
    /// Field-wise sum.
    pub fn add(&mut self, other: &Cost) {
        self.points += other.points;
        self.points_read += other.points_read;
        self.images += other.images;
        self.pixels += other.pixels;
        self.predicted_cpu_s += other.predicted_cpu_s;
    }
}

/// A plan read from disk: its path, the SHA-256 of its bytes (done markers carry it) and its tiles folder.
#[derive(Debug, Clone)]
pub struct LoadedPlan {
    pub plan: Plan,
    pub path: PathBuf,
    pub sha256: String,
}

impl LoadedPlan {
    /// Read and check `path` (format, tile ids, tasks naming each tile once, contiguous ranges).
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let bad = |m: String| Error::format(path, None, m);
        let plan: Plan = serde_json::from_slice(&bytes).map_err(|e| bad(format!("not a georay plan: {e}")))?;
        if plan.format != PLAN_FORMAT {
            return Err(bad(format!("format '{}', expected '{PLAN_FORMAT}'", plan.format)));
        }
        let mut next = 0u64;
        for (k, t) in plan.tiles.iter().enumerate() {
            if t.id as usize != k || t.points[0] != next || t.points[1] < t.points[0] {
                return Err(bad(format!("tile {k}: ids must count from 0 and owned points follow on")));
            }
            next = t.points[1];
        }
        if next != plan.point_count {
            return Err(bad(format!("tiles own {next} points of {}", plan.point_count)));
        }
        let mut seen = vec![0u32; plan.tiles.len()];
        for id in plan.tasks.iter().flatten() {
            *seen.get_mut(*id as usize).ok_or_else(|| bad(format!("task names tile {id}, which does not exist")))? += 1;
        }
        if let Some(k) = seen.iter().position(|&n| n != 1) {
            return Err(bad(format!("tile {k} is in {} tasks, expected exactly one", seen[k])));
        }
        Ok(Self { plan, path: path.to_path_buf(), sha256: sha256_hex(&bytes) })
    }

    /// `<plan stem>.tiles/` beside the plan.
    pub fn tiles_dir(&self) -> PathBuf {
        let stem = self.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "plan".into());
        self.path.with_file_name(format!("{stem}.tiles"))
    }

    /// The colorized points of tile `id`.
    pub fn tile_output(&self, id: u32) -> PathBuf {
        self.tiles_dir().join(format!("tile_{id:05}.laz"))
    }

    /// The tiles' rendered views (`georay plan --views`), named as `georay render` names them.
    pub fn views_dir(&self) -> PathBuf {
        self.tiles_dir().join("views")
    }

    /// The done marker of tile `id`.
    pub fn tile_marker(&self, id: u32) -> PathBuf {
        self.tiles_dir().join(format!("tile_{id:05}.done.json"))
    }

    /// Errors when any input differs (size or SHA-256) from what was planned.
    pub fn verify_inputs(&self, catalog: &ImageCatalog) -> Result<()> {
        let now = input_hashes(&self.plan.project, &self.plan.input, catalog, self.lidar_ranges()?)?;
        for planned in &self.plan.inputs {
            let current = now.iter().find(|h| h.what == planned.what && h.path == planned.path);
            if current != Some(planned) {
                let what = match current {
                    Some(c) => format!("{} bytes, sha256 {}", c.bytes, c.sha256),
                    None => "missing".into(),
                };
                return Err(Error::InvalidInput(format!(
                    "{} ({}) changed since {} was planned: planned {} bytes, sha256 {}; now {what}. Plan again (georay plan)",
                    planned.path.display(),
                    planned.what,
                    self.path.display(),
                    planned.bytes,
                    planned.sha256
                )));
            }
        }
        Ok(())
    }

    /// The LiDAR bytes outside every tile's chunks: header + VLRs, and the tail after the last chunk.
    fn lidar_ranges(&self) -> Result<[u64; 2]> {
        let first = self.plan.tiles.first().map_or(0, |t| t.bytes[0]);
        let last = self.plan.tiles.iter().map(|t| t.bytes[1]).max().unwrap_or(0);
        Ok([first, last])
    }

    /// Errors when tile `tile`'s bytes in the input differ from what was planned.
    pub fn verify_tile_bytes(&self, tile: &Tile) -> Result<()> {
        let now = range_sha256(&self.plan.input, tile.bytes[0], tile.bytes[1])?;
        if now != tile.bytes_sha256 {
            return Err(Error::InvalidInput(format!(
                "{}: bytes {}..{} of tile {} changed since {} was planned (sha256 {now}, planned {}). Plan again (georay plan)",
                self.plan.input.display(),
                tile.bytes[0],
                tile.bytes[1],
                tile.id,
                self.path.display(),
                tile.bytes_sha256
            )));
        }
        Ok(())
    }
}

/// The hashes a plan records: project, trajectory (and its times), each camera's timestamps, mask
/// and image listing (names and sizes), and the LiDAR's bytes outside `chunk_bytes` (the tiles
/// hash those).
pub fn input_hashes(
    project_path: &Path,
    lidar: &Path,
    catalog: &ImageCatalog,
    chunk_bytes: [u64; 2],
) -> Result<Vec<InputHash>> {
    let project = crate::project::Project::load(project_path)?;
    let mut out = Vec::new();
    let mut file = |what: &str, path: &Path| -> Result<()> {
        let (sha256, bytes) = file_sha256(path)?;
        out.push(InputHash { what: what.into(), path: path.to_path_buf(), bytes, sha256 });
        Ok(())
    };
    file("project", project_path)?;
    file("trajectory", &project.trajectory.path)?;
    if let Some(times) = &project.trajectory.times_path {
        file("trajectory times", times)?;
    }
    for camera in &project.cameras {
        file("timestamps", &camera.timestamps)?;
        if let Some(mask) = &camera.mask {
            file("mask", mask)?;
        }
    }
    for (index, camera) in catalog.cameras.iter().enumerate() {
        let mut listing = String::new();
        for image in catalog.images.iter().filter(|im| im.camera_index == index) {
            let path = camera.images_dir.join(&image.image);
            let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(u64::MAX);
            listing.push_str(&format!("{}\t{len}\n", image.image));
        }
        out.push(InputHash {
            what: format!("images of camera {}", camera.name),
            path: camera.images_dir.clone(),
            bytes: listing.len() as u64,
            sha256: sha256_hex(listing.as_bytes()),
        });
    }
    let len = std::fs::metadata(lidar).map_err(|e| Error::io(lidar, e))?.len();
    let head = range_sha256(lidar, 0, chunk_bytes[0].min(len))?;
    let tail = range_sha256(lidar, chunk_bytes[1].min(len), len)?;
    out.push(InputHash {
        what: "lidar header and tail".into(),
        path: lidar.to_path_buf(),
        bytes: len,
        sha256: sha256_hex(format!("{head}{tail}").as_bytes()),
    });
    Ok(out)
}
