//! Simulated KITTI-style sequences carry exact truth: every point, placed with the true pose at
//! its own .time, lies on a scene surface; the IMU integrated with the true biases follows the true
//! trajectory; the KITTI 00 excerpt is the ground truth it came from; poses.txt and times.txt are
//! the path's; a tunnel scan sees only tunnel and road; a seed fixes every byte.

use std::path::Path;

use georay::io::read_kitti_bin;
use georay::sim::imu::{imu_csv, simulate_imu_with_biases, ImuBias, ImuNoise, ImuSample, GRAVITY_MPS2};
use georay::sim::interfaces::BodyMotion;
use georay::sim::lidar::{simulate_revolution, LidarNoise};
use georay::sim::path_layout::DegradeKind;
use georay::sim::path_source::kitti_ground_xy;
use georay::sim::scene::ObjectKind;
use georay::sim::sequence::{imu_biases_csv, write_sequence};
use georay::sim::sequence_world::{build_sequence_world, SequenceConfig, SequenceLidar, SequencePath};
use georay::trajectory::kitti::{read_kitti, read_times};
use glam::{DQuat, DVec3};

use super::common::shared_data;

/// .bin coordinates are f32 (ulp 7.6e-6 m at 100 m) and .time f32 (ulp 7e-9 s at 0.1 s).
const ON_SURFACE_M: f64 = 1e-4;
/// Poses.txt is printed with ~17 significant digits.
const POSE_M: f64 = 1e-9;

fn corridor_cfg(length_m: f64) -> SequenceConfig {
    SequenceConfig { path: SequencePath::Corridor, length_m, ..SequenceConfig::kitti00(Path::new("unused")) }
}

fn read_times_f32(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

#[test]
fn points_at_their_times_lie_on_the_scene_and_poses_match_the_path() {
    for lidar in [SequenceLidar::Vlp16, SequenceLidar::Hdl64] {
        let dir = tempfile::tempdir().unwrap();
        let cfg = SequenceConfig { lidar, max_scans: Some(3), ..corridor_cfg(60.0) };
        let summary = write_sequence(&cfg, dir.path(), &mut |_, _| {}).unwrap();
        assert_eq!(summary.scans, 3);
        let world = build_sequence_world(&cfg).unwrap();
        let body_from_lidar = world.lidar.mounting.body_from_sensor();
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("sequence.json")).unwrap()).unwrap();
        let t0 = meta["time_origin_s"].as_f64().unwrap();
        assert_eq!(t0, world.start_s);
        assert_eq!(meta["lidar"]["beams"].as_u64().unwrap(), if lidar == SequenceLidar::Hdl64 { 64 } else { 16 });
        let stamps = read_times(&dir.path().join("times.txt"), 3).unwrap();
        let poses = read_kitti(&dir.path().join("poses.txt"), None).unwrap();
        let world_from_lidar0 = world.motion.world_from_body(t0) * body_from_lidar;
        for (scan, stamp) in stamps.iter().enumerate() {
            assert!((stamp - 0.1 * scan as f64).abs() < 1e-9);
            let sweep_s = t0 + stamp;
            let truth = world_from_lidar0.inverse() * world.motion.world_from_body(sweep_s) * body_from_lidar;
            let got = poses.poses()[scan];
            assert!((got.translation - truth.translation).length() < POSE_M, "scan {scan}");
            assert!(got.rotation.angle_between(truth.rotation) < 1e-9, "scan {scan}");
            let stem = dir.path().join("velodyne").join(format!("{scan:06}"));
            let (chunk, _) = read_kitti_bin(&stem.with_extension("bin")).unwrap();
            let times = read_times_f32(&stem.with_extension("time"));
            assert_eq!(times.len(), chunk.positions_m.len());
            assert!(chunk.positions_m.len() > 10_000, "{} points", chunk.positions_m.len());
            let (mut worst_m, mut distorted) = (0.0f64, 0usize);
            for (p, &dt) in chunk.positions_m.iter().zip(&times).step_by(5) {
                assert!((0.0..0.1).contains(&dt), "time {dt} outside the sweep");
                let at = |t: f64| (world.motion.world_from_body(t) * body_from_lidar).transform_point(*p);
                worst_m = worst_m.max(world.scene.surface_distance_m(at(sweep_s + f64::from(dt))));
                // Placed with the sweep-start pose instead, late points miss their surface.
                distorted += usize::from(dt > 0.05 && world.scene.surface_distance_m(at(sweep_s)) > 0.05);
            }
            assert!(worst_m < ON_SURFACE_M, "{lidar:?} scan {scan}: a point is {worst_m} m off the scene");
            assert!(distorted > 100, "{lidar:?}: motion distortion is recorded ({distorted} points)");
        }
    }
}

