//! The chunks of a LAS/LAZ file (LAZ: its chunk table; LAS: fixed runs of records) with the GPS
//! time of each chunk's first point, so a planner can map times to point ranges and a worker can
//! read only the chunks (and bytes) its tile needs.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::las_read::LasReader;
use crate::{Error, Result};

/// Records per pseudo-chunk of an uncompressed LAS (LASzip's default chunk size).
pub const LAS_PSEUDO_CHUNK_POINTS: u64 = 50_000;

/// One chunk: its points and bytes in the file, and the GPS time of its first point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LasChunkSpan {
    pub first_point: u64,
    pub point_count: u64,
    /// Byte offset of the chunk in the file and its length.
    pub byte_start: u64,
    pub byte_count: u64,
    /// GPS time of the chunk's first point, as stored.
    pub first_time_s: f64,
}

/// The chunks of one LAS/LAZ file, in point order, with non-decreasing first times.
#[derive(Debug, Clone, PartialEq)]
pub struct LasChunkIndex {
    pub path: PathBuf,
    pub point_count: u64,
    pub compressed: bool,
    /// Bytes before the point data (header and VLRs; LAZ: up to its chunk-table offset).
    pub point_data_start: u64,
    pub chunks: Vec<LasChunkSpan>,
}

/// Reads the chunk layout of `path` and the time of each chunk's first point (one decoded point per
/// chunk). Errors: no GPS time, or first times that decrease (the points are not in time order).
pub fn las_chunk_index(path: &Path) -> Result<LasChunkIndex> {
    let mut reader = LasReader::open(path)?;
    let info = reader.info().clone();
    if !info.fields().gps_time {
        return Err(Error::format(path, None, "no GPS time: tiles along the trajectory need point times"));
    }
    let point_data_start = offset_to_point_data(path)?;
    let mut spans: Vec<(u64, u64, u64, u64)> = Vec::new();
    if info.compressed {
        let las_header = las::Reader::from_path(path).map_err(|e| super::las_read::las_error(path, None, e))?;
        let layout = super::laz_check::laz_layout(path, las_header.header())
            .ok_or_else(|| Error::format(path, None, "LAZ without a readable chunk table"))?;
        let (mut point, mut byte) = (0u64, layout.first_chunk_byte);
        for entry in layout.table.as_ref() {
            let count = entry.point_count.min(info.point_count.saturating_sub(point));
            if count > 0 {
                spans.push((point, count, byte, entry.byte_count));
            }
            point += count;
            byte += entry.byte_count;
        }
    } else {
        let record = u64::from(info.record_len);
        let mut point = 0;
        while point < info.point_count {
            let count = LAS_PSEUDO_CHUNK_POINTS.min(info.point_count - point);
            spans.push((point, count, point_data_start + point * record, count * record));
            point += count;
        }
    }
    let mut chunks = Vec::with_capacity(spans.len());
    for (first_point, point_count, byte_start, byte_count) in spans {
        reader.seek(first_point)?;
        let time = first_time(&mut reader, path, first_point)?;
        if let Some(prev) = chunks.last().map(|c: &LasChunkSpan| c.first_time_s) {
            if time.partial_cmp(&prev).is_none_or(|o| o.is_lt()) {
                return Err(Error::format(
                    path,
                    Some(first_point),
                    format!("GPS time {time} s is before the previous chunk's {prev} s: the points are not in time order (sort them by GPS time first)"),
                ));
            }
        }
        chunks.push(LasChunkSpan { first_point, point_count, byte_start, byte_count, first_time_s: time });
    }
    Ok(LasChunkIndex {
        path: path.to_path_buf(),
        point_count: info.point_count,
        compressed: info.compressed,
        point_data_start,
        chunks,
    })
}

/// The header's "offset to point data" (bytes 96..100).
fn offset_to_point_data(path: &Path) -> Result<u64> {
    use std::io::{Read, Seek, SeekFrom};
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut word = [0u8; 4];
    file.seek(SeekFrom::Start(96)).and_then(|_| file.read_exact(&mut word)).map_err(|e| Error::io(path, e))?;
    Ok(u64::from(u32::from_le_bytes(word)))
}

fn first_time(reader: &mut LasReader, path: &Path, index: u64) -> Result<f64> {
    let chunk = reader.next_chunk(1)?.ok_or_else(|| Error::format(path, Some(index), "point missing"))?;
    let time = chunk.gps_time_s.as_ref().and_then(|t| t.first().copied());
    time.filter(|t| t.is_finite()).ok_or_else(|| Error::format(path, Some(index), "GPS time is not a finite number"))
}

impl LasChunkIndex {
    /// The first point whose time is `>= time_s` (the point count when none is): the chunk is found
    /// from the first times, then decoded to find the exact point. Times must not decrease.
    pub fn first_at_or_after(&self, time_s: f64) -> Result<u64> {
        // The last chunk starting before time_s holds the crossing (or it is the next chunk's start).
        let k = self.chunks.partition_point(|c| c.first_time_s < time_s);
        let Some(chunk) = k.checked_sub(1).and_then(|k| self.chunks.get(k)) else {
            return Ok(0);
        };
        let mut reader = LasReader::open(&self.path)?;
        reader.seek(chunk.first_point)?;
        let points = reader
            .next_chunk(chunk.point_count as usize)?
            .ok_or_else(|| Error::format(&self.path, Some(chunk.first_point), "chunk missing"))?;
        let times = points.gps_time_s.unwrap_or_default();
        if let Some(i) = times.windows(2).position(|w| w[1].partial_cmp(&w[0]).is_none_or(|o| o.is_lt())) {
            return Err(Error::format(
                &self.path,
                Some(chunk.first_point + i as u64 + 1),
                format!("GPS time {} s after {} s: the points are not in time order", times[i + 1], times[i]),
            ));
        }
        Ok(chunk.first_point + times.partition_point(|&t| t < time_s) as u64)
    }

    /// Indices of the chunks holding points `first..end` (empty for an empty range).
    pub fn chunks_of(&self, first: u64, end: u64) -> std::ops::Range<usize> {
        if first >= end {
            return 0..0;
        }
        let a = self.chunks.partition_point(|c| c.first_point + c.point_count <= first);
        let b = self.chunks.partition_point(|c| c.first_point < end);
        a..b.max(a)
    }
}
