//! Text trajectory readers and writers: TUM / KITTI / EuRoC on evo's real files, round trips, bad
//! input and summaries (SBET and GPS time are in trajectory_sbet.rs).

use std::path::Path;

use georay::trajectory::{csv, euroc, kitti, tum, Trajectory};
use georay::Error;
use glam::{DQuat, DVec3};

use crate::common::shared_data;
use crate::trajectory_sbet::is_format_error_at;

fn assert_unit_quats(traj: &Trajectory) {
    for p in traj.poses() {
        assert!((p.rotation.length() - 1.0).abs() < 1e-12);
    }
}

fn assert_pose(traj: &Trajectory, i: usize, t: f64, xyz: [f64; 3], q_xyzw: [f64; 4], tol: f64) {
    let p = traj.poses()[i];
    assert!((traj.times_s()[i] - t).abs() < 1e-6, "pose {i} time {} vs {t}", traj.times_s()[i]);
    assert!((p.translation - DVec3::from_array(xyz)).length() < tol, "pose {i}: {}", p.translation);
    let q = DQuat::from_array(q_xyzw).normalize();
    assert!(p.rotation.angle_between(q) < 10.0 * tol, "pose {i}: {:?} vs {q:?}", p.rotation);
}

#[test]
#[expect(clippy::excessive_precision, reason = "times copied verbatim from the file")]
fn tum_reads_evo_files() {
    let Some(dir) = shared_data("evo_test_trajectories") else {
        return;
    };
    let v102 = tum::read_tum(&dir.join("V102.txt")).unwrap();
    assert_eq!(v102.len(), 803, "807 lines; lines 433, 684, 736, 788 repeat the previous timestamp (later pose kept)");
    // Line 1 and line 807 of V102.txt.
    assert_pose(
        &v102,
        0,
        1.403715529112143517e9,
        [-0.06151, 0.04838, 0.17712],
        [0.81321, -0.0273, 0.58066, 0.02779],
        1e-12,
    );
    assert_pose(
        &v102,
        v102.len() - 1,
        1.403715609312143564e9,
        [0.09674, -0.07041, 0.07675],
        [0.81662, -0.02655, 0.57586, 0.02846],
        1e-12,
    );
    // The repeated time keeps line 433's pose.
    assert_pose(
        &v102,
        431,
        1.403715572212143183e9,
        [1.17006, -1.18651, 0.249],
        [0.78121, 0.40771, 0.38458, -0.27492],
        1e-12,
    );
    assert_unit_quats(&v102);
    let fr2 = tum::read_tum(&dir.join("fr2_desk_groundtruth.txt")).unwrap();
    assert_eq!(fr2.len(), 20960 - 3 - 1, "20960 lines minus 3 comment lines, minus 1 repeated timestamp");
    // Line 4 (first data line) and line 20960.
    assert_pose(&fr2, 0, 1311868163.8697, [-0.1357, -1.4217, 1.4764], [0.6453, -0.5498, 0.3363, -0.4101], 1e-9);
    assert_pose(
        &fr2,
        fr2.len() - 1,
        1311868263.2342,
        [0.6311, -2.2596, 1.6017],
        [0.8692, -0.2597, 0.1119, -0.4056],
        1e-9,
    );
    let rgbd = tum::read_tum(&dir.join("freiburg1_xyz-rgbdslam.txt")).unwrap();
    assert_eq!(rgbd.len(), 789 - 1, "789 lines minus one comment");
    assert_pose(
        &rgbd,
        0,
        1305031102.160407,
        [1.344379, 0.627206, 1.661754],
        [0.658249, 0.611043, -0.294444, -0.326553],
        1e-9,
    );
}

