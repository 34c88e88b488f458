//! `georay sim`: build a world, drive or fly a platform through it, write every product in real
//! formats plus a ground-truth folder. Memory is bounded by one LiDAR revolution and one image.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use super::camera_render::{render_image, PixelRays};
use super::config::SimConfig;
use super::imu::{imu_csv, simulate_imu, ImuNoise};
use super::lidar::{simulate_revolution, LidarNoise};
use super::noise::{gaussian, random_walk};
use super::outputs::{
    kitti_chunk, local_enu, revolution_chunks, sbet_records, small_rotation, write_json, write_kitti_odometry_calib,
};
use super::rig::SimCamera;
use super::surface_ids::{render_surface_ids, write_surface_ids};
use super::world::{build_world, World};
use crate::geometry::Pose;
use crate::io::{write_atomically, write_kitti_bin, ExtraFieldSpec, ExtraType, LasWriteOptions, LasWriter};
use crate::project::{write_image_times, ImageTime};
use crate::trajectory::{kitti::write_kitti, kitti::write_times, sbet::write_sbet, tum::write_tum, Trajectory};
use crate::{Error, Result};

/// What a simulation wrote (also written as `index.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SimSummary {
    pub out_dir: PathBuf,
    pub project: PathBuf,
    pub duration_s: f64,
    pub lidar_points: u64,
    pub lidar_files: Vec<PathBuf>,
    pub images: u64,
    pub image_pixels: u64,
    pub kitti_scans: u64,
    pub files: Vec<PathBuf>,
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Delivered (measured) trajectory: the truth plus GNSS/INS error random walks sampled at 1 Hz and
/// interpolated, at the IMU rate.
fn trajectories(world: &World, cfg: &SimConfig) -> Result<(Trajectory, Trajectory)> {
    let n = ((world.end_s - world.start_s) * cfg.imu_rate_hz).ceil() as usize + 1;
    let times: Vec<f64> = (0..n).map(|k| world.start_s + k as f64 / cfg.imu_rate_hz).collect();
    let truth: Vec<Pose> = times.iter().map(|&t| world.motion.world_from_body(t)).collect();
    let seconds = (world.end_s - world.start_s).ceil() as usize + 2;
    let walk = |stream: u64, sigma: f64| random_walk(cfg.seed, stream, seconds, sigma);
    let pos: Vec<Vec<f64>> = (0..3).map(|a| walk(100 + a, cfg.gnss_position_walk_m_per_sqrt_s)).collect();
    let att: Vec<Vec<f64>> = (0..3).map(|a| walk(200 + a, cfg.ins_attitude_walk_rad_per_sqrt_s)).collect();
    let at = |series: &Vec<Vec<f64>>, t: f64| {
        let s = (t - world.start_s).max(0.0);
        let (k, f) = (s.floor() as usize, s.fract());
        DVec3::from_array([0, 1, 2].map(|a| series[a][k] * (1.0 - f) + series[a][(k + 1).min(seconds - 1)] * f))
    };
    let measured: Vec<Pose> = times
        .iter()
        .zip(&truth)
        .map(|(&t, p)| Pose::new(small_rotation(at(&att, t)) * p.rotation, p.translation + at(&pos, t)))
        .collect();
    Ok((Trajectory::new(times.clone(), truth)?, Trajectory::new(times, measured)?))
}

