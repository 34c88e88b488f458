//! Every image of a project with its camera (model, folder, mask) and pose, indexed by camera centre
//! (backprojection, QC, intersection) and by capture time (colorize).

use std::collections::HashMap;
use std::path::PathBuf;

use glam::DVec3;

use super::camera_mask::{read_mask, Mask};
use super::sensors::{camera_from_spec, image_camera_from_world};
use crate::camera::Camera;
use crate::geometry::Pose;
use crate::project::Project;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Edge of a grid cell, metres: about the spacing of a few images along a drive, so a range query
/// of ~100 m scans a few hundred cells whatever the corridor length.
pub const GRID_CELL_M: f64 = 20.0;

/// One camera of the catalogue.
#[derive(Debug, Clone)]
pub struct CatalogCamera {
    /// Camera name from the project.
    pub name: String,
    /// Camera model (no range limit; queries set their own).
    pub camera: Camera,
    /// Folder of the camera's images.
    pub images_dir: PathBuf,
    /// Usable-pixel mask; read only by [`ImageCatalog::for_colorize`] (None elsewhere, or when the
    /// project gives none).
    pub mask: Option<Mask>,
}

/// One posed image.
#[derive(Debug, Clone)]
pub struct CatalogImage {
    /// Index into [`ImageCatalog::cameras`].
    pub camera_index: usize,
    /// Image file name, relative to the camera's folder.
    pub image: String,
    /// Capture time as the camera's timestamp file gives it (camera clock), seconds.
    pub camera_time_s: f64,
    /// The same instant on the trajectory's clock (`camera_time_s` + the camera's clock offset): the
    /// clock of the pose and of the points' GPS time, seconds.
    pub trajectory_time_s: f64,
    /// Pose of the image: `camera_from_body * body_from_world(trajectory_time_s)`.
    pub camera_from_world: Pose,
    /// Projection centre in the mapping frame.
    pub center_in_world: DVec3,
}

/// The posed images of a project, indexed by camera centre and by name.
#[derive(Debug, Clone)]
pub struct ImageCatalog {
    /// Cameras, in project order.
    pub cameras: Vec<CatalogCamera>,
    /// Images, camera by camera in timestamp-file order. An image's index is its id (below 2^32):
    /// the `image_id` colorize writes per point.
    pub images: Vec<CatalogImage>,
    /// Images whose time falls outside the trajectory: left out of `images`.
    pub images_outside_trajectory: usize,
    grid: HashMap<[i64; 3], Vec<u32>>,
    by_name: HashMap<(String, String), usize>,
}

/// What a catalogue is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Purpose {
    /// Poses only; skipped images warned once, with their count (corridors often start recording
    /// before the trajectory does).
    Geometry,
    /// Poses and masks (each camera's read before its images); each skipped image warned by name.
    Colorize,
    /// Poses from the timestamp files alone: the image files need not exist (planning from a
    /// trajectory before, or without, the images); skipped images counted as for `Geometry`.
    Stamps,
}

fn cell_of(point: DVec3) -> [i64; 3] {
    let c = (point / GRID_CELL_M).floor();
    [c.x as i64, c.y as i64, c.z as i64]
}

impl ImageCatalog {
    /// Every image of every camera of `project`, posed through `trajectory` (no masks). Images
    /// outside the trajectory's span are counted in `images_outside_trajectory` (and logged), not
    /// errors: corridors often start recording before the trajectory does.
    pub fn from_project(project: &Project, trajectory: &Trajectory) -> Result<Self> {
        Self::build(project, trajectory, Purpose::Geometry)
    }

    /// [`Self::from_project`] from the cameras' timestamp files alone, without checking that the
    /// image files exist (a corridor planned from its trajectory and image stamps).
    pub fn from_timestamps(project: &Project, trajectory: &Trajectory) -> Result<Self> {
        Self::build(project, trajectory, Purpose::Stamps)
    }

