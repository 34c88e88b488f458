//! The scan-to-map odometry loop: predict (IMU filter or constant velocity), deskew, register the
//! scan against the local map with the multi-scale ICP, validate, update the filter, grow the map.

use glam::DVec3;

use super::config::OdometryConfig;
use super::deskew::{deskew, SweepMotion};
use super::imu_motion::ImuMotion;
use super::local_map::LocalMap;
use super::scan_record::{PredictionSource, RegistrationSummary, ScanOutput, ScanRecord, ScanStatus};
use super::sequence::Scan;
use super::validate::{check_motion, check_registration, yaw_and_angle_deg};
use crate::ekf::rotvec_from_quat;
use crate::geometry::linalg::rotation_from_rotvec;
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::registration::{
    register_onto_finest_target, register_with_target_normals, voxel_downsample, IcpConfig, MultiScaleConfig,
    RegistrationResult,
};
use crate::Result;

/// Scan-to-map LiDAR(-inertial) odometry over a sequence, one scan at a time.
#[derive(Debug)]
pub struct Odometry {
    config: OdometryConfig,
    registration: MultiScaleConfig,
    imu: Option<ImuMotion>,
    map: LocalMap,
    /// Time and pose of the previous scan (accepted or predicted).
    last: Option<(f64, Pose)>,
    /// The last accepted motion `previous_from_current` per second, as (rotation vector, translation).
    motion_per_s: Option<(DVec3, DVec3)>,
    /// The first scan's cropped points, times and reflectance, kept until the first accepted
    /// motion lets it be deskewed (the map starts from it; left distorted, it would offset every
    /// later deskewed scan by half a sweep's motion).
    first_scan: Option<(Vec<DVec3>, Vec<f32>, Vec<f32>)>,
    /// Half the last read sweep, seconds (the reference time of a skipped scan).
    last_half_s: f64,
    /// The output frame (the first scan's sensor at its sweep start) from the inside world (its
    /// sensor at the middle of its sweep).
    output_from_world: Pose,
}

/// The points at `kept`.
fn scan_points_cropped(points_m: &[DVec3], kept: &[usize]) -> Vec<DVec3> {
    kept.iter().map(|&i| points_m[i]).collect()
}

/// `motion_per_s` scaled to `dt_s` (a constant twist, rotation and translation separately).
fn scaled_motion(motion_per_s: Option<(DVec3, DVec3)>, dt_s: f64) -> Pose {
    motion_per_s.map_or(Pose::IDENTITY, |(w, v)| Pose::new(rotation_from_rotvec(w * dt_s), v * dt_s))
}

impl Odometry {
    /// A pipeline; `imu` selects LiDAR-inertial mode (constant velocity until its filter has started).
    pub fn new(config: OdometryConfig, imu: Option<ImuMotion>) -> Result<Self> {
        config.validate()?;
        let registration = MultiScaleConfig {
            voxel_m: config.registration_voxel_m,
            icp: IcpConfig { method: config.icp_method, max_iterations: config.max_iterations, ..IcpConfig::default() },
            outliers: None,
            // The local map brings its own normals, which coarse stages average; 5 voxel edges is the
            // reach measured for that (the registration's default, 3, is for per-stage normals).
            coarse_correspondence_per_voxel: 5.0,
            ..MultiScaleConfig::default()
        };
        registration.validate()?;
        // The map keeps the registration's finest target per voxel (when its voxels nest in the
        // map's), so a scan's registration does not downsample the whole map again.
        let finest_voxel_m = registration.voxel_m * registration.scales.iter().copied().fold(f64::INFINITY, f64::min);
        let map = LocalMap::new(config.map_voxel_m, config.map_max_points_per_voxel, config.map_max_distance_m)?
            .with_fine_voxel(finest_voxel_m);
        Ok(Self {
            config,
            registration,
            imu,
            map,
            last: None,
            motion_per_s: None,
            first_scan: None,
            last_half_s: 0.0,
            output_from_world: Pose::IDENTITY,
        })
    }

