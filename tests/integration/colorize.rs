//! Colorize on the simulated corridor, scored against simulator truth: true-colour rate overall and
//! for points hidden from some camera, and the painted-through rate with vs without the depth test.

use georay::fusion::colorize::{colorize_file, ColorizeOptions, ColorizeSummary, IMAGE_ID_FIELD, VIEW_COUNT_FIELD};
use georay::fusion::colorize_blend::{ColorPolicy, UNCOLORED_IMAGE_ID};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::sensors::project_trajectory;
use georay::gpu::ResolvedBackend;
use georay::io::{read_point_cloud, ExtraValues, PointChunk};
use georay::project::Project;
use georay::sim::primitives::Ray;
use georay::sim::{build_world, generate, SimConfig, World};

/// A point has its true colour when every channel is within this of the truth (8-bit units):
/// bilinear sampling blurs the 0.3-0.5 speckle of the materials across pixel footprints.
const COLOR_TOL_8BIT: f64 = 40.0;
/// A surface nearer than the point by more than this along the camera ray hides it, metres.
const OCCLUSION_MARGIN_M: f64 = 0.25;
/// Evaluate every n-th point (ray casts against the scene are the cost).
const EVAL_STRIDE: usize = 7;

#[derive(Debug, Default)]
struct Accuracy {
    evaluated: usize,
    colored: usize,
    true_color: usize,
    /// Points hidden from at least one in-view image of the time window.
    occluded_somewhere: usize,
    occluded_somewhere_true_color: usize,
    /// Coloured points whose colour image cannot see them (an occluder is nearer).
    painted_through: usize,
}

impl Accuracy {
    fn true_color_rate(&self) -> f64 {
        self.true_color as f64 / self.evaluated.max(1) as f64
    }
    fn occluded_true_color_rate(&self) -> f64 {
        self.occluded_somewhere_true_color as f64 / self.occluded_somewhere.max(1) as f64
    }
    fn painted_through_rate(&self) -> f64 {
        self.painted_through as f64 / self.colored.max(1) as f64
    }
}

fn u32_field(chunk: &PointChunk, name: &str) -> Vec<u32> {
    match &chunk.extra_field(name).unwrap_or_else(|| panic!("no {name} field")).values {
        ExtraValues::U32(v) => v.clone(),
        other => panic!("{name} is {other:?}"),
    }
}

/// Whether the scene hides `point` from a camera at `centre` (a surface nearer by the margin).
fn hidden(world: &World, centre: glam::DVec3, point: glam::DVec3) -> bool {
    let to = point - centre;
    let dist = to.length();
    let ray = Ray { origin: centre, direction: to / dist };
    world.scene.cast(&ray, 1e-3, dist - OCCLUSION_MARGIN_M - 0.01 * dist).is_some()
}

fn evaluate(world: &World, catalogue: &ImageCatalog, out: &PointChunk, truth: &PointChunk, window_s: f64) -> Accuracy {
    let ids = u32_field(out, IMAGE_ID_FIELD);
    let rgb = out.rgb_u16.as_ref().expect("output has RGB");
    let true_rgb = truth.rgb_u16.as_ref().expect("truth has RGB");
    let times = truth.gps_time_s.as_ref().expect("truth has time");
    let centres: Vec<glam::DVec3> =
        catalogue.images.iter().map(|im| im.camera_from_world.inverse().translation).collect();
    let mut acc = Accuracy::default();
    for i in (0..out.len()).step_by(EVAL_STRIDE) {
        let p = truth.positions_m[i];
        acc.evaluated += 1;
        let correct = ids[i] != UNCOLORED_IMAGE_ID
            && (0..3)
                .all(|c| (f64::from(rgb[i][c]) / 257.0 - f64::from(true_rgb[i][c]) / 257.0).abs() <= COLOR_TOL_8BIT);
        let occluded_somewhere = catalogue.images.iter().enumerate().any(|(k, im)| {
            (im.trajectory_time_s - times[i]).abs() <= window_s
                && catalogue.cameras[im.camera_index].camera.project(im.camera_from_world.transform_point(p)).is_ok()
                && hidden(world, centres[k], p)
        });
        acc.true_color += usize::from(correct);
        if occluded_somewhere {
            acc.occluded_somewhere += 1;
            acc.occluded_somewhere_true_color += usize::from(correct);
        }
        if ids[i] != UNCOLORED_IMAGE_ID {
            acc.colored += 1;
            acc.painted_through += usize::from(hidden(world, centres[ids[i] as usize], p));
        }
    }
    acc
}

