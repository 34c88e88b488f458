//! LAZ chunks checked before decoding: the chunk table is read once, and a layered (LAS 1.4, point
//! format 6+) chunk's declared layer sizes must fit inside the chunk. The laz decoder sizes one
//! buffer per layer from those u32s, so a corrupt size would zero up to 4 GiB per layer (seconds of
//! memset per chunk, or an abort) before it finds the data missing.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use laz::laszip::{ChunkTable, LazItemType, LazVlr};

use crate::{Error, Result};

/// VLR of the LASzip compressor description.
const LASZIP_USER_ID: &str = "laszip encoded";
const LASZIP_RECORD_ID: u16 = 22204;

/// A LAZ file's compressor description, chunk table and the byte where the first chunk starts.
pub(super) struct LazLayout {
    pub vlr: LazVlr,
    pub table: ChunkTable,
    /// Byte offset of chunk 0 (after the 8-byte chunk-table offset).
    pub first_chunk_byte: u64,
}

/// Reads the LASzip VLR and the chunk table of `path`; None when either is missing or unreadable
/// (the decoder then reports the problem itself).
pub(super) fn laz_layout(path: &Path, header: &las::Header) -> Option<LazLayout> {
    let vlr = header.vlrs().iter().find(|v| v.user_id == LASZIP_USER_ID && v.record_id == LASZIP_RECORD_ID)?;
    let vlr = LazVlr::from_buffer(&vlr.data).ok()?;
    let mut file = File::open(path).ok()?;
    let mut word = [0u8; 4];
    file.seek(SeekFrom::Start(96)).ok()?;
    file.read_exact(&mut word).ok()?;
    let data_start = u64::from(u32::from_le_bytes(word));
    file.seek(SeekFrom::Start(data_start)).ok()?;
    let table = ChunkTable::read_from(BufReader::new(file), &vlr).ok()?;
    Some(LazLayout { vlr, table, first_chunk_byte: data_start + ChunkTable::OFFSET_SIZE as u64 })
}

/// Layer-size words a layered item stores per chunk (LASzip 1.4 "layered chunked" encoding);
/// None for the point-wise (point format 0-5) items.
fn layer_count(item: LazItemType) -> Option<u64> {
    match item {
        LazItemType::Point14 => Some(9),
        LazItemType::RGB14 | LazItemType::WavePacket14 => Some(1),
        LazItemType::RGBNIR14 => Some(2),
        LazItemType::Byte14(n) => Some(u64::from(n)),
        _ => None,
    }
}

/// Checks every layered chunk of `path`: its first point, point count and layer sizes must fit the
/// chunk's byte count from the table. The error names the chunk, its first point and byte offset.
pub(crate) fn check_laz_chunks(path: &Path, header: &las::Header) -> Result<()> {
    let Some(layout) = laz_layout(path, header) else {
        return Ok(());
    };
    let layers: Option<u64> = layout.vlr.items().iter().map(|i| layer_count(i.item_type())).sum();
    let Some(layers) = layers.filter(|&n| n > 0) else {
        return Ok(()); // point-wise chunks: no declared sizes to trust
    };
    let first_point_bytes = layout.vlr.items_size();
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut file = BufReader::new(file);
    let total = header.number_of_points();
    let (mut point, mut byte) = (0u64, layout.first_chunk_byte);
    for (k, entry) in layout.table.as_ref().iter().enumerate() {
        let bad = |message: String| {
            let end = point.saturating_add(entry.point_count).min(total);
            Error::format(path, Some(point), format!("LAZ chunk {k} (points {point}..{end}) at byte {byte}: {message}"))
        };
        let sizes_at = byte.saturating_add(first_point_bytes).saturating_add(4);
        let sizes_end = sizes_at.saturating_add(4 * layers);
        if sizes_end > file_len.min(byte.saturating_add(entry.byte_count)) {
            return Err(bad(format!("{} bytes cannot hold its layer sizes", entry.byte_count)));
        }
        file.seek(SeekFrom::Start(sizes_at)).map_err(|e| Error::io(path, e))?;
        let mut declared = 0u64;
        for _ in 0..layers {
            let mut word = [0u8; 4];
            file.read_exact(&mut word).map_err(|e| Error::io(path, e))?;
            declared += u64::from(u32::from_le_bytes(word));
        }
        let available = entry.byte_count - (sizes_end - byte);
        if declared > available {
            return Err(bad(format!("layer sizes claim {declared} bytes, the chunk has {available} after them")));
        }
        point = point.saturating_add(entry.point_count);
        byte = byte.saturating_add(entry.byte_count);
    }
    Ok(())
}

/// Finds the LASzip VLR among the `vlr_count` VLRs after the header (walking their raw 54-byte
/// headers, before the las crate parses them: it panics on a VLR listing no items) and checks it:
/// a supported compressor, at least one item, items as long as the point record. The error names
/// the VLR's byte offset. Returns the fixed chunk size in points (None: variable-size chunks).
pub(crate) fn check_laszip_vlr(
    path: &Path,
    file: &mut File,
    header_size: u64,
    vlr_count: u64,
    record_len: u16,
) -> Result<Option<u32>> {
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut at = header_size;
    for _ in 0..vlr_count {
        let mut head = [0u8; 54];
        if at.saturating_add(54) > file_len {
            break; // the las crate reports the truncated VLR
        }
        file.seek(SeekFrom::Start(at)).map_err(|e| Error::io(path, e))?;
        file.read_exact(&mut head).map_err(|e| Error::io(path, e))?;
        let user_id = String::from_utf8_lossy(&head[2..18]).trim_end_matches('\0').to_string();
        let record_id = u16::from_le_bytes([head[18], head[19]]);
        let data_len = u64::from(u16::from_le_bytes([head[20], head[21]]));
        if user_id == LASZIP_USER_ID && record_id == LASZIP_RECORD_ID {
            let bad = |message: String| Error::format(path, None, format!("LASzip VLR at byte {at}: {message}"));
            if at + 54 + data_len > file_len {
                return Err(bad(format!("{data_len} bytes of data run past the end of the file")));
            }
            let mut data = vec![0u8; data_len as usize];
            file.read_exact(&mut data).map_err(|e| Error::io(path, e))?;
            let compressor = data.get(..2).map_or(0, |b| u16::from_le_bytes([b[0], b[1]]));
            // 2: point-wise chunked (formats 0-5), 3: layered chunked (6-10); 0 and 1 are not read.
            if !(2..=3).contains(&compressor) {
                return Err(bad(format!("compressor {compressor} (expected 2 or 3, chunked LASzip)")));
            }
            let vlr = LazVlr::from_buffer(&data).map_err(|e| bad(e.to_string()))?;
            if vlr.items().is_empty() {
                return Err(bad("lists no items (expected the point's fields)".into()));
            }
            if vlr.items_size() != u64::from(record_len) {
                return Err(bad(format!(
                    "items describe {} bytes per point, the header's point record length is {record_len}",
                    vlr.items_size()
                )));
            }
            return Ok((!vlr.uses_variable_size_chunks()).then(|| vlr.chunk_size()));
        }
        at += 54 + data_len;
    }
    Err(Error::format(path, None, "LAZ file without its LASzip VLR (user id 'laszip encoded', record 22204)"))
}
