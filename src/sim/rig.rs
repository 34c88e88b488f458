//! The simulated sensor rigs: cameras and LiDARs with their true mountings, per platform.

use glam::DVec3;

use super::lidar::LidarModel;
use crate::camera::{BrownConrady, Camera, Intrinsics};
use crate::geometry::Mounting;

/// A simulated camera: model, true mounting, frame rate.
#[derive(Debug, Clone)]
pub struct SimCamera {
    pub name: String,
    pub camera: Camera,
    pub mounting: Mounting,
    /// View direction in the body frame (written to the project file as `view_in_body`).
    pub view_in_body: DVec3,
    pub rate_hz: f64,
}

/// A simulated LiDAR: beam model and true mounting.
#[derive(Debug, Clone)]
pub struct SimLidar {
    pub name: String,
    pub model: LidarModel,
    pub mounting: Mounting,
}

fn pinhole(width_px: u32, height_px: u32) -> Camera {
    let f = 0.62 * f64::from(width_px);
    let intrinsics = Intrinsics {
        fx: f,
        fy: f,
        cx: f64::from(width_px) * 0.5 - 0.5 + 1.3,
        cy: f64::from(height_px) * 0.5 - 0.5 - 0.8,
    };
    let distortion = BrownConrady { k1: -0.12, k2: 0.03, p1: 0.0004, p2: -0.0003, k3: 0.0, k4: 0.0, k5: 0.0, k6: 0.0 };
    let mut c = Camera::pinhole(width_px, height_px, intrinsics, distortion);
    c.max_range_m = 300.0;
    c
}

fn camera(name: &str, lever_arm_m: DVec3, view_in_body: DVec3, width_px: u32, height_px: u32) -> SimCamera {
    SimCamera {
        name: name.into(),
        camera: pinhole(width_px, height_px),
        mounting: Mounting {
            lever_arm_m,
            base_rotation: Mounting::camera_base_rotation(view_in_body),
            boresight_rad: DVec3::ZERO,
        },
        view_in_body,
        rate_hz: 1.0,
    }
}

/// Wheel-based MMS: two forward cameras, one rear, a VLP-16 on the roof (and an HDL-32E when
/// `two_lidars`). Body origin = IMU, 1.9 m above the road; body z is down, so "up" is negative z.
pub fn mms_rig(width_px: u32, height_px: u32, two_lidars: bool) -> (Vec<SimCamera>, Vec<SimLidar>) {
    let cameras = vec![
        camera("front_left", DVec3::new(0.9, -0.35, -0.45), DVec3::new(1.0, -0.12, 0.08), width_px, height_px),
        camera("front_right", DVec3::new(0.9, 0.35, -0.45), DVec3::new(1.0, 0.12, 0.08), width_px, height_px),
        camera("rear", DVec3::new(-0.8, 0.0, -0.4), DVec3::new(-1.0, 0.0, 0.1), width_px, height_px),
    ];
    let mut lidars = vec![SimLidar {
        name: "vlp16".into(),
        model: LidarModel::vlp16(),
        mounting: Mounting {
            lever_arm_m: DVec3::new(0.2, 0.0, -0.6),
            base_rotation: LidarModel::base_rotation(),
            boresight_rad: DVec3::ZERO,
        },
    }];
    if two_lidars {
        lidars.push(SimLidar {
            name: "hdl32e".into(),
            model: LidarModel::hdl32e(),
            mounting: Mounting {
                lever_arm_m: DVec3::new(-0.3, 0.0, -0.7),
                base_rotation: LidarModel::base_rotation(),
                boresight_rad: DVec3::ZERO,
            },
        });
    }
    (cameras, lidars)
}

/// UAV or tractor over plots: one nadir camera, one LiDAR looking down-forward.
pub fn nadir_rig(width_px: u32, height_px: u32) -> (Vec<SimCamera>, Vec<SimLidar>) {
    let mut cam = camera("nadir", DVec3::new(0.1, 0.0, 0.2), DVec3::new(0.0, 0.0, 1.0), width_px, height_px);
    cam.rate_hz = 2.0;
    // Spinning axis along body x so beams sweep the ground across track.
    let tilt = glam::DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2) * LidarModel::base_rotation();
    let lidar = SimLidar {
        name: "vlp16".into(),
        model: LidarModel::vlp16(),
        mounting: Mounting { lever_arm_m: DVec3::new(0.0, 0.0, 0.25), base_rotation: tilt, boresight_rad: DVec3::ZERO },
    };
    (vec![cam], vec![lidar])
}
