//! Rotation conventions: Applanix roll/pitch/heading, photogrammetric omega-phi-kappa, ENU/NED.

use glam::{DMat3, DQuat, DVec3};

/// Rotation taking NED axes to ENU axes: `point_in_enu = enu_from_ned() * point_in_ned`.
/// (x_e, y_e, z_e) = (y_n, x_n, -z_n); the matrix is its own inverse.
pub fn enu_from_ned() -> DMat3 {
    DMat3::from_cols(DVec3::new(0.0, 1.0, 0.0), DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 0.0, -1.0))
}

/// `level_from_body` for the Applanix convention: body x forward, y right, z down; the local-level
/// frame is NED (x north, y east, z down). `R = Rz(heading) * Ry(pitch) * Rx(roll)`, i.e. rotate by
/// heading about down, then pitch about the new right axis, then roll about the new forward axis.
/// Heading is clockwise from north, pitch positive nose up, roll positive right wing down.
pub fn quat_from_roll_pitch_heading_rad(roll_rad: f64, pitch_rad: f64, heading_rad: f64) -> DQuat {
    DQuat::from_rotation_z(heading_rad) * DQuat::from_rotation_y(pitch_rad) * DQuat::from_rotation_x(roll_rad)
}

/// Inverse of [`quat_from_roll_pitch_heading_rad`]: (roll, pitch, heading) in radians, heading in
/// (-pi, pi]. At pitch = +-90 deg roll and heading are not separable; roll is then set to 0.
pub fn roll_pitch_heading_rad_from_quat(ned_from_body: DQuat) -> (f64, f64, f64) {
    let m = DMat3::from_quat(ned_from_body);
    // m = Rz(h) Ry(p) Rx(r): m[0][2] (row 2, col 0) = -sin(p).
    let sin_pitch = (-m.x_axis.z).clamp(-1.0, 1.0);
    let pitch = sin_pitch.asin();
    if sin_pitch.abs() > 1.0 - 1e-12 {
        let heading = (-m.y_axis.x).atan2(m.y_axis.y);
        return (0.0, pitch, heading);
    }
    let roll = m.y_axis.z.atan2(m.z_axis.z);
    let heading = m.x_axis.y.atan2(m.x_axis.x);
    (roll, pitch, heading)
}

/// Photogrammetric omega-phi-kappa: `object_from_image = Rx(omega) * Ry(phi) * Rz(kappa)`, the
/// rotation taking the photogrammetric image frame (x right, y up, z towards the viewer, the camera
/// looking along -z) to the object frame (e.g. ENU or a projected frame). This is the transpose of
/// the classic M = R3(kappa) R2(phi) R1(omega) rotation matrix of the collinearity equations.
pub fn quat_from_opk_rad(omega_rad: f64, phi_rad: f64, kappa_rad: f64) -> DQuat {
    DQuat::from_rotation_x(omega_rad) * DQuat::from_rotation_y(phi_rad) * DQuat::from_rotation_z(kappa_rad)
}

/// `photogrammetric_from_camera_cv` and its inverse (they are equal): the OpenCV camera frame is
/// x right, y down, z forward; the photogrammetric image frame is x right, y up, z backward.
pub const CAMERA_CV_FROM_PHOTOGRAMMETRIC: DMat3 =
    DMat3::from_cols(DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0), DVec3::new(0.0, 0.0, -1.0));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_90_deg_points_body_forward_east() {
        let q = quat_from_roll_pitch_heading_rad(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let forward_in_ned = q * DVec3::X;
        assert!((forward_in_ned - DVec3::Y).length() < 1e-12, "{forward_in_ned}");
        let forward_in_enu = enu_from_ned() * forward_in_ned;
        assert!((forward_in_enu - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn positive_pitch_raises_the_nose() {
        let q = quat_from_roll_pitch_heading_rad(0.0, 0.1, 0.0);
        assert!((q * DVec3::X).z < 0.0, "nose must point up (negative down)");
    }

    #[test]
    fn positive_roll_lowers_the_right_wing() {
        let q = quat_from_roll_pitch_heading_rad(0.1, 0.0, 0.0);
        assert!((q * DVec3::Y).z > 0.0, "right wing must point down");
    }

    #[test]
    fn roll_pitch_heading_round_trip() {
        for &(r, p, h) in &[(0.1, -0.2, 3.0), (-1.0, 0.5, -2.0), (0.0, 0.0, 0.0), (3.1, 1.2, 0.3)] {
            let q = quat_from_roll_pitch_heading_rad(r, p, h);
            let (r2, p2, h2) = roll_pitch_heading_rad_from_quat(q);
            let q2 = quat_from_roll_pitch_heading_rad(r2, p2, h2);
            let same = (DMat3::from_quat(q) - DMat3::from_quat(q2)).abs_diff_eq(DMat3::ZERO, 1e-12);
            assert!(same, "{r},{p},{h} -> {r2},{p2},{h2}");
            assert!((r - r2).abs() < 1e-10 && (p - p2).abs() < 1e-10 && (h - h2).abs() < 1e-10);
        }
    }

    #[test]
    fn nadir_camera_with_zero_opk_looks_down() {
        // omega = phi = kappa = 0: the camera's viewing direction (-z photogrammetric) is object -z.
        let object_from_image = DMat3::from_quat(quat_from_opk_rad(0.0, 0.0, 0.0));
        let view_in_cv = DVec3::Z;
        let view_in_object = object_from_image * CAMERA_CV_FROM_PHOTOGRAMMETRIC * view_in_cv;
        assert!((view_in_object + DVec3::Z).length() < 1e-12);
    }
}
