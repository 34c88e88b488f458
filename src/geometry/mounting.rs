//! System calibration of one sensor: lever arm + boresight angles -> `body_from_sensor`.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::Pose;

/// Mounting of a sensor on the platform body (body x forward, y right, z down, as Applanix).
///
/// `body_from_sensor = Pose(base_rotation * boresight, lever_arm)`, where `base_rotation` is the
/// nominal axis permutation of the sensor (e.g. a forward-looking camera: camera z along body x) and
/// the boresight is the small calibrated correction `Rz(yaw) * Ry(pitch) * Rx(roll)` applied in the
/// sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mounting {
    /// Sensor origin in the body frame, metres.
    pub lever_arm_m: DVec3,
    /// Nominal `body_from_sensor` rotation before boresight correction.
    pub base_rotation: DQuat,
    /// Boresight angles (roll, pitch, yaw) in radians, about the sensor's x, y, z axes.
    pub boresight_rad: DVec3,
}

impl Default for Mounting {
    fn default() -> Self {
        Self { lever_arm_m: DVec3::ZERO, base_rotation: DQuat::IDENTITY, boresight_rad: DVec3::ZERO }
    }
}

impl Mounting {
    /// The rigid transform `body_from_sensor`.
    pub fn body_from_sensor(&self) -> Pose {
        let boresight = DQuat::from_rotation_z(self.boresight_rad.z)
            * DQuat::from_rotation_y(self.boresight_rad.y)
            * DQuat::from_rotation_x(self.boresight_rad.x);
        Pose::new(self.base_rotation * boresight, self.lever_arm_m)
    }

    /// Nominal rotation of a camera (x right, y down, z forward) looking along body direction
    /// `view_in_body` with its image "down" as close as possible to body +z (down).
    pub fn camera_base_rotation(view_in_body: DVec3) -> DQuat {
        let z = view_in_body.normalize();
        let down = if z.cross(DVec3::Z).length() < 1e-9 { DVec3::X } else { DVec3::Z };
        let x = down.cross(z).normalize();
        let y = z.cross(x);
        DQuat::from_mat3(&glam::DMat3::from_cols(x, y, z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_camera_axes() {
        let q = Mounting::camera_base_rotation(DVec3::X);
        assert!((q * DVec3::Z - DVec3::X).length() < 1e-12, "camera z = body forward");
        assert!((q * DVec3::Y - DVec3::Z).length() < 1e-12, "camera y = body down");
        assert!((q * DVec3::X - DVec3::Y).length() < 1e-12, "camera x = body right");
    }

    #[test]
    fn lever_arm_is_sensor_origin_in_body() {
        let m = Mounting { lever_arm_m: DVec3::new(1.5, -0.2, -1.8), ..Default::default() };
        assert_eq!(m.body_from_sensor() * DVec3::ZERO, m.lever_arm_m);
    }
}
