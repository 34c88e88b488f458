//! `georay lanes extract`: stream a project's LiDAR, find markings, lanes, widths and ROIs, and
//! write them (marking_points.laz, lanes.json, rois.json, rois.geojson, summary.json).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::ground::{SliceCluster, TileResult};
use super::lines::{chain_lines, MarkingLine};
use super::roi_file::write_roi_files;
use super::rois::{build_rois, Roi, RoiKind};
use super::station::StationLine;
use super::tiles::{StreamStats, TileStream};
use super::widths::{lane_samples, LaneSample};
use super::LaneOptions;
use crate::fusion::sensors::project_trajectory;
use crate::io::{
    open_point_cloud, write_bytes_atomically, ExtraField, ExtraFieldSpec, ExtraType, ExtraValues, LasWriteOptions,
    LasWriter, PointChunk,
};
use crate::project::{LidarSpec, Project};
use crate::{Error, Result};

/// What an extraction found and wrote (also `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct ExtractSummary {
    pub lidar: String,
    pub stream: StreamStats,
    pub ground_points: u64,
    pub marking_points: u64,
    pub lines: usize,
    pub lane_samples: usize,
    pub measured_lane_samples: usize,
    pub lanes: Vec<i32>,
    pub rois: usize,
    pub narrow_rois: usize,
    pub ambiguous_rois: usize,
    pub trajectory_length_m: f64,
    pub options: LaneOptions,
    pub files: Vec<PathBuf>,
}

/// Everything found, kept in memory for callers (tests, the benchmark).
#[derive(Debug, Clone)]
pub struct Extraction {
    pub summary: ExtractSummary,
    pub lines: Vec<MarkingLine>,
    pub samples: Vec<LaneSample>,
    pub rois: Vec<Roi>,
    pub station: StationLine,
}

/// The LiDAR to use: the one named, or the project's first.
pub fn pick_lidar<'a>(project: &'a Project, name: Option<&str>) -> Result<&'a LidarSpec> {
    match name {
        Some(n) => project.lidars.iter().find(|l| l.name == n).ok_or_else(|| {
            let names: Vec<&str> = project.lidars.iter().map(|l| l.name.as_str()).collect();
            Error::InvalidInput(format!("the project has no LiDAR named {n} (it has {names:?})"))
        }),
        None => project.lidars.first().ok_or_else(|| Error::InvalidInput("the project has no LiDAR".into())),
    }
}

/// Extract lanes from `project`'s LiDAR into `out_dir` (created). `progress(points read, total)`.
pub fn extract_lanes(
    project: &Project,
    lidar_name: Option<&str>,
    out_dir: &Path,
    options: &LaneOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Extraction> {
    options.validate()?;
    let lidar = pick_lidar(project, lidar_name)?;
    let trajectory = project_trajectory(project)?;
    let station = StationLine::from_trajectory(&trajectory, options.max_offset_m + 2.0)?;
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let body_from_lidar = lidar.mounting.mounting().body_from_sensor();
    let marking_path = out_dir.join("marking_points.laz");
    let las_options = LasWriteOptions {
        extra_fields: vec![
            ExtraFieldSpec {
                name: "source_index".into(),
                data_type: ExtraType::U32,
                description: "point index in the LiDAR files".into(),
            },
            ExtraFieldSpec {
                name: "normalized_intensity".into(),
                data_type: ExtraType::F32,
                description: "intensity / asphalt".into(),
            },
        ],
        ..LasWriteOptions::default()
    };
    let mut writer = LasWriter::create(&marking_path, las_options)?;
    let mut clusters: Vec<SliceCluster> = Vec::new();
    let (mut ground_points, mut marking_points) = (0u64, 0u64);
    let mut total = 0u64;
    let mut readers = Vec::new();
    for path in &lidar.paths {
        let reader = open_point_cloud(path)?;
        total += reader.point_count();
        readers.push((path, reader));
    }
    let mut stream = TileStream::new(*options, &station, &trajectory, body_from_lidar, lidar.clock_offset_s);
    let mut sink = |_tile: i64, result: TileResult| -> Result<()> {
        ground_points += result.ground_points as u64;
        marking_points += result.markings.len() as u64;
        clusters.extend_from_slice(&result.clusters);
        if !result.markings.is_empty() {
            writer.write_chunk(&marking_chunk(&result)?)?;
        }
        Ok(())
    };
    for (path, mut reader) in readers {
        let mut any_intensity = false;
        while let Some(chunk) = reader.next_chunk(options.chunk_points)? {
            any_intensity |= chunk.intensity.as_ref().is_some_and(|v| v.iter().any(|&i| i > 0));
            stream.push_chunk(&chunk, path, &mut sink)?;
            progress(stream.stats.points_read, total);
        }
        if !any_intensity {
            return Err(Error::Format {
                path: path.clone(),
                record: None,
                message:
                    "has no intensity (every point's intensity is 0); lane extraction finds markings by LiDAR intensity"
                        .into(),
            });
        }
    }
    let stats = stream.finish(&mut sink)?;
    writer.finish()?;
    let lines = chain_lines(&clusters, options);
    let samples = lane_samples(&lines, &station, options);
    let rois = build_rois(&samples, options);
    let mut files = vec![marking_path];
    write_lanes_json(&out_dir.join("lanes.json"), &lines, &samples, &station, options)?;
    files.push(out_dir.join("lanes.json"));
    write_roi_files(out_dir, &rois)?;
    files.push(out_dir.join("rois.json"));
    files.push(out_dir.join("rois.geojson"));
    let mut lanes: Vec<i32> = samples.iter().map(|s| s.lane).collect();
    lanes.sort_unstable();
    lanes.dedup();
    let summary = ExtractSummary {
        lidar: lidar.name.clone(),
        stream: stats,
        ground_points,
        marking_points,
        lines: lines.len(),
        lane_samples: samples.len(),
        measured_lane_samples: samples.iter().filter(|s| s.measured).count(),
        lanes,
        rois: rois.len(),
        narrow_rois: rois.iter().filter(|r| r.kind == RoiKind::NarrowLane).count(),
        ambiguous_rois: rois.iter().filter(|r| r.kind == RoiKind::AmbiguousMarking).count(),
        trajectory_length_m: station.length_m(),
        options: *options,
        files: files.clone(),
    };
    let mut with_summary = summary.clone();
    with_summary.files.push(out_dir.join("summary.json"));
    let text = serde_json::to_string_pretty(&with_summary).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(&out_dir.join("summary.json"), text.as_bytes())?;
    Ok(Extraction { summary: with_summary, lines, samples, rois, station })
}

fn marking_chunk(result: &TileResult) -> Result<PointChunk> {
    let index: Vec<u32> = result
        .markings
        .iter()
        .map(|m| u32::try_from(m.point.source_index))
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| Error::InvalidInput("more than 4294967295 points in one LiDAR's files".into()))?;
    Ok(PointChunk {
        positions_m: result.markings.iter().map(|m| m.point.position_m).collect(),
        intensity: Some(result.markings.iter().map(|m| m.point.intensity).collect()),
        gps_time_s: Some(result.markings.iter().map(|m| m.point.gps_time_s).collect()),
        extra: vec![
            ExtraField::new("source_index", ExtraValues::U32(index)),
            ExtraField::new(
                "normalized_intensity",
                ExtraValues::F32(result.markings.iter().map(|m| m.normalized_intensity).collect()),
            ),
        ],
        ..PointChunk::default()
    })
}