    /// The local map.
    pub fn map(&self) -> &LocalMap {
        &self.map
    }

    /// Process the scan stamped `time_s` (sweep start); `scan` is its reading (an error skips it,
    /// the pose then comes from the prediction).
    ///
    /// Inside, a scan's pose is the sensor's at the middle of its sweep (`time_s` + half the sweep):
    /// the sweep is deskewed about its middle, where an error of the predicted motion moves the
    /// points symmetrically and so does not move the registered pose (deskewed about the start, it
    /// moves it by half the error, which the next constant-velocity prediction feeds back). The
    /// record's pose is converted to the sweep start and to the first scan's start frame.
    pub fn process(&mut self, index: usize, time_s: f64, scan: Result<Scan>) -> Result<ScanOutput> {
        let mut record = ScanRecord {
            scan: index,
            time_s,
            status: ScanStatus::Skipped,
            reason: None,
            prediction: PredictionSource::None,
            init_fallback: false,
            deskewed: false,
            points_read: 0,
            points_used: 0,
            registration: None,
            step_m: 0.0,
            step_yaw_deg: 0.0,
            correction_m: 0.0,
            correction_deg: 0.0,
            nis: None,
            map_points: self.map.len(),
            world_from_lidar: Pose::IDENTITY,
        };
        // Range crop (ranges in the sensor frame at firing time, before deskewing).
        let (lo, hi) = (self.config.min_range_m, self.config.max_range_m);
        let scan = scan.map(|s| {
            let kept: Vec<usize> =
                (0..s.points_m.len()).filter(|&i| (lo..=hi).contains(&s.points_m[i].length())).collect();
            (s, kept)
        });
        let times = match &scan {
            Ok((s, kept)) => s
                .times_s
                .as_ref()
                .filter(|_| self.config.deskew)
                .map(|t| kept.iter().map(|&i| t[i]).collect::<Vec<f32>>()),
            Err(_) => None,
        };
        let span_s = times.as_ref().map_or(0.0, |t| f64::from(t.iter().copied().fold(0.0f32, f32::max)));
        // A scan without usable times (or not read) in a deskewed sequence: its registered pose is
        // still about the middle of its sweep.
        let half_s = if times.is_some() {
            0.5 * span_s
        } else if self.config.deskew {
            self.last_half_s
        } else {
            0.0
        };
        let ref_s = time_s + half_s;
        let dt_s = self.last.map_or(0.0, |(t, _)| ref_s - t);
        let last_pose = self.last.map_or(Pose::IDENTITY, |(_, p)| p);
        let cv_pose = last_pose * scaled_motion(self.motion_per_s, dt_s);
        let imu_covers = self.imu.as_ref().is_some_and(|m| m.covers(ref_s + span_s));
        let motion_known = self.motion_per_s.is_some();
        let mut sweep = None;
        let predicted = match (&mut self.imu, self.last) {
            (_, None) => Pose::IDENTITY,
            (Some(m), Some(_)) if imu_covers => {
                record.prediction = PredictionSource::Imu;
                m.predict_to(time_s)?;
                if span_s > 0.0 {
                    sweep = Some(m.sweep_motion(span_s)?);
                }
                m.predict_to(ref_s)?
            }
            _ => {
                record.prediction = PredictionSource::ConstantVelocity;
                cv_pose
            }
        };
        if sweep.is_none() && span_s > 0.0 && motion_known {
            sweep = Some(SweepMotion::constant_velocity(span_s, scaled_motion(self.motion_per_s, span_s))?);
        }
        // The sweep start from its middle (the conversion of the record's pose).
        let start_from_mid = match &sweep {
            Some(m) => m.at(half_s),
            None => scaled_motion(self.motion_per_s, half_s),
        };
        record.world_from_lidar = predicted;
        let mut out = ScanOutput { record: record.clone(), points_in_world_m: Vec::new(), reflectance: Vec::new() };
        if self.imu.as_ref().is_some_and(ImuMotion::ready) && !imu_covers {
            record.reason = Some("the IMU log does not cover this scan: constant-velocity prediction".into());
        }
        let (scan, kept) = match scan {
            Ok(s) => s,
            Err(e) => {
                record.reason = Some(format!("scan not read: {e}"));
                return self.finish(record, out, ref_s, imu_covers, start_from_mid);
            }
        };
        record.points_read = scan.points_m.len();
        let raw = scan_points_cropped(&scan.points_m, &kept);
        let points = match (&sweep, &times) {
            (Some(motion), Some(t)) => {
                record.deskewed = true;
                deskew(&raw, t, motion, half_s)?
            }
            _ => raw.clone(),
        };
        let reflectance: Vec<f32> = kept.iter().map(|&i| scan.reflectance[i]).collect();
        let source_points = voxel_downsample(&points, self.config.scan_voxel_m)?;
        record.points_used = source_points.len();
        if source_points.len() < 100 {
            record.reason = Some(format!("{} points after cropping and downsampling (need 100)", source_points.len()));
            return self.finish(record, out, ref_s, imu_covers, start_from_mid);
        }
        let accepted = if self.last.is_none() {
            record.status = ScanStatus::First;
            Some(Pose::IDENTITY)
        } else {
            let (init, fallback) = match check_motion(&last_pose, &predicted, dt_s, &self.config.limits) {
                Ok(()) => (predicted, false),
                Err(_) => (cv_pose, true),
            };
            record.init_fallback = fallback;
            let registered = match self.map.fine_target() {
                Some(fine) => {
                    register_onto_finest_target(&source_points, fine, init, &self.registration, ResolvedBackend::cpu())
                        .map(|r| r.result)
                }
                None => {
                    let (map_points, map_normals) = self.map.points_and_normals();
                    let cpu = ResolvedBackend::cpu();
                    register_with_target_normals(
                        &source_points,
                        &map_points,
                        &map_normals,
                        init,
                        &self.registration,
                        cpu,
                    )
                    .map(|r| r.result)
                }
            };
            match registered {
                Err(e) => {
                    record.reason = Some(format!("registration failed: {e}"));
                    None
                }
                Ok(r) => self.judge(&mut record, &r, &init, &last_pose, dt_s)?,
            }
        };
        let Some(pose) = accepted else {
            record.status = ScanStatus::Rejected;
            return self.finish(record, out, ref_s, imu_covers, start_from_mid);
        };
        record.world_from_lidar = pose;
        if self.last.is_some() && dt_s > 0.0 {
            let step = last_pose.inverse() * pose;
            self.motion_per_s = Some((rotvec_from_quat(step.rotation) / dt_s, step.translation / dt_s));
        }
        if let (ScanStatus::First, Some(t)) = (record.status, &times) {
            self.first_scan = Some((raw.clone(), t.clone(), reflectance.clone()));
        }
        let (mut points, mut source_points, mut start_from_mid) = (points, source_points, start_from_mid);
        if record.status == ScanStatus::Accepted {
            if let Some((first_points, first_times, first_reflectance)) = self.first_scan.take() {
                // The first measured motion: deskew the first scan and this one by it, restart the
                // map, and fix the output frame (the first scan's sweep start).
                let cv_sweep = |t: &[f32]| {
                    let span_s = f64::from(t.iter().copied().fold(0.0f32, f32::max)).max(1e-3);
                    SweepMotion::constant_velocity(span_s, scaled_motion(self.motion_per_s, span_s))
                        .map(|m| (m, 0.5 * span_s))
                };
                let (m0, half0) = cv_sweep(&first_times)?;
                let first = deskew(&first_points, &first_times, &m0, half0)?;
                self.output_from_world = m0.at(half0);
                if let (false, Some(t)) = (record.deskewed, &times) {
                    let (m, half) = cv_sweep(t)?;
                    points = deskew(&raw, t, &m, half)?;
                    source_points = voxel_downsample(&points, self.config.scan_voxel_m)?;
                    start_from_mid = m.at(half);
                    record.deskewed = true;
                }
                self.map.clear();
                self.map.add(&voxel_downsample(&first, self.config.scan_voxel_m)?, DVec3::ZERO);
                out.points_in_world_m = first;
                out.reflectance = first_reflectance;
            }
        }
        let world: Vec<DVec3> = source_points.iter().map(|&p| pose.transform_point(p)).collect();
        self.map.add(&world, pose.translation);
        self.map.remove_far_from(pose.translation);
        if record.status != ScanStatus::First || self.first_scan.is_none() {
            // (A first scan with times is written once deskewed, with the first accepted scan.)
            out.points_in_world_m.extend(points.iter().map(|&p| pose.transform_point(p)));
            out.reflectance.extend(reflectance);
        }
        self.finish(record, out, ref_s, imu_covers, start_from_mid)
    }

