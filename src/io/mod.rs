//! Point cloud, image and raster file formats: LAS/LAZ, PLY, PCD, KITTI .bin, images, EXR.

mod atomic;
mod chunk;
mod extra_bytes;
mod kitti;
mod las_check;
mod las_chunks;
mod las_encode;
mod las_read;
mod las_write;
mod laz_check;
mod laz_locate;
mod output_check;
mod pcd;
mod pipeline;
mod ply;
mod ply_ascii;
mod ply_binary;
mod ply_header;
mod raster;
mod temp_registry;
mod write_any;

use std::path::{Path, PathBuf};

pub use atomic::{write_atomically, write_bytes_atomically, AtomicFile};
pub use chunk::{ExtraField, ExtraValues, FieldSet, PointChunk};
pub use extra_bytes::ExtraBytesDescriptor;
pub use kitti::{read_kitti_bin, write_kitti_bin, KITTI_RECORD_BYTES, REFLECTANCE};
pub use las_check::{read_up_to, SUPPORTED_POINT_FORMATS};
pub use las_chunks::{las_chunk_index, LasChunkIndex, LasChunkSpan};
pub use las_encode::{ExtraFieldSpec, ExtraType};
pub use las_read::{CrsVlr, GpsTimeType, LasInfo, LasReader, VlrInfo};
pub use las_write::{LasWriteOptions, LasWriter};
pub use output_check::{check_output, check_output_dir};
pub use pcd::{read_pcd, read_pcd_meta};
pub use pipeline::{with_read_ahead, with_write_behind, ReadAhead, READ_AHEAD_CHUNKS, WRITE_BEHIND_CHUNKS};
pub use ply::{read_ply, write_ply, PlyEncoding};
pub use raster::{
    read_exr_f32, read_exr_info, read_image, read_image_info, write_exr_f32, ExrChannelInfo, ImageInfo, RasterF32,
};
pub use temp_registry::{remove_in_flight_temporaries, remove_stale_temporaries, temp_owner_pid, TEMP_MARKER};
pub use write_any::{point_cloud_output_format, write_point_cloud, write_point_cloud_with_crs};

use crate::{Error, Result};

/// Default chunk size for streaming readers, in points.
pub const DEFAULT_CHUNK_POINTS: usize = 1 << 20;

/// Point cloud file formats, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointFormat {
    Las,
    Laz,
    Ply,
    Pcd,
    KittiBin,
}

impl PointFormat {
    /// The format of `path` by its (case-insensitive) extension, if a point cloud one.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "las" => Self::Las,
            "laz" => Self::Laz,
            "ply" => Self::Ply,
            "pcd" => Self::Pcd,
            "bin" => Self::KittiBin,
            _ => return None,
        })
    }
}

/// A streaming point reader over any supported format. LAS/LAZ stream in bounded chunks; PLY, PCD
/// and KITTI .bin (per-scan files) are read whole at open, then handed out in chunks.
#[derive(Debug)]
pub struct PointReader {
    path: PathBuf,
    format: PointFormat,
    inner: Inner,
}

#[derive(Debug)]
enum Inner {
    Las(Box<LasReader>),
    Memory { chunk: PointChunk, next: usize, non_finite_skipped: u64 },
}

impl PointReader {
    /// Reads the next at most `max_points` points (at least one per call); None at the end.
    pub fn next_chunk(&mut self, max_points: usize) -> Result<Option<PointChunk>> {
        match &mut self.inner {
            Inner::Las(r) => r.next_chunk(max_points),
            Inner::Memory { chunk, next, .. } => Ok(take_range(chunk, next, max_points.max(1))),
        }
    }

    /// Total number of points in the file.
    pub fn point_count(&self) -> u64 {
        match &self.inner {
            Inner::Las(r) => r.info().point_count,
            Inner::Memory { chunk, .. } => chunk.len() as u64,
        }
    }

    /// Standard fields the file has.
    pub fn fields(&self) -> FieldSet {
        match &self.inner {
            Inner::Las(r) => r.info().fields(),
            Inner::Memory { chunk, .. } => chunk.fields(),
        }
    }

