//! The IMU half of odometry: the error-state EKF driven by the IMU log between scans, its sweep
//! motion for deskewing, and its update with the accepted LiDAR pose.

use glam::{DMat3, DVec3};

use super::deskew::SweepMotion;
use super::imu_log::ImuLog;
use crate::ekf::{pose_measurement_covariance, Eskf, ImuNoiseDensities, NominalState, PoseUpdate};
use crate::geometry::linalg::rotation_from_rotvec;
use crate::geometry::Pose;
use crate::{Error, Result};

/// Standard gravity, m/s^2.
const GRAVITY_MPS2: f64 = 9.80665;
/// Accepted LiDAR poses gathered (constant-velocity odometry) before the filter starts.
pub const WARMUP_SCANS: usize = 10;

/// The filter, its IMU log and the time its state is at; before it starts, the warm-up poses.
#[derive(Debug, Clone)]
pub struct ImuMotion {
    eskf: Option<Eskf>,
    noise: ImuNoiseDensities,
    log: ImuLog,
    body_from_lidar: Pose,
    time_s: f64,
    warmup: Vec<(f64, Pose)>,
}

impl ImuMotion {
    /// A filter that starts once [`WARMUP_SCANS`] LiDAR poses are in ([`ImuMotion::warm_up`]).
    pub fn new(log: ImuLog, body_from_lidar: Pose, noise: ImuNoiseDensities) -> Self {
        Self { eskf: None, noise, log, body_from_lidar, time_s: 0.0, warmup: Vec::new() }
    }

    /// True once the filter runs.
    pub fn ready(&self) -> bool {
        self.eskf.is_some()
    }

    /// Add an accepted LiDAR pose of the warm-up; with enough of them, start the filter: gravity and
    /// the first velocity by least squares from the LiDAR positions and the IMU, then the filter
    /// replays the warm-up scans (predict, update).
    ///
    /// With body poses `p_k, R_k` from LiDAR at `t_k` (`t_0 = 0`) and `s_k`, the double integral of
    /// `R(t) f(t)` from the accelerometer (`R(t)` from `R_0` and the gyro), the motion obeys
    /// `p_k - p_0 - s_k = v_0 t_k + g t_k^2 / 2`: linear in `(v_0, g)`; `g` is then scaled to
    /// 9.80665 m/s^2 and `v_0` solved again with it.
    pub fn warm_up(&mut self, time_s: f64, world_from_lidar: Pose) -> Result<()> {
        if self.ready() {
            return Ok(());
        }
        self.warmup.push((time_s, world_from_lidar));
        if self.warmup.len() < WARMUP_SCANS {
            return Ok(());
        }
        let (t0, lidar0) = self.warmup[0];
        let body = |p: &Pose| *p * self.body_from_lidar.inverse();
        let body0 = body(&lidar0);
        if !self.log.covers(t0, self.warmup[WARMUP_SCANS - 1].0) {
            // Not yet (the log starts later): slide the window on.
            self.warmup.remove(0);
            return Ok(());
        }
        // Double integral s_k of the rotated specific force, at each warm-up scan.
        let (mut s, mut v, mut r, mut t) = (DVec3::ZERO, DVec3::ZERO, body0.rotation, t0);
        let mut rows = Vec::with_capacity(WARMUP_SCANS - 1);
        for &(tk, pose) in &self.warmup[1..] {
            for (sample, dt) in self.log.steps(t, tk) {
                let a = r * sample.accel_mps2;
                s += v * dt + 0.5 * a * dt * dt;
                v += a * dt;
                r = (r * rotation_from_rotvec(sample.gyro_radps * dt)).normalize();
            }
            t = tk;
            rows.push((tk - t0, body(&pose).translation - body0.translation - s));
        }
        // Normal equations of [t I, t^2/2 I] (v_0, g) = y, per axis (the axes decouple).
        let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
        let (mut b1, mut b2) = (DVec3::ZERO, DVec3::ZERO);
        for &(tk, y) in &rows {
            let h = 0.5 * tk * tk;
            a11 += tk * tk;
            a12 += tk * h;
            a22 += h * h;
            b1 += y * tk;
            b2 += y * h;
        }
        let det = a11 * a22 - a12 * a12;
        if !(det > 0.0 && det.is_finite()) {
            return Err(Error::Degenerate("warm-up scans too close in time to find gravity".into()));
        }
        let gravity = (b2 * a11 - b1 * a12) / det;
        if gravity.length() < 0.5 * GRAVITY_MPS2 || gravity.length() > 1.5 * GRAVITY_MPS2 {
            return Err(Error::InvalidInput(format!(
                "gravity from the LiDAR poses and the accelerometer is {:.2} m/s^2 (expected ~9.81): is the \
                 accelerometer in m/s^2, body_from_lidar right, the IMU in the scans' time base?",
                gravity.length()
            )));
        }
        let gravity = gravity.normalize() * GRAVITY_MPS2;
        let v0 = (b1 - gravity * a12) / a11;
        let state = NominalState { velocity_mps: v0, ..NominalState::at_pose(body0) };
        let covariance = Eskf::diagonal_covariance(0.02, 0.3, 0.01, 0.1, 0.005);
        self.eskf = Some(Eskf::new(self.noise, gravity, state, covariance)?);
        self.time_s = t0;
        let warmup = std::mem::take(&mut self.warmup);
        for (tk, pose) in &warmup[1..] {
            self.predict_to(*tk)?;
            self.update(pose, 0.05, 0.2f64.to_radians(), None)?;
        }
        Ok(())
    }

