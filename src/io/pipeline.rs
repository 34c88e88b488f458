//! Reading ahead and writing behind on helper threads, so point decode and encode overlap compute.
//!
//! Both keep the chunk order, so outputs are the same bytes as a plain loop over
//! [`super::PointReader::next_chunk`] and [`LasWriter::write_chunk`]; memory grows by the chunk
//! each helper works on plus `depth` queued chunks each way. The helper threads use rayon's global pool for the parallel LAZ
//! (de)compression like any other caller.

use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use super::chunk::PointChunk;
use super::las_read::LasInfo;
use super::las_write::LasWriter;
use super::open_point_cloud;
use crate::{Error, Result};

/// Chunks queued between the read-ahead thread and its caller by default: 0 = the thread decodes
/// one chunk while the caller works on the last and hands it over when asked (each chunk is about
/// 45 bytes a point; colorize's peak memory was the limit).
pub const READ_AHEAD_CHUNKS: usize = 0;
/// Chunks queued for the write-behind thread by default: 0 = one chunk is encoded while the
/// caller works on the next.
pub const WRITE_BEHIND_CHUNKS: usize = 0;

/// What a read-ahead thread sends: a chunk, the end (`Ok(None)`), or the error that ended it.
type ReadMessage = Result<Option<PointChunk>>;

/// The caller's side of [`with_read_ahead`]: header facts and the chunks in file order.
#[derive(Debug)]
pub struct ReadAhead {
    /// Points in the file.
    pub point_count: u64,
    /// LAS/LAZ header facts (None for other formats).
    pub las_info: Option<LasInfo>,
    chunks: Receiver<ReadMessage>,
    ended: bool,
}

impl ReadAhead {
    /// The next chunk (None at the end); the reader's error where it failed.
    pub fn next_chunk(&mut self) -> Result<Option<PointChunk>> {
        if self.ended {
            return Ok(None);
        }
        let message = self
            .chunks
            .recv()
            .unwrap_or_else(|_| Err(Error::InvalidInput("the point reader thread stopped before the end".into())));
        if !matches!(message, Ok(Some(_))) {
            self.ended = true;
        }
        message
    }
}

/// Opens `path` (any point format [`open_point_cloud`] reads) on a helper thread that decodes
/// chunks of `chunk_points` up to `depth` ahead of `body`. Errors opening the file are returned
/// before `body` runs; read errors come from [`ReadAhead::next_chunk`] in order.
pub fn with_read_ahead<T>(
    path: &Path,
    chunk_points: usize,
    depth: usize,
    body: impl FnOnce(&mut ReadAhead) -> Result<T>,
) -> Result<T> {
    let (header_tx, header_rx) = sync_channel::<Result<(u64, Option<LasInfo>)>>(1);
    let (tx, rx) = sync_channel::<ReadMessage>(depth);
    std::thread::scope(|scope| {
        scope.spawn(move || read_chunks(path, chunk_points, &header_tx, &tx));
        let header = header_rx.recv().unwrap_or_else(|_| {
            Err(Error::InvalidInput(format!("{}: the point reader thread stopped", path.display())))
        });
        let (point_count, las_info) = header?;
        let mut ahead = ReadAhead { point_count, las_info, chunks: rx, ended: false };
        // `ahead` (the receiver) drops on return, which stops the thread if it is still reading.
        body(&mut ahead)
    })
}

fn read_chunks(
    path: &Path,
    chunk_points: usize,
    header: &SyncSender<Result<(u64, Option<LasInfo>)>>,
    chunks: &SyncSender<ReadMessage>,
) {
    let mut reader = match open_point_cloud(path) {
        Ok(reader) => reader,
        Err(e) => {
            let _ = header.send(Err(e));
            return;
        }
    };
    if header.send(Ok((reader.point_count(), reader.las_info().cloned()))).is_err() {
        return;
    }
    loop {
        let message = reader.next_chunk(chunk_points);
        let last = !matches!(message, Ok(Some(_)));
        // A closed channel: the caller is done (finished early or failed); stop reading.
        if chunks.send(message).is_err() || last {
            return;
        }
    }
}

