//! `georay colorize` on a real KITTI frame (../shared/data/kitti_object_3frames, 000000): the scan
//! coloured from camera 2's own image, checked against the image pixels on a labelled object, with
//! a top-view PNG as evidence.

use std::path::PathBuf;

use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::projection::project_world_points;
use georay::geometry::{Mounting, Pose};
use georay::io::{read_image, read_kitti_bin, read_point_cloud, write_ply, PlyEncoding};
use georay::project::{
    CameraModelKind, CameraModelSpec, CameraSpec, KittiCalib, LidarSpec, MountingSpec, Project, TrajectorySpec,
};
use georay::trajectory::TrajectoryFormat;

use crate::colorize_cli::{check_output, colorize, write_las, UNCOLORED};
use crate::common::shared_data;

// ---------------------------------------------------------------- 4: real data, KITTI 000000

/// Of the points inside camera 2's view, at least this fraction gets a colour. The HDL-64E scan is
/// dense in the image and the splat (3 px) closes the gaps between rings, so only truly hidden
/// points should fail the depth test; measured 0.89 on 000000.
const KITTI_MIN_COLORED_IN_VIEW: f64 = 0.7;
/// Coloured point vs the nearest image pixel at its projection, mean absolute 8-bit difference over
/// the points on the labelled pedestrian (bilinear vs nearest on a textured object).
const KITTI_MAX_MEAN_PIXEL_DIFF: f64 = 12.0;