struct Fixture {
    _dir: tempfile::TempDir,
    root: std::path::PathBuf,
    cfg: SimConfig,
}

fn corridor() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let cfg = SimConfig { length_m: 60.0, kitti_sequence: false, ..SimConfig::default() };
    generate(&cfg, dir.path(), &mut |_| {}).unwrap();
    Fixture { root: dir.path().to_path_buf(), _dir: dir, cfg }
}

fn run(fx: &Fixture, options: &ColorizeOptions, name: &str) -> (ColorizeSummary, PointChunk) {
    let project = Project::load(&fx.root.join("project.toml")).unwrap();
    let out = fx.root.join(name);
    let summary = colorize_file(
        &project,
        &fx.root.join("lidar/vlp16.laz"),
        &out,
        options,
        ResolvedBackend::cpu(),
        &mut |_, _| {},
    )
    .unwrap();
    (summary, read_point_cloud(&out).unwrap())
}

fn score(fx: &Fixture, out: &PointChunk, window_s: f64) -> Accuracy {
    let project = Project::load(&fx.root.join("project.toml")).unwrap();
    let catalogue = ImageCatalog::for_colorize(&project, &project_trajectory(&project).unwrap()).unwrap();
    let truth = read_point_cloud(&fx.root.join("ground_truth/vlp16_truth.laz")).unwrap();
    assert_eq!(truth.len(), out.len());
    evaluate(&build_world(&fx.cfg), &catalogue, out, &truth, window_s)
}

#[test]
fn colorize_depth_test_stops_painting_through_vs_naive() {
    let fx = corridor();
    let base = ColorizeOptions { chunk_points: 200_000, ..ColorizeOptions::default() };
    let naive_options = ColorizeOptions { depth_test: false, ..base.clone() };
    let (with_summary, with_depth) = run(&fx, &base, "with_depth.laz");
    let (_, naive) = run(&fx, &naive_options, "naive.laz");
    let w = score(&fx, &with_depth, base.time_window_s);
    let n = score(&fx, &naive, base.time_window_s);
    eprintln!("summary with depth test: {}", serde_json::to_string(&with_summary).unwrap());
    eprintln!(
        "with depth test: true colour {:.4}, occluded-somewhere true colour {:.4} ({} pts), painted through {:.5}, coloured {}/{}",
        w.true_color_rate(), w.occluded_true_color_rate(), w.occluded_somewhere, w.painted_through_rate(), w.colored, w.evaluated
    );
    eprintln!(
        "naive:           true colour {:.4}, occluded-somewhere true colour {:.4} ({} pts), painted through {:.5}, coloured {}/{}",
        n.true_color_rate(), n.occluded_true_color_rate(), n.occluded_somewhere, n.painted_through_rate(), n.colored, n.evaluated
    );
    assert!(with_summary.points_colored > 0 && with_summary.images_used > 0);
    assert!(
        w.painted_through_rate() <= 0.01,
        "painted-through rate with depth test {} > 1 %",
        w.painted_through_rate()
    );
    assert!(
        n.painted_through_rate() >= 5.0 * w.painted_through_rate().max(1e-3),
        "naive {} vs depth {}",
        n.painted_through_rate(),
        w.painted_through_rate()
    );
    assert!(w.occluded_true_color_rate() > n.occluded_true_color_rate(), "depth test must help occluded points");
}

#[test]
fn colorize_uncolored_points_keep_the_documented_state() {
    let fx = corridor();
    let (summary, out) =
        run(&fx, &ColorizeOptions { policy: ColorPolicy::Weighted, ..ColorizeOptions::default() }, "w.las");
    let ids = u32_field(&out, IMAGE_ID_FIELD);
    let views = match &out.extra_field(VIEW_COUNT_FIELD).unwrap().values {
        ExtraValues::U16(v) => v.clone(),
        other => panic!("{other:?}"),
    };
    let rgb = out.rgb_u16.as_ref().unwrap();
    let uncolored = ids.iter().filter(|&&id| id == UNCOLORED_IMAGE_ID).count() as u64;
    assert_eq!(uncolored, summary.points_uncolored);
    assert_eq!(summary.points_in, out.len() as u64);
    for i in 0..out.len() {
        assert_eq!(ids[i] == UNCOLORED_IMAGE_ID, views[i] == 0, "point {i}");
        if ids[i] == UNCOLORED_IMAGE_ID {
            assert_eq!(rgb[i], [0, 0, 0], "point {i}");
        }
    }
}