/// Run the simulation and write everything under `out_dir`. `progress` receives stage messages.
pub fn generate(cfg: &SimConfig, out_dir: &Path, progress: &mut dyn FnMut(&str)) -> Result<SimSummary> {
    let world = build_world(cfg);
    for sub in ["trajectory", "imu", "lidar", "cameras", "ground_truth"] {
        create_dir(&out_dir.join(sub))?;
    }
    let mut files = Vec::new();
    let (truth, measured) = trajectories(&world, cfg)?;
    progress("trajectories");
    let enu = local_enu(cfg.origin_lat_lon_h);
    let p = out_dir.join("trajectory/trajectory.tum");
    write_tum(&p, &measured)?;
    files.push(p);
    let p = out_dir.join("trajectory/sbet.out");
    write_sbet(&p, &sbet_records(&measured, &enu))?;
    files.push(p);
    let p = out_dir.join("ground_truth/trajectory_true.tum");
    write_tum(&p, &truth)?;
    files.push(p);
    let imu_noise = if cfg.imu_noise { ImuNoise { seed: cfg.seed, ..ImuNoise::mems() } } else { ImuNoise::off() };
    let imu = simulate_imu(&world.motion, world.start_s, world.end_s, cfg.imu_rate_hz, &imu_noise);
    let p = out_dir.join("imu/imu.csv");
    let text = imu_csv(&imu);
    write_atomically(&p, |f| std::io::Write::write_all(f, text.as_bytes()).map_err(|e| Error::io(&p, e)))?;
    files.push(p);

    let keep = match cfg.stretch_m {
        Some([from_m, to_m]) => super::stretch::stretch_window(&world, from_m, to_m),
        None => super::stretch::TimeWindow::ALL,
    };
    let (images, image_pixels) = write_cameras(&world, cfg, keep, out_dir, &mut files, progress)?;
    let (lidar_points, lidar_files, kitti_scans) =
        write_lidars(&world, cfg, keep, &measured, out_dir, &mut files, progress)?;
    super::truth::write_ground_truth(&world, cfg, out_dir, &mut files)?;
    if cfg.scene == super::config::SceneKind::Corridor {
        // A file beside the others, left out of index.json's list so every earlier output stays
        // byte for byte what it was. A stretch measures and detects in its own images only.
        let times: Vec<Vec<f64>> = world.cameras.iter().map(|c| image_times(&world, c)).collect();
        let check_points = super::check_points::simulate_check_points(&world, cfg.seed, out_dir, &times, keep)?;
        check_points.write_json(&out_dir.join("check_points.json"))?;
        // detections/ and ground_truth/object_map_truth.json: also left out of index.json.
        super::object_detections::write_simulated_detections(&world, cfg.seed, out_dir, &times, keep)?;
    }
    let project = super::truth::write_project(&world, cfg, out_dir, &lidar_files)?;
    files.push(project.clone());
    let summary = SimSummary {
        out_dir: out_dir.to_path_buf(),
        project,
        duration_s: world.end_s - world.start_s,
        lidar_points,
        lidar_files,
        images,
        image_pixels,
        kitti_scans,
        files,
    };
    write_json(&out_dir.join("index.json"), &summary)?;
    Ok(summary)
}

/// Image capture times of a camera over the drive.
pub fn image_times(world: &World, cam: &SimCamera) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = world.start_s + 0.25;
    while t <= world.end_s - 0.05 {
        out.push(t);
        t += 1.0 / cam.rate_hz;
    }
    out
}

/// Noise seed offset of the per-image exposure gains (kept apart from the LiDAR and IMU streams).
const EXPOSURE_SEED_XOR: u64 = 0x0E7F_05E5_0000_0001;

/// The exposure gain of image `k` of camera `camera_index`: `exp(sigma * n)`, n ~ N(0, 1).
pub fn image_exposure_gain(cfg: &SimConfig, camera_index: usize, k: usize) -> f64 {
    if cfg.image_exposure_sigma == 0.0 {
        return 1.0;
    }
    (cfg.image_exposure_sigma * gaussian(cfg.seed ^ EXPOSURE_SEED_XOR, camera_index as u64, k as u64)).exp()
}

fn write_cameras(
    world: &World,
    cfg: &SimConfig,
    keep: super::stretch::TimeWindow,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
    progress: &mut dyn FnMut(&str),
) -> Result<(u64, u64)> {
    let (mut images, mut pixels) = (0u64, 0u64);
    let mut gains_csv = String::from("camera,image,gain\n");
    for (camera_index, cam) in world.cameras.iter().enumerate() {
        let dir = out_dir.join("cameras").join(&cam.name);
        create_dir(&dir)?;
        let ids_dir = out_dir.join("ground_truth/surface_ids").join(&cam.name);
        if cfg.surface_ids {
            create_dir(&ids_dir)?;
        }
        let mut times = Vec::new();
        let rays = PixelRays::new(&cam.camera);
        for (k, t) in image_times(world, cam).into_iter().enumerate() {
            if !keep.contains(t) {
                continue;
            }
            let name = format!("{k:06}.png");
            if cfg.trajectory_only {
                times.push(ImageTime { image: name, time_s: t });
                images += 1;
                continue;
            }
            let world_from_camera = world.motion.world_from_body(t) * cam.mounting.body_from_sensor();
            let mut img = render_image(&world.scene, &rays, &world_from_camera, cam.camera.max_range_m);
            if cfg.surface_ids {
                let ids = render_surface_ids(&world.scene, &rays, &world_from_camera, cam.camera.max_range_m)?;
                write_surface_ids(&ids_dir.join(&name), &ids)?;
            }
            let gain = image_exposure_gain(cfg, camera_index, k);
            if gain != 1.0 {
                for v in img.iter_mut() {
                    *v = (f64::from(*v) * gain).round().clamp(0.0, 255.0) as u8;
                }
            }
            gains_csv.push_str(&format!("{},{name},{gain:.9}\n", cam.name));
            let path = dir.join(&name);
            write_atomically(&path, |f| {
                img.write_to(f, image::ImageFormat::Png).map_err(|e| Error::io(&path, std::io::Error::other(e)))
            })?;
            times.push(ImageTime { image: name, time_s: t });
            images += 1;
            pixels += u64::from(img.width()) * u64::from(img.height());
        }
        let p = dir.join("timestamps.txt");
        write_image_times(&p, &times)?;
        files.push(p);
        progress(&format!("camera {}: {} images", cam.name, times.len()));
    }
    if cfg.image_exposure_sigma != 0.0 {
        let p = out_dir.join("ground_truth/image_exposure.csv");
        write_atomically(&p, |f| std::io::Write::write_all(f, gains_csv.as_bytes()).map_err(|e| Error::io(&p, e)))?;
        files.push(p);
    }
    Ok((images, pixels))
}

