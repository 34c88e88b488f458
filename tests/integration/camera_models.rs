//! Camera models: reject reasons, domain bounds, round trips, equirectangular directions, IOPs.

use georay::camera::{BrownConrady, Camera, CameraModel, Intrinsics, KannalaBrandt, PhotogrammetricIop, RejectReason};
use georay::Error;
use glam::{DVec2, DVec3};

/// Largest pixel error of `project(pixel_to_ray(pixel) * depth)` in the round-trip tests.
const ROUND_TRIP_TOLERANCE_PX: f64 = 1e-6;

fn intrinsics(width_px: u32, height_px: u32, focal_px: f64) -> Intrinsics {
    Intrinsics {
        fx: focal_px,
        fy: focal_px * 1.001,
        cx: f64::from(width_px) / 2.0 - 0.5 + 3.25,
        cy: f64::from(height_px) / 2.0 - 0.5 - 2.5,
    }
}

/// A 1600 x 1200 pinhole camera; focal length 700 px, 1100 px with `_narrow` (corner at 0.9 normalized,
/// within reach of realistic lenses).
fn pinhole(coeffs: &[f64]) -> Camera {
    pinhole_focal(coeffs, 700.0)
}

fn pinhole_narrow(coeffs: &[f64]) -> Camera {
    pinhole_focal(coeffs, 1100.0)
}

fn pinhole_focal(coeffs: &[f64], focal_px: f64) -> Camera {
    let distortion = BrownConrady::from_opencv(coeffs).expect("valid coefficients");
    Camera::pinhole(1600, 1200, intrinsics(1600, 1200, focal_px), distortion)
}

fn fisheye(k1: f64, k2: f64, k3: f64, k4: f64) -> Camera {
    Camera::fisheye(1280, 1024, intrinsics(1280, 1024, 330.0), KannalaBrandt { k1, k2, k3, k4 })
}

/// Every model the round-trip and reject tests run over, with whether some of its pixels may
/// legitimately have no ray (distortion folds back inside the image).
#[rustfmt::skip]
fn all_cameras() -> Vec<(&'static str, Camera, bool)> {
    vec![
        ("pinhole_undistorted", pinhole(&[0.0; 4]), false),
        ("pinhole_realistic_5", pinhole_narrow(&[-0.2937, 0.1177, 4e-4, -3e-4, -0.0231]), false),
        ("pinhole_strong_5", pinhole(&[-0.45, 0.25, 2e-3, -1.5e-3, -0.08]), true),
        // Strong barrel whose fold (0.757 normalized distorted) lies just beyond the corners (0.67).
        ("pinhole_strong_5_all_reachable", pinhole_focal(&[-0.45, 0.25, 2e-3, -1.5e-3, -0.08], 1500.0), false),
        ("pinhole_rational_8", pinhole(&[2.65, 1.35, -4e-4, 2e-4, 0.06, 3.02, 2.11, 0.31]), false),
        ("pinhole_strong_8", pinhole(&[-0.05, 0.02, 1e-3, 1e-3, 0.0, 0.45, 0.08, 0.01]), true),
        ("fisheye_realistic", fisheye(0.012, -0.008, 0.0015, -2e-4), true),
        ("fisheye_strong", fisheye(-0.12, 0.05, -0.02, 0.003), true),
        ("equirectangular", Camera::equirectangular(2000, 1000), false),
    ]
}

/// How far (as a fraction) a pixel's distorted normalized radius is from the farthest the model
/// reaches inside its domain; > 0 means beyond reach.
fn beyond_reach(camera: &Camera, pixel: DVec2) -> f64 {
    let (intrinsics, reach) = match camera.model {
        CameraModel::Pinhole { intrinsics, distortion } => {
            (intrinsics, distortion.distort(DVec2::new(camera.max_normalized_radius(), 0.0)).length())
        }
        CameraModel::Fisheye { intrinsics, distortion } => {
            (intrinsics, distortion.theta_d(camera.max_normalized_radius().atan()))
        }
        CameraModel::Equirectangular => return -1.0,
    };
    intrinsics.normalized_from_pixel(pixel).length() / reach - 1.0
}