#[test]
fn kitti_reads_gt_with_times() {
    let Some(dir) = shared_data("evo_test_trajectories") else {
        return;
    };
    let traj = kitti::read_kitti(&dir.join("KITTI_00_gt.txt"), Some(&dir.join("KITTI_00_gt_times.txt"))).unwrap();
    assert_eq!(traj.len(), 4541);
    assert_unit_quats(&traj);
    // Line 2: translation column and time 1.037359e-01 (times file line 2).
    let p1 = traj.poses()[1];
    assert!((p1.translation - DVec3::new(-4.690294e-02, -2.839928e-02, 8.586941e-01)).length() < 1e-12);
    assert!((traj.times_s()[1] - 0.1037359).abs() < 1e-12);
    // Line 4541: t = (-5.583931, -3.562758, 96.96153), R[0][0] = 0.9989093, time 470.5816.
    let last = traj.poses()[4540];
    assert!((last.translation - DVec3::new(-5.583931, -3.562758, 96.96153)).length() < 1e-9);
    let m = glam::DMat3::from_quat(last.rotation);
    assert!((m.x_axis.x - 0.9989093).abs() < 1e-6 && (m.z_axis.x - (-4.575093e-02)).abs() < 1e-6);
    assert!((traj.times_s()[4540] - 470.5816).abs() < 1e-9);
    // Without a times file the frame index is the time.
    let by_index = kitti::read_kitti(&dir.join("KITTI_00_ORB.txt"), None).unwrap();
    assert_eq!((by_index.len(), by_index.times_s()[4540]), (4541, 4540.0));
}

#[test]
#[expect(clippy::excessive_precision, reason = "times copied verbatim from the file")]
fn euroc_reads_v102_groundtruth() {
    let Some(dir) = shared_data("evo_test_trajectories") else {
        return;
    };
    let traj = euroc::read_euroc(&dir.join("V102_groundtruth.csv")).unwrap();
    assert_eq!(traj.len(), 16702, "16703 lines minus the header");
    assert_unit_quats(&traj);
    // Line 2 and line 16703 (q in the file is w, x, y, z).
    assert_pose(
        &traj,
        0,
        1403715524.907143168,
        [0.515356, 1.996773, 0.971104],
        [0.789985, -0.205376, 0.554528, 0.161996],
        1e-12,
    );
    assert_pose(
        &traj,
        16701,
        1403715608.412143104,
        [0.524978, 1.98719, 0.971496],
        [0.790116, -0.206917, 0.554572, 0.159222],
        1e-12,
    );
    assert!((traj.times_s()[1] - traj.times_s()[0] - 0.005).abs() < 1e-6, "200 Hz");
}

fn synthetic_trajectory() -> Trajectory {
    let times: Vec<f64> = (0..50).map(|i| 1.7e9 + i as f64 * 0.1 + 1e-4 / 3.0).collect();
    let poses = (0..50)
        .map(|i| {
            let a = i as f64 * 0.13;
            georay::geometry::Pose::new(
                DQuat::from_euler(glam::EulerRot::ZYX, a, -0.3 * a.sin(), 0.1),
                DVec3::new(500_000.0 + a.cos() * 37.1, 4_600_000.0 + a / 3.0, 12.0 - a),
            )
        })
        .collect();
    Trajectory::new(times, poses).unwrap()
}

fn assert_same(a: &Trajectory, b: &Trajectory, time_tol: f64, tol: f64) {
    assert_eq!(a.len(), b.len());
    for ((ta, pa), (tb, pb)) in a.times_s().iter().zip(a.poses()).zip(b.times_s().iter().zip(b.poses())) {
        assert!((ta - tb).abs() <= time_tol, "time {ta} vs {tb}");
        assert!((pa.translation - pb.translation).length() <= tol, "{} vs {}", pa.translation, pb.translation);
        assert!(pa.rotation.angle_between(pb.rotation) <= 1e-7, "{:?} vs {:?}", pa.rotation, pb.rotation);
    }
}

#[test]
fn text_writers_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let traj = synthetic_trajectory();
    let p = |n: &str| dir.path().join(n);
    tum::write_tum(&p("t.txt"), &traj).unwrap();
    assert_same(&traj, &tum::read_tum(&p("t.txt")).unwrap(), 0.0, 0.0);
    csv::write_csv(&p("t.csv"), &traj).unwrap();
    assert_same(&traj, &csv::read_csv(&p("t.csv")).unwrap(), 0.0, 0.0);
    kitti::write_kitti(&p("k.txt"), &traj).unwrap();
    kitti::write_times(&p("k_times.txt"), traj.times_s()).unwrap();
    assert_same(&traj, &kitti::read_kitti(&p("k.txt"), Some(&p("k_times.txt"))).unwrap(), 0.0, 1e-9);
    euroc::write_euroc(&p("e.csv"), &traj).unwrap();
    assert_same(&traj, &euroc::read_euroc(&p("e.csv")).unwrap(), 1e-6, 0.0);
    let formats: Vec<_> = ["t.txt", "t.csv", "k.txt", "e.csv"]
        .iter()
        .map(|n| georay::trajectory::detect_trajectory_format(&p(n)).unwrap().unwrap().name())
        .collect();
    assert_eq!(formats, ["tum", "csv", "kitti", "euroc"]);
}