    /// Validate a registration; on success update the filter and return the pose.
    fn judge(
        &mut self,
        record: &mut ScanRecord,
        r: &RegistrationResult,
        init: &Pose,
        last_pose: &Pose,
        dt_s: f64,
    ) -> Result<Option<Pose>> {
        record.registration = Some(RegistrationSummary {
            iterations: r.iterations,
            fitness: r.fitness,
            inlier_rmse_m: r.inlier_rmse_m,
            correspondences: r.correspondences,
            converged: r.converged,
            degenerate: r.degenerate,
        });
        let correction = init.inverse() * r.target_from_source;
        record.correction_m = correction.translation.length();
        record.correction_deg = yaw_and_angle_deg(&correction).1;
        let verdict = check_registration(r, init, &self.config.limits)
            .and_then(|()| check_motion(last_pose, &r.target_from_source, dt_s, &self.config.limits));
        if let Err(reason) = verdict {
            record.reason = Some(reason);
            return Ok(None);
        }
        record.status = ScanStatus::Accepted;
        if let Some(m) = &mut self.imu {
            if record.prediction == PredictionSource::Imu {
                let free =
                    r.degenerate.then_some((r.weakest_translation_axis, self.config.degenerate_position_sigma_m));
                let sigma_rad = self.config.lidar_attitude_sigma_deg.to_radians();
                let update = m.update(&r.target_from_source, self.config.lidar_position_sigma_m, sigma_rad, free)?;
                record.nis = Some(update.nis);
            }
        }
        Ok(Some(r.target_from_source))
    }