#[test]
fn pixel_to_ray_round_trips_within_1e_6_px_over_the_whole_image() {
    for (name, camera, may_lack_rays) in all_cameras() {
        assert!(camera.max_normalized_radius().is_finite(), "{name}: domain bound must be finite");
        let (w, h) = (f64::from(camera.width_px), f64::from(camera.height_px));
        let mut pixels: Vec<DVec2> = Vec::new();
        for j in 0..=40 {
            for i in 0..=40 {
                // From 1e-7 px inside the image's edges (exactly on an edge, rounding may step
                // out), across a grid.
                let u = -0.5 + 1e-7 + (w - 2e-7) * f64::from(i) / 40.0;
                let v = -0.5 + 1e-7 + (h - 2e-7) * f64::from(j) / 40.0;
                pixels.push(DVec2::new(u, v));
            }
        }
        if matches!(camera.model, CameraModel::Equirectangular) {
            // The poles (v = -0.5, h - 0.5) have no longitude: use pixel-centre rows there.
            pixels.retain(|p| p.y > 0.0 && p.y < h - 1.0);
        }
        let (mut checked, mut without_ray) = (0, 0);
        for pixel in pixels {
            let ray = match camera.pixel_to_ray(pixel) {
                Ok(ray) => ray,
                Err(error) => {
                    let beyond = beyond_reach(&camera, pixel);
                    assert!(
                        may_lack_rays && beyond > -0.02,
                        "{name}: {pixel} has no ray ({error}) though it is within reach ({beyond})"
                    );
                    without_ray += 1;
                    continue;
                }
            };
            assert!((ray.length() - 1.0).abs() < 1e-12, "{name}: ray {ray} is not unit");
            for depth_m in [1.0, 100.0] {
                if !matches!(camera.model, CameraModel::Equirectangular) && ray.z * depth_m < camera.min_depth_m {
                    // Fisheye rays near 90 degrees: too near the image plane at this depth.
                    assert_eq!(camera.project(ray * depth_m).err(), Some(RejectReason::BehindCamera));
                    continue;
                }
                let projected = camera
                    .project(ray * depth_m)
                    .unwrap_or_else(|reason| panic!("{name}: ray {ray} of {pixel} at {depth_m} m rejected: {reason}"));
                let error_px = (projected.pixel - pixel).abs().max_element();
                assert!(
                    error_px <= ROUND_TRIP_TOLERANCE_PX,
                    "{name}: {pixel} -> {ray} -> {}: {error_px:e} px > {ROUND_TRIP_TOLERANCE_PX:e} px",
                    projected.pixel
                );
            }
            checked += 1;
        }
        eprintln!("{name}: {checked} pixels round-tripped, {without_ray} beyond the model's reach");
        assert!(checked > 200, "{name}: only {checked} pixels had rays ({without_ray} without)");
    }
}

#[test]
fn pixel_to_ray_errors_on_non_finite_pixels_and_unreachable_ones() {
    for (name, camera, _) in all_cameras() {
        for pixel in [DVec2::new(f64::NAN, 3.0), DVec2::new(2.0, f64::INFINITY)] {
            assert!(
                matches!(camera.pixel_to_ray(pixel), Err(Error::InvalidInput(_))),
                "{name}: {pixel} should be InvalidInput"
            );
        }
    }
    // Strong barrel distortion reaches at most ~0.64 normalized: the image corner has no ray.
    let strong = pinhole(&[-0.05, 0.02, 1e-3, 1e-3, 0.0, 0.45, 0.08, 0.01]);
    assert!(strong.pixel_to_ray(DVec2::new(-0.5, -0.5)).is_err(), "unreachable corner gave a ray");
}

/// Why `camera` rejects the point `(x, y, z)`, None when it projects.
fn why(camera: &Camera, x: f64, y: f64, z: f64) -> Option<RejectReason> {
    camera.project(DVec3::new(x, y, z)).err()
}

/// Asserts that `camera` (called `name`) gives `expected` for `[x, y, z]`.
fn expect(name: &str, camera: &Camera, [x, y, z]: [f64; 3], expected: Option<RejectReason>) {
    let got = why(camera, x, y, z);
    assert_eq!(got, expected, "{name}: ({x}, {y}, {z}) max_range_m {}", camera.max_range_m);
}

