//! No silent empty colorize (issue 12 item 1), through the real binary: a point cloud in the wrong
//! frame (offset reported), point times on another time base (both ranges reported), a project
//! without cameras, few points coloured (warning with the diagnosis), --min-colored-fraction (exit
//! 4), and --uncolored-rgb for points no image sees.

use std::path::Path;

use crate::colorize_cli::{georay, read_colored, s, sim_copy, stderr, write_las, UNCOLORED};
use georay::io::read_point_cloud;
use glam::DVec3;

/// A cloud in the wrong frame: 25 km off on each axis.
const OFF_M: DVec3 = DVec3::new(25_000.0, 25_000.0, 25_000.0);

/// `georay colorize --json --backend cpu` plus `extra`: (exit code, summary if printed, stderr).
fn colorize(project: &Path, out: &Path, extra: &[&str]) -> (i32, Option<serde_json::Value>, String) {
    let mut args = vec!["colorize", s(project), "--out", s(out), "--backend", "cpu", "--json"];
    args.extend_from_slice(extra);
    let run = georay(&args);
    let summary = serde_json::from_slice(&run.stdout).ok();
    (run.status.code().unwrap_or(-1), summary, stderr(&run))
}

/// Rewrite the corridor's LiDAR file with `edit` applied to the points with index % `every` == 0.
fn edit_lidar(dir: &Path, every: usize, edit: impl Fn(&mut DVec3, &mut f64)) {
    let path = dir.join("lidar/vlp16.laz");
    let mut cloud = read_point_cloud(&path).unwrap();
    let times = cloud.gps_time_s.as_mut().expect("the corridor has GPS times");
    for (i, (p, t)) in cloud.positions_m.iter_mut().zip(times.iter_mut()).enumerate() {
        if i % every == 0 {
            edit(p, t);
        }
    }
    write_las(&path, &cloud);
}

#[test]
fn colorize_cli_cloud_in_another_frame_exits_4_and_reports_the_offset() {
    let dir = sim_copy();
    // 25 km off on every axis (a wrong zone or a local frame taken for a projected one), so far
    // above every camera's view (the cameras would see a cloud moved along their axis).
    edit_lidar(dir.path(), 1, |p, _| *p += OFF_M);
    let out = dir.path().join("out.laz");
    let (code, summary, err) = colorize(&dir.path().join("project.toml"), &out, &[]);
    assert_eq!(code, 4, "nothing coloured must exit 4: {err}");
    assert!(err.contains("no point of") && err.contains("100 % of the points lie more than"), "{err}");
    assert!(err.contains("from the trajectory") && err.contains("CRS"), "{err}");
    let d = &summary.expect("the JSON summary is still printed")["diagnosis"];
    let gap = d["lidar_to_trajectory_gap_m"].as_f64().unwrap();
    let offset_x = d["lidar_centre_offset_m"][0].as_f64().unwrap();
    assert!(gap > 40_000.0 && gap < OFF_M.length() + 100.0, "gap {gap} m");
    assert!((offset_x - OFF_M.x).abs() < 100.0, "centre offset x {offset_x} m");
}

#[test]
fn colorize_cli_point_times_on_another_time_base_report_both_ranges() {
    let dir = sim_copy();
    // Adjusted standard GPS time (minus 1e9 s) read as week seconds: every point ~1e9 s off.
    edit_lidar(dir.path(), 1, |_, t| *t += 1.0e9);
    let out = dir.path().join("out.laz");
    let (code, summary, err) = colorize(&dir.path().join("project.toml"), &out, &[]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("wrong time base"), "{err}");
    let d = &summary.unwrap()["diagnosis"];
    let points = d["point_time_span_s"][0].as_f64().unwrap();
    let path = d["trajectory_time_span_s"].as_array().unwrap();
    let (lo, hi) = (path[0].as_f64().unwrap(), path[1].as_f64().unwrap());
    assert!(points > 1.0e9 && lo < 1.0e6 && hi > lo, "point {points}, trajectory {lo}..{hi}");
    // Both ranges are in the message, as the summary has them.
    for t in [points, lo, hi] {
        assert!(err.contains(&format!("{t:.3}")), "{t:.3} missing from: {err}");
    }
    assert!(d["image_time_span_s"].is_array(), "image times reported: {d}");
}

#[test]
fn colorize_cli_project_without_cameras_says_so() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let text = std::fs::read_to_string(&project).unwrap();
    let cut = text.find("[[cameras]]").expect("the corridor project has cameras");
    std::fs::write(&project, &text[..cut]).unwrap();
    let out = dir.path().join("out.laz");
    let (code, _, err) = colorize(&project, &out, &[]);
    assert_eq!(code, 3, "a project without cameras is bad input for colorize: {err}");
    assert!(err.contains("no cameras"), "{err}");
    assert!(!err.contains("timestamp"), "the message still talks about timestamps: {err}");
    assert!(!out.exists());
}

