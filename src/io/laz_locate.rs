//! A failed LAZ read located: the compressed chunk that does not decode, and its byte offset.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// VLR of the LASzip compressor description.
const LASZIP_USER_ID: &str = "laszip encoded";
const LASZIP_RECORD_ID: u16 = 22204;

/// Decodes, one by one, the chunks of `path` that hold points `first..first + n` and names the
/// first that fails: "LAZ chunk K (points A..B) at byte OFFSET (LEN bytes)". None when the file
/// has no chunk table or every chunk decodes alone.
pub(super) fn locate_corrupt_chunk(path: &Path, header: &las::Header, first: u64, n: u64) -> Option<String> {
    let vlr = header.vlrs().iter().find(|v| v.user_id == LASZIP_USER_ID && v.record_id == LASZIP_RECORD_ID)?;
    let laz_vlr = laz::LazVlr::from_buffer(&vlr.data).ok()?;
    let mut file = File::open(path).ok()?;
    let mut word = [0u8; 4];
    file.seek(SeekFrom::Start(96)).ok()?;
    file.read_exact(&mut word).ok()?;
    let data_start = u64::from(u32::from_le_bytes(word));
    file.seek(SeekFrom::Start(data_start)).ok()?;
    let table = laz::laszip::ChunkTable::read_from(BufReader::new(file), &laz_vlr).ok()?;
    let total = header.number_of_points();
    let mut reader = las::Reader::with_options(
        BufReader::new(File::open(path).ok()?),
        las::ReaderOptions::default().with_laz_parallelism(las::LazParallelism::No),
    )
    .ok()?;
    let (mut point, mut byte) = (0u64, data_start + laz::laszip::ChunkTable::OFFSET_SIZE as u64);
    for (k, entry) in table.as_ref().iter().enumerate() {
        let count = entry.point_count.min(total.saturating_sub(point));
        let end = point + count;
        if end > first && point < first + n && count > 0 {
            let bad =
                reader.seek(point).is_err() || reader.read_points(count).map_or(true, |d| d.len() as u64 != count);
            if bad {
                return Some(format!(
                    "LAZ chunk {k} (points {point}..{end}) at byte {byte} ({} bytes) does not decode",
                    entry.byte_count
                ));
            }
        }
        point = end;
        byte += entry.byte_count;
    }
    None
}
