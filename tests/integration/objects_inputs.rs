//! Detection inputs and bad input: georay JSON, YOLO and COCO give the same boxes; boxes outside the
//! image, zero-area boxes, unknown classes, images the project lacks and images without a scan are
//! counted warnings; malformed files are errors naming the file; the association equals its f64
//! reference.

use std::path::Path;

use glam::{DQuat, DVec3};

use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::image_catalog::{CatalogCamera, CatalogImage, ImageCatalog};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use georay::objects::associate::{associate, AssociationOptions};
use georay::objects::classes::{builtin_class, region_fractions};
use georay::objects::detections::{Detection, DetectionFile};
use georay::objects::detections_load::{load_detections, LoadOptions};
use georay::objects::matching::{match_detections, Warnings};
use georay::reference::object_position::object_position_f64;

use crate::common::Rng;

fn camera() -> Camera {
    let d = BrownConrady { k1: -0.12, k2: 0.03, p1: 0.0004, p2: -0.0003, ..Default::default() };
    Camera::pinhole(640, 400, Intrinsics { fx: 400.0, fy: 400.0, cx: 320.8, cy: 198.7 }, d)
}

/// One camera "cam", two images 000000.png (t = 10) and 000001.png (t = 11), identity poses.
fn catalog() -> ImageCatalog {
    let cameras =
        vec![CatalogCamera { name: "cam".into(), camera: camera(), images_dir: "/nonexistent".into(), mask: None }];
    let images = (0..2)
        .map(|k| CatalogImage {
            camera_index: 0,
            image: format!("{k:06}.png"),
            camera_time_s: 10.0 + k as f64,
            trajectory_time_s: 10.0 + k as f64,
            camera_from_world: Pose::IDENTITY,
            center_in_world: DVec3::ZERO,
        })
        .collect();
    ImageCatalog::new(cameras, images, 0).unwrap()
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::create_dir_all(dir.join(name).parent().unwrap()).unwrap();
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn objects_formats_give_the_same_boxes() {
    let tmp = tempfile::tempdir().unwrap();
    let (ours, yolo, coco) = (tmp.path().join("ours"), tmp.path().join("yolo"), tmp.path().join("coco"));
    // Box [64, 40, 192, 200] (pixel edges) of class "pole" in image 000001, three ways.
    write(
        &ours,
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [
        {"camera": "cam", "image": "000001.png", "detections": [{"class": "pole", "confidence": 0.8, "box": [64, 40, 192, 200]}]}]}"#,
    );
    write(&yolo, "classes.txt", "tree\npole\n");
    write(&yolo, "cam/000001.txt", "1 0.2 0.3 0.2 0.4 0.8\n");
    write(&coco, "results.json", r#"[{"image_id": 1, "category_id": 7, "bbox": [64, 40, 128, 160], "score": 0.8}]"#);
    write(&coco, "annotations.json", r#"{"categories": [{"id": 7, "name": "pole"}]}"#);
    let catalog = catalog();
    for dir in [&ours, &yolo, &coco] {
        let loaded = load_detections(dir, &LoadOptions::default()).unwrap();
        let mut w = Warnings::default();
        let matched = match_detections(&catalog, &loaded, 0.0, &mut w).unwrap();
        assert_eq!(w.total(), 0, "{}: {w:?}", dir.display());
        let boxes = &matched[&1];
        assert_eq!(boxes.len(), 1, "{}", dir.display());
        assert_eq!(boxes[0].class, "pole");
        for (a, b) in boxes[0].box_px.iter().zip([64.0, 40.0, 192.0, 200.0]) {
            assert!((a - b).abs() < 1e-9, "{}: box {:?}", dir.display(), boxes[0].box_px);
        }
    }
    // By timestamp: t = 10.0005 is image 000000 (within 1 ms).
    write(
        &ours,
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [
        {"time_s": 10.0005, "detections": [{"class": "tree", "confidence": 0.5, "box": [1, 1, 30, 60]}]}]}"#,
    );
    let matched = match_detections(
        &catalog,
        &load_detections(&ours, &LoadOptions::default()).unwrap(),
        0.0,
        &mut Warnings::default(),
    )
    .unwrap();
    assert_eq!(matched.keys().copied().collect::<Vec<_>>(), vec![0]);
}

#[test]
fn objects_bad_boxes_and_classes_are_counted_warnings() {
    let tmp = tempfile::tempdir().unwrap();
    write(
        tmp.path(),
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [
        {"camera": "cam", "image": "000000.png", "detections": [
            {"class": "pole", "confidence": 0.9, "box": [700, 10, 760, 90]},
            {"class": "pole", "confidence": 0.9, "box": [100, 10, 100, 90]},
            {"class": "pole", "confidence": 0.9, "box": [120, 50, 110, 90]},
            {"class": "pole", "confidence": 0.9, "box": [-20, 10, 40, 90]},
            {"class": "unicorn", "confidence": 0.9, "box": [10, 10, 40, 90]},
            {"class": "tree", "confidence": 0.1, "box": [10, 10, 40, 90]},
            {"class": "Tree", "confidence": 0.9, "box": [10, 10, 40, 90]}]},
        {"camera": "cam", "image": "000009.png", "detections": []}]}"#,
    );
    let loaded = load_detections(tmp.path(), &LoadOptions::default()).unwrap();
    let mut w = Warnings::default();
    let matched = match_detections(&catalog(), &loaded, 0.5, &mut w).unwrap();
    assert_eq!(w.boxes_outside_image, 1);
    assert_eq!(w.zero_area_boxes, 2);
    assert_eq!(w.boxes_clipped, 1);
    assert_eq!(w.below_min_confidence, 1);
    assert_eq!(w.unknown_classes.get("unicorn"), Some(&1));
    assert_eq!(w.images_not_in_project, vec!["cam/000009.png".to_string()]);
    let kept = &matched[&0];
    assert_eq!(kept.len(), 2, "the clipped box and the case-insensitive class stay: {kept:?}");
    assert_eq!(kept[0].box_px, [0.0, 10.0, 40.0, 90.0]);
    // YOLO ids beyond the names file are counted too.
    let yolo = tmp.path().join("yolo");
    write(&yolo, "classes.txt", "tree\n");
    write(&yolo, "cam/000000.txt", "0 0.5 0.5 0.1 0.2\n3 0.5 0.5 0.1 0.2\n3 0.2 0.5 0.1 0.2\n");
    let loaded = load_detections(&yolo, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.unknown_class_ids.get(&3), Some(&2));
}