#[test]
fn text_readers_reject_bad_input_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.txt");
    let check = |text: &str, read: &dyn Fn(&Path) -> georay::Result<Trajectory>, line: u64, needle: &str| {
        std::fs::write(&path, text).unwrap();
        let e = read(&path).unwrap_err();
        assert!(e.to_string().contains("bad.txt"), "{e}");
        assert!(is_format_error_at(&e, line - 1, needle), "expected line {line} '{needle}': {e}");
        assert!(e.to_string().contains(&format!("line {line}")), "{e}");
    };
    let good = "1.0 0 0 0 0 0 0 1\n";
    check(&format!("# c\n{good}2.0 0 x 0 0 0 0 1\n"), &tum::read_tum, 3, "'x' is not a number");
    check(&format!("{good}2.0 0 0 0 0 0 1\n"), &tum::read_tum, 2, "expected 8 numbers");
    check(&format!("{good}2.0 0 NaN 0 0 0 0 1\n"), &tum::read_tum, 2, "not finite");
    check(&format!("{good}0.5 0 0 0 0 0 0 1\n"), &tum::read_tum, 2, "not after");
    check(&format!("{good}2.0 0 0 0 0 0 0 2\n"), &tum::read_tum, 2, "quaternion norm");
    check("1 0 0 0 0 1 0 0 0 0 1\n", &|p| kitti::read_kitti(p, None), 1, "expected 12 numbers");
    check("2 0 0 0 0 1 0 0 0 0 1 0\n", &|p| kitti::read_kitti(p, None), 1, "not a rotation");
    check("#timestamp\n100,0,0,0,1,0,0\n", &euroc::read_euroc, 2, "at least 8 columns");
    check("#timestamp\n1.5,0,0,0,1,0,0,0\n", &euroc::read_euroc, 2, "nanoseconds");
    check("time_s,x_m,y_m,z_m,qw,qx,qy,qz\n1,0,0,0,1,0,0\n", &csv::read_csv, 2, "expected 8 numbers");
    check("time_s,x_m,y_m,z_m\n1,0,0,0\n", &csv::read_csv, 1, "orientation");
    for (text, read) in [("", &tum::read_tum as &dyn Fn(&Path) -> _), ("# only a comment\n", &tum::read_tum)] {
        std::fs::write(&path, text).unwrap();
        let e = read(&path).unwrap_err();
        assert!(matches!(&e, Error::Format { record: None, message, .. } if message.contains("no poses")), "{e}");
    }
    std::fs::write(&path, "1 0 0 0 0 1 0 0 0 0 1 0\n").unwrap();
    let times = dir.path().join("times.txt");
    std::fs::write(&times, "0.0\n0.1\n").unwrap();
    let e = kitti::read_kitti(&path, Some(&times)).unwrap_err();
    assert!(e.to_string().contains("2 times but the pose file has 1 poses"), "{e}");
}

#[test]
fn summarize_reports_counts_span_and_length() {
    let Some(dir) = shared_data("evo_test_trajectories") else {
        return;
    };
    let s = georay::inspect::summarize_trajectory(&dir.join("KITTI_00_gt.txt")).unwrap();
    assert_eq!(s.facts["poses"], 4541);
    assert!((s.facts["time_end_s"].as_f64().unwrap() - 470.5816).abs() < 1e-9, "times file found beside it");
    let length = s.facts["path_length_m"].as_f64().unwrap();
    assert!((3700.0..3800.0).contains(&length), "KITTI 00 is about 3.7 km: {length}");
    let s = georay::inspect::summarize_trajectory(&dir.join("V102_groundtruth.csv")).unwrap();
    assert_eq!((s.format.as_str(), s.facts["poses"].as_u64()), ("EuRoC ground-truth CSV", Some(16702)));
    assert!((s.facts["rate_hz_median"].as_f64().unwrap() - 200.0).abs() < 0.1);
    if let Some(sbet_dir) = shared_data("pdal_las_sbet_samples") {
        let s = georay::inspect::summarize_trajectory(&sbet_dir.join("sbet/2-points.sbet")).unwrap();
        assert_eq!((s.format.as_str(), s.facts["poses"].as_u64()), ("Applanix SBET", Some(2)));
    }
}
