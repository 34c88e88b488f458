//! Camera projection and undistortion against OpenCV's own answers (tests/data/opencv).

use georay::camera::{BrownConrady, Camera, Intrinsics, KannalaBrandt};
use glam::{DVec2, DVec3};

use crate::common::fixture;

/// Largest pixel difference allowed between georay and cv2.projectPoints / cv2.fisheye.projectPoints.
const PROJECT_TOLERANCE_PX: f64 = 1e-6;

/// Largest difference allowed between georay's and OpenCV's undistorted normalized coordinates,
/// expressed in pixels (difference times the focal length).
const UNDISTORT_TOLERANCE_PX: f64 = 1e-6;

const CAMERAS: [&str; 7] =
    ["pinhole4", "pinhole5", "pinhole5_strong", "pinhole8", "pinhole8_strong", "fisheye", "fisheye_strong"];

struct Fixture {
    camera: Camera,
    focal_px: f64,
    python_max_normalized_radius: f64,
}

fn load_camera(name: &str) -> Fixture {
    let path = fixture("opencv/cameras.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let all: serde_json::Value = serde_json::from_str(&text).expect("cameras.json parses");
    let c = &all[name];
    let num = |key: &str| c[key].as_f64().unwrap_or_else(|| panic!("{name}.{key} is a number"));
    let intrinsics = Intrinsics { fx: num("fx"), fy: num("fy"), cx: num("cx"), cy: num("cy") };
    let coeffs: Vec<f64> = c["distortion"]
        .as_array()
        .expect("distortion is an array")
        .iter()
        .map(|v| v.as_f64().expect("coefficient is a number"))
        .collect();
    let width_px = num("width_px") as u32;
    let height_px = num("height_px") as u32;
    let camera = match c["model"].as_str() {
        Some("pinhole") => Camera::pinhole(
            width_px,
            height_px,
            intrinsics,
            BrownConrady::from_opencv(&coeffs).expect("fixture coefficients are valid"),
        ),
        Some("fisheye") => {
            let [k1, k2, k3, k4] = coeffs[..] else { panic!("{name}: fisheye needs 4 coefficients") };
            Camera::fisheye(width_px, height_px, intrinsics, KannalaBrandt { k1, k2, k3, k4 })
        }
        other => panic!("{name}: unknown model {other:?}"),
    };
    Fixture {
        camera,
        focal_px: intrinsics.fx.min(intrinsics.fy),
        python_max_normalized_radius: num("max_normalized_radius"),
    }
}

/// The numeric rows of a fixture CSV (comment lines start with '#'; one header line).
fn rows(file: &str) -> Vec<Vec<f64>> {
    let path = fixture(&format!("opencv/{file}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|line| !line.starts_with('#'))
        .skip(1)
        .map(|line| {
            line.split(',').map(|field| field.parse().unwrap_or_else(|e| panic!("{file}: {field:?}: {e}"))).collect()
        })
        .collect()
}

#[test]
fn project_matches_opencv_project_points_within_1e_6_px() {
    for name in CAMERAS {
        let Fixture { camera, .. } = load_camera(name);
        let points = rows(&format!("{name}_project.csv"));
        assert!(points.len() >= 100, "{name}: only {} fixture points", points.len());
        let mut worst_px: f64 = 0.0;
        for row in &points {
            let point = DVec3::new(row[0], row[1], row[2]);
            let expected = DVec2::new(row[3], row[4]);
            let projected = camera
                .project(point)
                .unwrap_or_else(|reason| panic!("{name}: {point} rejected ({reason}), OpenCV: {expected}"));
            let error_px = (projected.pixel - expected).abs().max_element();
            worst_px = worst_px.max(error_px);
            assert!(
                error_px <= PROJECT_TOLERANCE_PX,
                "{name}: {point} -> {} but OpenCV says {expected}: {error_px:e} px > {PROJECT_TOLERANCE_PX:e} px",
                projected.pixel
            );
            assert_eq!(projected.depth_m, point.z, "{name}: depth is z");
            assert!((projected.range_m - point.length()).abs() <= 1e-12 * point.length());
        }
        eprintln!("{name}: {} points, worst {worst_px:e} px vs OpenCV", points.len());
    }
}

#[test]
fn pixel_to_ray_matches_opencv_undistort_points_within_1e_6_px() {
    for name in CAMERAS {
        let Fixture { camera, focal_px, .. } = load_camera(name);
        let pixels = rows(&format!("{name}_undistort.csv"));
        assert!(pixels.len() >= 20, "{name}: only {} fixture pixels", pixels.len());
        let mut worst_px: f64 = 0.0;
        for row in &pixels {
            let pixel = DVec2::new(row[0], row[1]);
            let expected = DVec2::new(row[2], row[3]);
            let ray = camera
                .pixel_to_ray(pixel)
                .unwrap_or_else(|e| panic!("{name}: {pixel} has no ray ({e}), OpenCV: {expected}"));
            assert!((ray.length() - 1.0).abs() < 1e-12, "{name}: ray {ray} is not unit");
            let normalized = DVec2::new(ray.x / ray.z, ray.y / ray.z);
            let error_px = (normalized - expected).abs().max_element() * focal_px;
            worst_px = worst_px.max(error_px);
            assert!(
                error_px <= UNDISTORT_TOLERANCE_PX,
                "{name}: {pixel} -> {normalized} but OpenCV says {expected}: \
                 {error_px:e} px > {UNDISTORT_TOLERANCE_PX:e} px"
            );
        }
        eprintln!("{name}: {} pixels, worst {worst_px:e} px-equivalent vs OpenCV", pixels.len());
    }
}

#[test]
fn max_normalized_radius_agrees_with_fixture_scan() {
    for name in CAMERAS {
        let Fixture { camera, python_max_normalized_radius: python, .. } = load_camera(name);
        let ours = camera.max_normalized_radius();
        // The Python scan reports the last increasing 1e-3 step; georay bisects past it.
        // Both cap at a bound (10, or tan(89.9 deg) for fisheye) or georay lies within one step.
        let within = if python >= 10.0 {
            (ours - python).abs() <= 1e-9 * python
        } else {
            ours >= python && ours <= python + 1e-3
        };
        assert!(within, "{name}: georay max_normalized_radius {ours} vs fixture scan {python}");
    }
}