#[test]
fn objects_malformed_detection_files_are_errors_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("a.json", r#"{"format": "other", "version": 1, "images": []}"#, "expected \"georay-detections\""),
        (
            "b.json",
            r#"{"format": "georay-detections", "version": 1, "images": [{"detections": []}]}"#,
            "names no image",
        ),
        (
            "c.json",
            r#"{"format": "georay-detections", "version": 1, "images": [{"image": "x.png", "detections": [{"class": "pole", "confidence": 1.5, "box": [0, 0, 1, 1]}]}]}"#,
            "confidence 1.5",
        ),
        ("d.json", r#"{"hello": 1}"#, "neither a georay-detections"),
        ("e.txt", "0 0.5 0.5\n", "expected 'class cx cy w h"),
        ("f.txt", "0 0.5 0.5 0.1 0.1\n", "needs class names"),
    ];
    for (name, text, message) in cases {
        let dir = tmp.path().join(name.replace('.', "_"));
        write(&dir, name, text);
        if name == "e.txt" {
            write(&dir, "classes.txt", "tree\n");
        }
        let e = load_detections(&dir, &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(message), "{name}: {e}");
    }
    // Two cameras share image names: an entry without a camera is ambiguous, an error.
    let mut cat = catalog();
    let mut second = cat.cameras[0].clone();
    second.name = "cam2".into();
    let mut images = cat.images.clone();
    images.push(CatalogImage { camera_index: 1, ..images[0].clone() });
    cat = ImageCatalog::new(vec![cat.cameras[0].clone(), second], images, 0).unwrap();
    let dir = tmp.path().join("ambiguous");
    write(
        &dir,
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [{"frame": "0", "detections": []}]}"#,
    );
    let e =
        match_detections(&cat, &load_detections(&dir, &LoadOptions::default()).unwrap(), 0.0, &mut Warnings::default())
            .unwrap_err();
    assert!(e.to_string().contains("name the camera"), "{e}");
    DetectionFile::new(vec![]).write(&dir.join("empty.json")).unwrap();
}

