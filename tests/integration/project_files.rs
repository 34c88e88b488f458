//! Project TOML (round trip, missing files, bad keys and values) and KITTI calibration files.

use std::path::{Path, PathBuf};

use georay::project::{
    read_image_times, write_image_times, CameraModelKind, CameraModelSpec, CameraSpec, Dataset, FrameSpec, ImageTime,
    KittiCalib, KittiCalibKind, LidarSpec, MountingSpec, Project, SbetHeadingSpec, TrajectorySpec,
};
use georay::trajectory::TrajectoryFormat;
use georay::Error;
use glam::{DAffine3, DMat3, DVec3};

use crate::common::shared_data;

/// A project whose files all exist under `dir`.
fn sample_project(dir: &Path) -> Project {
    std::fs::create_dir_all(dir.join("scans")).unwrap();
    std::fs::create_dir_all(dir.join("images/cam0")).unwrap();
    for f in ["scans/b.laz", "scans/a.laz", "scans/notes.txt", "traj.out", "mask.png"] {
        std::fs::write(dir.join(f), b"").unwrap();
    }
    let times = [ImageTime { image: "000000.jpg".into(), time_s: 151_631.25 }];
    write_image_times(&dir.join("images/cam0_times.csv"), &times).unwrap();
    // The image each stamp names is there (a stamp naming a missing image is an error).
    std::fs::write(dir.join("images/cam0/000000.jpg"), b"").unwrap();
    Project {
        datasets: vec![Dataset { name: "corridor-A".into(), platform: "van-1".into(), date: "2024-05-01".into() }],
        trajectory: TrajectorySpec {
            path: dir.join("traj.out"),
            format: TrajectoryFormat::Sbet,
            frame: FrameSpec::Utm { zone: 10, north: true },
            sbet_heading: Some(SbetHeadingSpec::True),
            gps_week: Some(2300),
            ..Default::default()
        },
        lidars: vec![LidarSpec {
            name: "front".into(),
            paths: vec![dir.join("scans/a.laz"), dir.join("scans/b.laz")],
            format: "laz".into(),
            mounting: MountingSpec {
                lever_arm_m: [1.2, 0.0, -1.8],
                boresight_rad: [0.001, -0.002, 0.0125],
                base_rotation_xyzw: Some([0.0, 0.0, 0.0, 1.0]),
                view_in_body: None,
            },
            clock_offset_s: -0.018,
        }],
        cameras: vec![CameraSpec {
            name: "cam0".into(),
            model: CameraModelSpec {
                model: CameraModelKind::Pinhole,
                fx: 1000.5,
                fy: 999.25,
                cx: 960.0,
                cy: 600.0,
                distortion: vec![-0.1, 0.01, 0.0001, -0.0002, 0.001],
                width: 1920,
                height: 1200,
            },
            images: dir.join("images/cam0"),
            timestamps: dir.join("images/cam0_times.csv"),
            mounting: MountingSpec {
                lever_arm_m: [1.5, 0.0, -1.9],
                view_in_body: Some([1.0, 0.0, 0.0]),
                ..Default::default()
            },
            clock_offset_s: 0.0,
            mask: Some(dir.join("mask.png")),
        }],
    }
}

#[test]
fn project_toml_round_trip_with_relative_paths_and_globs() {
    let dir = tempfile::tempdir().unwrap();
    let project = sample_project(dir.path());
    let toml_path = dir.path().join("project.toml");
    project.save(&toml_path).unwrap();
    let text = std::fs::read_to_string(&toml_path).unwrap();
    assert!(text.contains("path = \"traj.out\""), "paths are written relative to the TOML:\n{text}");
    assert_eq!(Project::load(&toml_path).unwrap(), project);

    // A glob expands to the sorted matching files.
    let globbed = text.replace("paths = [\"scans/a.laz\", \"scans/b.laz\"]", "paths = [\"scans/*.laz\"]");
    assert_ne!(globbed, text, "the sample must contain the literal paths list:\n{text}");
    std::fs::write(&toml_path, globbed).unwrap();
    let loaded = Project::load(&toml_path).unwrap();
    assert_eq!(loaded.lidars[0].paths, vec![dir.path().join("scans/a.laz"), dir.path().join("scans/b.laz")]);

    let camera = &loaded.cameras[0];
    assert_eq!(camera.read_image_times().unwrap(), vec![ImageTime { image: "000000.jpg".into(), time_s: 151_631.25 }]);
    let m = camera.mounting.mounting();
    assert!((m.body_from_sensor().rotation * DVec3::Z - DVec3::X).length() < 1e-12, "optical axis forward");
    let options = loaded.trajectory.read_options();
    assert!(options.sbet.frame.is_some());
}

