//! Trajectory readers and writers: SBET against PDAL's published values, TUM / KITTI / EuRoC on
//! evo's real files, round trips, bad input, GPS time and the SBET orientation conventions.

use std::path::Path;

use georay::geometry::geodesy::{Geodetic, MappingFrame, MappingFrameConverter, Utm};
use georay::trajectory::gps_time::{adjusted_standard_gps_time_s, gps_week_time_from_adjusted};
use georay::trajectory::sbet::{self, SbetHeading, SbetOptions, SbetRecord, SbetTimeBase};
use georay::trajectory::{csv, euroc, kitti, tum, Trajectory};
use georay::Error;
use glam::{DQuat, DVec3};

use crate::common::shared_data;

/// PDAL test/unit/io/SbetReaderTest.cpp, `checkPoint` arguments for records 0 and 1 (radians).
#[expect(clippy::excessive_precision, reason = "PDAL's printed digits, copied verbatim")]
const PDAL_SBET: [[f64; 17]; 2] = [
    [
        1.516310028360710e+05,
        5.680211852972264e-01,
        -2.041654392303940e+00,
        1.077152953296560e+02,
        -2.332420866600025e+00,
        -3.335067504871401e-01,
        -3.093961631767838e-02,
        -2.813407149321339e-02,
        -2.429905393889139e-02,
        3.046773230278662e+00,
        -2.198414736922658e-02,
        7.859639737752390e-01,
        7.849084719295495e-01,
        -2.978807916450262e-01,
        6.226807982589819e-05,
        9.312162756440178e-03,
        7.217812320996525e-02,
    ],
    [
        1.516310078318641e+05,
        5.680211834722869e-01,
        -2.041654392034053e+00,
        1.077151424357507e+02,
        -2.336228229691271e+00,
        -3.324663118952635e-01,
        -3.022948961008987e-02,
        -2.813856631423094e-02,
        -2.425215669392169e-02,
        3.047131105236811e+00,
        -2.198416007932108e-02,
        8.397590491636475e-01,
        3.252165276637165e-01,
        -1.558883225990844e-01,
        8.379685112283802e-04,
        7.372886784718076e-03,
        7.179027672314571e-02,
    ],
];
/// Field indices PDAL reports in degrees by default (lat, lon, roll, pitch, heading, wander, rates).
const ANGLE_FIELDS: [usize; 9] = [1, 2, 7, 8, 9, 10, 14, 15, 16];

fn is_format_error_at(e: &Error, record: u64, needle: &str) -> bool {
    matches!(e, Error::Format { record: Some(r), message, .. } if *r == record && message.contains(needle))
}

#[test]
fn sbet_two_points_match_pdal_reference_values() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else {
        return;
    };
    let records = sbet::read_sbet(&dir.join("sbet/2-points.sbet")).unwrap();
    assert_eq!(records.len(), 2);
    for (r, expected) in records.iter().zip(PDAL_SBET) {
        let got = r.to_fields();
        for (i, (g, e)) in got.iter().zip(expected).enumerate() {
            // PDAL prints 16 significant digits; its own check is EXPECT_FLOAT_EQ.
            assert!((g - e).abs() <= 1e-14 * e.abs().max(1.0), "field {i}: {g} vs PDAL {e}");
            // The brief's tolerance: 1e-4 with angles in degrees, as PDAL's default output.
            let (g_deg, e_deg) = if ANGLE_FIELDS.contains(&i) { (g.to_degrees(), e.to_degrees()) } else { (*g, e) };
            assert!((g_deg - e_deg).abs() < 1e-4, "field {i} in degrees: {g_deg} vs {e_deg}");
        }
    }
    assert!((records[0].heading_rad.to_degrees() - 174.567).abs() < 1e-3);
}

fn synthetic_records(n: usize) -> Vec<SbetRecord> {
    (0..n)
        .map(|i| {
            let mut f = [0.0; 17];
            for (j, v) in f.iter_mut().enumerate() {
                *v = (i as f64 * 0.37 + j as f64 * 1.13).sin() * 0.1 + j as f64 * 1e-7;
            }
            f[0] = 151_631.0 + i as f64 * 0.005;
            f[1] = 0.568 + i as f64 * 1e-9;
            f[2] = -2.0416;
            f[3] = 107.7 + i as f64 * 1e-3;
            SbetRecord::from_fields(f)
        })
        .collect()
}

#[test]
fn sbet_write_read_round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.sbet");
    let records = synthetic_records(1000);
    sbet::write_sbet(&path, &records).unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 136 * 1000);
    let back = sbet::read_sbet(&path).unwrap();
    for (a, b) in records.iter().zip(&back) {
        let same = a.to_fields().iter().zip(b.to_fields()).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "{a:?} != {b:?}");
    }
    let mut streamed = sbet::SbetReader::open(&path).unwrap();
    assert_eq!(streamed.record_count(), 1000);
    assert_eq!(streamed.nth(999).unwrap().unwrap(), records[999]);
    // Only the finished file is left in the folder (atomic write through a temporary file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn sbet_truncated_and_non_finite_inputs_are_errors_naming_the_record() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.sbet");
    let records = synthetic_records(3);
    let bytes: Vec<u8> = records.iter().flat_map(|r| r.to_le_bytes()).collect();
    std::fs::write(&path, &bytes[..136 * 2 + 50]).unwrap();
    let e = sbet::read_sbet(&path).unwrap_err();
    assert!(is_format_error_at(&e, 2, "50 trailing bytes"), "{e}");
    assert!(e.to_string().contains("cut.sbet"), "{e}");

    let mut bad = records.clone();
    bad[1].roll_rad = f64::NAN;
    sbet::write_sbet(&path, &bad).unwrap();
    let e = sbet::read_sbet(&path).unwrap_err();
    assert!(is_format_error_at(&e, 1, "roll_rad"), "{e}");

    let mut back_in_time = records.clone();
    back_in_time[2].time_s = back_in_time[0].time_s;
    let e = sbet::sbet_to_trajectory(&path, &back_in_time, &SbetOptions::default()).unwrap_err();
    assert!(is_format_error_at(&e, 2, "not after"), "{e}");

    std::fs::write(&path, b"").unwrap();
    assert!(sbet::read_sbet_trajectory(&path, &SbetOptions::default()).is_err());
}

