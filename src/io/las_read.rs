//! LAS/LAZ 1.2-1.4 reading (point formats 0-3, 6-8) in bounded chunks, and the header facts.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use super::chunk::{FieldSet, PointChunk};
use super::extra_bytes::{self, ExtraBytesDescriptor};
use super::las_check::{check_las_header, laz_parallel_is_safe};
use crate::{Error, Result};

/// How the GPS time of the points counts (LAS global encoding bit 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum GpsTimeType {
    /// Seconds of the GPS week (bit clear).
    WeekSeconds,
    /// Adjusted standard GPS time: GPS seconds since 1980-01-06 minus 1e9 (bit set).
    AdjustedStandard,
}

/// One VLR or EVLR of a LAS file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VlrInfo {
    pub user_id: String,
    pub record_id: u16,
    pub description: String,
    /// Payload length in bytes.
    pub data_len: usize,
    /// True for an extended VLR (after the points).
    pub extended: bool,
}

/// One `LASF_Projection` record (2112 WKT, 34735-34737 GeoTIFF), its payload as stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CrsVlr {
    pub record_id: u16,
    pub description: String,
    pub data: Vec<u8>,
}

/// Header facts of a LAS/LAZ file.
#[derive(Debug, Clone, PartialEq)]
pub struct LasInfo {
    /// (major, minor), e.g. (1, 4).
    pub version: (u8, u8),
    pub point_format_id: u8,
    /// True for LAZ.
    pub compressed: bool,
    pub point_count: u64,
    /// Bytes per point record, extra bytes included.
    pub record_len: u16,
    /// Header bounds (not recomputed from the points).
    pub bounds_min_m: DVec3,
    pub bounds_max_m: DVec3,
    pub scale_m: DVec3,
    pub offset_m: DVec3,
    pub gps_time_type: GpsTimeType,
    pub vlrs: Vec<VlrInfo>,
    pub has_wkt_crs: bool,
    pub has_geotiff_crs: bool,
    /// The coordinate reference system records (WKT, GeoTIFF keys / doubles / ASCII), as stored,
    /// for writers to carry into derived files.
    pub crs_vlrs: Vec<CrsVlr>,
    pub extra_bytes: Vec<ExtraBytesDescriptor>,
    pub generating_software: String,
    pub system_identifier: String,
}

impl LasInfo {
    /// Standard fields the point format carries.
    pub fn fields(&self) -> FieldSet {
        let f = self.point_format_id;
        FieldSet {
            intensity: true,
            gps_time: matches!(f, 1 | 3 | 4 | 5 | 6..=10),
            rgb: matches!(f, 2 | 3 | 5 | 7 | 8 | 10),
            classification: true,
            returns: true,
        }
    }
}

/// A streaming LAS/LAZ reader: memory is bounded by the chunk size, whatever the file's.
pub struct LasReader {
    path: PathBuf,
    reader: las::Reader,
    info: LasInfo,
    next_index: u64,
}

impl std::fmt::Debug for LasReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LasReader").field("path", &self.path).field("next_index", &self.next_index).finish()
    }
}

pub(crate) fn las_error(path: &Path, record: Option<u64>, e: las::Error) -> Error {
    match e {
        las::Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            Error::format(path, record, format!("truncated point data: {io}"))
        }
        // A seek past what the OS allows or undecodable bytes: an offset or length in the file is
        // corrupt, not the disk.
        las::Error::Io(io)
            if matches!(io.kind(), std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData) =>
        {
            Error::format(
                path,
                record,
                format!("corrupt offset or length in the header, a VLR or the point data: {io}"),
            )
        }
        las::Error::Io(io) => Error::io(path, io),
        other => Error::format(path, record, other.to_string()),
    }
}