fn config_error(toml_path: &Path) -> String {
    match Project::load(toml_path).unwrap_err() {
        Error::Config { path, message } => {
            assert_eq!(path, toml_path);
            message
        }
        other => panic!("expected a Config error, got {other}"),
    }
}

#[test]
fn project_load_names_missing_files_and_bad_keys() {
    let dir = tempfile::tempdir().unwrap();
    let toml_path = dir.path().join("p.toml");
    sample_project(dir.path()).save(&toml_path).unwrap();
    let good = std::fs::read_to_string(&toml_path).unwrap();
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "sample lacks '{from}':\n{good}");
        std::fs::write(&toml_path, good.replacen(from, to, 1)).unwrap();
    };

    std::fs::remove_file(dir.path().join("mask.png")).unwrap();
    let message = config_error(&toml_path);
    assert!(message.contains("cameras[0].mask") && message.contains("mask.png"), "{message}");
    std::fs::write(dir.path().join("mask.png"), b"").unwrap();

    edit("path = \"traj.out\"", "path = \"nowhere.out\"");
    let message = config_error(&toml_path);
    assert!(message.contains("trajectory.path") && message.contains("nowhere.out"), "{message}");

    edit("scans/a.laz", "scans/*.ply");
    assert!(config_error(&toml_path).contains("lidars[0].paths[0]: no file matches"));

    edit("fx = 1000.5", "fxx = 1000.5");
    let message = config_error(&toml_path);
    assert!(message.contains("fxx"), "unknown keys are named: {message}");

    edit("fx = 1000.5", "fx = -1.0");
    assert!(config_error(&toml_path).contains("cameras[0].model.fx"));

    edit("model = \"pinhole\"", "model = \"fisheye\"");
    let message = config_error(&toml_path);
    assert!(message.contains("cameras[0].model.distortion") && message.contains("5 coefficients"), "{message}");

    edit("zone = 10", "zone = 61");
    assert!(config_error(&toml_path).contains("trajectory.frame.zone"));

    edit("format = \"laz\"", "format = \"xyz\"");
    assert!(config_error(&toml_path).contains("lidars[0].format"));

    edit("date = \"2024-05-01\"", "date = \"May 1st\"");
    assert!(config_error(&toml_path).contains("datasets[0].date"));

    edit("clock_offset_s = -0.018", "clock_offset_s = nan");
    assert!(config_error(&toml_path).contains("lidars[0].clock_offset_s"));

    std::fs::write(dir.path().join("t.csv"), "000000.jpg,1.0\n000001.jpg,abc\n").unwrap();
    let e = read_image_times(&dir.path().join("t.csv")).unwrap_err();
    assert!(matches!(&e, Error::Format { record: Some(1), message, .. } if message.contains("line 2")), "{e}");
}

fn padded(m: DMat3) -> DAffine3 {
    DAffine3::from_mat3(m)
}

fn project_with(p: &[[f64; 4]; 3], x: DVec3) -> DVec3 {
    let v = [x.x, x.y, x.z, 1.0];
    let r: Vec<f64> = p.iter().map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum()).collect();
    DVec3::new(r[0], r[1], r[2])
}

