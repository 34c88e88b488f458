//! Absolute pose error (ATE): per-pair errors for a pose relation, per-axis position errors and
//! yaw / pitch / roll errors about the gravity axis.

use glam::{DMat3, DVec3};
use serde::Serialize;

use super::align::GravityAxis;
use super::poses::PoseMatrix;
use super::relation::PoseRelation;
use super::stats::{RmseMae, Stats};

/// Per-pair APE values (kept for plots; the summary is [`ApeSummary`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ApeSeries {
    /// Error of each pair for the chosen relation.
    pub errors: Vec<f64>,
    /// `t_est - t_ref` of each pair in the reference frame, metres.
    pub position_delta_m: Vec<DVec3>,
    /// (yaw, pitch, roll) of estimate minus reference per pair, wrapped to [-pi, pi), radians.
    pub attitude_delta_rad: Vec<[f64; 3]>,
}

/// RMSE and MAE of the three attitude angles, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AttitudeErrors {
    /// Rotation about the gravity axis.
    pub yaw_deg: RmseMae,
    /// Rotation about the second horizontal axis (y for gravity z).
    pub pitch_deg: RmseMae,
    /// Rotation about the first horizontal axis (x for gravity z).
    pub roll_deg: RmseMae,
}

/// APE summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ApeSummary {
    /// The relation the statistics are of.
    pub pose_relation: PoseRelation,
    /// Unit of `stats`.
    pub unit: &'static str,
    /// Statistics of the errors (evo's set plus MAE).
    pub stats: Stats,
    /// RMSE / MAE of `t_est - t_ref` along x, y, z, metres.
    pub per_axis_m: [RmseMae; 3],
    /// Yaw / pitch / roll errors.
    pub attitude: AttitudeErrors,
}

/// APE of aligned estimate poses against their reference pairs. For `Trans` the error is
/// |t_est - t_ref|; otherwise evo's `E = est^-1 ref` (rigid inverse) goes through the relation.
pub fn ape(
    reference: &[PoseMatrix],
    estimate: &[PoseMatrix],
    relation: PoseRelation,
    gravity: GravityAxis,
) -> (ApeSeries, ApeSummary) {
    let mut series = ApeSeries {
        errors: Vec::with_capacity(reference.len()),
        position_delta_m: Vec::with_capacity(reference.len()),
        attitude_delta_rad: Vec::with_capacity(reference.len()),
    };
    for (q, p) in reference.iter().zip(estimate) {
        let delta = p.translation - q.translation;
        let error = match relation {
            PoseRelation::Trans => delta.length(),
            _ => relation.error(&p.inverse_rigid().compose(q)),
        };
        let (yq, yp) = (yaw_pitch_roll_rad(&q.rotation, gravity), yaw_pitch_roll_rad(&p.rotation, gravity));
        series.errors.push(error);
        series.position_delta_m.push(delta);
        series.attitude_delta_rad.push([0, 1, 2].map(|k| wrap_pi(yp[k] - yq[k])));
    }
    let axis = |k: usize| RmseMae::of(series.position_delta_m.iter().map(|d| d[k]));
    let angle = |k: usize| RmseMae::of(series.attitude_delta_rad.iter().map(|d| d[k].to_degrees()));
    let summary = ApeSummary {
        pose_relation: relation,
        unit: relation.unit(),
        stats: Stats::of(&series.errors),
        per_axis_m: [axis(0), axis(1), axis(2)],
        attitude: AttitudeErrors { yaw_deg: angle(0), pitch_deg: angle(1), roll_deg: angle(2) },
    };
    (series, summary)
}

/// Wrap an angle to [-pi, pi).
pub fn wrap_pi(angle_rad: f64) -> f64 {
    use std::f64::consts::PI;
    (angle_rad + PI).rem_euclid(2.0 * PI) - PI
}

/// (yaw, pitch, roll) of `world_from_body` with `R = Rz(yaw) Ry(pitch) Rx(roll)` written in the
/// axes (first horizontal, second horizontal, gravity) of [`GravityAxis::horizontal`]: for gravity
/// z that is yaw about z, pitch about y, roll about x; for gravity y (KITTI camera frame) yaw about
/// y, pitch about x, roll about z.
pub fn yaw_pitch_roll_rad(rotation: &DMat3, gravity: GravityAxis) -> [f64; 3] {
    let (a, b) = gravity.horizontal();
    let axes = [a, b, gravity.index()];
    // m[i][j] in the permuted axes; glam's col(j)[i] is row i, column j.
    let m = |i: usize, j: usize| rotation.col(axes[j])[axes[i]];
    let yaw = m(1, 0).atan2(m(0, 0));
    let pitch = (-m(2, 0)).clamp(-1.0, 1.0).asin();
    let roll = m(2, 1).atan2(m(2, 2));
    [yaw, pitch, roll]
}
