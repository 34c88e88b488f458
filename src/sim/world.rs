//! The simulated world of a configuration: scene, platform motion and sensor rig, and the
//! delivered (deliberately wrong) calibration the project file states.

use super::config::{PlotsPlatform, SceneKind, SimConfig};
use super::corridor::build_corridor;
use super::lanes_layout::{build_lanes_scene, DRIVE_OFFSET_M};
use super::lidar::IntensityModel;
use super::platform::Motion;
use super::plots::build_plots_sampled;
use super::rig::{mms_rig, nadir_rig, SimCamera, SimLidar};
use super::scene::Scene;
use crate::geometry::Mounting;

/// The built world and platform of a configuration.
pub struct World {
    pub scene: Scene,
    pub motion: Motion,
    pub cameras: Vec<SimCamera>,
    pub lidars: Vec<SimLidar>,
    pub start_s: f64,
    pub end_s: f64,
    /// How the LiDARs make intensity.
    pub intensity: IntensityModel,
}

/// Build the scene, motion and rig for `cfg` (no files written).
pub fn build_world(cfg: &SimConfig) -> World {
    let [w, h] = cfg.image_size_px;
    let (scene, motion, (cameras, lidars), duration_s) = match cfg.scene {
        SceneKind::Corridor => {
            let ccfg = cfg.corridor_config();
            let mut motion = Motion::mms_car(cfg.start_time_s, -0.5 * ccfg.lane_width_m);
            motion.start_m.x = 5.0;
            let duration_s = ((cfg.length_m - 15.0) / motion.speed_mps).max(1.0);
            (build_corridor(&ccfg), motion, mms_rig(w, h, cfg.two_lidars), duration_s)
        }
        SceneKind::Lanes => {
            let lcfg = cfg.lanes_config();
            let mut motion = Motion::mms_car(cfg.start_time_s, DRIVE_OFFSET_M);
            motion.start_m.x = 5.0;
            motion.road = Some(lcfg.alignment());
            let duration_s = ((cfg.length_m - 15.0) / motion.speed_mps).max(1.0);
            (build_lanes_scene(&lcfg), motion, mms_rig(w, h, cfg.two_lidars), duration_s)
        }
        SceneKind::Plots => {
            let pcfg = cfg.plots_config();
            let y_mid = 0.5 * (f64::from(pcfg.ranges) * (pcfg.plot_size_m[1] + pcfg.alley_m) - pcfg.alley_m);
            let motion = match cfg.plots_platform {
                PlotsPlatform::Uav => Motion::uav(cfg.start_time_s, y_mid, 20.0),
                // Along the first alley between plot ranges.
                PlotsPlatform::Tractor => Motion::tractor(cfg.start_time_s, pcfg.plot_size_m[1] + 0.5 * pcfg.alley_m),
            };
            let duration_s = ((cfg.length_m + 5.0) / motion.speed_mps).max(1.0);
            (build_plots_sampled(&pcfg, &cfg.plots_removed_plot_ids), motion, nadir_rig(w, h), duration_s)
        }
    };
    let intensity = match cfg.scene {
        SceneKind::Lanes => IntensityModel::RangeFalloff(Default::default()),
        SceneKind::Corridor | SceneKind::Plots => IntensityModel::Lambertian,
    };
    World { scene, motion, cameras, lidars, start_s: cfg.start_time_s, end_s: cfg.start_time_s + duration_s, intensity }
}

/// The delivered calibration of camera `index`: the true mounting plus the configured boresight error
/// (on the first camera only).
pub fn delivered_camera_mounting(cfg: &SimConfig, index: usize, truth: &Mounting) -> Mounting {
    let mut m = *truth;
    if index == 0 {
        m.boresight_rad.z += cfg.camera_boresight_error_deg.to_radians();
    }
    m
}