#[test]
fn kitti_object_calib_matches_the_file() {
    let Some(dir) = shared_data("kitti_object_3frames") else {
        return;
    };
    let calib = KittiCalib::read(&dir.join("calib/000000.txt")).unwrap();
    assert_eq!(calib.kind, KittiCalibKind::Object);
    // Values as printed in calib/000000.txt.
    let p2 = calib.projections[2];
    assert_eq!(p2[0], [7.070493e2, 0.0, 6.040814e2, 4.575831e1]);
    assert_eq!(p2[1], [0.0, 7.070493e2, 1.805066e2, -3.454157e-1]);
    assert_eq!(p2[2], [0.0, 0.0, 1.0, 4.981016e-3]);
    assert_eq!(calib.projections[1][0][3], -3.797842e2);
    assert_eq!(
        calib.rectified_from_camera0.x_axis,
        DVec3::new(9.999128e-1, -1.012729e-2, 8.470675e-3),
        "R0_rect column 0"
    );
    let tr = calib.camera0_from_velodyne;
    assert_eq!(tr.translation, DVec3::new(-2.457729e-2, -6.127237e-2, -3.321029e-1));
    assert_eq!(tr.matrix3.x_axis, DVec3::new(6.927964e-3, -1.162982e-3, 9.999753e-1), "Tr_velo_to_cam column 0");
    assert_eq!(calib.velodyne_from_imu.unwrap().translation, DVec3::new(-8.086759e-1, 3.195559e-1, -7.997231e-1));
    let k = calib.intrinsics(2);
    assert_eq!((k.fx_px, k.fy_px, k.cx_px, k.cy_px), (7.070493e2, 7.070493e2, 6.040814e2, 1.805066e2));
    // t2 = K^-1 P2[:,3]: x = (45.75831 - 604.0814 * 0.004981016) / 707.0493.
    let t2 = calib.camera_offset_m(2);
    assert!((t2.x - 0.060_461).abs() < 1e-6 && (t2.z - 4.981016e-3).abs() < 1e-15, "{t2}");
    // KITTI's projection P2 * R0_rect * Tr * X equals K * (camera_i_from_velodyne * X).
    let cam_from_velo = calib.camera_from_velodyne();
    let expected = padded(calib.rectified_from_camera0) * calib.camera0_from_velodyne;
    assert!(cam_from_velo.abs_diff_eq(expected, 1e-15));
    let k_mat = [[k.fx_px, 0.0, k.cx_px, 0.0], [0.0, k.fy_px, k.cy_px, 0.0], [0.0, 0.0, 1.0, 0.0]];
    for x in [DVec3::new(10.0, 2.0, -1.5), DVec3::new(35.0, -8.0, 0.5)] {
        let kitti = project_with(&p2, cam_from_velo.transform_point3(x));
        let ours = project_with(&k_mat, calib.camera_i_from_velodyne(2).transform_point3(x));
        assert!((kitti - ours).length() < 1e-9, "{kitti} vs {ours}");
    }
    let summary = georay::inspect::summarize_trajectory(&dir.join("calib/000000.txt")).unwrap();
    assert_eq!(summary.format, "KITTI calibration");
}

#[test]
fn kitti_odometry_calib_matches_the_file() {
    let Some(dir) = shared_data("kitti_overlapnet_pair") else {
        return;
    };
    let calib = KittiCalib::read(&dir.join("calib.txt")).unwrap();
    assert_eq!(calib.kind, KittiCalibKind::Odometry);
    assert_eq!(calib.rectified_from_camera0, DMat3::IDENTITY);
    let tr = calib.camera_from_velodyne();
    assert_eq!(tr.translation, DVec3::new(-1.198459927713e-2, -5.403984729748e-2, -2.921968648686e-1));
    assert_eq!(tr.matrix3.y_axis, DVec3::new(-9.999672484946e-1, 8.081198471645e-3, 4.859485810390e-4), "Tr column 1");
    assert_eq!(calib.intrinsics(0).fx_px, 7.188560e2);
    assert_eq!(calib.projections[1][0][3], -3.861448e2);
    // Stereo baseline of the grey pair: -P1[0][3] / fx = 0.537 m (KITTI's 54 cm).
    assert!((calib.camera_offset_m(1).x + 0.537_165).abs() < 1e-6, "{}", calib.camera_offset_m(1));
}

#[test]
fn kitti_calib_errors_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join("calib.txt");
    std::fs::write(&path, "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 2 3\n").unwrap();
    let e = KittiCalib::read(&path).unwrap_err();
    assert!(matches!(&e, Error::Format { record: Some(1), message, .. } if message.contains("P1: expected 12")), "{e}");
    std::fs::write(&path, "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n").unwrap();
    assert!(KittiCalib::read(&path).unwrap_err().to_string().contains("missing key P1"));
}