#[test]
fn colorize_cli_few_points_coloured_warns_with_the_diagnosis() {
    let dir = sim_copy();
    // The first three quarters of the drive's points OFF_M away: a quarter or less can be coloured.
    let path = dir.path().join("lidar/vlp16.laz");
    let mut cloud = read_point_cloud(&path).unwrap();
    let n = cloud.len();
    for p in cloud.positions_m.iter_mut().take(3 * n / 4) {
        *p += OFF_M;
    }
    write_las(&path, &cloud);
    let out = dir.path().join("out.laz");
    let (code, summary, err) = colorize(&dir.path().join("project.toml"), &out, &[]);
    assert_eq!(code, 0, "some points coloured: no failure without --min-colored-fraction: {err}");
    assert!(err.contains("WARN") && err.contains("of the points were coloured"), "{err}");
    assert!(err.contains("75 % of the points lie more than"), "the warning lacks the diagnosis: {err}");
    let summary = summary.unwrap();
    assert!(summary["points_coloured"].as_u64().unwrap() > 0);
    assert!(summary["diagnosis"]["causes"].as_array().is_some_and(|c| !c.is_empty()));
}

#[test]
fn colorize_cli_min_colored_fraction_exits_4_below_it() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let out = dir.path().join("out.laz");
    let (code, summary, err) = colorize(&project, &out, &[]);
    assert_eq!(code, 0, "{err}");
    let summary = summary.unwrap();
    let fraction = summary["points_coloured"].as_f64().unwrap() / summary["points_in"].as_f64().unwrap();
    assert!(summary["diagnosis"].is_null(), "a well coloured run has no diagnosis: {summary}");
    let below = format!("{:.4}", fraction - 0.01);
    let above = format!("{:.4}", fraction + 0.01);
    let (code, _, err) = colorize(&project, &out, &["--min-colored-fraction", &below]);
    assert_eq!(code, 0, "fraction {fraction} is above {below}: {err}");
    let (code, summary, err) = colorize(&project, &out, &["--min-colored-fraction", &above]);
    assert_eq!(code, 4, "fraction {fraction} is below {above}: {err}");
    assert!(err.contains("below --min-colored-fraction"), "{err}");
    assert!(summary.is_some() && out.exists(), "the summary and the output are still there for inspection");
    let (code, _, err) = colorize(&project, &out, &["--min-colored-fraction", "1.5"]);
    assert_eq!(code, 3, "{err}");
}

#[test]
fn colorize_cli_uncolored_points_take_the_input_rgb_or_the_chosen_one() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    // No RGB in the corridor's LiDAR: --uncolored-rgb decides.
    let out = dir.path().join("grey.laz");
    let (code, _, err) = colorize(&project, &out, &["--uncolored-rgb", "128,130,132"]);
    assert_eq!(code, 0, "{err}");
    let c = read_colored(&out);
    let uncolored: Vec<usize> = (0..c.image_id.len()).filter(|&i| c.image_id[i] == UNCOLORED).collect();
    assert!(!uncolored.is_empty(), "the corridor has points no camera sees");
    assert!(uncolored.iter().all(|&i| c.rgb[i] == [128 * 257, 130 * 257, 132 * 257] && c.view_count[i] == 0));
    // With RGB in the input, uncoloured points keep theirs; coloured ones get the image's.
    let path = dir.path().join("lidar/vlp16.laz");
    let mut cloud = read_point_cloud(&path).unwrap();
    let input_rgb: Vec<[u16; 3]> = (0..cloud.len()).map(|i| [i as u16, 7, 65_000]).collect();
    cloud.rgb_u16 = Some(input_rgb.clone());
    write_las(&path, &cloud);
    let out = dir.path().join("kept.laz");
    let (code, _, err) = colorize(&project, &out, &["--uncolored-rgb", "128,130,132"]);
    assert_eq!(code, 0, "{err}");
    let kept = read_colored(&out);
    assert_eq!(kept.image_id, c.image_id, "input RGB changed which points are coloured");
    for (i, (&id, &input)) in kept.image_id.iter().zip(&input_rgb).enumerate() {
        let expected = if id == UNCOLORED { input } else { c.rgb[i] };
        assert_eq!(kept.rgb[i], expected, "point {i} (image {id}): uncoloured keep the input RGB");
    }
    let (code, _, err) = colorize(&project, &out, &["--uncolored-rgb", "300,0,0"]);
    assert_eq!(code, 2, "a bad colour is a usage error: {err}");
}