/// Integrate bias-corrected IMU samples (trapezoidal) from the true state at the first sample;
/// the largest position error against the true motion, metres.
fn dead_reckoning_error_m(motion: &dyn BodyMotion, imu: &[ImuSample], biases: &[ImuBias], subtract: bool) -> f64 {
    let corrected = |k: usize| {
        let (bw, ba) = if subtract { (biases[k].gyro_radps, biases[k].accel_mps2) } else { (DVec3::ZERO, DVec3::ZERO) };
        (imu[k].gyro_radps - bw, imu[k].accel_mps2 - ba)
    };
    let g = DVec3::new(0.0, 0.0, -GRAVITY_MPS2);
    let start = motion.world_from_body(imu[0].time_s);
    let (mut q, mut p, mut v) = (start.rotation, start.translation, motion.velocity_mps(imu[0].time_s));
    let mut worst = 0.0f64;
    for k in 0..imu.len() - 1 {
        let dt = imu[k + 1].time_s - imu[k].time_s;
        let ((w0, a0), (w1, a1)) = (corrected(k), corrected(k + 1));
        let q1 = (q * DQuat::from_scaled_axis(0.5 * (w0 + w1) * dt)).normalize();
        let (f0, f1) = (q * a0 + g, q1 * a1 + g);
        p += v * dt + (2.0 * f0 + f1) / 6.0 * dt * dt;
        v += 0.5 * (f0 + f1) * dt;
        q = q1;
        worst = worst.max((p - motion.world_from_body(imu[k + 1].time_s).translation).length());
    }
    worst
}

#[test]
fn imu_with_true_biases_follows_the_true_trajectory() {
    let mut cases = vec![corridor_cfg(60.0)];
    if let Some(data) = shared_data("evo_test_trajectories") {
        // KITTI 00 from 250 m: the first right turn, with braking and acceleration.
        cases.push(SequenceConfig {
            path_offset_m: 250.0,
            length_m: 80.0,
            ..SequenceConfig::kitti00(data.parent().unwrap())
        });
    }
    for cfg in cases {
        let dir = tempfile::tempdir().unwrap();
        let cfg = SequenceConfig { max_scans: Some(2), ..cfg };
        write_sequence(&cfg, dir.path(), &mut |_, _| {}).unwrap();
        let world = build_sequence_world(&cfg).unwrap();
        let noise = ImuNoise { seed: cfg.seed, ..ImuNoise::mems() };
        // The files hold exactly these samples (over the written sweeps).
        let (imu, biases) = simulate_imu_with_biases(&world.motion, world.start_s, world.start_s + 0.2, 200.0, &noise);
        assert_eq!(std::fs::read_to_string(dir.path().join("imu.csv")).unwrap(), imu_csv(&imu));
        assert_eq!(std::fs::read_to_string(dir.path().join("truth/imu_biases.csv")).unwrap(), imu_biases_csv(&biases));
        let end_s = world.start_s + 4.0;
        let (exact, _) = simulate_imu_with_biases(&world.motion, world.start_s, end_s, 200.0, &ImuNoise::off());
        let (noisy, biases) = simulate_imu_with_biases(&world.motion, world.start_s, end_s, 200.0, &noise);
        let big_bias =
            ImuNoise { gyro_bias_walk_radps_per_sqrt_s: 2e-3, accel_bias_walk_mps2_per_sqrt_s: 3e-2, ..noise };
        let (biased, big) = simulate_imu_with_biases(&world.motion, world.start_s, end_s, 200.0, &big_bias);
        let e_exact = dead_reckoning_error_m(&world.motion, &exact, &biases, false);
        let e_noisy = dead_reckoning_error_m(&world.motion, &noisy, &biases, true);
        let e_corrected = dead_reckoning_error_m(&world.motion, &biased, &big, true);
        let e_uncorrected = dead_reckoning_error_m(&world.motion, &biased, &big, false);
        eprintln!(
            "{:?}: 4 s dead reckoning {e_exact:.4} / {e_noisy:.4} / {e_corrected:.4} / {e_uncorrected:.4} m",
            cfg.path
        );
        // Trapezoidal integration of the exact IMU: millimetres over 4 s; white noise adds about
        // sigma_a * T^1.5 / sqrt(3) = 1 cm; the true biases remove the bias walk's drift.
        assert!(e_exact < 5e-3, "{:?}: exact IMU drifts {e_exact} m in 4 s", cfg.path);
        assert!(e_noisy < 0.05, "{:?}: noisy IMU minus true biases drifts {e_noisy} m", cfg.path);
        assert!(
            e_corrected < 0.05 && e_uncorrected > 4.0 * e_corrected.max(0.01),
            "{:?}: {e_corrected} vs {e_uncorrected}",
            cfg.path
        );
    }
}

