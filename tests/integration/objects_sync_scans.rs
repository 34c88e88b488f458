//! The synchronised scans read in one bounded streaming pass: every window holds exactly the
//! points within +-window of its time (checked against selecting from all points at once), the
//! points held at once stay near one window's worth, and a file whose points are out of time order
//! falls back to holding the windows and still gives the same windows.

use georay::io::{read_point_cloud, write_point_cloud};
use georay::objects::sync_scans::{for_each_synchronised_scan, SyncStats};
use georay::project::Project;
use glam::DVec3;

/// Windows of +-20 ms (a fifth of a revolution), 60 ms apart.
const HALF_WINDOW_S: f64 = 0.02;

fn windows(project: &Project, times: &[f64], chunk_points: usize) -> (Vec<Vec<DVec3>>, SyncStats) {
    let mut out = vec![Vec::new(); times.len()];
    let mut calls = 0;
    let stats = for_each_synchronised_scan(project, times, HALF_WINDOW_S, chunk_points, |k, points| {
        calls += 1;
        assert_eq!(points.positions_m.len(), points.times_s.len());
        assert!(points.times_s.iter().all(|t| (t - times[k]).abs() <= HALF_WINDOW_S + 1e-9));
        out[k] = points.positions_m;
        Ok(())
    })
    .unwrap();
    assert!(calls >= times.len());
    (out, stats)
}

fn sorted(mut v: Vec<DVec3>) -> Vec<[f64; 3]> {
    v.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).then(a.z.total_cmp(&b.z)));
    v.into_iter().map(|p| p.to_array()).collect()
}

#[test]
fn objects_sync_scans_are_bounded_and_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = crate::common::tiny_sim(tmp.path());
    let project = Project::load(&sim.join("project.toml")).unwrap();
    let all = read_point_cloud(&sim.join("lidar/vlp16.laz")).unwrap();
    let point_times = all.gps_time_s.clone().unwrap();
    let (t0, t1) = (point_times[0], point_times[point_times.len() - 1]);
    // Windows every 60 ms, two images 10 ms apart (overlapping windows), one past the end.
    let mut times: Vec<f64> = (0..((t1 - t0) / 0.06) as usize).map(|k| t0 + 0.03 + 0.06 * k as f64).collect();
    times.push(times[3] + 0.01);
    times.push(t1 + 1.0);
    times.sort_by(f64::total_cmp);
    let expected: Vec<Vec<[f64; 3]>> = times
        .iter()
        .map(|&ti| {
            sorted(
                all.positions_m
                    .iter()
                    .zip(&point_times)
                    // The reader's test: t - H <= ti <= t + H.
                    .filter(|(_, &t)| ti >= t - HALF_WINDOW_S && ti <= t + HALF_WINDOW_S)
                    .map(|(p, _)| *p)
                    .collect(),
            )
        })
        .collect();
    assert!(expected.last().unwrap().is_empty() && expected[3].len() > 100);
    let (got, stats) = windows(&project, &times, 2000);
    assert!(!stats.unordered_fallback);
    for (k, (g, e)) in got.into_iter().zip(&expected).enumerate() {
        assert_eq!(&sorted(g), e, "window {k}");
    }
    let largest = expected.iter().map(Vec::len).max().unwrap() as u64;
    assert_eq!(stats.points_in_windows, expected.iter().map(|e| e.len() as u64).sum::<u64>());
    // Held at once: the windows one chunk spans, not all of them.
    assert!(
        stats.peak_points_held <= 2 * largest + 2000 && stats.peak_points_held * 3 < stats.points_in_windows,
        "{stats:?} (largest window {largest})"
    );

    // The same points in reverse time order: the fallback, the same windows.
    let mut reversed = all.clone();
    reversed.positions_m.reverse();
    reversed.gps_time_s.as_mut().unwrap().reverse();
    reversed.intensity = None;
    write_point_cloud(&sim.join("lidar/reversed.laz"), &reversed).unwrap();
    let toml = std::fs::read_to_string(sim.join("project.toml")).unwrap().replace("vlp16.laz", "reversed.laz");
    std::fs::write(sim.join("reversed.toml"), toml).unwrap();
    let project = Project::load(&sim.join("reversed.toml")).unwrap();
    let (got, stats) = windows(&project, &times, 2000);
    assert!(stats.unordered_fallback, "{stats:?}");
    // (Rewritten through the LAS quantisation: the same points to the millimetre.)
    for (k, (g, e)) in got.into_iter().zip(&expected).enumerate() {
        assert_eq!(g.len(), e.len(), "reversed: window {k}");
        let sum: DVec3 = g.iter().copied().sum();
        let expected_sum: DVec3 = e.iter().map(|p| DVec3::from_array(*p)).sum();
        assert!(sum.distance(expected_sum) <= 1e-3 * (e.len() as f64 + 1.0), "reversed: window {k}");
    }
}
