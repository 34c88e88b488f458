//! Registration preprocessing: voxel downsampling (plain, weighted, with normals), PCA normals and
//! statistical outlier removal on hand-checkable clouds.

use georay::registration::{
    estimate_normals, remove_outliers_with_normals, remove_statistical_outliers, voxel_downsample,
    voxel_downsample_weighted, voxel_downsample_with_normals, NormalConfig, OutlierConfig,
};
use glam::DVec3;

#[test]
fn centroids_in_key_order() {
    let pts = [DVec3::new(0.1, 0.1, 0.1), DVec3::new(1.5, 0.0, 0.0), DVec3::new(0.3, 0.3, 0.3)];
    let out = voxel_downsample(&pts, 1.0).expect("valid input");
    assert_eq!(out.len(), 2);
    assert!((out[0] - DVec3::splat(0.2)).length() < 1e-12);
    assert!((out[1] - DVec3::new(1.5, 0.0, 0.0)).length() < 1e-12);
}

#[test]
fn weighted_downsampling_of_nested_voxels_is_the_raw_centroid() {
    // 0.5 m voxels nest in 1 m ones: the weighted coarse centroids equal the raw ones.
    let pts: Vec<DVec3> = (0..500)
        .map(|i| DVec3::new(f64::from(i % 17) * 0.13, f64::from(i % 23) * 0.11, f64::from(i % 7) * 0.3))
        .collect();
    let (fine, counts) = voxel_downsample_weighted(&pts, None, 0.5).expect("valid input");
    assert_eq!(counts.iter().sum::<u32>(), 500);
    let (coarse, coarse_counts) = voxel_downsample_weighted(&fine, Some(&counts), 1.0).expect("valid input");
    let direct = voxel_downsample(&pts, 1.0).expect("valid input");
    assert_eq!(coarse.len(), direct.len());
    assert_eq!(coarse_counts.iter().sum::<u32>(), 500);
    for (a, b) in coarse.iter().zip(&direct) {
        assert!((*a - *b).length() < 1e-12, "{a:?} vs {b:?}");
    }
    assert!(voxel_downsample_weighted(&pts, Some(&[1, 2]), 1.0).is_err());
}

#[test]
fn packed_and_wide_keys_give_the_same_centroids() {
    // Offsets beyond 2^20 voxels from the first point take the unpacked path; the order must
    // be the (ix, iy, iz) order either way.
    let near = [DVec3::new(0.5, -3.5, 2.5), DVec3::new(-7.5, 0.5, 0.5), DVec3::new(0.6, -3.4, 2.4)];
    let out = voxel_downsample(&near, 1.0).expect("valid input");
    assert_eq!(out, vec![DVec3::new(-7.5, 0.5, 0.5), (near[0] + near[2]) / 2.0]);
    let mut wide = near.to_vec();
    wide.push(DVec3::new(3.0e6, 0.0, 0.0));
    let out = voxel_downsample(&wide, 1.0).expect("valid input");
    assert_eq!(out, vec![DVec3::new(-7.5, 0.5, 0.5), (near[0] + near[2]) / 2.0, DVec3::new(3.0e6, 0.0, 0.0)]);
}

#[test]
fn normals_are_averaged_per_voxel() {
    let pts =
        [DVec3::new(0.1, 0.1, 0.0), DVec3::new(0.2, 0.1, 0.0), DVec3::new(0.3, 0.1, 0.0), DVec3::new(1.5, 0.0, 0.0)];
    let normals = [Some(DVec3::Z), Some(DVec3::X), None, None];
    let d = voxel_downsample_with_normals(&pts, Some(&[1, 3, 5, 1]), &normals, 1.0).expect("valid input");
    assert_eq!(d.weights, vec![9, 1]);
    let expected = DVec3::new(3.0, 0.0, 1.0).normalize();
    assert!(d.normals[0].is_some_and(|n| (n - expected).length() < 1e-12), "{:?}", d.normals);
    assert_eq!(d.normals[1], None, "no valid normal in the voxel");
    assert!(voxel_downsample_with_normals(&pts, None, &normals[..2], 1.0).is_err());
}

