//! The merged map, voxelised and streamed to LAS/LAZ: a voxel's centroid is written once the
//! sensor is farther than the flush distance from it, so memory holds only the cells near the sensor.

use std::path::Path;

use foldhash::fast::FixedState;
use glam::DVec3;
use hashbrown::HashMap;

use crate::io::{LasWriteOptions, LasWriter, PointChunk};
use crate::registration::voxel_key;
use crate::{Error, Result};

/// Calls to [`MapWriter::add`] between two flushes.
const FLUSH_EVERY_SCANS: usize = 10;

/// Running sums of one map voxel.
#[derive(Debug, Clone, Copy, Default)]
struct Cell {
    sum_m: DVec3,
    reflectance_sum: f64,
    count: u32,
}

/// Streams a voxelised point map into a LAS/LAZ file.
#[derive(Debug)]
pub struct MapWriter {
    voxel_m: f64,
    flush_distance_m: f64,
    cells: HashMap<[i64; 3], Cell, FixedState>,
    writer: LasWriter,
    adds: usize,
    most_cells: usize,
}

impl MapWriter {
    /// A writer of `path` (.las / .laz) with voxels `voxel_m` wide, flushing cells farther than
    /// `flush_distance_m` from the sensor.
    pub fn create(path: &Path, voxel_m: f64, flush_distance_m: f64) -> Result<Self> {
        if !(voxel_m.is_finite() && voxel_m > 0.0 && flush_distance_m.is_finite() && flush_distance_m > 0.0) {
            return Err(Error::InvalidInput(format!(
                "map voxel {voxel_m} m and flush distance {flush_distance_m} m must be positive"
            )));
        }
        let writer = LasWriter::create(path, LasWriteOptions::default())?;
        Ok(Self {
            voxel_m,
            flush_distance_m,
            cells: HashMap::with_hasher(FixedState::default()),
            writer,
            adds: 0,
            most_cells: 0,
        })
    }

    /// Add world points (reflectance 0..1 each) seen from `sensor_m`.
    pub fn add(&mut self, points_m: &[DVec3], reflectance: &[f32], sensor_m: DVec3) -> Result<()> {
        for (i, &p) in points_m.iter().enumerate() {
            let cell = self.cells.entry(voxel_key(p, self.voxel_m)).or_default();
            cell.sum_m += p;
            cell.reflectance_sum += f64::from(reflectance.get(i).copied().unwrap_or(0.0));
            cell.count += 1;
        }
        self.most_cells = self.most_cells.max(self.cells.len());
        self.adds += 1;
        if self.adds % FLUSH_EVERY_SCANS == 0 {
            let (v, d) = (self.voxel_m, self.flush_distance_m);
            self.flush(|k| {
                let centre = (DVec3::new(k[0] as f64, k[1] as f64, k[2] as f64) + 0.5) * v;
                (centre - sensor_m).length() > d
            })?;
        }
        Ok(())
    }

    /// Write (in key order) and forget the cells `leave` picks.
    fn flush(&mut self, leave: impl Fn(&[i64; 3]) -> bool) -> Result<()> {
        let mut keys: Vec<[i64; 3]> = self.cells.keys().filter(|k| leave(k)).copied().collect();
        if keys.is_empty() {
            return Ok(());
        }
        keys.sort_unstable();
        let mut chunk = PointChunk { intensity: Some(Vec::with_capacity(keys.len())), ..PointChunk::default() };
        for k in &keys {
            if let Some(c) = self.cells.remove(k) {
                let n = f64::from(c.count);
                chunk.positions_m.push(c.sum_m / n);
                let level = (c.reflectance_sum / n).clamp(0.0, 1.0) * 65535.0;
                if let Some(i) = chunk.intensity.as_mut() {
                    i.push(level.round() as u16);
                }
            }
        }
        self.writer.write_chunk(&chunk)
    }

    /// Most cells held at once (the memory bound in practice).
    pub fn most_cells_held(&self) -> usize {
        self.most_cells
    }

    /// Write the remaining cells and close the file; returns the points written.
    pub fn finish(mut self) -> Result<u64> {
        self.flush(|_| true)?;
        self.writer.finish()
    }
}
