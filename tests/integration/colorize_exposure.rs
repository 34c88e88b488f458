//! Exposure differences between images: the simulator scales each image by a known gain
//! (ground_truth/image_exposure.csv); colourised points then carry their image's gain, and
//! `normalize_exposure` must shrink the spread of those gains across images (the seams).

use std::collections::BTreeMap;

use georay::fusion::colorize::{colorize_file, ColorizeOptions, IMAGE_ID_FIELD};
use georay::fusion::colorize_blend::UNCOLORED_IMAGE_ID;
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::sensors::project_trajectory;
use georay::gpu::ResolvedBackend;
use georay::io::{read_point_cloud, ExtraValues, PointChunk};
use georay::project::Project;
use georay::sim::{generate, SimConfig};

const EXPOSURE_SIGMA: f64 = 0.3;
/// Images with fewer bright, coloured points than this are left out of the per-image statistics.
const MIN_POINTS_PER_IMAGE: usize = 200;

fn luma(rgb: [u16; 3]) -> f64 {
    0.299 * f64::from(rgb[0]) + 0.587 * f64::from(rgb[1]) + 0.114 * f64::from(rgb[2])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn std_dev(v: &[f64]) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

/// Per image id: the median of ln(coloured luma / true luma) over its bright points.
fn log_gain_per_image(out: &PointChunk, truth: &PointChunk) -> BTreeMap<u32, f64> {
    let ids = match out.extra.iter().find(|f| f.name == IMAGE_ID_FIELD).map(|f| &f.values) {
        Some(ExtraValues::U32(v)) => v.clone(),
        other => panic!("no u32 image_id field: {other:?}"),
    };
    let (rgb, true_rgb) = (out.rgb_u16.as_ref().unwrap(), truth.rgb_u16.as_ref().unwrap());
    let mut ratios: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
    for ((&id, &c), &t) in ids.iter().zip(rgb).zip(true_rgb) {
        // Bright truth only: clamping at 0 and 8-bit rounding distort the ratio of dark colours.
        if id != UNCOLORED_IMAGE_ID && luma(t) > 12_000.0 && luma(c) > 0.0 && luma(c) < 60_000.0 {
            ratios.entry(id).or_default().push((luma(c) / luma(t)).ln());
        }
    }
    ratios.into_iter().filter(|(_, r)| r.len() >= MIN_POINTS_PER_IMAGE).map(|(id, r)| (id, median(r))).collect()
}

#[test]
fn exposure_gains_show_as_seams_and_normalisation_shrinks_them() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let cfg = SimConfig {
        length_m: 60.0,
        image_size_px: [320, 200],
        image_exposure_sigma: EXPOSURE_SIGMA,
        kitti_sequence: false,
        ..SimConfig::default()
    };
    generate(&cfg, root, &mut |_| {}).unwrap();
    let project = Project::load(&root.join("project.toml")).unwrap();
    let catalogue = ImageCatalog::for_colorize(&project, &project_trajectory(&project).unwrap()).unwrap();
    // The simulator's gains, by (camera, image file).
    let csv = std::fs::read_to_string(root.join("ground_truth/image_exposure.csv")).unwrap();
    let gains: BTreeMap<(String, String), f64> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            ((f[0].to_string(), f[1].to_string()), f[2].parse().unwrap())
        })
        .collect();
    assert_eq!(gains.len(), catalogue.images.len());
    let true_log_gain = |id: u32| {
        let im = &catalogue.images[id as usize];
        gains[&(catalogue.cameras[im.camera_index].name.clone(), im.image.clone())].ln()
    };
    let truth = read_point_cloud(&root.join("ground_truth/vlp16_truth.laz")).unwrap();
    let run = |normalize_exposure: bool, name: &str| {
        let options = ColorizeOptions { normalize_exposure, ..ColorizeOptions::default() };
        colorize_file(
            &project,
            &root.join("lidar/vlp16.laz"),
            &root.join(name),
            &options,
            ResolvedBackend::cpu(),
            &mut |_, _| {},
        )
        .unwrap();
        log_gain_per_image(&read_point_cloud(&root.join(name)).unwrap(), &truth)
    };

    let raw = run(false, "raw.laz");
    assert!(raw.len() >= 10, "only {} images with enough points", raw.len());
    // Without normalisation each image's points carry that image's gain: the colour ratio is the
    // simulator's gain (bilinear blur and 8-bit rounding leave a few per cent).
    let worst = raw.iter().map(|(&id, &g)| (g - true_log_gain(id)).abs()).fold(0.0, f64::max);
    assert!(worst < 0.05, "measured vs simulated log gain differs by up to {worst:.3}");
    let raw_spread = std_dev(&raw.values().copied().collect::<Vec<_>>());
    assert!(raw_spread > 0.15, "gain spread across images {raw_spread:.3}: the seams should show");

    let normalized = run(true, "normalized.laz");
    let norm_spread = std_dev(&normalized.values().copied().collect::<Vec<_>>());
    eprintln!("per-image log-gain spread: raw {raw_spread:.3}, normalised {norm_spread:.3}");
    assert!(norm_spread < 0.35 * raw_spread, "normalised spread {norm_spread:.3} vs raw {raw_spread:.3}");
}