#[test]
fn kitti_excerpt_follows_the_kitti_00_ground_truth() {
    let Some(data) = shared_data("evo_test_trajectories") else { return };
    let gt = read_kitti(&data.join("KITTI_00_gt.txt"), Some(&data.join("KITTI_00_gt_times.txt"))).unwrap();
    let cfg =
        SequenceConfig { path_offset_m: 300.0, length_m: 400.0, ..SequenceConfig::kitti00(data.parent().unwrap()) };
    let world = build_sequence_world(&cfg).unwrap();
    let first = world.samples.first_source_index;
    // Ground-truth arc length, to find the excerpt's poses independently of the simulator.
    let xy: Vec<glam::DVec2> = gt.poses().iter().map(|p| kitti_ground_xy(p.translation)).collect();
    let mut s = vec![0.0];
    for w in xy.windows(2) {
        s.push(s.last().unwrap() + (w[1] - w[0]).length());
    }
    let i_start = s.iter().position(|&v| v >= 300.0).unwrap();
    let i_end = s.iter().position(|&v| v >= 700.0).unwrap();
    assert!(first < i_start);
    let t_origin = gt.times_s()[i_start];
    let (mut sq, mut worst, mut yaw_sq) = (0.0, 0.0f64, 0.0);
    for (i, xy_i) in xy.iter().enumerate().take(i_end + 1).skip(i_start) {
        let t = world.start_s + gt.times_s()[i] - t_origin;
        let pose = world.motion.world_from_body(t);
        let e = (pose.translation.truncate() - *xy_i).length();
        sq += e * e;
        worst = worst.max(e);
        let fwd = gt.poses()[i].rotation * DVec3::Z;
        let body_x = pose.transform_vector(DVec3::X);
        let d_yaw = (body_x.y.atan2(body_x.x) - (-fwd.x).atan2(fwd.z) + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        yaw_sq += d_yaw * d_yaw;
    }
    let n = (i_end - i_start + 1) as f64;
    let (rms, yaw_rms_deg) = ((sq / n).sqrt(), (yaw_sq / n).sqrt().to_degrees());
    eprintln!("KITTI 00 excerpt: position rms {rms:.4} m, worst {worst:.3} m, heading rms {yaw_rms_deg:.3} deg");
    // Smoothing (sigma 2 poses) cuts corners by centimetres and flattens the ground truth's jumps.
    assert!(rms < 0.1 && worst < 1.0, "excerpt vs KITTI 00: rms {rms} m, worst {worst} m");
    assert!(yaw_rms_deg < 0.5, "heading rms {yaw_rms_deg} deg");
    let drive_m = *world.drive_stations_m.last().unwrap();
    assert!((drive_m - 400.0).abs() < 2.0, "drive {drive_m} m");
    // Replayed with KITTI's own speeds: same duration.
    let duration = world.end_s - world.start_s;
    assert!((duration - (gt.times_s()[i_end] - t_origin)).abs() < 1e-9);
}

#[test]
fn tunnel_scans_see_only_tunnel_and_road_and_field_scans_only_ground() {
    for kind in [DegradeKind::Tunnel, DegradeKind::Field] {
        let cfg = SequenceConfig { degrade: Some(kind), degrade_length_m: 150.0, ..corridor_cfg(400.0) };
        let world = build_sequence_world(&cfg).unwrap();
        let stretch = world.degraded[0];
        assert!((stretch.station_m[1] - stretch.station_m[0] - 150.0).abs() < 1e-9);
        let mid_s = world.time_at_station(0.5 * (stretch.station_m[0] + stretch.station_m[1]));
        let scan = ((mid_s - world.start_s) * 10.0).floor() as u64;
        let noise = LidarNoise { range_sigma_m: 0.0, seed: 1, intensity: Default::default() };
        let returns = simulate_revolution(
            &world.scene,
            &world.motion,
            &world.lidar.mounting,
            &world.lidar.model,
            world.start_s,
            scan,
            &noise,
        );
        let sensor = world.motion.world_from_body(mid_s).translation;
        let near: Vec<_> =
            returns.iter().filter(|r| (r.true_point_in_world_m - sensor).truncate().length() < 50.0).collect();
        assert!(near.len() > 10_000, "{kind:?}: {} near returns", near.len());
        let mut tunnel_hits = 0;
        for r in &near {
            match world.scene.object(r.object_id) {
                None => assert_eq!(r.object_id, 0),
                Some(o) => {
                    assert!(
                        kind == DegradeKind::Tunnel && o.kind == ObjectKind::Tunnel,
                        "{kind:?}: hit a {:?}",
                        o.kind
                    );
                    tunnel_hits += 1;
                }
            }
            if r.object_id == 0 {
                // Unpainted: the ground has one reflectivity along the whole stretch.
                let m = world.scene.ground_material(r.true_point_in_world_m.x, r.true_point_in_world_m.y);
                assert!(m == georay::sim::materials::ASPHALT || m == georay::sim::materials::GRASS);
            }
        }
        if kind == DegradeKind::Tunnel {
            assert!(tunnel_hits > near.len() / 3, "{tunnel_hits} of {} on walls and ceiling", near.len());
        }
    }
}

#[test]
fn a_seed_fixes_every_byte_whatever_the_thread_count() {
    let cfg = SequenceConfig { max_scans: Some(2), ..corridor_cfg(40.0) };
    let (a, b, c) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_sequence(&cfg, a.path(), &mut |_, _| {}).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    one.install(|| write_sequence(&cfg, b.path(), &mut |_, _| {})).unwrap();
    write_sequence(&SequenceConfig { seed: 2, ..cfg.clone() }, c.path(), &mut |_, _| {}).unwrap();
    for f in [
        "velodyne/000001.bin",
        "velodyne/000001.time",
        "poses.txt",
        "times.txt",
        "imu.csv",
        "truth/imu_biases.csv",
        "truth/objects.json",
        "sequence.json",
        "project.toml",
    ] {
        assert_eq!(std::fs::read(a.path().join(f)).unwrap(), std::fs::read(b.path().join(f)).unwrap(), "{f}");
    }
    assert_ne!(
        std::fs::read(a.path().join("truth/objects.json")).unwrap(),
        std::fs::read(c.path().join("truth/objects.json")).unwrap()
    );
}

#[test]
fn georay_sim_sequence_writes_a_project_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seq");
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().unwrap();
    let o = run(&[
        "sim",
        "--scene",
        "sequence",
        "--path",
        "corridor",
        "--lidar",
        "hdl64",
        "--length-m",
        "40",
        "--max-scans",
        "1",
        "--degrade",
        "tunnel",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["scans"], 1);
    let project = georay::project::Project::load(&out.join("project.toml")).unwrap();
    assert_eq!(project.lidars[0].paths.len(), 1);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sequence.json")).unwrap()).unwrap();
    assert_eq!(meta["degraded"][0]["kind"], "tunnel");
    let bad = run(&["sim", "--scene", "sequence", "--imu-hz", "0", "--out", out.to_str().unwrap()]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("--imu-hz"));
    let missing = dir.path().join("none_gt.txt");
    let bad =
        run(&["sim", "--scene", "sequence", "--path-poses", missing.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("none_gt.txt"));
    if let Some(data) = shared_data("evo_test_trajectories") {
        let poses = data.join("KITTI_00_gt.txt");
        let bad = run(&[
            "sim",
            "--scene",
            "sequence",
            "--path-poses",
            poses.to_str().unwrap(),
            "--path-offset-m",
            "5000",
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(!bad.status.success() && err.contains("does not fit"), "{err}");
    }
}
