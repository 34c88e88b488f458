//! `georay merge`: the tiles' outputs, in tile order (= the input's point order), rewritten into
//! one LAS/LAZ with colorize's header and in colorize's write batches, so the file is byte for
//! byte the single-process `georay colorize` output; optionally an index of the per-tile LAZ.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::plan_file::LoadedPlan;
use super::run_shard::{valid_marker, TileDone};
use crate::fusion::colorize::colorize_write_options;
use crate::io::{write_bytes_atomically, LasReader, LasWriter, PointChunk};
use crate::{Error, Result};

/// What a merge wrote.
#[derive(Debug, Clone, Serialize)]
pub struct MergeSummary {
    pub output: PathBuf,
    pub tiles: usize,
    pub points: u64,
    pub points_colored: u64,
    /// The backend the tiles ran on (all the same, else the merge refuses).
    pub backend: String,
}

/// One line of the per-tile index.
#[derive(Debug, Clone, Serialize)]
struct TileIndexEntry {
    tile: u32,
    file: PathBuf,
    points: [u64; 2],
    station_m: [f64; 2],
    bbox_min_m: [f64; 3],
    bbox_max_m: [f64; 3],
    sha256: String,
}

/// Every tile's valid marker, in tile order; an error naming the tiles without one.
pub fn done_tiles(plan: &LoadedPlan) -> Result<Vec<TileDone>> {
    let mut done = Vec::new();
    let mut missing = Vec::new();
    for tile in &plan.plan.tiles {
        match valid_marker(plan, tile.id) {
            Some(d) => done.push(d),
            None => missing.push(tile.id),
        }
    }
    if let Some(&first) = missing.first() {
        let task = plan.plan.tasks.iter().position(|t| t.contains(&first)).unwrap_or(0);
        let more = if missing.len() > 1 {
            format!(" (and {} more: {:?})", missing.len() - 1, &missing[1..])
        } else {
            String::new()
        };
        return Err(Error::InvalidInput(format!(
            "tile {first} has no finished output for this plan: {} is missing, stale or does not match its marker {}{more}; run `georay run-shard {} --index {task}`",
            plan.tile_output(first).display(),
            plan.tile_marker(first).display(),
            plan.path.display()
        )));
    }
    Ok(done)
}

/// Merge the tiles of `plan` into `out` (.las/.laz, atomically); with `tile_index`, also write
/// that JSON index of the per-tile LAZ files.
pub fn merge_plan(plan: &LoadedPlan, out: &Path, tile_index: Option<&Path>) -> Result<MergeSummary> {
    let done = done_tiles(plan)?;
    let backends: std::collections::BTreeSet<String> = done.iter().map(|d| d.backend.clone()).collect();
    if backends.len() > 1 {
        return Err(Error::InvalidInput(format!(
            "tiles ran on different backends {backends:?}: GPU and CPU agree within tolerance, not bit for bit; rerun them on one"
        )));
    }
    let input = LasReader::open(&plan.plan.input)?;
    let mut writer = LasWriter::create(out, colorize_write_options(Some(input.info())))?;
    drop(input);
    // Colorize writes batches of chunk_points from the first point: so does the merge.
    let batch = plan.plan.colorize.chunk_points.max(1);
    let mut pending = PointChunk::default();
    let mut points = 0u64;
    for tile in &plan.plan.tiles {
        let path = plan.tile_output(tile.id);
        let mut reader = LasReader::open(&path)?;
        if reader.info().point_count != tile.points[1] - tile.points[0] {
            return Err(Error::format(
                &path,
                None,
                format!(
                    "{} points, tile {} owns {}",
                    reader.info().point_count,
                    tile.id,
                    tile.points[1] - tile.points[0]
                ),
            ));
        }
        while let Some(chunk) = reader.next_chunk(batch)? {
            points += chunk.len() as u64;
            pending.append(chunk).map_err(|m| Error::format(&path, None, m))?;
            while pending.len() >= batch {
                let rest = pending.slice(batch..pending.len());
                writer.write_chunk(&pending.slice(0..batch))?;
                pending = rest;
            }
        }
    }
    if !pending.is_empty() {
        writer.write_chunk(&pending)?;
    }
    writer.finish()?;
    if points != plan.plan.point_count {
        return Err(Error::InvalidInput(format!("merged {points} points, the plan has {}", plan.plan.point_count)));
    }
    if let Some(index_path) = tile_index {
        let entries: Vec<TileIndexEntry> = plan
            .plan
            .tiles
            .iter()
            .zip(&done)
            .map(|(t, d)| TileIndexEntry {
                tile: t.id,
                file: plan.tile_output(t.id),
                points: t.points,
                station_m: t.station_m,
                bbox_min_m: t.bbox_min_m,
                bbox_max_m: t.bbox_max_m,
                sha256: d.output_sha256.clone(),
            })
            .collect();
        let text = serde_json::to_string_pretty(&entries).map_err(|e| Error::InvalidInput(e.to_string()))?;
        write_bytes_atomically(index_path, text.as_bytes())?;
    }
    Ok(MergeSummary {
        output: out.to_path_buf(),
        tiles: done.len(),
        points,
        points_colored: done.iter().map(|d| d.points_colored).sum(),
        backend: backends.into_iter().next().unwrap_or_else(|| "none".into()),
    })
}
