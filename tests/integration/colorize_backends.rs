//! Colorize's fast CPU paths against the plain ones: per-image bin culling must keep every point
//! that projects into the image (same projections, bit for bit), and the separable depth splat
//! must give the `splat_depth` twin's exact bits.

use crate::common::Rng;
use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::depth_map::{splat_projected_cpu, splat_projected_sloped, BinnedPoints, ImageView};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use glam::{DQuat, DVec3};

fn camera() -> Camera {
    let d = BrownConrady::from_opencv(&[-0.12, 0.03, 0.0004, -0.0002, 0.0]).unwrap();
    Camera::pinhole(641, 401, Intrinsics { fx: 450.0, fy: 450.0, cx: 320.3, cy: 200.6 }, d)
}

/// Camera at UTM-sized coordinates looking along world +y.
fn camera_from_world() -> Pose {
    let world_from_camera =
        Pose::new(DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2), DVec3::new(500_000.0, 4_000_000.0, 100.0));
    world_from_camera.inverse()
}

/// Points all around the camera (most outside the frustum), plus some non-finite ones.
fn cloud(n: usize) -> Vec<DVec3> {
    let mut rng = Rng(7);
    let centre = DVec3::new(500_000.0, 4_000_000.0, 100.0);
    (0..n)
        .map(|i| {
            if i % 997 == 5 {
                return DVec3::new(f64::NAN, 0.0, 0.0);
            }
            centre + DVec3::new(rng.range(-60.0, 60.0), rng.range(-60.0, 60.0), rng.range(-20.0, 20.0))
        })
        .collect()
}

#[test]
fn colorize_bin_culling_keeps_every_point_in_view_with_identical_projection() {
    let (cam, pose) = (camera(), camera_from_world());
    for n in [1, 1000, 300_000] {
        let points = cloud(n);
        let full = project_world_points(None, &cam, &pose, &points).unwrap();
        let binned = BinnedPoints::new(&points);
        assert_eq!(binned.positions_m.len(), n);
        let view = ImageView::new(&cam, &pose).unwrap();
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        let kept = view.project_bins(None, &binned, &mut scratch, &mut out).unwrap();
        let mut seen = vec![false; n];
        for &(b, offset) in &kept {
            let bin = binned.bins[b];
            for (k, p) in out[offset..offset + bin.end - bin.start].iter().enumerate() {
                let i = binned.order[bin.start + k] as usize;
                assert_eq!(*p, full[i], "point {i}");
                seen[i] = true;
            }
        }
        let in_view = full.iter().filter(|p| p.code == 0).count();
        let missed = full.iter().zip(&seen).filter(|(p, s)| p.code == 0 && !**s).count();
        assert_eq!(missed, 0, "n = {n}: {missed} of {in_view} points in view were culled");
        if n == 300_000 {
            assert!(out.len() < n / 2, "culling kept {} of {n} points", out.len());
        }
    }
}

#[test]
fn colorize_separable_splat_matches_splat_depth_twin_bits() {
    let (cam, pose) = (camera(), camera_from_world());
    for n in [1, 777, 300_000] {
        let projected = project_world_points(None, &cam, &pose, &cloud(n)).unwrap();
        for (r, g) in [(0, 0.0), (1, 0.0), (3, 0.0), (3, 0.048), (4, 0.3)] {
            let twin = splat_projected_sloped(None, &cam, &projected, r, g).unwrap();
            let fast = splat_projected_cpu(&cam, &projected, r, g).unwrap();
            assert!(twin == fast, "n = {n}, r = {r}, growth {g}: separable splat differs from the twin");
        }
    }
}