#[test]
fn reject_reasons_each_case_for_every_model() {
    use RejectReason::{BehindCamera, BeyondRange, NonFinite, OutsideImage, OutsideModelDomain};
    for (name, camera, _) in all_cameras() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            expect(name, &camera, [bad, 0.0, 5.0], Some(NonFinite));
            expect(name, &camera, [0.0, bad, -5.0], Some(NonFinite));
            expect(name, &camera, [0.0, 0.0, bad], Some(NonFinite));
        }
        expect(name, &camera, [0.0, 0.0, 0.0], Some(BehindCamera));
        expect(name, &camera, [0.0, 0.0, 0.049], Some(BehindCamera));
        let mut limited = camera;
        limited.max_range_m = 50.0;
        expect(name, &limited, [0.0, 30.0, 40.0001], Some(BeyondRange));
        expect(name, &limited, [0.0, 3.0, 40.0], None);
        if matches!(camera.model, CameraModel::Equirectangular) {
            // Only nearness counts: behind the camera projects.
            expect(name, &camera, [0.0, 0.0, -1.0], None);
            expect(name, &camera, [0.0, 0.0, -0.01], Some(BehindCamera));
            // Straight down lands on v = h - 0.5, outside the half-open image.
            expect(name, &camera, [0.0, 2.0, 0.0], Some(OutsideImage));
            assert_eq!(camera.max_normalized_radius(), f64::MAX);
            continue;
        }
        expect(name, &camera, [0.0, 0.0, -1.0], Some(BehindCamera));
        let r_max = camera.max_normalized_radius();
        let outside = Some(OutsideModelDomain);
        expect(name, &camera, [r_max * 1.0001, 0.0, 1.0], outside);
        expect(name, &camera, [0.0, 2.0 * r_max, 1.0], outside);
        // Just inside the domain: projects or falls outside the image, never OutsideModelDomain.
        let just_inside = why(&camera, 0.999 * r_max, 0.0, 1.0);
        assert_ne!(just_inside, outside, "{name}: r_max {r_max}");
        // Order: BehindCamera before BeyondRange before OutsideModelDomain.
        expect(name, &limited, [100.0, 0.0, 0.04], Some(BehindCamera));
        expect(name, &limited, [1000.0, 0.0, 1.0], Some(BeyondRange));
    }
}

#[test]
fn outside_image_uses_the_half_open_pixel_convention() {
    use RejectReason::OutsideImage;
    let intrinsics = Intrinsics { fx: 100.0, fy: 100.0, cx: 49.5, cy: 24.5 };
    let camera = Camera::pinhole(100, 50, intrinsics, BrownConrady::default());
    // u = 100 x / z + 49.5 and v = 100 y / z + 24.5, at z = 1.
    let at = |u: f64, v: f64| why(&camera, (u - 49.5) / 100.0, (v - 24.5) / 100.0, 1.0);
    assert_eq!(at(-0.5, -0.5), None, "top-left corner of the top-left pixel is inside");
    assert_eq!(at(-0.5001, 3.0), Some(OutsideImage));
    assert_eq!(at(3.0, -0.5001), Some(OutsideImage));
    assert_eq!(at(99.5, 3.0), Some(OutsideImage), "u = width - 0.5 is outside");
    assert_eq!(at(3.0, 49.5), Some(OutsideImage), "v = height - 0.5 is outside");
    assert_eq!(at(99.4999, 49.4999), None);
    let projected = camera.project(DVec3::new(0.3, -0.1, 2.0)).expect("in view");
    assert_eq!(projected.pixel, DVec2::new(64.5, 19.5));
    assert_eq!(projected.depth_m, 2.0);
    assert_eq!(projected.range_m, DVec3::new(0.3, -0.1, 2.0).length());
}

