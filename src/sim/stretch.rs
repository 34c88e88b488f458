//! A stretch of a simulated drive (`georay sim --from-m A --to-m B`): the times during which the
//! platform drives stations `[A, B)` of the same world (same seed, same objects), so a stretch's
//! LiDAR revolutions and images are exactly those of the full run in that stretch.

use super::world::World;

/// Step of the station integration along the motion, seconds.
const STEP_S: f64 = 0.01;

/// The capture times kept: `[start, end)` (everything when no stretch is asked for).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    pub start_s: f64,
    pub end_s: f64,
}

impl TimeWindow {
    /// The whole drive.
    pub const ALL: Self = Self { start_s: f64::NEG_INFINITY, end_s: f64::INFINITY };

    /// Whether a capture at `time_s` is kept.
    pub fn contains(&self, time_s: f64) -> bool {
        time_s >= self.start_s && time_s < self.end_s
    }
}

/// The times the platform is at stations `from_m` and `to_m` along its path (arc length from the
/// start of the motion, integrated every 10 ms; beyond the drive: its end).
pub fn stretch_window(world: &World, from_m: f64, to_m: f64) -> TimeWindow {
    let at = |station_m: f64| {
        if station_m <= 0.0 {
            return f64::NEG_INFINITY;
        }
        let (mut t, mut s) = (world.start_s, 0.0);
        let mut p = world.motion.world_from_body(t).translation;
        while t < world.end_s {
            let next = world.motion.world_from_body(t + STEP_S).translation;
            let ds = next.distance(p);
            if s + ds >= station_m {
                return t + STEP_S * ((station_m - s) / ds.max(1e-12));
            }
            (t, s, p) = (t + STEP_S, s + ds, next);
        }
        f64::INFINITY
    };
    TimeWindow { start_s: at(from_m), end_s: at(to_m) }
}