/// `solve_exposure`: the least-squares gains match the simulator's (each relative to the
/// geometric mean of the solved images) within 3 %, and the coloured points' per-image gain
/// spread all but vanishes.
#[test]
fn least_squares_exposure_recovers_the_simulated_gains() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let cfg = SimConfig {
        length_m: 40.0,
        image_size_px: [320, 200],
        image_exposure_sigma: 0.2,
        kitti_sequence: false,
        ..SimConfig::default()
    };
    generate(&cfg, root, &mut |_| {}).unwrap();
    let project = Project::load(&root.join("project.toml")).unwrap();
    let csv = std::fs::read_to_string(root.join("ground_truth/image_exposure.csv")).unwrap();
    let gains: BTreeMap<String, f64> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (format!("{}/{}", f[0], f[1]), f[2].parse().unwrap())
        })
        .collect();
    let truth = read_point_cloud(&root.join("ground_truth/vlp16_truth.laz")).unwrap();
    let run = |solve_exposure: bool, name: &str| {
        let options = ColorizeOptions { solve_exposure, ..ColorizeOptions::default() };
        let input = root.join("lidar/vlp16.laz");
        let s = colorize_file(&project, &input, &root.join(name), &options, ResolvedBackend::cpu(), &mut |_, _| {})
            .unwrap();
        (s, log_gain_per_image(&read_point_cloud(&root.join(name)).unwrap(), &truth))
    };
    let (summary, solved) = run(true, "solved.laz");
    let solution = summary.exposure.expect("exposure solution in the summary");
    let ids: Vec<usize> = (0..solution.gains.len()).filter(|&i| solution.solved[i]).collect();
    assert!(ids.len() * 10 >= solution.gains.len() * 9, "{} of {} images solved", ids.len(), solution.gains.len());
    let mean = |f: &dyn Fn(usize) -> f64| ids.iter().map(|&i| f(i)).sum::<f64>() / ids.len() as f64;
    let true_log = |i: usize| gains[&solution.images[i]].ln();
    let (mean_true, mean_solved) = (mean(&true_log), mean(&|i| solution.gains[i].ln()));
    let worst = ids
        .iter()
        .map(|&i| ((solution.gains[i].ln() - mean_solved) - (true_log(i) - mean_true)).abs())
        .fold(0.0, f64::max);
    eprintln!("{} images solved, worst log-gain error {worst:.4}", ids.len());
    assert!(worst < 0.03, "recovered gain off by up to {:.1} %", 100.0 * worst);
    let (_, raw) = run(false, "raw.laz");
    let spread = |m: &BTreeMap<u32, f64>| std_dev(&m.values().copied().collect::<Vec<_>>());
    eprintln!("per-image log-gain spread of the colours: raw {:.3}, solved {:.3}", spread(&raw), spread(&solved));
    assert!(spread(&solved) < 0.25 * spread(&raw), "solved {:.3} vs raw {:.3}", spread(&solved), spread(&raw));
}
