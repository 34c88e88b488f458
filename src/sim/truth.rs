//! The ground-truth folder (objects, lanes, plots, true calibration) and the delivered project file.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::config::{SceneKind, SimConfig};
use super::outputs::write_json;
use super::plots::plot_boundaries;
use super::world::{delivered_camera_mounting, World};
use crate::camera::{Camera, CameraModel};
use crate::geometry::Mounting;
use crate::project::{
    CameraModelKind, CameraModelSpec, CameraSpec, Dataset, LidarSpec, MountingSpec, Project, TrajectorySpec,
};
use crate::trajectory::TrajectoryFormat;
use crate::Result;

#[derive(Serialize)]
struct SensorTruth<'a> {
    name: &'a str,
    mounting: MountingSpec,
}

/// Write objects.json, lanes.json (corridor) or plots.json (plots), calibration_true.json, config.json.
pub fn write_ground_truth(world: &World, cfg: &SimConfig, out_dir: &Path, files: &mut Vec<PathBuf>) -> Result<()> {
    let gt = out_dir.join("ground_truth");
    let mut put = |name: &str, value: &dyn erased::Json| -> Result<()> {
        let p = gt.join(name);
        value.write(&p)?;
        files.push(p);
        Ok(())
    };
    put("objects.json", &world.scene.objects)?;
    match cfg.scene {
        SceneKind::Corridor => {
            let ccfg = cfg.corridor_config();
            put("lanes.json", &(ccfg, &world.scene.ground.strips))?;
        }
        SceneKind::Lanes => {
            let lanes = super::lanes_truth::lanes_truth(&cfg.lanes_config());
            put("lanes_truth.json", &lanes)?;
        }
        SceneKind::Plots => {
            let pcfg = cfg.plots_config();
            put("plots.json", &plot_boundaries(&pcfg))?;
        }
    }
    let sensors: Vec<SensorTruth> = world
        .cameras
        .iter()
        .map(|c| SensorTruth { name: &c.name, mounting: MountingSpec::from_mounting(&c.mounting) })
        .chain(
            world
                .lidars
                .iter()
                .map(|l| SensorTruth { name: &l.name, mounting: MountingSpec::from_mounting(&l.mounting) }),
        )
        .collect();
    put("calibration_true.json", &sensors)?;
    put("config.json", cfg)?;
    Ok(())
}

/// Camera model as a project-file spec.
pub fn camera_model_spec(camera: &Camera) -> CameraModelSpec {
    let (model, i, distortion) = match &camera.model {
        CameraModel::Pinhole { intrinsics, distortion: d } => {
            (CameraModelKind::Pinhole, Some(*intrinsics), vec![d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6])
        }
        CameraModel::Fisheye { intrinsics, distortion: d } => {
            (CameraModelKind::Fisheye, Some(*intrinsics), vec![d.k1, d.k2, d.k3, d.k4])
        }
        CameraModel::Equirectangular => (CameraModelKind::Equirectangular, None, Vec::new()),
    };
    let (fx, fy, cx, cy) = i.map_or((0.0, 0.0, 0.0, 0.0), |i| (i.fx, i.fy, i.cx, i.cy));
    CameraModelSpec { model, fx, fy, cx, cy, distortion, width: camera.width_px, height: camera.height_px }
}

fn mounting_spec(m: &Mounting) -> MountingSpec {
    MountingSpec::from_mounting(m)
}

/// Write `project.toml`: the delivered trajectory (TUM, ENU world) and calibration (with the
/// configured boresight error on the first camera).
pub fn write_project(world: &World, cfg: &SimConfig, out_dir: &Path, lidar_files: &[PathBuf]) -> Result<PathBuf> {
    let (name, platform) = match cfg.scene {
        SceneKind::Corridor => ("sim_corridor", "mms_car"),
        SceneKind::Plots => ("sim_plots", cfg.plots_platform.name()),
        SceneKind::Lanes => ("sim_lanes", "mms_car"),
    };
    let project = Project {
        datasets: vec![Dataset { name: name.into(), platform: platform.into(), date: "2026-06-01".into() }],
        trajectory: TrajectorySpec {
            path: out_dir.join("trajectory/trajectory.tum"),
            format: TrajectoryFormat::Tum,
            ..TrajectorySpec::default()
        },
        lidars: world
            .lidars
            .iter()
            .zip(lidar_files)
            .map(|(l, p)| LidarSpec {
                name: l.name.clone(),
                paths: vec![p.clone()],
                format: "laz".into(),
                mounting: mounting_spec(&l.mounting),
                clock_offset_s: 0.0,
            })
            .collect(),
        cameras: world
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| CameraSpec {
                name: c.name.clone(),
                model: camera_model_spec(&c.camera),
                images: out_dir.join("cameras").join(&c.name),
                timestamps: out_dir.join("cameras").join(&c.name).join("timestamps.txt"),
                mounting: mounting_spec(&delivered_camera_mounting(cfg, i, &c.mounting)),
                clock_offset_s: 0.0,
                mask: None,
            })
            .collect(),
    };
    let path = out_dir.join("project.toml");
    project.save(&path)?;
    Ok(path)
}

mod erased {
    //! Object-safe JSON writing for the ground-truth list above.
    use std::path::Path;

    pub trait Json {
        fn write(&self, path: &Path) -> crate::Result<()>;
    }

    impl<T: serde::Serialize> Json for T {
        fn write(&self, path: &Path) -> crate::Result<()> {
            super::write_json(path, self)
        }
    }
}