/// An object (points on a 1 m box face 12 m ahead) over a background wall 20 m ahead; the box
/// region holds both. The kernel-twin association equals the f64 reference's median.
#[test]
fn objects_association_matches_f64_reference() {
    let camera = camera();
    let camera_from_world = Pose::new(DQuat::from_rotation_z(0.3), DVec3::new(5.0, -2.0, 1.0));
    let world_from_camera = camera_from_world.inverse();
    let mut rng = Rng(7);
    let mut points = Vec::new();
    for _ in 0..400 {
        points.push(world_from_camera.transform_point(DVec3::new(
            rng.range(-0.5, 0.5),
            rng.range(-0.8, 0.8),
            12.0 + rng.range(0.0, 0.3),
        )));
    }
    for _ in 0..250 {
        points.push(world_from_camera.transform_point(DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            20.0 + rng.range(-0.1, 0.1),
        )));
    }
    let projected = project_world_points(None, &camera, &camera_from_world, &points).unwrap();
    let detection = Detection { class: "pole".into(), confidence: 0.9, box_px: [300.0, 160.0, 345.0, 240.0] };
    let class = builtin_class("pole");
    let options = AssociationOptions::default();
    let a = associate(&detection, class, &projected, &points, &camera_from_world, &options).unwrap();
    let r = object_position_f64(
        &camera,
        &camera_from_world,
        &points,
        detection.box_px,
        region_fractions(class, 0.5),
        0.5,
        0.1,
        3,
    )
    .unwrap();
    assert_eq!((a.points_in_region, a.points_kept), (r.points_in_region, r.points_kept));
    assert!(
        a.position_in_camera.distance(r.position_in_camera) < 1e-9,
        "{:?} vs {:?}",
        a.position_in_camera,
        r.position_in_camera
    );
    assert!(
        (a.position_in_camera.z - 12.15).abs() < 0.1,
        "the object's face, not the wall: {:?}",
        a.position_in_camera
    );
    // The correction moves it back along the ray by the pole's half depth.
    let moved = a.corrected_in_camera - a.position_in_camera;
    assert!(
        (moved.length() - class.unwrap().half_depth_m).abs() < 1e-12
            && moved.normalize().dot(a.position_in_camera.normalize()) > 0.999_999
    );
    // A box over empty sky: no support, with the reason.
    let sky = Detection { box_px: [0.0, 0.0, 20.0, 20.0], ..detection };
    let n = associate(&sky, class, &projected, &points, &camera_from_world, &options).unwrap_err();
    assert!(n.reason.contains("no LiDAR point"), "{n:?}");
}

