//! Motion compensation of a spinning LiDAR's sweep: every point moved into the sensor frame at the
//! sweep's start by the predicted motion at its own firing time.

use glam::DVec3;
use rayon::prelude::*;

use crate::geometry::Pose;
use crate::{Error, Result};

/// The predicted sensor motion over a sweep: `start_from_sensor(tau)` at knots `tau` seconds after
/// the sweep start (ascending, the first at 0 with the identity), interpolated between knots
/// (translation linearly, rotation by slerp) and held beyond the last.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMotion {
    knots_s: Vec<f64>,
    start_from_sensor: Vec<Pose>,
}

impl SweepMotion {
    /// From knots; the first must be at 0 s, times strictly ascending.
    pub fn new(knots_s: Vec<f64>, start_from_sensor: Vec<Pose>) -> Result<Self> {
        let ascending = knots_s.windows(2).all(|w| w[1] > w[0]);
        if knots_s.len() != start_from_sensor.len() || knots_s.first() != Some(&0.0) || !ascending {
            return Err(Error::InvalidInput(format!(
                "sweep motion needs ascending knots from 0 s, one pose each ({} knots, {} poses)",
                knots_s.len(),
                start_from_sensor.len()
            )));
        }
        if start_from_sensor.iter().any(|p| !p.is_finite()) {
            return Err(Error::InvalidInput("sweep motion pose is not finite".into()));
        }
        Ok(Self { knots_s, start_from_sensor })
    }

    /// Constant velocity: `start_from_sensor(span_s)` = `start_from_end`, interpolated in between.
    pub fn constant_velocity(span_s: f64, start_from_end: Pose) -> Result<Self> {
        if !(span_s.is_finite() && span_s > 0.0) {
            return Err(Error::InvalidInput(format!("sweep span must be positive, got {span_s} s")));
        }
        Self::new(vec![0.0, span_s], vec![Pose::IDENTITY, start_from_end])
    }

    /// `start_from_sensor` at `tau_s` after the sweep start.
    pub fn at(&self, tau_s: f64) -> Pose {
        let k = self.knots_s.partition_point(|&t| t <= tau_s);
        if k == 0 {
            return self.start_from_sensor[0];
        }
        if k == self.knots_s.len() {
            return self.start_from_sensor[k - 1];
        }
        let (t0, t1) = (self.knots_s[k - 1], self.knots_s[k]);
        self.start_from_sensor[k - 1].interpolate(&self.start_from_sensor[k], (tau_s - t0) / (t1 - t0))
    }
}

/// Points per parallel task of [`deskew`].
const DESKEW_CHUNK_POINTS: usize = 8192;

/// Each point (sensor frame at its firing time, `times_s[i]` after the sweep start) in the sensor
/// frame at `reference_s` after the sweep start. Same order as the input; thread-count independent.
pub fn deskew(points_m: &[DVec3], times_s: &[f32], motion: &SweepMotion, reference_s: f64) -> Result<Vec<DVec3>> {
    if points_m.len() != times_s.len() {
        return Err(Error::InvalidInput(format!("{} point times for {} points", times_s.len(), points_m.len())));
    }
    let reference_from_start = motion.at(reference_s).inverse();
    // A spinning LiDAR fires its lasers together, so runs of points share a time: each run's pose
    // is computed once (the same pose, bit for bit, as per point).
    Ok(points_m
        .par_chunks(DESKEW_CHUNK_POINTS)
        .zip(times_s.par_chunks(DESKEW_CHUNK_POINTS))
        .flat_map_iter(|(points, times)| {
            let mut last: Option<(f32, Pose)> = None;
            points.iter().zip(times).map(move |(&p, &t)| {
                let pose = match last {
                    Some((lt, pose)) if lt == t => pose,
                    _ => {
                        let pose = reference_from_start * motion.at(f64::from(t));
                        last = Some((t, pose));
                        pose
                    }
                };
                pose.transform_point(p)
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use glam::DQuat;

    use super::*;

    #[test]
    fn deskew_undoes_a_known_constant_motion() {
        // The sensor turns 0.1 rad and moves 1 m forward over 0.1 s; a wall point seen at 0.05 s.
        let end = Pose::new(DQuat::from_rotation_z(0.1), DVec3::new(1.0, 0.0, 0.0));
        let motion = SweepMotion::constant_velocity(0.1, end).unwrap();
        let mid = Pose::IDENTITY.interpolate(&end, 0.5);
        let world = DVec3::new(10.0, 3.0, 1.0);
        let seen = mid.inverse().transform_point(world);
        let fixed = deskew(&[seen, world], &[0.05, 0.0], &motion, 0.0).unwrap();
        // The times are f32 (as in the .time files): 0.05 s is off by 7e-10 s.
        assert!((fixed[0] - world).length() < 1e-6 && fixed[1] == world, "{fixed:?}");
        // About the middle: the point seen then stays; the one seen at the start moves back.
        let about_mid = deskew(&[seen, world], &[0.05, 0.0], &motion, 0.05).unwrap();
        assert!((about_mid[0] - seen).length() < 1e-6, "{about_mid:?}");
        assert!((about_mid[1] - mid.inverse().transform_point(world)).length() < 1e-6);
        assert!(deskew(&[world], &[], &motion, 0.0).is_err());
    }
}