fn write_lidars(
    world: &World,
    cfg: &SimConfig,
    keep: super::stretch::TimeWindow,
    measured: &Trajectory,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
    progress: &mut dyn FnMut(&str),
) -> Result<(u64, Vec<PathBuf>, u64)> {
    let (mut points, mut lidar_files, mut kitti_scans) = (0u64, Vec::new(), 0u64);
    let noise = LidarNoise { range_sigma_m: cfg.lidar_range_sigma_m, seed: cfg.seed, intensity: world.intensity };
    for (li, lidar) in world.lidars.iter().enumerate() {
        let path = out_dir.join("lidar").join(format!("{}.laz", lidar.name));
        let truth_path = out_dir.join("ground_truth").join(format!("{}_truth.laz", lidar.name));
        let mut writer = LasWriter::create(&path, LasWriteOptions::default())?;
        let truth_options = LasWriteOptions {
            extra_fields: vec![ExtraFieldSpec {
                name: "object_id".into(),
                data_type: ExtraType::U32,
                description: "scene object (0 = ground)".into(),
            }],
            ..LasWriteOptions::default()
        };
        let mut truth_writer = LasWriter::create(&truth_path, truth_options)?;
        let kitti_dir = out_dir.join("kitti").join(&lidar.name);
        let write_kitti_seq = cfg.kitti_sequence && li == 0;
        if write_kitti_seq {
            create_dir(&kitti_dir.join("velodyne"))?;
        }
        let period_s = 1.0 / lidar.model.rotation_hz;
        let revolutions = ((world.end_s - world.start_s) / period_s).floor() as u64;
        let body_from_lidar = lidar.mounting.body_from_sensor();
        let (mut scan_times, mut scan_poses) = (Vec::new(), Vec::new());
        for rev in 0..revolutions {
            if cfg.trajectory_only || !keep.contains(world.start_s + rev as f64 * period_s) {
                continue;
            }
            let returns = simulate_revolution(
                &world.scene,
                &world.motion,
                &lidar.mounting,
                &lidar.model,
                world.start_s,
                rev,
                &noise,
            );
            let (delivered, truth) =
                revolution_chunks(&returns, |t| Ok(measured.world_from_body_at(t)? * body_from_lidar))?;
            writer.write_chunk(&delivered)?;
            truth_writer.write_chunk(&truth)?;
            if write_kitti_seq {
                write_kitti_bin(&kitti_dir.join("velodyne").join(format!("{rev:06}.bin")), &kitti_chunk(&returns))?;
                let t = world.start_s + rev as f64 * period_s;
                scan_times.push(t);
                scan_poses.push(world.motion.world_from_body(t) * body_from_lidar);
                kitti_scans += 1;
            }
            points += returns.len() as u64;
        }
        writer.finish()?;
        truth_writer.finish()?;
        if write_kitti_seq && !scan_times.is_empty() {
            // KITTI convention: poses relative to the first scan's frame.
            let first_inv = scan_poses[0].inverse();
            let relative: Vec<Pose> = scan_poses.iter().map(|p| first_inv * *p).collect();
            write_kitti(&kitti_dir.join("poses.txt"), &Trajectory::new(scan_times.clone(), relative)?)?;
            let rel_times: Vec<f64> = scan_times.iter().map(|t| t - scan_times[0]).collect();
            write_times(&kitti_dir.join("times.txt"), &rel_times)?;
            write_kitti_odometry_calib(&kitti_dir.join("calib.txt"))?;
            files.push(kitti_dir.join("poses.txt"));
        }
        progress(&format!("lidar {}: {} revolutions", lidar.name, revolutions));
        files.push(truth_path);
        lidar_files.push(path);
    }
    Ok((points, lidar_files, kitti_scans))
}