    fn filter(&self) -> Result<&Eskf> {
        self.eskf.as_ref().ok_or_else(|| Error::InvalidInput("the IMU filter has not started".into()))
    }

    fn filter_mut(&mut self) -> Result<&mut Eskf> {
        self.eskf.as_mut().ok_or_else(|| Error::InvalidInput("the IMU filter has not started".into()))
    }

    /// True when the filter runs and the IMU log covers `[its time, to_s]`.
    pub fn covers(&self, to_s: f64) -> bool {
        self.ready() && self.log.covers(self.time_s, to_s)
    }

    /// The LiDAR pose the filter's state gives.
    pub fn world_from_lidar(&self) -> Result<Pose> {
        Ok(self.filter()?.state().pose() * self.body_from_lidar)
    }

    /// Filter state.
    pub fn state(&self) -> Result<&NominalState> {
        Ok(self.filter()?.state())
    }

    /// Propagate the filter (state and covariance) to `to_s`; returns the predicted LiDAR pose.
    pub fn predict_to(&mut self, to_s: f64) -> Result<Pose> {
        let steps = self.log.steps(self.time_s, to_s);
        let eskf = self.filter_mut()?;
        for (sample, dt) in steps {
            eskf.predict(sample.accel_mps2, sample.gyro_radps, dt)?;
        }
        self.time_s = self.time_s.max(to_s);
        self.world_from_lidar()
    }

    /// The motion over the sweep that starts now and lasts `span_s`, from the nominal state alone.
    pub fn sweep_motion(&self, span_s: f64) -> Result<SweepMotion> {
        let start = self.world_from_lidar()?.inverse();
        let (mut knots, mut poses) = (vec![0.0], vec![Pose::IDENTITY]);
        let eskf = self.filter()?;
        let mut state = *eskf.state();
        let mut tau = 0.0;
        for (sample, dt) in self.log.steps(self.time_s, self.time_s + span_s) {
            state = state.propagate(sample.accel_mps2, sample.gyro_radps, dt, eskf.gravity_mps2);
            tau += dt;
            knots.push(tau);
            poses.push(start * state.pose() * self.body_from_lidar);
        }
        SweepMotion::new(knots, poses)
    }

    /// Update with an accepted LiDAR pose. `free_axis` (unit, world frame) is the direction a
    /// degenerate registration left unconstrained: its position variance is `free_sigma_m^2`.
    pub fn update(
        &mut self,
        world_from_lidar: &Pose,
        sigma_m: f64,
        sigma_rad: f64,
        free_axis: Option<(DVec3, f64)>,
    ) -> Result<PoseUpdate> {
        let world_from_body = *world_from_lidar * self.body_from_lidar.inverse();
        let mut v = pose_measurement_covariance(DVec3::splat(sigma_m), DVec3::splat(sigma_rad));
        if let Some((axis, free_sigma_m)) = free_axis {
            let extra = DMat3::from_cols(axis * axis.x, axis * axis.y, axis * axis.z) * (free_sigma_m * free_sigma_m);
            for (i, row) in v.iter_mut().take(3).enumerate() {
                for (j, x) in row.iter_mut().take(3).enumerate() {
                    *x += extra.col(j)[i];
                }
            }
        }
        self.filter_mut()?.update_pose(&world_from_body, &v)
    }

    /// Restart the filter at `time_s` and `world_from_lidar` with `velocity_mps` (after a stretch
    /// the IMU log does not cover); biases are kept.
    pub fn reanchor(&mut self, time_s: f64, world_from_lidar: &Pose, velocity_mps: DVec3) -> Result<()> {
        let pose = *world_from_lidar * self.body_from_lidar.inverse();
        let old = self.filter()?;
        let state = NominalState {
            velocity_mps,
            accel_bias_mps2: old.state().accel_bias_mps2,
            gyro_bias_radps: old.state().gyro_bias_radps,
            ..NominalState::at_pose(pose)
        };
        let covariance = Eskf::diagonal_covariance(0.05, 2.0, 0.01, 0.05, 0.005);
        self.eskf = Some(Eskf::new(self.noise, old.gravity_mps2, state, covariance)?);
        self.time_s = time_s;
        Ok(())
    }
}
