//! Seed inputs of each target: small valid files, written by georay's own writers where it has one
//! (LAS/LAZ, PLY, KITTI .bin, SBET, TUM, KITTI, EuRoC, CSV) and by hand for the others.

use std::path::Path;

use glam::{DQuat, DVec3};

use georay::geometry::Pose;
use georay::io::{write_kitti_bin, write_ply, LasWriteOptions, LasWriter, PlyEncoding, PointChunk};
use georay::trajectory::sbet::{write_sbet, SbetRecord};
use georay::trajectory::{csv, euroc, kitti, tum, Trajectory};

/// Writes every target's seeds under `corpus/<target>/seed-*`.
pub fn write_all(corpus: &Path) -> georay::Result<()> {
    let dir = |name: &str| {
        let d = corpus.join(name);
        std::fs::create_dir_all(&d).map_err(|e| georay::Error::io(&d, e))?;
        Ok::<_, georay::Error>(d)
    };
    let chunk = points();
    for (target, ext) in [("las", "las"), ("laz", "laz")] {
        let d = dir(target)?;
        for (format, wkt) in [(0u8, None), (1, None), (3, None), (6, Some("GEOGCS[\"WGS 84\"]")), (7, None)] {
            let options =
                LasWriteOptions { point_format: Some(format), wkt_crs: wkt.map(String::from), ..Default::default() };
            let mut w = LasWriter::create(&d.join(format!("seed-pf{format}.{ext}")), options)?;
            w.write_chunk(&chunk)?;
            w.finish()?;
        }
    }
    let d = dir("ply")?;
    write_ply(&d.join("seed-ascii.ply"), &chunk, PlyEncoding::Ascii)?;
    write_ply(&d.join("seed-binary.ply"), &chunk, PlyEncoding::BinaryLittleEndian)?;
    let d = dir("pcd")?;
    text(&d.join("seed-ascii.pcd"), PCD_ASCII)?;
    let mut binary = PCD_BINARY_HEADER.as_bytes().to_vec();
    for p in &chunk.positions_m {
        for v in [p.x as f32, p.y as f32, p.z as f32, 7.5f32] {
            binary.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(d.join("seed-binary.pcd"), binary).map_err(|e| georay::Error::io(&d, e))?;
    write_kitti_bin(&dir("kitti_bin")?.join("seed.bin"), &chunk)?;
    let records: Vec<SbetRecord> = (0..3)
        .map(|i| SbetRecord {
            time_s: 1000.0 + f64::from(i) * 0.005,
            latitude_rad: 0.8,
            longitude_rad: -2.1 + f64::from(i) * 1e-7,
            altitude_m: 50.0,
            heading_rad: 0.3,
            ..SbetRecord::default()
        })
        .collect();
    write_sbet(&dir("sbet")?.join("seed.sbet"), &records)?;
    let trajectory = trajectory()?;
    tum::write_tum(&dir("tum")?.join("seed.tum"), &trajectory)?;
    kitti::write_kitti(&dir("kitti_poses")?.join("seed_poses.txt"), &trajectory)?;
    euroc::write_euroc(&dir("euroc")?.join("seed_euroc.csv"), &trajectory)?;
    csv::write_csv(&dir("csv")?.join("seed.csv"), &trajectory)?;
    text(&dir("csv")?.join("seed-rph.csv"), CSV_ROLL_PITCH_HEADING)?;
    let d = dir("kitti_calib")?;
    text(&d.join("seed-odometry.txt"), CALIB_ODOMETRY)?;
    text(&d.join("seed-object.txt"), CALIB_OBJECT)?;
    let d = dir("project")?;
    text(&d.join("seed-minimal.toml"), PROJECT_MINIMAL)?;
    text(&d.join("seed-full.toml"), PROJECT_FULL)?;
    Ok(())
}

fn text(path: &Path, content: &str) -> georay::Result<()> {
    std::fs::write(path, content).map_err(|e| georay::Error::io(path, e))
}

fn points() -> PointChunk {
    let positions_m = vec![
        DVec3::new(10.0, 20.0, 1.0),
        DVec3::new(10.5, 20.25, 1.5),
        DVec3::new(11.0, 19.75, 0.5),
        DVec3::new(12.125, 21.0, 2.0),
    ];
    PointChunk {
        intensity: Some(vec![100, 200, 300, 400]),
        gps_time_s: Some(vec![1000.0, 1000.001, 1000.002, 1000.003]),
        rgb_u16: Some(vec![[257, 514, 771]; 4]),
        classification: Some(vec![2, 2, 5, 1]),
        return_number: Some(vec![1, 1, 2, 1]),
        number_of_returns: Some(vec![1, 2, 2, 1]),
        positions_m,
        ..PointChunk::default()
    }
}

fn trajectory() -> georay::Result<Trajectory> {
    let poses = (0..3)
        .map(|i| {
            let yaw = 0.1 * f64::from(i);
            Pose::new(DQuat::from_rotation_z(yaw), DVec3::new(f64::from(i), 0.5 * f64::from(i), 0.0))
        })
        .collect();
    Trajectory::new(vec![0.0, 0.1, 0.2], poses)
}

const PCD_ASCII: &str = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n\
SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n\
1 2 3 0.5\n4 5 6 0.25\n7 8 9 1\n";

const PCD_BINARY_HEADER: &str = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n\
COUNT 1 1 1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n";

const CSV_ROLL_PITCH_HEADING: &str =
    "time_s,x_m,y_m,z_m,roll_rad,pitch_rad,heading_rad\n0,0,0,0,0,0,0\n0.1,1,0,0,0.01,0,0.1\n0.2,2,0,0,0,0.02,0.2\n";

const CALIB_ODOMETRY: &str = "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\n\
P1: 718.856 0 607.1928 -386.1448 0 718.856 185.2157 0 0 0 1 0\n\
P2: 718.856 0 607.1928 45.38225 0 718.856 185.2157 -0.1130887 0 0 1 0.003779761\n\
P3: 718.856 0 607.1928 -337.2877 0 718.856 185.2157 2.369057 0 0 1 0.004915215\n\
Tr: 0.0004276802 -0.9999672 -0.008084491 -0.01198459 -0.007210626 0.008081198 -0.9999413 -0.05403984 \
0.999974 0.000485948 -0.007206933 -0.2921968\n";

const CALIB_OBJECT: &str = "P0: 707.0493 0 604.0814 0 0 707.0493 180.5066 0 0 0 1 0\n\
P1: 707.0493 0 604.0814 -379.7842 0 707.0493 180.5066 0 0 0 1 0\n\
P2: 707.0493 0 604.0814 45.75831 0 707.0493 180.5066 -0.3454157 0 0 1 0.004981016\n\
P3: 707.0493 0 604.0814 -334.1081 0 707.0493 180.5066 2.33066 0 0 1 0.00201383\n\
R0_rect: 0.9999128 0.01009263 -0.008511932 -0.01012729 0.9999406 -0.004037671 0.008470675 0.004123522 0.9999556\n\
Tr_velo_to_cam: 0.006927964 -0.9999722 -0.002757829 -0.02457729 -0.001162699 0.002749586 -0.9999955 -0.06127237 \
0.9999753 0.006931141 -0.001143748 -0.3321029\n\
Tr_imu_to_velo: 0.9999976 0.0007553071 -0.002035826 -0.8086759 -0.0007854027 0.9998898 -0.01482298 0.3195559 \
0.002024406 0.01482454 0.9998881 -0.7997231\n";

const PROJECT_MINIMAL: &str = "[trajectory]\npath = \"traj.tum\"\nformat = \"tum\"\n";

const PROJECT_FULL: &str = "[[datasets]]\nname = \"corridor-A\"\nplatform = \"van-1\"\ndate = \"2024-05-01\"\n\n\
[trajectory]\npath = \"traj.tum\"\nformat = \"tum\"\nframe = { kind = \"utm\", zone = 10, north = true }\n\n\
[[lidars]]\nname = \"front\"\npaths = [\"scan*.bin\"]\nformat = \"kitti_bin\"\nclock_offset_s = 0.0\n\
mounting = { lever_arm_m = [1.2, 0.0, -1.8], boresight_rad = [0.0, 0.0, 0.0] }\n\n\
[[cameras]]\nname = \"cam0\"\nimages = \"images\"\ntimestamps = \"images_times.csv\"\n\
model = { model = \"pinhole\", fx = 1000.0, fy = 1000.0, cx = 960.0, cy = 600.0, distortion = [], width = 1920, \
height = 1200 }\nmounting = { lever_arm_m = [1.5, 0.0, -1.9], boresight_rad = [0.0, 0.0, 0.0], \
view_in_body = [1.0, 0.0, 0.0] }\n";