    /// Book-keeping common to every outcome: step numbers, the previous pose, the filter's warm-up
    /// or restart after a stretch the IMU does not cover, the record's pose in the output frame.
    fn finish(
        &mut self,
        mut record: ScanRecord,
        mut out: ScanOutput,
        ref_s: f64,
        imu_covers: bool,
        start_from_mid: Pose,
    ) -> Result<ScanOutput> {
        let pose = record.world_from_lidar;
        if let Some((_, last_pose)) = self.last {
            let (yaw, _) = yaw_and_angle_deg(&(last_pose.inverse() * pose));
            record.step_m = (pose.translation - last_pose.translation).length();
            record.step_yaw_deg = yaw;
        }
        if let Some(m) = &mut self.imu {
            if !m.ready() {
                if matches!(record.status, ScanStatus::First | ScanStatus::Accepted) {
                    m.warm_up(ref_s, pose)?;
                }
            } else if !imu_covers {
                let v = self.motion_per_s.map_or(DVec3::ZERO, |(_, v)| v);
                m.reanchor(ref_s, &pose, pose.rotation * v)?;
            }
        }
        record.map_points = self.map.len();
        if record.status != ScanStatus::Skipped {
            self.last_half_s = ref_s - record.time_s;
        }
        self.last = Some((ref_s, pose));
        record.world_from_lidar = self.output_from_world * pose * start_from_mid.inverse();
        for p in &mut out.points_in_world_m {
            *p = self.output_from_world.transform_point(*p);
        }
        out.record = record;
        Ok(out)
    }
}
