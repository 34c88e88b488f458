//! The synchronised scan of each image (LiDAR points within +-window of its time) read in one
//! streaming pass with memory bounded by the open windows: every file is read chunk by chunk, the
//! file furthest behind in time first, and a window is handed on (and dropped) as soon as every
//! file has moved past its end. Files whose points are not in time order fall back to holding
//! every window until the end (counted in the result).

use glam::DVec3;

use crate::io::{open_point_cloud, PointReader, DEFAULT_CHUNK_POINTS};
use crate::project::Project;
use crate::{Error, Result};

/// The points of one window with their times (LiDAR clock + offset = trajectory clock).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScanWindow {
    pub positions_m: Vec<DVec3>,
    pub times_s: Vec<f64>,
}

impl ScanWindow {
    /// The points within `half_window_s` of `time_s`.
    pub fn within(&self, time_s: f64, half_window_s: f64) -> Vec<DVec3> {
        self.positions_m
            .iter()
            .zip(&self.times_s)
            .filter(|(_, &t)| (t - time_s).abs() <= half_window_s)
            .map(|(p, _)| *p)
            .collect()
    }
}

/// How the windows were read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct SyncStats {
    /// Points read into windows (a point in two windows counts twice).
    pub points_in_windows: u64,
    /// Most points held in open windows at once.
    pub peak_points_held: u64,
    /// The points were not in time order: windows were held to the end of the files.
    pub unordered_fallback: bool,
}

struct Source {
    reader: PointReader,
    path: std::path::PathBuf,
    clock_offset_s: f64,
    /// Latest time read (LiDAR time + offset); -inf before the first chunk, +inf when done.
    reached_s: f64,
}

/// Pass each window `k` (times `times_s` ascending, points in file order within a file) to
/// `visit(k, points)` in ascending k. When a point turns up in a window already passed on (the
/// points are not in time order), every window is read again and passed on a second time: the
/// last call for a k is the one that counts.
pub fn for_each_synchronised_scan(
    project: &Project,
    times_s: &[f64],
    half_window_s: f64,
    chunk_points: usize,
    mut visit: impl FnMut(usize, ScanWindow) -> Result<()>,
) -> Result<SyncStats> {
    match stream(project, times_s, half_window_s, chunk_points, true, &mut visit)? {
        Some(stats) => Ok(stats),
        None => {
            tracing::warn!("LiDAR points are not in time order: the synchronised scans are held until the files end");
            let stats = stream(project, times_s, half_window_s, chunk_points, false, &mut visit)?;
            Ok(SyncStats { unordered_fallback: true, ..stats.unwrap_or_default() })
        }
    }
}

/// One pass; `ordered` closes windows as the files move past them and returns None at the first
/// point that falls in a window already closed.
fn stream(
    project: &Project,
    times_s: &[f64],
    half_window_s: f64,
    chunk_points: usize,
    ordered: bool,
    visit: &mut impl FnMut(usize, ScanWindow) -> Result<()>,
) -> Result<Option<SyncStats>> {
    let mut sources = Vec::new();
    for lidar in &project.lidars {
        for path in &lidar.paths {
            let reader = open_point_cloud(path)?;
            sources.push(Source {
                reader,
                path: path.clone(),
                clock_offset_s: lidar.clock_offset_s,
                reached_s: f64::NEG_INFINITY,
            });
        }
    }
    let mut windows: Vec<ScanWindow> = vec![ScanWindow::default(); times_s.len()];
    let (mut first_open, mut held, mut stats) = (0usize, 0u64, SyncStats::default());
    let mut pending: Vec<(usize, ScanWindow)> = Vec::new();
    // The file furthest behind moves the frontier.
    let behind = |sources: &[Source]| {
        (0..sources.len())
            .filter(|&i| sources[i].reached_s < f64::INFINITY)
            .min_by(|&a, &b| sources[a].reached_s.total_cmp(&sources[b].reached_s))
    };
    while let Some(s) = behind(&sources) {
        let source = &mut sources[s];
        match source.reader.next_chunk(chunk_points.max(1))? {
            None => source.reached_s = f64::INFINITY,
            Some(chunk) => {
                let times = chunk.gps_time_s.as_deref().ok_or_else(|| {
                    Error::format(
                        &source.path,
                        None,
                        "no GPS time: the synchronised scan of an image cannot be selected",
                    )
                })?;
                for (p, &t) in chunk.positions_m.iter().zip(times) {
                    let t = t + source.clock_offset_s;
                    source.reached_s = source.reached_s.max(t);
                    let first = times_s.partition_point(|&ti| ti < t - half_window_s);
                    for (k, &ti) in times_s.iter().enumerate().skip(first) {
                        if ti > t + half_window_s {
                            break;
                        }
                        if k < first_open {
                            return Ok(None);
                        }
                        windows[k].positions_m.push(*p);
                        windows[k].times_s.push(t);
                        held += 1;
                        stats.points_in_windows += 1;
                    }
                }
            }
        }
        stats.peak_points_held = stats.peak_points_held.max(held);
        if ordered {
            let frontier_s = sources.iter().map(|s| s.reached_s).fold(f64::INFINITY, f64::min);
            while first_open < times_s.len() && times_s[first_open] + half_window_s < frontier_s {
                let points = std::mem::take(&mut windows[first_open]);
                held -= points.positions_m.len() as u64;
                pending.push((first_open, points));
                first_open += 1;
            }
            // Visited only after the whole chunk was placed, so a disorder found in it comes first.
            for (k, points) in pending.drain(..) {
                visit(k, points)?;
            }
        }
    }
    for (k, points) in windows.into_iter().enumerate().skip(first_open) {
        visit(k, points)?;
    }
    Ok(Some(stats))
}

/// [`for_each_synchronised_scan`] with the default chunk size, every window collected (tests and
/// small projects).
pub fn synchronised_scans(project: &Project, times_s: &[f64], half_window_s: f64) -> Result<Vec<Vec<DVec3>>> {
    let mut out = vec![Vec::new(); times_s.len()];
    for_each_synchronised_scan(project, times_s, half_window_s, DEFAULT_CHUNK_POINTS, |k, points| {
        out[k] = points.positions_m;
        Ok(())
    })?;
    Ok(out)
}
