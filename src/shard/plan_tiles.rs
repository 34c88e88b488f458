//! Tiles along the trajectory: stations (arc length) as a function of time, the times where the
//! platform crosses each tile boundary, and a tile's mapping-frame box.

use glam::DVec3;

use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Arc length of the trajectory at each of its poses (metres, non-decreasing in time).
#[derive(Debug, Clone)]
pub struct Stations {
    times_s: Vec<f64>,
    stations_m: Vec<f64>,
    positions_m: Vec<DVec3>,
}

impl Stations {
    /// From the trajectory's positions; fewer than two poses is an error.
    pub fn new(trajectory: &Trajectory) -> Result<Self> {
        let times_s = trajectory.times_s().to_vec();
        let positions_m: Vec<DVec3> = trajectory.poses().iter().map(|p| p.translation).collect();
        if times_s.len() < 2 {
            return Err(Error::Degenerate("the trajectory has fewer than two poses: no tiles along it".into()));
        }
        let mut stations_m = vec![0.0; positions_m.len()];
        for i in 1..positions_m.len() {
            stations_m[i] = stations_m[i - 1] + positions_m[i].distance(positions_m[i - 1]);
        }
        Ok(Self { times_s, stations_m, positions_m })
    }

    /// Total length, metres.
    pub fn length_m(&self) -> f64 {
        self.stations_m.last().copied().unwrap_or(0.0)
    }

    /// First and last trajectory time.
    pub fn span_s(&self) -> (f64, f64) {
        (self.times_s[0], self.times_s[self.times_s.len() - 1])
    }

    /// The first time the platform reaches `station_m` (clamped to the span at the ends), by
    /// linear interpolation between poses.
    pub fn time_at(&self, station_m: f64) -> f64 {
        let i = self.stations_m.partition_point(|&s| s < station_m);
        if i == 0 {
            return self.times_s[0];
        }
        let Some(&s1) = self.stations_m.get(i) else {
            return self.times_s[self.times_s.len() - 1];
        };
        let (s0, t0, t1) = (self.stations_m[i - 1], self.times_s[i - 1], self.times_s[i]);
        let f = if s1 > s0 { (station_m - s0) / (s1 - s0) } else { 0.0 };
        t0 + f * (t1 - t0)
    }

    /// Box of the positions between times `t0` and `t1` (poses within plus the interpolated ends),
    /// grown by `grow_m` on every side.
    pub fn bbox(&self, t0: f64, t1: f64, grow_m: f64) -> (DVec3, DVec3) {
        let at = |t: f64| {
            let i = self.times_s.partition_point(|&x| x <= t).clamp(1, self.times_s.len() - 1);
            let (ta, tb) = (self.times_s[i - 1], self.times_s[i]);
            let f = if tb > ta { ((t - ta) / (tb - ta)).clamp(0.0, 1.0) } else { 0.0 };
            self.positions_m[i - 1].lerp(self.positions_m[i], f)
        };
        let (mut lo, mut hi) = (at(t0).min(at(t1)), at(t0).max(at(t1)));
        for (t, p) in self.times_s.iter().zip(&self.positions_m) {
            if *t >= t0 && *t <= t1 {
                (lo, hi) = (lo.min(*p), hi.max(*p));
            }
        }
        (lo - DVec3::splat(grow_m), hi + DVec3::splat(grow_m))
    }
}

/// Sample points of a box for frustum tests: a lattice of about `step_m` spacing (at least two
/// per axis), corners included.
pub fn box_samples(lo: DVec3, hi: DVec3, step_m: f64) -> Vec<DVec3> {
    let n = |a: f64, b: f64| (((b - a) / step_m).ceil() as usize).clamp(1, 200) + 1;
    let (nx, ny, nz) = (n(lo.x, hi.x), n(lo.y, hi.y), n(lo.z, hi.z).min(4));
    let mut out = Vec::with_capacity(nx * ny * nz);
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let f = DVec3::new(i as f64 / (nx - 1) as f64, j as f64 / (ny - 1) as f64, k as f64 / (nz - 1) as f64);
                out.push(lo + (hi - lo) * f);
            }
        }
    }
    out
}
