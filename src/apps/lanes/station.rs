//! The station line: the trajectory's ground track resampled by arc length, and the station
//! (along) and offset (left positive) of any point against it.

use std::collections::HashMap;

use glam::{DVec2, DVec3};

use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Spacing of the station line's vertices, metres.
pub const VERTEX_SPACING_M: f64 = 0.5;
/// Grid cell of the segment index, metres.
const CELL_M: f64 = 5.0;

/// The reference line stations and offsets are measured against.
#[derive(Debug, Clone)]
pub struct StationLine {
    /// Vertices (mapping frame, xy) and their station, metres.
    vertices: Vec<DVec2>,
    stations_m: Vec<f64>,
    /// Height of the trajectory at each vertex, metres.
    heights_m: Vec<f64>,
    cells: HashMap<(i64, i64), Vec<u32>>,
    reach_m: f64,
}

/// Where a point lies against the station line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationOffset {
    pub station_m: f64,
    /// Perpendicular offset, left of the direction of travel positive, metres.
    pub offset_m: f64,
}

fn cell_of(p: DVec2) -> (i64, i64) {
    ((p.x / CELL_M).floor() as i64, (p.y / CELL_M).floor() as i64)
}

impl StationLine {
    /// The ground track of `trajectory` resampled every [`VERTEX_SPACING_M`]; points farther than
    /// `reach_m` from it have no station. A platform that never moves [`VERTEX_SPACING_M`] (a
    /// single scan) gets a straight line along its heading, `reach_m` each way.
    pub fn from_trajectory(trajectory: &Trajectory, reach_m: f64) -> Result<Self> {
        let poses = trajectory.poses();
        let first = poses.first().ok_or_else(|| Error::InvalidInput("the trajectory has no pose".into()))?;
        let mut vertices = vec![first.translation.truncate()];
        let mut heights = vec![first.translation.z];
        for p in poses {
            let xy = p.translation.truncate();
            if let Some(&last) = vertices.last() {
                if xy.distance(last) >= VERTEX_SPACING_M {
                    vertices.push(xy);
                    heights.push(p.translation.z);
                }
            }
        }
        if vertices.len() < 2 {
            // Body x is forward (Applanix and Velodyne alike).
            let forward = first.transform_vector(DVec3::X).truncate().try_normalize().unwrap_or(DVec2::X);
            let n = (reach_m / VERTEX_SPACING_M).ceil() as i64;
            vertices = (-n..=n).map(|k| vertices[0] + forward * (k as f64 * VERTEX_SPACING_M)).collect();
            heights = vec![first.translation.z; vertices.len()];
        }
        Ok(Self::from_vertices(vertices, heights, reach_m))
    }

    /// A station line through `vertices` (xy, mapping frame) with the platform heights there.
    pub fn from_vertices(vertices: Vec<DVec2>, heights_m: Vec<f64>, reach_m: f64) -> Self {
        let mut stations_m = Vec::with_capacity(vertices.len());
        let mut s = 0.0;
        for (i, v) in vertices.iter().enumerate() {
            if i > 0 {
                s += v.distance(vertices[i - 1]);
            }
            stations_m.push(s);
        }
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        let r = (reach_m / CELL_M).ceil() as i64;
        for (i, w) in vertices.windows(2).enumerate() {
            let (a, b) = (cell_of(w[0].min(w[1])), cell_of(w[0].max(w[1])));
            for cx in a.0 - r..=b.0 + r {
                for cy in a.1 - r..=b.1 + r {
                    cells.entry((cx, cy)).or_default().push(i as u32);
                }
            }
        }
        Self { vertices, stations_m, heights_m, cells, reach_m }
    }

    /// Length of the line, metres.
    pub fn length_m(&self) -> f64 {
        self.stations_m.last().copied().unwrap_or(0.0)
    }

    /// Station and offset of the nearest foot on the line within the reach (ties: the lower segment).
    pub fn locate(&self, p: DVec2) -> Option<StationOffset> {
        let segments = self.cells.get(&cell_of(p))?;
        let mut best: Option<(f64, StationOffset)> = None;
        for &i in segments {
            let i = i as usize;
            let (a, b) = (self.vertices[i], self.vertices[i + 1]);
            let ab = b - a;
            let len = ab.length();
            if len <= 0.0 {
                continue;
            }
            let dir = ab / len;
            let t = (p - a).dot(dir).clamp(0.0, len);
            let foot = a + dir * t;
            let dist = p.distance(foot);
            if dist <= self.reach_m && best.as_ref().is_none_or(|(d, _)| dist < *d) {
                let offset_m = dir.perp_dot(p - a);
                best = Some((dist, StationOffset { station_m: self.stations_m[i] + t, offset_m }));
            }
        }
        best.map(|(_, so)| so)
    }

    /// Mapping-frame point (xy) of a station and offset, and the unit direction of travel there.
    pub fn point_at(&self, station_m: f64, offset_m: f64) -> (DVec2, DVec2) {
        let n = self.vertices.len();
        let i = self.stations_m.partition_point(|&s| s <= station_m).clamp(1, n - 1) - 1;
        let (a, b) = (self.vertices[i], self.vertices[i + 1]);
        let dir = (b - a).try_normalize().unwrap_or(DVec2::X);
        let foot = a + dir * (station_m - self.stations_m[i]);
        (foot + dir.perp() * offset_m, dir)
    }

    /// Platform height at a station (linear between vertices), metres.
    pub fn height_at(&self, station_m: f64) -> f64 {
        let n = self.vertices.len();
        let i = self.stations_m.partition_point(|&s| s <= station_m).clamp(1, n - 1) - 1;
        let f = ((station_m - self.stations_m[i]) / (self.stations_m[i + 1] - self.stations_m[i]).max(1e-9))
            .clamp(0.0, 1.0);
        self.heights_m[i] * (1.0 - f) + self.heights_m[i + 1] * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn station_and_offset_round_trip_on_a_bent_line() {
        let vertices: Vec<DVec2> = (0..200)
            .map(|k| {
                let a = k as f64 * 0.005;
                DVec2::new(100.0 * a.sin(), 100.0 * (1.0 - a.cos()))
            })
            .collect();
        let line = StationLine::from_vertices(vertices.clone(), vec![0.0; 200], 12.0);
        for (s, d) in [(10.0, 3.0), (50.3, -7.5), (80.0, 0.0)] {
            let (p, _) = line.point_at(s, d);
            let so = line.locate(p).unwrap();
            // A point off a polyline's vertex may foot on the next segment: the station moves by up
            // to offset x kink angle (3 m x 0.005 rad).
            assert!((so.station_m - s).abs() < 0.02 && (so.offset_m - d).abs() < 1e-3, "{s} {d} -> {so:?}");
        }
        assert!(line.locate(DVec2::new(50.0, 40.0)).is_none(), "beyond the reach");
    }
}
