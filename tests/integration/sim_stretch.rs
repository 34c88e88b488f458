//! `georay sim --from-m/--to-m` simulates a stretch of the same world: its LiDAR points are
//! exactly the full run's points of those revolutions, its images the full run's images of that
//! time; `--trajectory-only` writes the trajectory and image timestamps without points or pixels.

use std::path::Path;

use georay::io::read_point_cloud;
use georay::sim::{generate, SimConfig};

fn sim(dir: &Path, cfg: &SimConfig) {
    generate(cfg, dir, &mut |_| {}).unwrap();
}

fn mm(p: glam::DVec3) -> [i64; 3] {
    [p.x, p.y, p.z].map(|v| (v * 1000.0).round() as i64)
}

#[test]
fn sim_stretch_equals_the_full_run_in_that_stretch_and_trajectory_only_has_no_points() {
    let dir = tempfile::tempdir().unwrap();
    let base = SimConfig { length_m: 40.0, kitti_sequence: false, image_size_px: [32, 20], ..SimConfig::default() };
    let (full_dir, part_dir, traj_dir) = (dir.path().join("full"), dir.path().join("part"), dir.path().join("traj"));
    sim(&full_dir, &base);
    sim(&part_dir, &SimConfig { stretch_m: Some([8.0, 17.0]), ..base.clone() });
    sim(&traj_dir, &SimConfig { trajectory_only: true, ..base.clone() });

    let full = read_point_cloud(&full_dir.join("lidar/vlp16.laz")).unwrap();
    let part = read_point_cloud(&part_dir.join("lidar/vlp16.laz")).unwrap();
    let (ft, pt) = (full.gps_time_s.as_ref().unwrap(), part.gps_time_s.as_ref().unwrap());
    assert!(part.len() > 1000 && part.len() * 2 < full.len(), "{} of {} points", part.len(), full.len());
    // The stretch is a contiguous run of the full file, point for point.
    let first = ft.iter().position(|&t| t == pt[0]).expect("the stretch's first time is in the full run");
    assert!(first > 0, "the stretch starts at the drive's start");
    for (i, &t) in pt.iter().enumerate() {
        let j = first + i;
        assert_eq!(ft[j], t, "time of point {i}");
        assert_eq!(mm(full.positions_m[j]), mm(part.positions_m[i]), "position of point {i}");
        assert_eq!(full.intensity.as_ref().unwrap()[j], part.intensity.as_ref().unwrap()[i], "intensity of point {i}");
    }
    assert!(ft[first + part.len()..].iter().all(|&t| t > *pt.last().unwrap()), "the stretch ends early");
    // 9 m of driving at ~10 m/s: about a second of revolutions (10 Hz).
    let span_s = pt.last().unwrap() - pt[0];
    assert!((0.5..1.5).contains(&span_s), "stretch spans {span_s} s");

    // Its images are the full run's images of that time, same names, same pixels.
    let stamps = |d: &Path| std::fs::read_to_string(d.join("cameras/front_left/timestamps.txt")).unwrap();
    let (full_stamps, part_stamps) = (stamps(&full_dir), stamps(&part_dir));
    let part_lines: Vec<&str> = part_stamps.lines().filter(|l| l.contains(".png")).collect();
    assert!(!part_lines.is_empty(), "no image in the stretch");
    for line in &part_lines {
        assert!(full_stamps.contains(line), "{line} is not in the full run");
        let name = line.split(',').next().unwrap();
        let png = |d: &Path| std::fs::read(d.join("cameras/front_left").join(name)).unwrap();
        assert!(png(&full_dir) == png(&part_dir), "{name} differs");
    }

    // A stretch measures its check points and detections in its own images only.
    // (detections list every kept image, with or without detections: they must name some.)
    for (file, must_name) in [("check_points.json", false), ("detections/detections.json", true)] {
        let value: serde_json::Value = serde_json::from_slice(&std::fs::read(part_dir.join(file)).unwrap()).unwrap();
        let mut named = 0;
        let mut stack = vec![&value];
        while let Some(v) = stack.pop() {
            match v {
                serde_json::Value::Object(o) => {
                    if let (Some(cam), Some(img)) =
                        (o.get("camera").and_then(|c| c.as_str()), o.get("image").and_then(|i| i.as_str()))
                    {
                        assert!(
                            part_dir.join("cameras").join(cam).join(img).is_file(),
                            "{file} names {cam}/{img}, not in the stretch"
                        );
                        named += 1;
                    }
                    stack.extend(o.values());
                }
                serde_json::Value::Array(a) => stack.extend(a),
                _ => {}
            }
        }
        assert!(named > 0 || !must_name, "{file} names no image");
    }

    // Trajectory only: the same trajectory and timestamps, no points, no pixels.
    assert_eq!(read_point_cloud(&traj_dir.join("lidar/vlp16.laz")).unwrap().len(), 0);
    assert_eq!(stamps(&traj_dir), full_stamps);
    let tum = |d: &Path| std::fs::read(d.join("trajectory/trajectory.tum")).unwrap();
    assert!(tum(&traj_dir) == tum(&full_dir));
    assert!(!traj_dir.join("cameras/front_left/000000.png").exists());
}