#[derive(Serialize)]
struct LineRecord {
    id: u32,
    first_station_m: f64,
    observations: usize,
    mean_normalized_intensity: f64,
    coverage: f64,
    /// Middle of the marking every slice, mapping frame.
    points_m: Vec<[f64; 3]>,
    measured: Vec<bool>,
}

#[derive(Serialize)]
struct LaneRecord<'a> {
    lane: i32,
    samples: Vec<&'a LaneSample>,
}

#[derive(Serialize)]
struct LanesFile<'a> {
    slice_m: f64,
    narrow_threshold_m: f64,
    lines: Vec<LineRecord>,
    lanes: Vec<LaneRecord<'a>>,
}

fn write_lanes_json(
    path: &Path,
    lines: &[MarkingLine],
    samples: &[LaneSample],
    station: &StationLine,
    options: &LaneOptions,
) -> Result<()> {
    let records = lines
        .iter()
        .map(|l| LineRecord {
            id: l.id,
            first_station_m: l.first_slice as f64 * options.slice_m,
            observations: l.observations,
            mean_normalized_intensity: l.mean_normalized,
            coverage: l.coverage,
            points_m: l
                .profile
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let s = (l.first_slice + k as i64) as f64 * options.slice_m + 0.5 * options.slice_m;
                    let (xy, _) = station.point_at(s, p.offset_m);
                    [xy.x, xy.y, p.z_m]
                })
                .collect(),
            measured: l.profile.iter().map(|p| p.measured).collect(),
        })
        .collect();
    let mut ids: Vec<i32> = samples.iter().map(|s| s.lane).collect();
    ids.sort_unstable();
    ids.dedup();
    let lanes = ids
        .iter()
        .map(|&lane| LaneRecord { lane, samples: samples.iter().filter(|s| s.lane == lane).collect() })
        .collect();
    let file =
        LanesFile { slice_m: options.slice_m, narrow_threshold_m: options.narrow_threshold_m, lines: records, lanes };
    let text = serde_json::to_string(&file).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(path, text.as_bytes())
}

#[derive(serde::Deserialize)]
struct LaneRecordIn {
    samples: Vec<LaneSample>,
}

#[derive(serde::Deserialize)]
struct LanesFileIn {
    lanes: Vec<LaneRecordIn>,
}

/// The lane samples of a `lanes.json` written by [`extract_lanes`] (sorted by slice, then lane).
pub fn read_lane_samples(path: &Path) -> Result<Vec<LaneSample>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let file: LanesFileIn = serde_json::from_str(&text).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        record: None,
        message: format!("not a lanes.json (line {}, column {}): {e}", e.line(), e.column()),
    })?;
    let mut samples: Vec<LaneSample> = file.lanes.into_iter().flat_map(|l| l.samples).collect();
    samples.sort_by_key(|s| (s.slice, s.lane));
    Ok(samples)
}
