//! Sensor tables of a project file as written in TOML: mountings and camera models.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::geometry::Mounting;

/// Sensor mounting as written in TOML: lever arm, boresight and the nominal base rotation, given
/// as a quaternion (`base_rotation_xyzw`) or, for cameras, a viewing direction in the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MountingSpec {
    /// Sensor origin in the body frame (x forward, y right, z down), metres.
    pub lever_arm_m: [f64; 3],
    /// Boresight (roll, pitch, yaw) about the sensor's x, y, z axes, radians.
    #[serde(default)]
    pub boresight_rad: [f64; 3],
    /// Nominal `body_from_sensor` rotation, quaternion x, y, z, w (default identity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_rotation_xyzw: Option<[f64; 4]>,
    /// Cameras: body direction of the optical axis; the base rotation then follows
    /// [`Mounting::camera_base_rotation`]. Exclusive with `base_rotation_xyzw`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view_in_body: Option<[f64; 3]>,
}

impl MountingSpec {
    /// As a [`Mounting`] (values are assumed validated by [`crate::project::Project::load`]).
    pub fn mounting(&self) -> Mounting {
        let base_rotation = match (self.base_rotation_xyzw, self.view_in_body) {
            (Some(q), _) => DQuat::from_array(q).normalize(),
            (None, Some(v)) => Mounting::camera_base_rotation(DVec3::from_array(v)),
            (None, None) => DQuat::IDENTITY,
        };
        Mounting {
            lever_arm_m: DVec3::from_array(self.lever_arm_m),
            base_rotation,
            boresight_rad: DVec3::from_array(self.boresight_rad),
        }
    }

    /// From a [`Mounting`] (base rotation written as a quaternion).
    pub fn from_mounting(m: &Mounting) -> Self {
        Self {
            lever_arm_m: m.lever_arm_m.to_array(),
            boresight_rad: m.boresight_rad.to_array(),
            base_rotation_xyzw: Some(m.base_rotation.to_array()),
            view_in_body: None,
        }
    }
}

/// Camera model parameters, plain fields (the camera module converts them to its own types).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraModelSpec {
    /// pinhole (OpenCV Brown-Conrady), fisheye (Kannala-Brandt) or equirectangular.
    pub model: CameraModelKind,
    /// Focal length x, pixels.
    pub fx: f64,
    /// Focal length y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// OpenCV order: pinhole k1 k2 p1 p2 [k3 [k4 k5 k6]]; fisheye k1..k4; equirectangular none.
    #[serde(default)]
    pub distortion: Vec<f64>,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

/// Camera model families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraModelKind {
    /// OpenCV pinhole with Brown-Conrady distortion.
    Pinhole,
    /// OpenCV fisheye (Kannala-Brandt).
    Fisheye,
    /// Equirectangular panorama.
    Equirectangular,
}
