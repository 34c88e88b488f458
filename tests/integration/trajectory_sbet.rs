//! SBET reading and writing against PDAL's published values, round trips, bad input, GPS time and
//! the SBET orientation conventions (the text trajectory formats are in trajectory_readers.rs).

use std::path::Path;

use georay::geometry::geodesy::{Geodetic, MappingFrame, MappingFrameConverter, Utm};
use georay::trajectory::gps_time::{adjusted_standard_gps_time_s, gps_week_time_from_adjusted};
use georay::trajectory::sbet::{self, SbetHeading, SbetOptions, SbetRecord, SbetTimeBase};
use georay::Error;
use glam::DVec3;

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

pub(crate) fn is_format_error_at(e: &Error, record: u64, needle: &str) -> bool {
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
