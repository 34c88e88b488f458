//! Every image of a project with its camera model and pose, and a uniform grid of camera centres
//! for "which images are within range of this point" queries.

use std::collections::HashMap;

use glam::DVec3;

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
    pub images_dir: std::path::PathBuf,
}

/// One posed image.
#[derive(Debug, Clone)]
pub struct CatalogImage {
    /// Index into [`ImageCatalog::cameras`].
    pub camera_index: usize,
    /// Image file name, relative to the camera's folder.
    pub image: String,
    /// Capture time, camera clock, seconds.
    pub time_s: f64,
    /// Pose of the image: `camera_from_body * body_from_world(t + clock offset)`.
    pub camera_from_world: Pose,
    /// Projection centre in the mapping frame.
    pub center_in_world: DVec3,
}

/// The posed images of a project, indexed by camera centre.
#[derive(Debug, Clone)]
pub struct ImageCatalog {
    /// Cameras, in project order.
    pub cameras: Vec<CatalogCamera>,
    /// Images, camera by camera in timestamp-file order.
    pub images: Vec<CatalogImage>,
    /// Images whose time falls outside the trajectory: left out of `images`.
    pub unposed_images: usize,
    grid: HashMap<[i64; 3], Vec<u32>>,
    by_name: HashMap<(String, String), usize>,
}

fn cell_of(point: DVec3) -> [i64; 3] {
    let c = (point / GRID_CELL_M).floor();
    [c.x as i64, c.y as i64, c.z as i64]
}

impl ImageCatalog {
    /// Every image of every camera of `project`, posed through `trajectory`. Images outside the
    /// trajectory's span are counted in `unposed_images` (and logged), not errors: corridors often
    /// start recording before the trajectory does.
    pub fn from_project(project: &Project, trajectory: &Trajectory) -> Result<Self> {
        let mut cameras = Vec::new();
        let mut images = Vec::new();
        let mut unposed_images = 0;
        for (camera_index, spec) in project.cameras.iter().enumerate() {
            cameras.push(CatalogCamera {
                name: spec.name.clone(),
                camera: camera_from_spec(&spec.name, &spec.model)?,
                images_dir: spec.images.clone(),
            });
            for entry in spec.read_image_times()? {
                match image_camera_from_world(trajectory, spec, entry.time_s) {
                    Ok(camera_from_world) => images.push(CatalogImage {
                        camera_index,
                        center_in_world: camera_from_world.inverse().translation,
                        image: entry.image,
                        time_s: entry.time_s,
                        camera_from_world,
                    }),
                    Err(Error::TimeOutOfRange { .. }) => unposed_images += 1,
                    Err(e) => return Err(e),
                }
            }
        }
        if unposed_images > 0 {
            tracing::warn!(unposed_images, "images outside the trajectory span were left out");
        }
        Self::new(cameras, images, unposed_images)
    }

    /// One catalogue over several datasets (dates, platforms), each a project with its trajectory,
    /// all in the same mapping frame. With more than one project, cameras are named
    /// `dataset/camera` (the project's first dataset name, else `project<i>`; `name#<i>` when two
    /// projects share a name) so names stay unique.
    pub fn from_projects(projects: &[(Project, Trajectory)]) -> Result<Self> {
        if let [(project, trajectory)] = projects {
            return Self::from_project(project, trajectory);
        }
        let (mut cameras, mut images, mut unposed_images) = (Vec::new(), Vec::new(), 0);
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
            unposed_images += one.unposed_images;
        }
        Self::new(cameras, images, unposed_images)
    }

    /// A catalogue of given cameras and posed images; poses must be finite.
    pub fn new(cameras: Vec<CatalogCamera>, images: Vec<CatalogImage>, unposed_images: usize) -> Result<Self> {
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
        Ok(Self { cameras, images, unposed_images, grid, by_name })
    }

    /// The index of `camera`/`image`, if the catalogue has it.
    pub fn find(&self, camera: &str, image: &str) -> Option<usize> {
        self.by_name.get(&(camera.to_string(), image.to_string())).copied()
    }

    /// The camera of image `index`.
    pub fn camera_of(&self, index: usize) -> Option<&CatalogCamera> {
        self.images.get(index).and_then(|image| self.cameras.get(image.camera_index))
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
