//! KITTI Velodyne scans (.bin): little-endian f32 records x, y, z (m), reflectance.

use std::io::Write;
use std::path::Path;

use glam::DVec3;

use super::chunk::{ExtraField, ExtraValues, PointChunk};
use super::write_atomically;
use crate::{Error, Result};

/// Bytes per KITTI record.
pub const KITTI_RECORD_BYTES: usize = 16;

/// Name of the reflectance field in `PointChunk::extra`.
pub const REFLECTANCE: &str = "reflectance";

/// Reads a KITTI .bin scan; reflectance lands in `extra` as F32 "reflectance". Records with a
/// non-finite coordinate are skipped; the second value is how many were.
pub fn read_kitti_bin(path: &Path) -> Result<(PointChunk, u64)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.len() % KITTI_RECORD_BYTES != 0 {
        return Err(Error::format(
            path,
            Some((bytes.len() / KITTI_RECORD_BYTES) as u64),
            format!(
                "KITTI .bin size {} is not a multiple of {KITTI_RECORD_BYTES} bytes (x y z reflectance f32)",
                bytes.len()
            ),
        ));
    }
    let n = bytes.len() / KITTI_RECORD_BYTES;
    let mut positions_m = Vec::with_capacity(n);
    let mut reflectance = Vec::with_capacity(n);
    let mut skipped = 0u64;
    for rec in bytes.chunks_exact(KITTI_RECORD_BYTES) {
        let f = |k: usize| f32::from_le_bytes([rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]]);
        let p = DVec3::new(f64::from(f(0)), f64::from(f(1)), f64::from(f(2)));
        if !p.is_finite() {
            skipped += 1;
            continue;
        }
        positions_m.push(p);
        reflectance.push(f(3));
    }
    // A scan with no usable point is degenerate input, not an empty result to carry on with.
    if n == 0 {
        return Err(Error::format(path, None, "empty scan: no points (0 bytes, expected 16-byte records)"));
    }
    if positions_m.is_empty() {
        return Err(Error::format(path, None, format!("all {n} records have non-finite coordinates: no points")));
    }
    if skipped > 0 {
        tracing::warn!("{}: skipped {skipped} records with non-finite coordinates", path.display());
    }
    let chunk = PointChunk {
        positions_m,
        extra: vec![ExtraField::new(REFLECTANCE, ExtraValues::F32(reflectance))],
        ..PointChunk::default()
    };
    Ok((chunk, skipped))
}

/// Writes a KITTI .bin atomically: positions as f32; reflectance from the F32 "reflectance" field,
/// else intensity / 65535, else 0.
pub fn write_kitti_bin(path: &Path, chunk: &PointChunk) -> Result<()> {
    chunk.check_lengths().map_err(Error::InvalidInput)?;
    let refl = match chunk.extra_field(REFLECTANCE).map(|f| &f.values) {
        Some(ExtraValues::F32(v)) => Some(v.clone()),
        _ => chunk.intensity.as_ref().map(|v| v.iter().map(|&i| f32::from(i) / 65535.0).collect()),
    };
    write_atomically(path, |out| {
        for (i, p) in chunk.positions_m.iter().enumerate() {
            let r = refl.as_ref().map_or(0.0, |v| v[i]);
            for v in [p.x as f32, p.y as f32, p.z as f32, r] {
                out.write_all(&v.to_le_bytes()).map_err(|e| Error::io(path, e))?;
            }
        }
        Ok(())
    })
}
