//! Association by time against a brute-force oracle (evo's linear-search rule: the first stamp of
//! least |difference|, accepted when <= max_diff), evo's shorter-drives rule and the offset's sign.

use georay::eval::{associate, nearest_stamps, AssociationKind, AssociationOptions, PoseMatrix};
use glam::DVec3;

use crate::common::Rng;
use crate::eval_four_dof::series;

/// evo's fallback for unsorted stamps: argmin over all of `long` (first on ties).
fn brute_force(short: &[f64], long: &[f64], max_diff: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (i, t) in short.iter().enumerate() {
        let mut best = 0;
        for (j, s) in long.iter().enumerate() {
            if (s - t).abs() < (long[best] - t).abs() {
                best = j;
            }
        }
        if (long[best] - t).abs() <= max_diff {
            out.push((i, best));
        }
    }
    out
}

#[test]
fn nearest_stamps_equals_brute_force_argmin() {
    let mut rng = Rng(3);
    for trial in 0..50 {
        let mut long: Vec<f64> = (0..200).map(|_| (rng.range(0.0, 10.0) * 100.0).round() / 100.0).collect();
        long.sort_by(f64::total_cmp);
        long.dedup();
        // Stamps on the grid make exact ties (midpoints) likely.
        let short: Vec<f64> = (0..80).map(|_| (rng.range(-0.5, 10.5) * 200.0).round() / 200.0).collect();
        let max_diff = [0.0, 0.005, 0.01, 0.05][trial % 4];
        assert_eq!(nearest_stamps(&short, &long, max_diff), brute_force(&short, &long, max_diff), "trial {trial}");
    }
}

fn poses(n: usize) -> Vec<PoseMatrix> {
    (0..n).map(|i| PoseMatrix::new(glam::DMat3::IDENTITY, DVec3::new(i as f64, 0.0, 0.0))).collect()
}

#[test]
fn the_shorter_trajectory_drives_and_the_offset_shifts_the_estimate() {
    // Reference at 10 Hz, estimate at 2 Hz stamped 0.3 s late.
    let ref_times: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let est_times: Vec<f64> = (0..20).map(|i| i as f64 * 0.5 + 0.3).collect();
    let reference = series("ref", Some(ref_times.clone()), poses(100));
    let estimate = series("est", Some(est_times.clone()), poses(20));
    let late = associate(&reference, &estimate, &AssociationOptions::default()).unwrap();
    assert_eq!(late.kind, AssociationKind::Time);
    assert_eq!(late.len(), 20, "the shorter estimate drives: each of its stamps finds a reference stamp");
    assert_eq!(late.reference[0].translation.x, 3.0, "0.3 s pairs with reference pose 3");
    // An offset of -0.3 s moves the estimate onto reference stamps 0, 5, 10, ...
    let options = AssociationOptions { est_offset_s: -0.3, ..Default::default() };
    let shifted = associate(&reference, &estimate, &options).unwrap();
    assert_eq!(shifted.len(), 20);
    for (k, p) in shifted.reference.iter().enumerate() {
        assert_eq!(p.translation.x, 5.0 * k as f64);
    }
    // With the reference the shorter one, it drives (and the offset is applied the same way).
    let dense = series("dense", Some((0..400).map(|i| i as f64 * 0.025).collect()), poses(400));
    let short_ref = series("ref", Some(est_times), poses(20));
    let a = associate(&short_ref, &dense, &AssociationOptions { est_offset_s: 0.3, ..Default::default() }).unwrap();
    assert_eq!(a.len(), 20);
    assert_eq!(a.est_indices[0], 0, "reference 0.3 s meets estimate 0.0 s + 0.3 s");
}
