//! Backprojection across several datasets: two drives of the same corridor (different times, as two
//! survey dates) are searched together and each contributes its own images.

use std::process::Command;

use georay::sim::{generate, SimConfig};

#[test]
fn backproject_searches_every_dataset_given() {
    let dir = tempfile::tempdir().unwrap();
    let mut projects = Vec::new();
    for (k, start_time_s) in [(0, 302_400.0), (1, 388_800.0)] {
        let cfg = SimConfig {
            length_m: 30.0,
            image_size_px: [96, 60],
            kitti_sequence: false,
            start_time_s,
            ..Default::default()
        };
        let out = dir.path().join(format!("drive{k}"));
        projects.push(generate(&cfg, &out, &mut |_| {}).unwrap().project);
    }
    // A point on the road 12 m along the corridor, seen by both drives.
    let run = |paths: &[std::path::PathBuf]| {
        let out = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("backproject")
            .args(paths)
            .args(["--point", "12,-1.75,0", "--json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let single = run(&projects[..1]);
    let both = run(&projects);
    let hits = |v: &serde_json::Value| v["hits"].as_array().unwrap().clone();
    let (one, two) = (hits(&single), hits(&both));
    assert!(!one.is_empty(), "the first drive sees the point: {single}");
    assert_eq!(two.len(), 2 * one.len(), "the same corridor driven twice doubles the hits: {both}");
    let cameras: Vec<&str> = two.iter().map(|h| h["camera"].as_str().unwrap()).collect();
    assert!(cameras.iter().any(|c| c.starts_with("sim_corridor/")), "{cameras:?}");
    assert!(cameras.iter().any(|c| c.starts_with("sim_corridor#1/")), "{cameras:?}");
    // Sorted by distance from the camera.
    let d: Vec<f64> = two.iter().map(|h| h["distance_m"].as_f64().unwrap()).collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]), "{d:?}");
}