/// Runs `body` with a sink that hands chunks to `writer` on a helper thread (up to `depth`
/// queued), then finishes the writer there: the points written. A write error stops `body` at
/// its next hand-over and is the error returned; when `body` fails the output is abandoned.
pub fn with_write_behind<T>(
    writer: LasWriter,
    depth: usize,
    body: impl FnOnce(&mut dyn FnMut(PointChunk) -> Result<()>) -> Result<T>,
) -> Result<(T, u64)> {
    let (tx, rx) = sync_channel::<Option<PointChunk>>(depth);
    std::thread::scope(|scope| {
        let thread = scope.spawn(move || write_chunks(writer, &rx));
        let mut sink = |chunk: PointChunk| {
            tx.send(Some(chunk)).map_err(|_| Error::InvalidInput("the point writer thread stopped".into()))
        };
        let result = body(&mut sink);
        // The end marker only after success: otherwise the writer drops unfinished (no output).
        let ended = result.is_ok() && tx.send(None).is_ok();
        drop(tx);
        let written =
            thread.join().unwrap_or_else(|_| Err(Error::InvalidInput("the point writer thread panicked".into())));
        match (result, written) {
            (Ok(value), Ok(Some(points))) if ended => Ok((value, points)),
            // A write error explains a failed hand-over better than the hand-over does.
            (_, Err(e)) => Err(e),
            (Err(e), _) => Err(e),
            (Ok(_), _) => Err(Error::InvalidInput("the point writer thread stopped before the end".into())),
        }
    })
}

/// Writes what `chunks` brings; `Ok(Some(points))` once the end marker came and the file is
/// complete, `Ok(None)` when the sender left without it (the output is abandoned).
fn write_chunks(mut writer: LasWriter, chunks: &Receiver<Option<PointChunk>>) -> Result<Option<u64>> {
    while let Ok(message) = chunks.recv() {
        match message {
            Some(chunk) => writer.write_chunk(&chunk)?,
            None => return writer.finish().map(Some),
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::io::{read_point_cloud, LasWriteOptions};

    fn chunk(n: usize, first: usize) -> PointChunk {
        let positions_m = (first..first + n).map(|i| DVec3::new(i as f64 * 0.01, 2.0, -1.0)).collect();
        let gps_time_s = Some((first..first + n).map(|i| i as f64 * 1e-3).collect());
        PointChunk { positions_m, gps_time_s, ..PointChunk::default() }
    }

    fn write(path: &Path, chunks: &[PointChunk]) -> u64 {
        let mut w = LasWriter::create(path, LasWriteOptions::default()).unwrap();
        for c in chunks {
            w.write_chunk(c).unwrap();
        }
        w.finish().unwrap()
    }

    #[test]
    fn read_ahead_and_write_behind_give_the_plain_loops_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let (input, plain, behind) = (dir.path().join("in.laz"), dir.path().join("a.laz"), dir.path().join("b.laz"));
        let parts: Vec<PointChunk> = (0..5).map(|k| chunk(1000 + 7 * k, k * 2000)).collect();
        write(&input, &parts);
        // The plain loop: the reader's chunks of 777 points into a writer.
        let mut reader = open_point_cloud(&input).unwrap();
        let mut direct = Vec::new();
        while let Some(c) = reader.next_chunk(777).unwrap() {
            direct.push(c);
        }
        write(&plain, &direct);
        for depth in [0, 2] {
            let ahead = with_read_ahead(&input, 777, depth, |r| {
                assert_eq!(r.point_count, direct.iter().map(|c| c.len() as u64).sum::<u64>());
                let writer = LasWriter::create(&behind, LasWriteOptions::default())?;
                with_write_behind(writer, depth, |emit| {
                    let mut seen = Vec::new();
                    while let Some(c) = r.next_chunk()? {
                        seen.push(c.clone());
                        emit(c)?;
                    }
                    assert_eq!(r.next_chunk()?, None, "the end stays the end");
                    Ok(seen)
                })
            });
            let (seen, written) = ahead.unwrap();
            assert_eq!(seen, direct, "depth {depth}: same chunks in the same order");
            assert_eq!(written, read_point_cloud(&input).unwrap().len() as u64);
            assert_eq!(std::fs::read(&plain).unwrap(), std::fs::read(&behind).unwrap(), "depth {depth}");
        }
    }

    #[test]
    fn errors_reach_the_caller_and_a_failed_body_leaves_no_output() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.laz");
        let err = with_read_ahead(&missing, 100, 0, |_| Ok(())).unwrap_err();
        assert!(err.to_string().contains("missing.laz"), "{err}");
        let out = dir.path().join("out.laz");
        let writer = LasWriter::create(&out, LasWriteOptions::default()).unwrap();
        let result = with_write_behind(writer, 0, |emit| {
            emit(chunk(10, 0))?;
            Err::<(), _>(Error::InvalidInput("stop".into()))
        });
        assert!(result.unwrap_err().to_string().contains("stop"));
        assert!(!out.exists(), "an abandoned output is not renamed into place");
        // A chunk the writer rejects (columns of different lengths) fails the run with its error.
        let writer = LasWriter::create(&out, LasWriteOptions::default()).unwrap();
        let mut bad = chunk(10, 0);
        bad.gps_time_s = Some(vec![0.0; 3]);
        let result = with_write_behind(writer, 0, |emit| {
            emit(bad)?;
            emit(chunk(10, 10))
        });
        assert!(result.is_err());
        assert!(!out.exists());
    }
}