#[test]
fn equirectangular_known_directions() {
    let camera = Camera::equirectangular(4000, 2000);
    let pixel = |p: DVec3| camera.project(p).map(|i| i.pixel).expect("projects");
    let close = |a: DVec2, b: DVec2| (a - b).abs().max_element() < 1e-9;
    assert!(close(pixel(DVec3::Z), DVec2::new(1999.5, 999.5)), "forward -> image centre");
    assert!(close(pixel(DVec3::X * 3.0), DVec2::new(2999.5, 999.5)), "right -> 3/4 width");
    assert!(close(pixel(-DVec3::X), DVec2::new(999.5, 999.5)), "left -> 1/4 width");
    assert!(close(pixel(DVec3::new(0.0, -1.0, 1.0)), DVec2::new(1999.5, 499.5)), "45 deg up");
    assert!(close(pixel(DVec3::new(0.0, 1.0, 1.0)), DVec2::new(1999.5, 1499.5)), "45 deg down");
    // At the poles the longitude is atan2 of two zeros: only v is defined.
    assert_eq!(pixel(DVec3::new(0.0, -1.0, 0.0)).y, -0.5, "up -> top edge");
    // Straight behind wraps to the left edge whatever the sign of x's zero.
    assert!(close(pixel(DVec3::new(0.0, 0.0, -1.0)), DVec2::new(-0.5, 999.5)), "behind, +0");
    assert!(close(pixel(DVec3::new(-0.0, 0.0, -1.0)), DVec2::new(-0.5, 999.5)), "behind, -0");
    let point = DVec3::new(1.0, -2.0, 2.0);
    let projected = camera.project(point).expect("projects");
    assert_eq!((projected.depth_m, projected.range_m), (3.0, 3.0));
}

#[test]
fn photogrammetric_iop_converts_to_opencv_intrinsics() {
    let iop = PhotogrammetricIop {
        principal_distance_mm: 35.0,
        principal_point_offset_mm: DVec2::new(0.12, -0.09),
        pixel_size_mm: 0.006,
        width_px: 6000,
        height_px: 4000,
    };
    let camera = Camera::from_photogrammetric_iop(&iop).expect("valid IOP");
    let CameraModel::Pinhole { intrinsics, distortion } = camera.model else { panic!("pinhole") };
    // fx = 35 / 0.006; cx = 3000 - 0.5 + 0.12 / 0.006; cy = 2000 - 0.5 + 0.09 / 0.006 (y up).
    let expected = [35.0 / 0.006, 35.0 / 0.006, 3019.5, 2014.5];
    let got = [intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy];
    for (g, e) in got.iter().zip(expected) {
        assert!((g - e).abs() < 1e-9, "IOP intrinsics {got:?} vs hand-computed {expected:?}");
    }
    assert_eq!(distortion, BrownConrady::default());
    assert_eq!((camera.width_px, camera.height_px), (6000, 4000));

    type Breaks = fn(&mut PhotogrammetricIop);
    let broken: [(&str, Breaks); 7] = [
        ("principal_distance_mm", |i| i.principal_distance_mm = 0.0),
        ("principal_distance_mm", |i| i.principal_distance_mm = f64::NAN),
        ("pixel_size_mm", |i| i.pixel_size_mm = -0.006),
        ("pixel_size_mm", |i| i.pixel_size_mm = f64::INFINITY),
        ("principal_point_offset_mm", |i| i.principal_point_offset_mm.y = f64::NAN),
        ("width_px", |i| i.width_px = 0),
        ("height_px", |i| i.height_px = 0),
    ];
    for (field, breaks) in broken {
        let mut bad = iop;
        breaks(&mut bad);
        match Camera::from_photogrammetric_iop(&bad) {
            Err(Error::InvalidInput(message)) => assert!(message.contains(field), "{message}"),
            other => panic!("{field}: expected InvalidInput, got {other:?}"),
        }
    }
}

#[test]
fn brown_conrady_from_opencv_accepts_4_5_8_coefficients_only() {
    let four = BrownConrady::from_opencv(&[0.1, 0.2, 0.3, 0.4]).expect("4");
    assert_eq!(four.to_opencv(), [0.1, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0]);
    let five = BrownConrady::from_opencv(&[0.1, 0.2, 0.3, 0.4, 0.5]).expect("5");
    assert_eq!(five.k3, 0.5);
    let eight = BrownConrady::from_opencv(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]).expect("8");
    assert_eq!((eight.k1, eight.k2, eight.p1, eight.p2), (1.0, 2.0, 3.0, 4.0));
    assert_eq!((eight.k3, eight.k4, eight.k5, eight.k6), (5.0, 6.0, 7.0, 8.0));
    for len in [0, 1, 3, 6, 7, 9, 12, 14] {
        assert!(
            matches!(BrownConrady::from_opencv(&vec![0.0; len]), Err(Error::InvalidInput(_))),
            "{len} coefficients should be InvalidInput"
        );
    }
    assert!(matches!(BrownConrady::from_opencv(&[0.0, f64::NAN, 0.0, 0.0]), Err(Error::InvalidInput(_))));
}