#[test]
fn objects_cli_frames_without_scan_exit_nothing_produced() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = crate::common::tiny_sim(tmp.path());
    let dir = tmp.path().join("det");
    write(
        &dir,
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [
        {"camera": "front_left", "image": "000000.png", "detections": [{"class": "pole", "confidence": 0.9, "box": [2, 2, 10, 12]}]}]}"#,
    );
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("objects")
            .arg(sim.join("project.toml"))
            .arg("--detections")
            .arg(&dir)
            .args(["--backend", "cpu", "--no-views", "--out"])
            .arg(tmp.path().join("out"))
            .args(extra)
            .output()
            .unwrap()
    };
    // Beyond the rule, the support window (0.25 s by default) places what the synchronised scan
    // cannot, and says so.
    let out = run(&["--sync-window-s", "0.0000001"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(tmp.path().join("out/observations.csv")).unwrap();
    let row = csv.lines().nth(1).unwrap();
    assert!(row.starts_with("front_left,000000.png") && row.ends_with(",0.25"), "{csv}");
    std::fs::remove_dir_all(tmp.path().join("out")).unwrap();
    // A window too short to hold any LiDAR point and no support window: every image is "without
    // scan", nothing placed.
    let out = run(&["--sync-window-s", "0.0000001", "--support-window-s", "0"]);
    assert_eq!(out.status.code(), Some(4), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("out/summary.json")).unwrap()).unwrap();
    // (A firing can fall exactly on the image time: then the image has a few points, none in the box.)
    let without_scan = summary["warnings"]["images_without_scan"].as_array().unwrap();
    assert!(without_scan.is_empty() || without_scan[0] == "front_left/000000.png", "{summary}");
    assert_eq!(summary["no_lidar_support"], 1);
    assert_eq!(summary["with_lidar_support"], 0);
    // A camera the project does not have: bad input (exit 3) naming the file.
    write(
        &dir,
        "d.json",
        r#"{"format": "georay-detections", "version": 1, "images": [{"camera": "nope", "image": "000000.png", "detections": []}]}"#,
    );
    let out = run(&[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("d.json") && err.contains("\"nope\""), "{err}");
}

/// A KITTI frame whose scan is missing: an error naming the missing file.
#[test]
fn objects_kitti_frame_without_scan_is_an_error_naming_it() {
    let Some(data) = crate::common::shared_data("kitti_object_3frames") else { return };
    let tmp = tempfile::tempdir().unwrap();
    for sub in ["image_2", "calib", "velodyne"] {
        std::fs::create_dir_all(tmp.path().join(sub)).unwrap();
    }
    std::fs::copy(data.join("image_2/000000.png"), tmp.path().join("image_2/000000.png")).unwrap();
    std::fs::copy(data.join("calib/000000.txt"), tmp.path().join("calib/000000.txt")).unwrap();
    let e = georay::objects::kitti_frames::kitti_frame_ids(tmp.path()).unwrap_err().to_string();
    assert!(e.contains("000000") && e.contains("velodyne"), "{e}");
}

/// A YOLOv8-shaped output `[1, 4 + 2, 4]` written by hand: two overlapping boxes of class 1 (NMS
/// keeps the better), one of class 0 below the threshold, one of class 0 kept; boxes scaled from a
/// 320 x 320 input to a 640 x 400 image. The same candidates as YOLOv5 rows `[1, 4, 5 + 2]` decode
/// alike; a tensor of another shape is an error naming its shape.
#[test]
fn objects_yolo_decoding_nms_and_shape_check() {
    use georay::objects::yolo_decode::{decode_yolo, DecodeOptions};
    let names = vec!["tree".to_string(), "pole".to_string()];
    // Candidates (cx, cy, w, h, score_tree, score_pole).
    let rows = [
        [100.0f32, 100.0, 20.0, 40.0, 0.05, 0.9],
        [102.0, 101.0, 20.0, 40.0, 0.02, 0.8],
        [200.0, 50.0, 10.0, 10.0, 0.1, 0.0],
        [50.0, 250.0, 30.0, 60.0, 0.7, 0.1],
    ];
    let mut attributes_first = vec![0.0f32; 6 * 4];
    for (c, row) in rows.iter().enumerate() {
        for (a, v) in row.iter().enumerate() {
            attributes_first[a * 4 + c] = *v;
        }
    }
    let options = DecodeOptions {
        score_threshold: 0.25,
        iou_threshold: 0.45,
        input_size_px: [320, 320],
        image_size_px: [640, 400],
    };
    let d = decode_yolo(&[1, 6, 4], &attributes_first, &names, &options).unwrap();
    assert_eq!(d.len(), 2, "{d:?}");
    assert_eq!((d[0].class.as_str(), d[1].class.as_str()), ("pole", "tree"));
    assert!((d[0].confidence - 0.9).abs() < 1e-6);
    let expected = [(100.0 - 10.0) * 2.0, (100.0 - 20.0) * 1.25, (100.0 + 10.0) * 2.0, (100.0 + 20.0) * 1.25];
    for (a, b) in d[0].box_px.iter().zip(expected) {
        assert!((a - b).abs() < 1e-4, "{:?}", d[0].box_px);
    }
    // YOLOv5 rows: objectness 1 reproduces the same detections.
    let v5: Vec<f32> = rows.iter().flat_map(|r| [r[0], r[1], r[2], r[3], 1.0, r[4], r[5]]).collect();
    assert_eq!(decode_yolo(&[1, 4, 7], &v5, &names, &options).unwrap(), d);
    // Not a detector's output: a classifier's [1, 1000] or a wrong class count.
    for shape in [vec![1usize, 1000], vec![1, 9, 4], vec![2, 6, 4]] {
        let n: usize = shape.iter().product();
        let e = decode_yolo(&shape, &vec![0.0; n], &names, &options).unwrap_err().to_string();
        assert!(e.contains("not a YOLO detector") && e.contains(&format!("{shape:?}")), "{e}");
    }
}