#[test]
fn colorize_cli_kitti_000000_takes_the_image_colors() {
    let Some(data) = shared_data("kitti_object_3frames") else { return };
    let dir = tempfile::tempdir().unwrap();
    let calib = KittiCalib::read(&data.join("calib/000000.txt")).unwrap();
    let image = read_image(&data.join("image_2/000000.png")).unwrap();
    let (w, h) = (image.width(), image.height());
    let k = calib.intrinsics(2);
    let a = calib.camera_i_from_velodyne(2);
    let camera_from_velodyne = Pose::from_mat3_translation(a.matrix3, a.translation);
    let body_from_camera = camera_from_velodyne.inverse();
    // World = body = Velodyne frame: a still vehicle over two identity poses, the scan and the image
    // in the middle.
    std::fs::write(dir.path().join("trajectory.tum"), "0.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n").unwrap();
    let images = dir.path().join("image_2");
    std::fs::create_dir(&images).unwrap();
    std::fs::copy(data.join("image_2/000000.png"), images.join("000000.png")).unwrap();
    std::fs::write(dir.path().join("times.txt"), "000000.png,0.5\n").unwrap();
    let (mut scan, _) = read_kitti_bin(&data.join("velodyne/000000.bin")).unwrap();
    scan.extra.clear();
    scan.gps_time_s = Some(vec![0.5; scan.len()]);
    let las = dir.path().join("000000.las");
    write_las(&las, &scan);
    let scan = read_point_cloud(&las).unwrap(); // as colorize sees it (mm-quantised)
    let project = Project {
        datasets: Vec::new(),
        trajectory: TrajectorySpec {
            path: dir.path().join("trajectory.tum"),
            format: TrajectoryFormat::Tum,
            ..TrajectorySpec::default()
        },
        lidars: vec![LidarSpec {
            name: "hdl64".into(),
            paths: vec![las.clone()],
            format: "las".into(),
            ..Default::default()
        }],
        cameras: vec![CameraSpec {
            name: "image_2".into(),
            model: CameraModelSpec {
                model: CameraModelKind::Pinhole,
                fx: k.fx_px,
                fy: k.fy_px,
                cx: k.cx_px,
                cy: k.cy_px,
                // Rectified images: zero distortion. (`distortion = []`, as in the project-file docs,
                // loads but colorize rejects it: "needs 4, 5 or 8 coefficients".)
                distortion: vec![0.0; 5],
                width: w,
                height: h,
            },
            images: images.clone(),
            timestamps: dir.path().join("times.txt"),
            mounting: MountingSpec::from_mounting(&Mounting {
                lever_arm_m: body_from_camera.translation,
                base_rotation: body_from_camera.rotation,
                boresight_rad: glam::DVec3::ZERO,
            }),
            clock_offset_s: 0.0,
            mask: None,
        }],
    };
    let project_path = dir.path().join("kitti.toml");
    project.save(&project_path).unwrap();
    let out = dir.path().join("coloured.laz");
    let (summary, c) = colorize(&project_path, &out, &[]);
    check_output(&summary, &c, &scan, 1);

    // Independent projection through the KITTI calib.
    let camera = Camera::pinhole(
        w,
        h,
        Intrinsics { fx: k.fx_px, fy: k.fy_px, cx: k.cx_px, cy: k.cy_px },
        BrownConrady::default(),
    );
    let projected = project_world_points(None, &camera, &camera_from_velodyne, &scan.positions_m).unwrap();
    let in_view: Vec<usize> = (0..scan.len()).filter(|&i| projected[i].code == 0).collect();
    let colored_in_view = in_view.iter().filter(|&&i| c.image_id[i] == 0).count();
    let colored_out_of_view = (0..scan.len()).filter(|&i| projected[i].code != 0 && c.image_id[i] != UNCOLORED).count();
    let fraction = colored_in_view as f64 / in_view.len().max(1) as f64;
    assert_eq!(colored_out_of_view, 0, "points outside the image coloured");
    assert!(fraction >= KITTI_MIN_COLORED_IN_VIEW, "{colored_in_view} of {} in view coloured", in_view.len());
    assert!(
        in_view.iter().filter(|&&i| c.image_id[i] == 0).all(|&i| c.rgb[i] != [0, 0, 0]),
        "coloured points with black colour"
    );

    // Points on the labelled pedestrian: projected inside its 2D box and within its depth.
    let label = std::fs::read_to_string(data.join("label_2/000000.txt")).unwrap();
    let mut on_object = 0usize;
    let mut diff_sum = 0.0;
    for line in label.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 15 || f[0] == "DontCare" {
            continue;
        }
        let v: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
        let (left, top, right, bottom) = (v[3], v[4], v[5], v[6]);
        let (length_m, z_m) = (v[9], v[12]);
        let half_depth = v[8].max(length_m) / 2.0 + 0.5;
        for &i in &in_view {
            let p = projected[i];
            let (u, vv, d) = (f64::from(p.u_px), f64::from(p.v_px), f64::from(p.depth_m));
            if u < left || u > right || vv < top || vv > bottom || (d - z_m).abs() > half_depth || c.image_id[i] != 0 {
                continue;
            }
            on_object += 1;
            let px = image.get_pixel((u + 0.5).floor() as u32, (vv + 0.5).floor() as u32).0;
            let diff = (0..3).map(|k| (f64::from(c.rgb[i][k]) / 257.0 - f64::from(px[k])).abs()).sum::<f64>() / 3.0;
            diff_sum += diff;
        }
    }
    let mean_diff = diff_sum / on_object.max(1) as f64;
    eprintln!(
        "KITTI 000000: {} points, {} in view, {colored_in_view} coloured ({fraction:.3}); {on_object} coloured on \
         the labelled object, mean |colour - pixel| {mean_diff:.2}",
        scan.len(),
        in_view.len()
    );
    assert!(on_object >= 50, "only {on_object} coloured points on the labelled object");
    assert!(mean_diff <= KITTI_MAX_MEAN_PIXEL_DIFF, "object colours differ from the image by {mean_diff:.1}");

    // Evidence: the coloured cloud as PLY, and a top view (x forward up the image, 0.1 m/px).
    let mut ply = c.chunk.clone();
    ply.extra.clear();
    write_ply(&dir.path().join("coloured.ply"), &ply, PlyEncoding::BinaryLittleEndian).unwrap();
    let (size, res_m) = (500u32, 0.1);
    let mut top = image::RgbImage::from_pixel(size, size, image::Rgb([0, 0, 0]));
    let mut order: Vec<usize> = (0..scan.len()).collect();
    order.sort_by(|&a, &b| scan.positions_m[a].z.total_cmp(&scan.positions_m[b].z));
    for i in order {
        let p = scan.positions_m[i];
        let (col, row) = ((size as f64 / 2.0 - p.y / res_m).floor(), (size as f64 - 1.0 - p.x / res_m).floor());
        if col < 0.0 || row < 0.0 || col >= size as f64 || row >= size as f64 {
            continue;
        }
        let rgb = if c.image_id[i] == UNCOLORED { [70, 70, 90] } else { c.rgb[i].map(|x| (x / 257) as u8) };
        top.put_pixel(col as u32, row as u32, image::Rgb(rgb));
    }
    let evidence = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("colorize_cli_kitti_000000_top.png");
    top.save(&evidence).unwrap();
    top.save(dir.path().join("top.png")).unwrap();
    eprintln!("top view: {}", evidence.display());
}
