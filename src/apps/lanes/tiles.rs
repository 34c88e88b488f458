//! Streaming points into station tiles: a tile is handed on once the platform has driven far
//! enough past it that no later return can land in it, so memory holds a few tiles whatever the
//! corridor length. Which tile a point joins, or whether it is too late, depends on the points
//! before it only, never on the chunk size.

use std::collections::BTreeMap;
use std::path::Path;

use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use super::ground::{process_tile, RoadPoint, TileResult};
use super::station::StationLine;
use super::LaneOptions;
use crate::geometry::Pose;
use crate::io::PointChunk;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Counts of the stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StreamStats {
    pub points_read: u64,
    /// Points within range and offset, put into tiles.
    pub road_band_points: u64,
    /// Points whose time is outside the trajectory.
    pub outside_trajectory: u64,
    /// Points that arrived after their tile was finished (the platform reversed), dropped.
    pub late_points: u64,
    pub tiles: u64,
}

/// The tile stream of one LiDAR.
pub struct TileStream<'a> {
    options: LaneOptions,
    station: &'a StationLine,
    trajectory: &'a Trajectory,
    body_from_lidar: Pose,
    clock_offset_s: f64,
    tiles: BTreeMap<i64, Vec<RoadPoint>>,
    running_max_ego_m: f64,
    next_index: u64,
    pub stats: StreamStats,
}

/// What the parallel pass gives per point.
enum Located {
    Outside,
    Far,
    Near(RoadPoint, f64),
}

impl<'a> TileStream<'a> {
    pub fn new(
        options: LaneOptions,
        station: &'a StationLine,
        trajectory: &'a Trajectory,
        body_from_lidar: Pose,
        clock_offset_s: f64,
    ) -> Self {
        Self {
            options,
            station,
            trajectory,
            body_from_lidar,
            clock_offset_s,
            tiles: BTreeMap::new(),
            running_max_ego_m: f64::NEG_INFINITY,
            next_index: 0,
            stats: StreamStats::default(),
        }
    }

    fn tile_of(&self, station_m: f64) -> i64 {
        (station_m / self.options.tile_length_m).floor() as i64
    }

    fn tile_end_m(&self, tile: i64) -> f64 {
        (tile + 1) as f64 * self.options.tile_length_m
    }

    /// Margin past a tile's end after which no return can land in it, metres.
    fn margin_m(&self) -> f64 {
        self.options.max_range_m + 5.0
    }

    /// Add a chunk of `path`; finished tiles go to `sink` in station order.
    pub fn push_chunk(
        &mut self,
        chunk: &PointChunk,
        path: &Path,
        sink: &mut dyn FnMut(i64, TileResult) -> Result<()>,
    ) -> Result<()> {
        let intensity = chunk.intensity.as_ref().ok_or_else(|| Error::Format {
            path: path.to_path_buf(),
            record: None,
            message: "the points have no intensity; lane extraction finds markings by LiDAR intensity".into(),
        })?;
        let times = chunk.gps_time_s.as_ref().ok_or_else(|| Error::Format {
            path: path.to_path_buf(),
            record: None,
            message: "the points have no GPS time; it is needed to place the LiDAR on the trajectory".into(),
        })?;
        let first = self.next_index;
        let this: &Self = self;
        let located: Vec<Located> = (0..chunk.len())
            .collect::<Vec<_>>()
            .par_chunks(4096)
            .flat_map_iter(|block| {
                let mut cache: Option<(f64, DVec3, f64)> = None;
                block
                    .iter()
                    .map(|&i| {
                        let p = chunk.positions_m[i];
                        this.locate(p, times[i], intensity[i], first + i as u64, &mut cache)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        self.next_index += chunk.len() as u64;
        self.stats.points_read += chunk.len() as u64;
        for l in located {
            match l {
                Located::Outside => self.stats.outside_trajectory += 1,
                Located::Far => {}
                Located::Near(p, ego_m) => {
                    self.running_max_ego_m = self.running_max_ego_m.max(ego_m);
                    let tile = self.tile_of(p.station_m);
                    if self.tile_end_m(tile) + self.margin_m() < self.running_max_ego_m {
                        self.stats.late_points += 1;
                    } else {
                        self.stats.road_band_points += 1;
                        self.tiles.entry(tile).or_default().push(p);
                    }
                }
            }
        }
        self.flush(false, sink)
    }

    fn locate(
        &self,
        p: DVec3,
        time_s: f64,
        intensity: u16,
        source_index: u64,
        cache: &mut Option<(f64, DVec3, f64)>,
    ) -> Located {
        let t = time_s + self.clock_offset_s;
        let (origin, ego_m) = match *cache {
            Some((ct, o, e)) if ct == t => (o, e),
            _ => {
                let Ok(world_from_body) = self.trajectory.world_from_body_at(t) else { return Located::Outside };
                let origin = (world_from_body * self.body_from_lidar).translation;
                let ego_m = self.station.locate(origin.truncate()).map_or(f64::NEG_INFINITY, |so| so.station_m);
                *cache = Some((t, origin, ego_m));
                (origin, ego_m)
            }
        };
        let range_m = p.distance(origin);
        if range_m > self.options.max_range_m || range_m <= 0.0 {
            return Located::Far;
        }
        let Some(so) = self.station.locate(p.truncate()) else { return Located::Far };
        if so.offset_m.abs() > self.options.max_offset_m {
            return Located::Far;
        }
        let point = RoadPoint {
            source_index,
            position_m: p,
            gps_time_s: time_s,
            station_m: so.station_m,
            offset_m: so.offset_m,
            range_m: range_m as f32,
            cos_incidence: ((origin.z - p.z).abs() / range_m) as f32,
            intensity,
        };
        Located::Near(point, ego_m)
    }

    /// Hand on the tiles that are complete (all of them when `all`).
    fn flush(&mut self, all: bool, sink: &mut dyn FnMut(i64, TileResult) -> Result<()>) -> Result<()> {
        while let Some((&tile, _)) = self.tiles.first_key_value() {
            if !all && self.tile_end_m(tile) + self.margin_m() >= self.running_max_ego_m {
                break;
            }
            let Some((tile, points)) = self.tiles.pop_first() else { break };
            let s0 = tile as f64 * self.options.tile_length_m;
            self.stats.tiles += 1;
            sink(tile, process_tile(&points, s0, &self.options))?;
        }
        Ok(())
    }

    /// Hand on every remaining tile.
    pub fn finish(mut self, sink: &mut dyn FnMut(i64, TileResult) -> Result<()>) -> Result<StreamStats> {
        self.flush(true, sink)?;
        Ok(self.stats)
    }
}
