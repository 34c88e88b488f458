//! A time-ordered pose sequence with lerp + slerp interpolation and a hard error outside its span.

use crate::geometry::Pose;
use crate::{Error, Result};

/// Queries this far outside the first/last pose are clamped to it; further is an error.
pub const TIME_TOLERANCE_S: f64 = 1e-6;

/// Platform trajectory: `world_from_body` at strictly increasing times (seconds, in the
/// trajectory's own time base; sensors carry their clock offset to it).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    times_s: Vec<f64>,
    world_from_body: Vec<Pose>,
}

impl Trajectory {
    /// From parallel vectors; times must be finite and strictly increasing, poses finite.
    pub fn new(times_s: Vec<f64>, world_from_body: Vec<Pose>) -> Result<Self> {
        if times_s.len() != world_from_body.len() {
            return Err(Error::InvalidInput(format!(
                "trajectory has {} times but {} poses",
                times_s.len(),
                world_from_body.len()
            )));
        }
        for (i, (t, pose)) in times_s.iter().zip(&world_from_body).enumerate() {
            if !t.is_finite() || !pose.is_finite() {
                return Err(Error::InvalidInput(format!("trajectory pose {i} is not finite")));
            }
            if i > 0 && *t <= times_s[i - 1] {
                return Err(Error::InvalidInput(format!(
                    "trajectory time {t} at pose {i} is not after {} (times must increase)",
                    times_s[i - 1]
                )));
            }
        }
        Ok(Self { times_s, world_from_body })
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// True when there are no poses.
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// Pose times, seconds.
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// Poses `world_from_body`.
    pub fn poses(&self) -> &[Pose] {
        &self.world_from_body
    }

    /// First and last time, or None when empty.
    pub fn span_s(&self) -> Option<(f64, f64)> {
        Some((*self.times_s.first()?, *self.times_s.last()?))
    }

    /// `world_from_body(t)`: position lerp and rotation slerp between the bracketing poses.
    /// A time outside the span by more than [`TIME_TOLERANCE_S`] is [`Error::TimeOutOfRange`].
    pub fn world_from_body_at(&self, time_s: f64) -> Result<Pose> {
        let (start_s, end_s) = self.span_s().ok_or_else(|| Error::InvalidInput("empty trajectory".into()))?;
        if !time_s.is_finite() || time_s < start_s - TIME_TOLERANCE_S || time_s > end_s + TIME_TOLERANCE_S {
            return Err(Error::TimeOutOfRange { time_s, start_s, end_s });
        }
        let upper = self.times_s.partition_point(|&t| t <= time_s);
        if upper == 0 {
            return Ok(self.world_from_body[0]);
        }
        if upper == self.times_s.len() {
            return Ok(self.world_from_body[upper - 1]);
        }
        let (t0, t1) = (self.times_s[upper - 1], self.times_s[upper]);
        let fraction = (time_s - t0) / (t1 - t0);
        Ok(self.world_from_body[upper - 1].interpolate(&self.world_from_body[upper], fraction))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, DVec3};

    fn two_pose() -> Trajectory {
        Trajectory::new(
            vec![10.0, 12.0],
            vec![Pose::IDENTITY, Pose::new(DQuat::from_rotation_z(0.4), DVec3::new(4.0, 2.0, 0.0))],
        )
        .unwrap()
    }

    #[test]
    fn interpolates_inside_and_rejects_outside() {
        let traj = two_pose();
        let mid = traj.world_from_body_at(11.0).unwrap();
        assert!((mid.translation - DVec3::new(2.0, 1.0, 0.0)).length() < 1e-12);
        assert!((mid.rotation * DVec3::X - DQuat::from_rotation_z(0.2) * DVec3::X).length() < 1e-12);
        assert!(matches!(traj.world_from_body_at(12.1), Err(Error::TimeOutOfRange { .. })));
        assert!(matches!(traj.world_from_body_at(9.0), Err(Error::TimeOutOfRange { .. })));
        assert!(matches!(traj.world_from_body_at(f64::NAN), Err(Error::TimeOutOfRange { .. })));
        assert!(traj.world_from_body_at(12.0 + 0.5e-6).is_ok());
    }

    #[test]
    fn rejects_unordered_times() {
        assert!(Trajectory::new(vec![1.0, 1.0], vec![Pose::IDENTITY; 2]).is_err());
    }
}
