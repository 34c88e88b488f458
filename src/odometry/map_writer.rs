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

/// Bits per axis of a packed cell key, and the bias that makes an offset from the origin non-negative.
const PACK_BITS: u32 = 21;
const PACK_BIAS: i64 = 1 << (PACK_BITS - 1);

/// `key` as its biased offsets from `origin` in one u64, when each is within 2^20 cells.
fn pack(origin: [i64; 3], key: [i64; 3]) -> Option<u64> {
    let mut packed = 0u64;
    for a in 0..3 {
        let o = key[a].checked_sub(origin[a])?.checked_add(PACK_BIAS)?;
        if !(0..2 * PACK_BIAS).contains(&o) {
            return None;
        }
        packed = packed << PACK_BITS | o as u64;
    }
    Some(packed)
}

/// The key of a packed one.
fn unpack(origin: [i64; 3], packed: u64) -> [i64; 3] {
    let mask = (1u64 << PACK_BITS) - 1;
    [0u32, 1, 2].map(|a| {
        let offset = ((packed >> ((2 - a) * PACK_BITS)) & mask) as i64;
        origin[a as usize] + offset - PACK_BIAS
    })
}

/// Streams a voxelised point map into a LAS/LAZ file.
#[derive(Debug)]
pub struct MapWriter {
    voxel_m: f64,
    flush_distance_m: f64,
    /// The packed keys' origin: the first point's cell.
    origin: Option<[i64; 3]>,
    /// Cells within 2^20 of the origin per axis, by packed key (a cheaper hash and a smaller table
    /// than by the wide key: this table is the writer's memory traffic)...
    cells: HashMap<u64, Cell, FixedState>,
    /// ...and the others by their key. A cell lives in one of the two for good, so its sums run in
    /// the points' order either way.
    far: HashMap<[i64; 3], Cell, FixedState>,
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
            origin: None,
            cells: HashMap::with_hasher(FixedState::default()),
            far: HashMap::with_hasher(FixedState::default()),
            writer,
            adds: 0,
            most_cells: 0,
        })
    }

    /// Add world points (reflectance 0..1 each) seen from `sensor_m`.
    pub fn add(&mut self, points_m: &[DVec3], reflectance: &[f32], sensor_m: DVec3) -> Result<()> {
        for (i, &p) in points_m.iter().enumerate() {
            let key = voxel_key(p, self.voxel_m);
            let origin = *self.origin.get_or_insert(key);
            let cell = match pack(origin, key) {
                Some(packed) => self.cells.entry(packed).or_default(),
                None => self.far.entry(key).or_default(),
            };
            cell.sum_m += p;
            cell.reflectance_sum += f64::from(reflectance.get(i).copied().unwrap_or(0.0));
            cell.count += 1;
        }
        self.most_cells = self.most_cells.max(self.cells.len() + self.far.len());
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
        let Some(origin) = self.origin else { return Ok(()) };
        let mut keys: Vec<[i64; 3]> = self.cells.keys().map(|&k| unpack(origin, k)).filter(|k| leave(k)).collect();
        keys.extend(self.far.keys().filter(|k| leave(k)));
        if keys.is_empty() {
            return Ok(());
        }
        keys.sort_unstable();
        let mut chunk = PointChunk { intensity: Some(Vec::with_capacity(keys.len())), ..PointChunk::default() };
        for k in &keys {
            let cell = match pack(origin, *k) {
                Some(packed) => self.cells.remove(&packed),
                None => self.far.remove(k),
            };
            if let Some(c) = cell {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_keys_unpack_and_far_keys_do_not_pack() {
        let origin = [5, -7, 1 << 40];
        for key in [origin, [5 + PACK_BIAS - 1, -7 - PACK_BIAS, (1 << 40) + 3], [-20, 100, (1 << 40) - 9]] {
            assert_eq!(pack(origin, key).map(|p| unpack(origin, p)), Some(key), "{key:?}");
        }
        assert_eq!(pack(origin, [5 + PACK_BIAS, 0, 1 << 40]), None);
        assert_eq!(pack(origin, [i64::MIN, 0, 0]), None);
        // The packed order is the key order.
        let (a, b) = (pack(origin, [4, 9, 1 << 40]), pack(origin, [5, -8, 1 << 40]));
        assert!(a < b);
    }
}
