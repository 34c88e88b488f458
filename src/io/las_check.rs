//! Size checks on a LAS/LAZ header made before the las crate sees the file, so that a corrupt
//! count or length errors instead of driving a huge allocation.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use crate::{Error, Result};

/// Point formats georay reads and writes (0-3: LAS 1.2 style; 6-8: LAS 1.4 extended).
pub const SUPPORTED_POINT_FORMATS: [u8; 7] = [0, 1, 2, 3, 6, 7, 8];

/// Base record length of each LAS point format 0..=10 (without extra bytes).
const BASE_RECORD_LEN: [u16; 11] = [20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67];

/// The header fields the checks need, read straight from the bytes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawFacts {
    pub point_format_id: u8,
    pub compressed: bool,
    pub record_len: u16,
    /// LAZ: chunks in the chunk table (None when there is no table).
    pub laz_chunk_count: Option<u64>,
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn le_f64(b: &[u8], at: usize) -> f64 {
    f64::from_bits(le_u64(b, at))
}

fn le_u64(b: &[u8], at: usize) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(a)
}

/// Reads up to `buf.len()` bytes (fewer only where the file ends); returns how many were read.
pub fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// Checks the header of the LAS/LAZ file at `path` against the file's size and returns its facts.
pub(crate) fn check_las_header(path: &Path) -> Result<RawFacts> {
    let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let bad = |msg: String| Error::format(path, None, msg);
    let mut h = [0u8; 375];
    let got = read_up_to(&mut file, &mut h).map_err(|e| Error::io(path, e))?;
    if got < 227 || &h[0..4] != b"LASF" {
        return Err(bad(format!(
            "not a LAS file: expected the 'LASF' signature and a header of at least 227 bytes, got {got} bytes"
        )));
    }
    let (major, minor) = (h[24], h[25]);
    if major != 1 || minor > 4 {
        return Err(Error::Unsupported { path: path.into(), message: format!("LAS version {major}.{minor}") });
    }
    let header_size = u64::from(le_u16(&h, 94));
    let offset_to_point_data = u64::from(le_u32(&h, 96));
    let vlr_count = u64::from(le_u32(&h, 100));
    let format_byte = h[104];
    let compressed = format_byte & 0xC0 != 0;
    let point_format_id = format_byte & 0x3F;
    let record_len = le_u16(&h, 105);
    let legacy_count = u64::from(le_u32(&h, 107));
    let is_14 = minor >= 4;
    if is_14 && got < 375 {
        return Err(bad(format!("LAS 1.4 header needs 375 bytes, file has {got}")));
    }
    let point_count = if is_14 && legacy_count == 0 { le_u64(&h, 247) } else { legacy_count };
    if header_size < 227 || header_size > offset_to_point_data || offset_to_point_data > file_len {
        return Err(bad(format!(
            "header size {header_size} / offset to point data {offset_to_point_data} inconsistent with file size {file_len} bytes"
        )));
    }
    for (axis, at) in [("x", 131), ("y", 139), ("z", 147)] {
        let scale = le_f64(&h, at);
        let offset = le_f64(&h, at + 24);
        if !(scale.is_finite() && scale > 0.0 && offset.is_finite()) {
            return Err(bad(format!(
                "{axis} scale {scale} / offset {offset}: a positive finite scale and a finite offset are expected"
            )));
        }
    }
    if !SUPPORTED_POINT_FORMATS.contains(&point_format_id) {
        return Err(Error::Unsupported {
            path: path.into(),
            message: format!("LAS point format {point_format_id} (supported: 0-3, 6-8)"),
        });
    }
    let base_len = BASE_RECORD_LEN[usize::from(point_format_id)];
    if record_len < base_len {
        return Err(bad(format!(
            "point record length {record_len} is shorter than point format {point_format_id}'s {base_len} bytes"
        )));
    }
    // 54 bytes per VLR header at least.
    if vlr_count.saturating_mul(54) > offset_to_point_data - header_size {
        return Err(bad(format!(
            "{vlr_count} VLRs cannot fit between the header and the point data at byte {offset_to_point_data}"
        )));
    }
    let point_bytes = point_count
        .checked_mul(u64::from(record_len))
        .ok_or_else(|| bad(format!("point count {point_count} x record length {record_len} overflows")))?;
    let end_of_points = offset_to_point_data
        .checked_add(point_bytes)
        .ok_or_else(|| bad(format!("point count {point_count} overflows the file offsets")))?;
    if !compressed && end_of_points > file_len {
        let first_cut = (file_len - offset_to_point_data) / u64::from(record_len);
        return Err(Error::format(
            path,
            Some(first_cut),
            format!(
                "header claims {point_count} points of {record_len} bytes from byte {offset_to_point_data}: \
                 needs {end_of_points} bytes, file has {file_len}; point record {first_cut} is the first cut off \
                 (truncated or corrupt)"
            ),
        ));
    }
    if is_14 {
        let start_of_first_evlr = le_u64(&h, 235);
        let evlr_count = le_u32(&h, 243);
        if start_of_first_evlr > 0 && evlr_count > 0 {
            check_evlr(path, &mut file, start_of_first_evlr, file_len)?;
        }
    }
    let mut laz_chunk_count = None;
    if compressed {
        let chunk_size = super::laz_check::check_laszip_vlr(path, &mut file, header_size, vlr_count, record_len)?;
        laz_chunk_count = check_laz_chunk_table(path, &mut file, offset_to_point_data, file_len)?;
        // Fixed-size chunks hold at most chunks x chunk_size points (the last may be short).
        if let (Some(chunks), Some(size)) = (laz_chunk_count, chunk_size) {
            if point_count > chunks.saturating_mul(u64::from(size)) {
                return Err(bad(format!(
                    "header claims {point_count} points, the LAZ chunk table holds {chunks} chunks of {size} points"
                )));
            }
        }
    }
    Ok(RawFacts { point_format_id, compressed, record_len, laz_chunk_count })
}

