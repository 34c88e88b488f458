//! A target cloud ready for ICP: points, optional normals and the resident voxel hash.

use glam::DVec3;

use super::voxel_hash::VoxelHashGrid;
use crate::{Error, Result};

/// A target cloud ready for ICP: points, optional normals and the resident voxel hash.
#[derive(Debug, Clone)]
pub struct IcpTarget {
    points_m: Vec<DVec3>,
    normals: Vec<Option<DVec3>>,
    grid: VoxelHashGrid,
}

impl IcpTarget {
    /// Index `points_m` for correspondences within `max_correspondence_m`; `normals` may be empty.
    pub fn new(points_m: Vec<DVec3>, normals: Vec<Option<DVec3>>, max_correspondence_m: f64) -> Result<Self> {
        if points_m.is_empty() {
            return Err(Error::InvalidInput("the target cloud is empty".into()));
        }
        if !normals.is_empty() && normals.len() != points_m.len() {
            return Err(Error::InvalidInput(format!("{} normals for {} points", normals.len(), points_m.len())));
        }
        let normals = if normals.is_empty() { vec![None; points_m.len()] } else { normals };
        let grid = VoxelHashGrid::new(&points_m, max_correspondence_m)?;
        Ok(Self { points_m, normals, grid })
    }

    /// The target points, metres.
    pub fn points_m(&self) -> &[DVec3] {
        &self.points_m
    }

    /// The max correspondence distance (the grid's radius), metres.
    pub fn max_correspondence_m(&self) -> f64 {
        self.grid.radius_m()
    }

    /// The CPU voxel hash over the points.
    pub fn grid(&self) -> &VoxelHashGrid {
        &self.grid
    }

    /// The normals by point index (None = not usable).
    pub(crate) fn normals(&self) -> &[Option<DVec3>] {
        &self.normals
    }

    /// Fraction of points with a valid normal.
    pub fn valid_normal_fraction(&self) -> f64 {
        self.normals.iter().filter(|n| n.is_some()).count() as f64 / self.points_m.len() as f64
    }
}