#[test]
fn sbet_orientation_conventions_heading_east_and_convergence() {
    let origin = Geodetic::from_degrees(44.05, -121.0, 130.0);
    let mut r = SbetRecord {
        time_s: 10.0,
        latitude_rad: origin.latitude_rad,
        longitude_rad: origin.longitude_rad,
        altitude_m: origin.height_m,
        heading_rad: 90f64.to_radians(),
        wander_rad: 0.2,
        ..Default::default()
    };
    let enu = MappingFrameConverter::new(MappingFrame::LocalEnu { origin }).unwrap();
    let pose = sbet::sbet_world_from_body(&r, &enu, SbetHeading::True).unwrap();
    assert!(pose.translation.length() < 1e-6, "{}", pose.translation);
    assert!((pose.rotation * DVec3::X - DVec3::X).length() < 1e-12, "body forward = east");
    assert!((pose.rotation * DVec3::Z + DVec3::Z).length() < 1e-12, "body down = -up");
    // Platform heading in the wander frame: true = 90 deg - 0.2 rad.
    let wander = sbet::sbet_world_from_body(&r, &enu, SbetHeading::PlatformMinusWander).unwrap();
    assert!((wander.rotation.angle_between(pose.rotation) - 0.2).abs() < 1e-12);
    // UTM: heading north points along true north, which is rotated from grid north by convergence.
    r.heading_rad = 0.0;
    let utm = MappingFrameConverter::new(MappingFrame::Utm { zone: 10, north: true }).unwrap();
    let pose = sbet::sbet_world_from_body(&r, &utm, SbetHeading::True).unwrap();
    let c = Utm::new(10, true).unwrap().convergence_rad(origin).unwrap();
    let forward = pose.rotation * DVec3::X;
    assert!((forward - DVec3::new(c.sin(), c.cos(), 0.0)).length() < 1e-12, "{forward} vs convergence {c}");
    assert!(c.abs() > 1e-3, "the test point should be far enough from the central meridian");
}

#[test]
fn sbet_real_file_to_utm_and_adjusted_time() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else {
        return;
    };
    let path = dir.join("sbet/2-points.sbet");
    let options = SbetOptions {
        frame: Some(MappingFrame::Utm { zone: 11, north: true }),
        time_base: SbetTimeBase::AdjustedStandard { gps_week: 2000 },
        ..Default::default()
    };
    let traj = sbet::read_sbet_trajectory(&path, &options).unwrap();
    // pyproj (tests/data/geodesy/geodesy.json, sbet_sample_tijuana, record 0 to 1e-10 deg).
    let p = traj.poses()[0].translation;
    assert!((p.x - 502_048.735_510).abs() < 2e-3 && (p.y - 3_600_871.656_565).abs() < 2e-3, "{p}");
    // 2000 * 604800 - 1e9 = 209 600 000 s, plus the seconds of week.
    assert!((traj.times_s()[0] - (209_600_000.0 + 151_631.002_836_071)).abs() < 1e-6);
}

#[test]
fn sbet_week_rollover_is_unwrapped() {
    let mut records = synthetic_records(2);
    records[0].time_s = 604_799.9;
    records[1].time_s = 0.1;
    let traj = sbet::sbet_to_trajectory(Path::new("mem.sbet"), &records, &SbetOptions::default()).unwrap();
    assert!((traj.times_s()[1] - 604_800.1).abs() < 1e-9);
}

#[test]
fn gps_time_matches_hand_computed_values() {
    // Week 1788: 1788 * 604800 = 1 081 382 400 s; minus 1e9 = 81 382 400; + 233 801.91.
    let adjusted = adjusted_standard_gps_time_s(1788, 233_801.91);
    assert!((adjusted - 81_616_201.91).abs() < 1e-6, "{adjusted}");
    // 4_6_crop.las's first GPS time (adjusted standard) falls in that week.
    let w = gps_week_time_from_adjusted(81_616_201.91);
    assert_eq!(w.week, 1788);
    assert!((w.seconds_of_week - 233_801.91).abs() < 1e-6);
}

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
    let s = georay::trajectory::summarize(&dir.join("KITTI_00_gt.txt")).unwrap();
    assert_eq!(s.facts["poses"], 4541);
    assert!((s.facts["time_end_s"].as_f64().unwrap() - 470.5816).abs() < 1e-9, "times file found beside it");
    let length = s.facts["path_length_m"].as_f64().unwrap();
    assert!((3700.0..3800.0).contains(&length), "KITTI 00 is about 3.7 km: {length}");
    let s = georay::trajectory::summarize(&dir.join("V102_groundtruth.csv")).unwrap();
    assert_eq!((s.format.as_str(), s.facts["poses"].as_u64()), ("EuRoC ground-truth CSV", Some(16702)));
    assert!((s.facts["rate_hz_median"].as_f64().unwrap() - 200.0).abs() < 0.1);
    if let Some(sbet_dir) = shared_data("pdal_las_sbet_samples") {
        let s = georay::trajectory::summarize(&sbet_dir.join("sbet/2-points.sbet")).unwrap();
        assert_eq!((s.format.as_str(), s.facts["poses"].as_u64()), ("Applanix SBET", Some(2)));
    }
}