fn check_evlr(path: &Path, file: &mut File, start: u64, file_len: u64) -> Result<()> {
    let bad = |msg: String| Error::format(path, None, msg);
    if start.saturating_add(60) > file_len {
        return Err(bad(format!("first EVLR at byte {start} lies beyond the file's {file_len} bytes")));
    }
    let mut evlr = [0u8; 60];
    file.seek(SeekFrom::Start(start)).map_err(|e| Error::io(path, e))?;
    file.read_exact(&mut evlr).map_err(|e| Error::io(path, e))?;
    let len = le_u64(&evlr, 20);
    if start.saturating_add(60).saturating_add(len) > file_len {
        return Err(bad(format!("EVLR at byte {start} claims {len} bytes, beyond the file's {file_len} bytes")));
    }
    Ok(())
}

/// LAZ: the point data starts with the chunk table's offset; its chunk count must fit the data.
fn check_laz_chunk_table(path: &Path, file: &mut File, data_start: u64, file_len: u64) -> Result<Option<u64>> {
    let bad = |msg: String| Error::format(path, None, msg);
    let mut word = [0u8; 8];
    file.seek(SeekFrom::Start(data_start)).map_err(|e| Error::io(path, e))?;
    if read_up_to(file, &mut word).map_err(|e| Error::io(path, e))? < 8 {
        return Err(bad("LAZ point data is missing its chunk table offset".into()));
    }
    let mut table_at = i64::from_le_bytes(word);
    let mut where_from = format!("at byte {data_start}");
    // As laz reads it: an offset not past the point data start (a writer that could not seek back,
    // -1) is looked for in the file's last 8 bytes; not there either means no table (laz scans).
    if table_at <= data_start as i64 && file_len >= 8 {
        file.seek(SeekFrom::Start(file_len - 8)).map_err(|e| Error::io(path, e))?;
        file.read_exact(&mut word).map_err(|e| Error::io(path, e))?;
        table_at = i64::from_le_bytes(word);
        where_from = format!("in the last 8 bytes (byte {})", file_len - 8);
    }
    let Ok(table_at) = u64::try_from(table_at) else {
        return Ok(None);
    };
    if table_at <= data_start {
        return Ok(None);
    }
    // An empty LAZ (zero points) has its table right after the offset word.
    if table_at < data_start + 8 || table_at.saturating_add(8) > file_len {
        return Err(bad(format!(
            "LAZ chunk table offset {table_at} (read {where_from}) outside the point data (file {file_len} bytes)"
        )));
    }
    file.seek(SeekFrom::Start(table_at)).map_err(|e| Error::io(path, e))?;
    file.read_exact(&mut word).map_err(|e| Error::io(path, e))?;
    let chunk_count = u64::from(le_u32(&word, 4));
    if chunk_count > table_at - data_start {
        return Err(bad(format!(
            "LAZ chunk table claims {chunk_count} chunks in {} bytes of point data",
            table_at - data_start
        )));
    }
    Ok(Some(chunk_count))
}

/// VLR of the LASzip compressor description.
const LASZIP_USER_ID: &str = "laszip encoded";
const LASZIP_RECORD_ID: u16 = 22204;

/// Whether the parallel LAZ decompressor may be used: it asserts (panics) when the header promises
/// more points than the chunks hold, so it is used only with fixed-size chunks whose capacity
/// matches the count; a count beyond that capacity is an error.
pub(crate) fn laz_parallel_is_safe(path: &Path, header: &las::Header, chunk_count: Option<u64>) -> Result<bool> {
    let Some(chunks) = chunk_count else {
        return Ok(false);
    };
    let Some(vlr) = header.vlrs().iter().find(|v| v.user_id == LASZIP_USER_ID && v.record_id == LASZIP_RECORD_ID)
    else {
        return Err(Error::format(path, None, "LAZ file without its LASzip VLR"));
    };
    if vlr.data.len() < 16 {
        return Err(Error::format(path, None, format!("LASzip VLR of {} bytes, expected at least 16", vlr.data.len())));
    }
    let chunk_size = u64::from(le_u32(&vlr.data, 12));
    if chunk_size == u64::from(u32::MAX) {
        return Ok(false); // variable-size chunks: counts are inside the compressed table
    }
    let count = header.number_of_points();
    let capacity = chunks.saturating_mul(chunk_size);
    if count > capacity || (chunks > 0 && count <= (chunks - 1) * chunk_size) {
        return Err(Error::format(
            path,
            None,
            format!("header claims {count} points, the LAZ chunk table holds {chunks} chunks of {chunk_size} points"),
        ));
    }
    Ok(true)
}