#[test]
fn plane_normal_faces_sensor() {
    let pts: Vec<DVec3> = (0..100).map(|i| DVec3::new((i % 10) as f64, (i / 10) as f64, -2.0)).collect();
    let normals = estimate_normals(&pts, &NormalConfig::default()).expect("valid input");
    assert_eq!(normals.len(), 100);
    for n in normals {
        let n = n.unwrap_or(DVec3::ZERO);
        assert!((n - DVec3::Z).length() < 1e-9, "{n:?}");
    }
}

#[test]
fn collinear_and_coincident_neighbourhoods_have_no_normal() {
    let line: Vec<DVec3> = (0..30).map(|i| DVec3::new(i as f64 * 0.1, 0.0, 0.0)).collect();
    let normals = estimate_normals(&line, &NormalConfig::default()).expect("valid input");
    assert!(normals.len() == 30 && normals.iter().all(Option::is_none), "{normals:?}");
    let same = vec![DVec3::ONE; 12];
    let normals = estimate_normals(&same, &NormalConfig::default()).expect("valid input");
    assert!(normals.len() == 12 && normals.iter().all(Option::is_none));
}

#[test]
fn isolated_points_are_removed_and_order_kept() {
    let mut pts: Vec<DVec3> = (0..400).map(|i| DVec3::new((i % 20) as f64 * 0.1, (i / 20) as f64 * 0.1, 0.0)).collect();
    pts.insert(37, DVec3::new(50.0, 0.0, 0.0));
    pts.push(DVec3::new(0.0, -40.0, 9.0));
    let kept = remove_statistical_outliers(&pts, &OutlierConfig::default()).expect("valid input");
    assert_eq!(kept.len(), 400);
    assert!(kept.iter().all(|p| p.length() < 10.0));
    assert_eq!(kept[37], DVec3::new(17.0 * 0.1, 0.1, 0.0), "input order kept");
}

#[test]
fn shared_pass_normals_equal_normals_of_the_kept_points() {
    // A wavy surface and a strict threshold, so many removed points sit in kept points' lists.
    let pts: Vec<DVec3> = (0..900)
        .map(|i| {
            let (u, v) = (f64::from(i % 30) * 0.2, f64::from(i / 30) * 0.2);
            let lift = if i % 7 == 0 { 0.15 } else { 0.0 };
            DVec3::new(u, v, (u * 0.7).sin() * 0.3 + (v * 0.4).cos() * 0.2 + lift)
        })
        .collect();
    let outliers = OutlierConfig { k_neighbours: 8, std_ratio: 0.3 };
    let normal_config = NormalConfig { sensor_origin_m: DVec3::new(3.0, 3.0, 10.0), ..NormalConfig::default() };
    let cleaned = remove_outliers_with_normals(&pts, &outliers, &normal_config).expect("valid input");
    let kept: Vec<DVec3> = cleaned.kept_indices.iter().map(|&i| pts[i as usize]).collect();
    assert_eq!(kept, remove_statistical_outliers(&pts, &outliers).expect("valid input"));
    assert!(kept.len() < 850 && kept.len() > 300, "{} kept", kept.len());
    let direct = estimate_normals(&kept, &normal_config).expect("valid input");
    assert_eq!(direct.len(), cleaned.normals.len());
    for (i, (a, b)) in cleaned.normals.iter().zip(&direct).enumerate() {
        match (a, b) {
            (Some(a), Some(b)) => assert!((*a - *b).length() < 1e-9, "point {i}: {a:?} vs {b:?}"),
            (None, None) => {}
            _ => panic!("point {i}: {a:?} vs {b:?}"),
        }
    }
}