    /// Names of the extra fields the file has.
    pub fn extra_field_names(&self) -> Vec<String> {
        match &self.inner {
            Inner::Las(r) => r.info().extra_bytes.iter().map(|d| d.name.clone()).collect(),
            Inner::Memory { chunk, .. } => chunk.extra.iter().map(|f| f.name.clone()).collect(),
        }
    }

    /// LAS/LAZ header facts; None for other formats.
    pub fn las_info(&self) -> Option<&LasInfo> {
        match &self.inner {
            Inner::Las(r) => Some(r.info()),
            Inner::Memory { .. } => None,
        }
    }

    /// Points skipped at read because a coordinate was NaN or infinite (PLY, PCD, KITTI; LAS
    /// coordinates are integers and cannot be).
    pub fn non_finite_skipped(&self) -> u64 {
        match &self.inner {
            Inner::Las(_) => 0,
            Inner::Memory { non_finite_skipped, .. } => *non_finite_skipped,
        }
    }

    /// The file's format.
    pub fn format(&self) -> PointFormat {
        self.format
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads every remaining point into one chunk (for per-scan files; LAS corridors should stream).
    pub fn read_all(&mut self) -> Result<PointChunk> {
        let mut all = PointChunk::default();
        while let Some(c) = self.next_chunk(DEFAULT_CHUNK_POINTS)? {
            let first = all.len() as u64;
            all.append(c).map_err(|m| Error::format(&self.path, Some(first), m))?;
        }
        Ok(all)
    }
}

/// Opens a point cloud, choosing the reader by extension (.las .laz .ply .pcd .bin).
pub fn open_point_cloud(path: &Path) -> Result<PointReader> {
    let format = PointFormat::from_path(path).ok_or_else(|| Error::Unsupported {
        path: path.to_path_buf(),
        message: "point cloud extension (expected .las, .laz, .ply, .pcd or .bin)".into(),
    })?;
    let inner = match format {
        PointFormat::Las | PointFormat::Laz => Inner::Las(Box::new(LasReader::open(path)?)),
        PointFormat::Ply => memory(read_ply(path)?),
        PointFormat::Pcd => memory(read_pcd(path)?),
        PointFormat::KittiBin => memory(read_kitti_bin(path)?),
    };
    Ok(PointReader { path: path.to_path_buf(), format, inner })
}

fn memory((chunk, non_finite_skipped): (PointChunk, u64)) -> Inner {
    Inner::Memory { chunk, next: 0, non_finite_skipped }
}

/// Reads a whole point cloud file into one chunk.
pub fn read_point_cloud(path: &Path) -> Result<PointChunk> {
    open_point_cloud(path)?.read_all()
}

fn take_range(chunk: &PointChunk, next: &mut usize, max: usize) -> Option<PointChunk> {
    let (a, b) = (*next, (*next + max).min(chunk.len()));
    if a >= b {
        return None;
    }
    *next = b;
    if a == 0 && b == chunk.len() {
        return Some(chunk.clone());
    }
    Some(chunk.slice(a..b))
}

/// Positions of the points of `paths` whose GPS time lies within `half_window_s` of `time_s`, in
/// file and record order, streamed chunk by chunk (memory holds the kept points only); a file
/// without GPS time is an error.
pub fn read_positions_near_time(paths: &[PathBuf], time_s: f64, half_window_s: f64) -> Result<Vec<glam::DVec3>> {
    let mut points = Vec::new();
    for path in paths {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(DEFAULT_CHUNK_POINTS)? {
            let times = chunk
                .gps_time_s
                .as_deref()
                .ok_or_else(|| Error::format(path, None, "no GPS time: points cannot be selected by time"))?;
            let near = |t: f64| (t - time_s).abs() <= half_window_s;
            points.extend(chunk.positions_m.iter().zip(times).filter(|(_, t)| near(**t)).map(|(p, _)| *p));
        }
    }
    Ok(points)
}
