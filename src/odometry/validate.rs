//! Motion validation: a registration or a prediction is judged against fitness, RMSE, correction
//! and speed / yaw-rate limits; a failure says which limit and by how much.

use super::config::MotionLimits;
use crate::ekf::rotvec_from_quat;
use crate::geometry::Pose;
use crate::registration::RegistrationResult;

/// Yaw (rotation about the LiDAR's z axis, signed) and total rotation angle of `pose`, degrees.
pub fn yaw_and_angle_deg(pose: &Pose) -> (f64, f64) {
    let w = rotvec_from_quat(pose.rotation);
    (w.z.to_degrees(), w.length().to_degrees())
}

/// The motion `previous -> current` over `dt_s` within the speed and yaw-rate limits.
pub fn check_motion(previous: &Pose, current: &Pose, dt_s: f64, limits: &MotionLimits) -> Result<(), String> {
    if !current.is_finite() {
        return Err("the pose is not finite".into());
    }
    if dt_s <= 0.0 {
        return Ok(());
    }
    let step = previous.inverse() * *current;
    let speed = step.translation.length() / dt_s;
    if speed > limits.max_speed_mps {
        return Err(format!("speed {speed:.1} m/s over the limit {} m/s", limits.max_speed_mps));
    }
    let yaw_rate = yaw_and_angle_deg(&step).0.abs() / dt_s;
    if yaw_rate > limits.max_yaw_rate_degps {
        return Err(format!("yaw rate {yaw_rate:.1} deg/s over the limit {} deg/s", limits.max_yaw_rate_degps));
    }
    Ok(())
}

/// A registration's quality and its correction from `init` within the limits.
pub fn check_registration(r: &RegistrationResult, init: &Pose, limits: &MotionLimits) -> Result<(), String> {
    if r.fitness < limits.min_fitness {
        return Err(format!("fitness {:.3} below {}", r.fitness, limits.min_fitness));
    }
    if r.inlier_rmse_m > limits.max_inlier_rmse_m {
        return Err(format!("inlier RMSE {:.3} m over {} m", r.inlier_rmse_m, limits.max_inlier_rmse_m));
    }
    let correction = init.inverse() * r.target_from_source;
    let (meters, degrees) = (correction.translation.length(), yaw_and_angle_deg(&correction).1);
    if meters > limits.max_correction_m {
        return Err(format!("correction {meters:.2} m from the prediction over {} m", limits.max_correction_m));
    }
    if degrees > limits.max_correction_deg {
        return Err(format!("correction {degrees:.2} deg from the prediction over {} deg", limits.max_correction_deg));
    }
    Ok(())
}