    /// [`Self::from_project`] plus each camera's mask; each image outside the trajectory is warned
    /// by name (it is a hole in the colours), and no usable image at all is an error.
    pub fn for_colorize(project: &Project, trajectory: &Trajectory) -> Result<Self> {
        if project.cameras.is_empty() {
            return Err(Error::InvalidInput("the project has no cameras: nothing to colour the points from".into()));
        }
        let catalog = Self::build(project, trajectory, Purpose::Colorize)?;
        if catalog.images.is_empty() && catalog.images_outside_trajectory == 0 {
            let names: Vec<&str> = project.cameras.iter().map(|c| c.name.as_str()).collect();
            return Err(Error::InvalidInput(format!("no camera lists an image ({})", names.join(", "))));
        }
        if catalog.images.is_empty() {
            // Every image outside the trajectory: say both time ranges (a wrong time base or offset).
            let mut span: Option<(f64, f64)> = None;
            for spec in &project.cameras {
                for entry in spec.read_image_times()? {
                    let t = entry.time_s + spec.clock_offset_s;
                    span = Some(span.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
                }
            }
            let range = |s: Option<(f64, f64)>| s.map_or("none".into(), |(a, b)| format!("{a:.3} .. {b:.3} s"));
            return Err(Error::InvalidInput(format!(
                "no image has a timestamp inside the trajectory ({} outside): image times {} (with clock \
                 offsets), trajectory {}; wrong time base or clock offset?",
                catalog.images_outside_trajectory,
                range(span),
                range(trajectory.span_s())
            )));
        }
        Ok(catalog)
    }

    fn build(project: &Project, trajectory: &Trajectory, purpose: Purpose) -> Result<Self> {
        let (mut cameras, mut images, mut outside) = (Vec::new(), Vec::new(), 0);
        for (camera_index, spec) in project.cameras.iter().enumerate() {
            let camera = camera_from_spec(&spec.name, &spec.model)?;
            let mask = match purpose {
                Purpose::Colorize => spec.mask.as_deref().map(|p| read_mask(p, &camera)).transpose()?,
                Purpose::Geometry | Purpose::Stamps => None,
            };
            let times = match purpose {
                Purpose::Stamps => crate::project::read_image_times(&spec.timestamps)?,
                Purpose::Geometry | Purpose::Colorize => spec.read_image_times()?,
            };
            for entry in times {
                match image_camera_from_world(trajectory, spec, entry.time_s) {
                    Ok(camera_from_world) => images.push(CatalogImage {
                        camera_index,
                        center_in_world: camera_from_world.inverse().translation,
                        trajectory_time_s: entry.time_s + spec.clock_offset_s,
                        camera_time_s: entry.time_s,
                        image: entry.image,
                        camera_from_world,
                    }),
                    Err(Error::TimeOutOfRange { .. }) => {
                        if purpose == Purpose::Colorize {
                            tracing::warn!(camera = %spec.name, image = %entry.image, time_s = entry.time_s, "image time outside the trajectory; skipped");
                        }
                        outside += 1;
                    }
                    Err(e) => return Err(e),
                }
            }
            cameras.push(CatalogCamera { name: spec.name.clone(), camera, images_dir: spec.images.clone(), mask });
        }
        if purpose != Purpose::Colorize && outside > 0 {
            tracing::warn!(unposed_images = outside, "images outside the trajectory span were left out");
        }
        Self::new(cameras, images, outside)
    }

    /// One catalogue over several datasets (dates, platforms), each a project with its trajectory,
    /// all in the same mapping frame. With more than one project, cameras are named
    /// `dataset/camera` (the project's first dataset name, else `project<i>`; `name#<i>` when two
    /// projects share a name) so names stay unique.
    pub fn from_projects(projects: &[(Project, Trajectory)]) -> Result<Self> {
        if let [(project, trajectory)] = projects {
            return Self::from_project(project, trajectory);
        }
        let (mut cameras, mut images, mut outside) = (Vec::new(), Vec::new(), 0);
        let mut prefixes = std::collections::HashSet::new();
        for (i, (project, trajectory)) in projects.iter().enumerate() {
            let one = Self::from_project(project, trajectory)?;
            let mut prefix = project.datasets.first().map_or_else(|| format!("project{i}"), |d| d.name.clone());
            if !prefixes.insert(prefix.clone()) {
                prefix = format!("{prefix}#{i}");
                prefixes.insert(prefix.clone());
            }
            let offset = cameras.len();
            cameras
                .extend(one.cameras.into_iter().map(|c| CatalogCamera { name: format!("{prefix}/{}", c.name), ..c }));
            images
                .extend(one.images.into_iter().map(|im| CatalogImage { camera_index: im.camera_index + offset, ..im }));
            outside += one.images_outside_trajectory;
        }
        Self::new(cameras, images, outside)
    }

    /// A catalogue of given cameras and posed images; poses must be finite.
    pub fn new(
        cameras: Vec<CatalogCamera>,
        images: Vec<CatalogImage>,
        images_outside_trajectory: usize,
    ) -> Result<Self> {
        let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let mut by_name = HashMap::new();
        for (i, image) in images.iter().enumerate() {
            let camera = cameras.get(image.camera_index).ok_or_else(|| {
                Error::InvalidInput(format!("image {} names camera index {}", image.image, image.camera_index))
            })?;
            if !image.camera_from_world.is_finite() || !image.center_in_world.is_finite() {
                return Err(Error::InvalidInput(format!(
                    "image {}/{} has a non-finite pose",
                    camera.name, image.image
                )));
            }
            let index = u32::try_from(i).map_err(|_| Error::InvalidInput("more than 2^32 images".into()))?;
            grid.entry(cell_of(image.center_in_world)).or_default().push(index);
            by_name.insert((camera.name.clone(), image.image.clone()), i);
        }
        Ok(Self { cameras, images, images_outside_trajectory, grid, by_name })
    }

    /// The index of `camera`/`image`, if the catalogue has it.
    pub fn find(&self, camera: &str, image: &str) -> Option<usize> {
        self.by_name.get(&(camera.to_string(), image.to_string())).copied()
    }

    /// The camera of image `index`.
    pub fn camera_of(&self, index: usize) -> Option<&CatalogCamera> {
        self.images.get(index).and_then(|image| self.cameras.get(image.camera_index))
    }

    /// The file of image `index`.
    pub fn image_path(&self, index: usize) -> Option<PathBuf> {
        Some(self.camera_of(index)?.images_dir.join(&self.images[index].image))
    }

    /// Ids of the images taken within `window_s` of `[start_s, end_s]` (trajectory clock),
    /// ascending; all of them when the points carry no time (`None`).
    pub fn candidates(&self, time_range_s: Option<(f64, f64)>, window_s: f64) -> Vec<u32> {
        let in_window = |t: f64| time_range_s.is_none_or(|(a, b)| t >= a - window_s && t <= b + window_s);
        (0u32..).zip(&self.images).filter(|(_, im)| in_window(im.trajectory_time_s)).map(|(id, _)| id).collect()
    }

    /// Indices of the images whose centre is within `range_m` of `point`, ascending. Scans only
    /// the grid cells the sphere touches; falls back to a full scan when that is fewer cells.
    pub fn within_range(&self, point: DVec3, range_m: f64) -> Vec<usize> {
        if !point.is_finite() || range_m.is_nan() || range_m < 0.0 {
            return Vec::new();
        }
        let range_sq = range_m * range_m;
        let near = |i: usize| self.images[i].center_in_world.distance_squared(point) <= range_sq;
        let lo = cell_of(point - DVec3::splat(range_m));
        let hi = cell_of(point + DVec3::splat(range_m));
        let cells = (0..3).map(|a| (hi[a] - lo[a] + 1) as f64).product::<f64>();
        let mut out: Vec<usize> = if !cells.is_finite() || cells > self.grid.len() as f64 {
            (0..self.images.len()).filter(|&i| near(i)).collect()
        } else {
            let mut found = Vec::new();
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        if let Some(list) = self.grid.get(&[x, y, z]) {
                            found.extend(list.iter().map(|&i| i as usize).filter(|&i| near(i)));
                        }
                    }
                }
            }
            found
        };
        out.sort_unstable();
        out
    }
}