impl LasReader {
    /// Opens `path` after checking its header against the file size.
    pub fn open(path: &Path) -> Result<Self> {
        let facts = check_las_header(path)?;
        let open = |parallel: las::LazParallelism| -> Result<las::Reader> {
            let file = File::open(path).map_err(|e| Error::io(path, e))?;
            let options = las::ReaderOptions::default().with_laz_parallelism(parallel);
            las::Reader::with_options(BufReader::new(file), options).map_err(|e| match las_error(path, None, e) {
                Error::Format { path, record, message } => {
                    let place = if facts.compressed { "header, VLRs or LAZ chunk table" } else { "header or VLRs" };
                    Error::Format { path, record, message: format!("{place}: {message}") }
                }
                other => other,
            })
        };
        let mut reader = open(las::LazParallelism::No)?;
        if facts.compressed {
            super::laz_check::check_laz_chunks(path, reader.header())?;
        }
        if facts.compressed && laz_parallel_is_safe(path, reader.header(), facts.laz_chunk_count)? {
            reader = open(las::LazParallelism::Yes)?;
        }
        let h = reader.header();
        let t = h.transforms();
        let b = h.bounds();
        let mut vlrs = Vec::new();
        let mut descriptors = Vec::new();
        for (vlr, extended) in h.vlrs().iter().map(|v| (v, false)).chain(h.evlrs().iter().map(|v| (v, true))) {
            if vlr.user_id == extra_bytes::USER_ID && vlr.record_id == extra_bytes::RECORD_ID {
                descriptors = extra_bytes::parse_descriptors(&vlr.data).map_err(|m| Error::format(path, None, m))?;
            }
            vlrs.push(VlrInfo {
                user_id: vlr.user_id.clone(),
                record_id: vlr.record_id,
                description: vlr.description.clone(),
                data_len: vlr.data.len(),
                extended,
            });
        }
        let base_len = usize::from(facts.record_len) - usize::from(h.point_format().extra_bytes);
        let described: usize = descriptors.iter().map(|d| d.byte_len).sum();
        if described > usize::from(h.point_format().extra_bytes) {
            return Err(Error::format(
                path,
                None,
                format!(
                    "Extra Bytes VLR describes {described} bytes per point, records have {} extra (record length {}, base {base_len})",
                    h.point_format().extra_bytes,
                    facts.record_len
                ),
            ));
        }
        let info = LasInfo {
            version: (h.version().major, h.version().minor),
            point_format_id: facts.point_format_id,
            compressed: facts.compressed,
            point_count: h.number_of_points(),
            record_len: facts.record_len,
            bounds_min_m: DVec3::new(b.min.x, b.min.y, b.min.z),
            bounds_max_m: DVec3::new(b.max.x, b.max.y, b.max.z),
            scale_m: DVec3::new(t.x.scale, t.y.scale, t.z.scale),
            offset_m: DVec3::new(t.x.offset, t.y.offset, t.z.offset),
            gps_time_type: if h.gps_time_type().is_standard() {
                GpsTimeType::AdjustedStandard
            } else {
                GpsTimeType::WeekSeconds
            },
            has_wkt_crs: h.all_vlrs().any(|v| v.is_wkt_crs()),
            has_geotiff_crs: h.all_vlrs().any(|v| v.is_geotiff_crs()),
            crs_vlrs: h
                .all_vlrs()
                .filter(|v| v.is_wkt_crs() || v.is_geotiff_crs())
                .map(|v| CrsVlr { record_id: v.record_id, description: v.description.clone(), data: v.data.clone() })
                .collect(),
            vlrs,
            extra_bytes: descriptors,
            generating_software: h.generating_software().to_string(),
            system_identifier: h.system_identifier().to_string(),
        };
        Ok(Self { path: path.to_path_buf(), reader, info, next_index: 0 })
    }

    /// Header facts.
    pub fn info(&self) -> &LasInfo {
        &self.info
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Moves to point `index` (0-based; the point count = the end): the next chunk starts there.
    /// LAZ decodes from the start of the compressed chunk holding it (the chunk table says where).
    pub fn seek(&mut self, index: u64) -> Result<()> {
        if index > self.info.point_count {
            return Err(Error::format(
                &self.path,
                Some(index),
                format!("seek past the last point ({} points)", self.info.point_count),
            ));
        }
        self.reader.seek(index).map_err(|e| las_error(&self.path, Some(index), e))?;
        self.next_index = index;
        Ok(())
    }

    /// The index of the next point read.
    pub fn position(&self) -> u64 {
        self.next_index
    }

    /// Reads the next at most `max_points` points; None at the end.
    pub fn next_chunk(&mut self, max_points: usize) -> Result<Option<PointChunk>> {
        let remaining = self.info.point_count - self.next_index;
        let n = remaining.min(max_points.max(1) as u64);
        if n == 0 {
            return Ok(None);
        }
        let first = self.next_index;
        let data = match self.reader.read_points(n) {
            Ok(data) => data,
            Err(e) if self.info.compressed => {
                let located = super::laz_locate::locate_corrupt_chunk(&self.path, self.reader.header(), first, n);
                return Err(match located {
                    Some(chunk) => Error::format(&self.path, Some(first), format!("{chunk}: {e}")),
                    None => las_error(&self.path, Some(first), e),
                });
            }
            Err(e) => return Err(las_error(&self.path, Some(first), e)),
        };
        if data.len() as u64 != n {
            return Err(Error::format(
                &self.path,
                Some(first + data.len() as u64),
                format!("expected {} points, the point data ended", self.info.point_count),
            ));
        }
        self.next_index += n;
        let record_len = data.record_len();
        let positions_m = positions_of_records(data.raw_bytes(), record_len, data.transforms());
        let extra_start = record_len - usize::from(data.format().extra_bytes);
        let extra = extra_bytes::decode_fields(&self.info.extra_bytes, data.raw_bytes(), record_len, extra_start);
        Ok(Some(PointChunk {
            positions_m,
            intensity: Some(data.intensity().collect()),
            gps_time_s: data.gps_time().map(|g| g.collect()),
            rgb_u16: data.rgb().map(|c| c.map(|(r, g, b)| [r, g, b]).collect()),
            classification: Some(data.classification().collect()),
            return_number: Some(data.return_number().collect()),
            number_of_returns: Some(data.number_of_returns().collect()),
            extra,
        }))
    }
}

/// World positions of raw LAS records (X, Y, Z: little-endian i32 at bytes 0, 4, 8 of every
/// point format), scaled and offset by `t` exactly as `las::PointData::x()` does; in parallel.
fn positions_of_records(raw: &[u8], record_len: usize, t: &las::Vector<las::Transform>) -> Vec<DVec3> {
    let coordinate = |r: &[u8], at: usize| match r.get(at..at + 4) {
        Some(&[a, b, c, d]) => i32::from_le_bytes([a, b, c, d]),
        _ => 0,
    };
    raw.par_chunks_exact(record_len.max(12))
        .map(|r| DVec3::new(t.x.direct(coordinate(r, 0)), t.y.direct(coordinate(r, 4)), t.z.direct(coordinate(r, 8))))
        .collect()
}