#[test]
fn colorize_medoid_keeps_the_three_nearest_views_and_outvotes_an_odd_one() {
    use georay::fusion::colorize_blend::{NearestViews, Observation};
    let obs = |image_id: u32, range_m: f64, rgb: [f32; 3]| Observation {
        image_id,
        rgb,
        time_gap_s: None,
        range_m,
        off_axis_rad: 0.0,
    };
    let mut v = NearestViews::default();
    assert_eq!(v.medoid(), None, "no view, no colour");
    // The nearest view sees a pole's edge (odd colour); two others agree; a fourth is too far. The
    // medoid is the agreeing view nearer the odd one: summed L1 332 vs 337 (and 655 for the odd one).
    v.add(&obs(0, 9.0, [100.0, 100.0, 100.0]));
    v.add(&obs(1, 30.0, [0.0, 0.0, 0.0]));
    v.add(&obs(2, 5.0, [250.0, 10.0, 10.0]));
    v.add(&obs(3, 11.0, [104.0, 98.0, 101.0]));
    assert_eq!(v.medoid(), Some((3, [104.0, 98.0, 101.0])), "the far view is dropped, the odd one outvoted");
    // Two views: the nearer wins the tie.
    let mut two = NearestViews::default();
    two.add(&obs(7, 20.0, [1.0, 2.0, 3.0]));
    two.add(&obs(8, 10.0, [9.0, 9.0, 9.0]));
    assert_eq!(two.medoid(), Some((8, [9.0, 9.0, 9.0])));
    // Views whose depth map lacks the point's scan time rank after every view whose map has it,
    // however near: here the two nearest are out of the occluder window and the kept three are
    // the in-window ones (4, 5, 6; summed L1 122, 120, 238), so the odd colour cannot be chosen.
    let mut ranked = NearestViews::default();
    ranked.add_ranked(&obs(4, 25.0, [50.0, 50.0, 50.0]), true);
    ranked.add_ranked(&obs(9, 3.0, [200.0, 0.0, 0.0]), false);
    ranked.add_ranked(&obs(5, 30.0, [52.0, 50.0, 50.0]), true);
    ranked.add_ranked(&obs(10, 4.0, [200.0, 0.0, 0.0]), false);
    ranked.add_ranked(&obs(6, 40.0, [90.0, 90.0, 90.0]), true);
    assert_eq!(ranked.medoid(), Some((5, [52.0, 50.0, 50.0])), "in-window views first, then the nearest");
    // With fewer than three in-window views the out-of-window ones fill up, nearest first.
    let mut few = NearestViews::default();
    few.add_ranked(&obs(1, 20.0, [10.0, 10.0, 10.0]), true);
    few.add_ranked(&obs(2, 5.0, [12.0, 10.0, 10.0]), false);
    few.add_ranked(&obs(3, 2.0, [14.0, 10.0, 10.0]), false);
    few.add_ranked(&obs(4, 9.0, [99.0, 99.0, 99.0]), false);
    assert_eq!(few.medoid(), Some((2, [12.0, 10.0, 10.0])), "in-window 1, then the out-of-window 3 and 2");
}

#[test]
fn colorize_medoid_policy_paints_through_no_more_than_nearest_distance() {
    let fx = corridor();
    let base = ColorizeOptions { chunk_points: 200_000, ..ColorizeOptions::default() };
    assert_eq!(base.policy, ColorPolicy::Medoid, "medoid is the default");
    let (_, medoid) = run(&fx, &base, "medoid.laz");
    let nearest = ColorizeOptions { policy: ColorPolicy::NearestDistance, ..base.clone() };
    let (_, near) = run(&fx, &nearest, "nearest.laz");
    let (m, n) = (score(&fx, &medoid, base.time_window_s), score(&fx, &near, base.time_window_s));
    eprintln!(
        "painted through: medoid {:.5}, nearest distance {:.5}",
        m.painted_through_rate(),
        n.painted_through_rate()
    );
    assert_eq!(m.colored, n.colored, "the policy changes colours, not which points are coloured");
    assert!(m.painted_through_rate() <= n.painted_through_rate(), "medoid paints through more than one view");
}
