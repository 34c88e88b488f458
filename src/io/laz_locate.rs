//! A failed LAZ read located: the compressed chunk that does not decode, and its byte offset.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// Decodes, one by one, the chunks of `path` that hold points `first..first + n` and names the
/// first that fails: "LAZ chunk K (points A..B) at byte OFFSET (LEN bytes)". None when the file
/// has no chunk table or every chunk decodes alone.
pub(super) fn locate_corrupt_chunk(path: &Path, header: &las::Header, first: u64, n: u64) -> Option<String> {
    let layout = super::laz_check::laz_layout(path, header)?;
    let total = header.number_of_points();
    let mut reader = las::Reader::with_options(
        BufReader::new(File::open(path).ok()?),
        las::ReaderOptions::default().with_laz_parallelism(las::LazParallelism::No),
    )
    .ok()?;
    let (mut point, mut byte) = (0u64, layout.first_chunk_byte);
    for (k, entry) in layout.table.as_ref().iter().enumerate() {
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
