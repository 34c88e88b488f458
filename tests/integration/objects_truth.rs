//! The object map against exact truth: the simulator's corridor (positions within 0.3 m per class,
//! one confirmed object per true object seen at least twice with LiDAR support, GPU = CPU, the
//! GeoJSON through the geodesy) and the real KITTI frames (errors against the labels' 3D centres).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use georay::fusion::sensors::project_trajectory;
use georay::geometry::geodesy::{Geodetic, LocalEnu};
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::objects::detections_load::{load_detections, LoadOptions};
use georay::objects::kitti_frames::{kitti_errors, kitti_frame_ids, label_detections, observe_kitti};
use georay::objects::project_run::{observe_project, ObserveOptions};
use georay::project::Project;
use serde_json::Value;

/// The design's bound on every class's position error, metres.
const MAX_ERROR_M: f64 = 0.3;
/// Observations within this of a true object are attributed to it, metres.
const ATTRIBUTION_M: f64 = 1.0;

/// An 80 m corridor (one traffic light, trees, poles, hydrants), simulated once per test binary.
fn sim_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep().join("sim");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
            .args(["sim", "--length-m", "80", "--no-kitti", "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "sim: {}", String::from_utf8_lossy(&out.stderr));
        dir
    })
}

struct Truth {
    class: String,
    position: [f64; 3],
    vertical_axis: bool,
}

fn truth(sim: &Path) -> Vec<Truth> {
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("ground_truth/object_map_truth.json")).unwrap())
            .unwrap();
    v["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| Truth {
            class: o["class"].as_str().unwrap().into(),
            position: [0, 1, 2].map(|k| o["position_m"][k].as_f64().unwrap()),
            vertical_axis: o["anchor"] == "vertical_axis",
        })
        .collect()
}

fn error_m(t: &Truth, p: [f64; 3]) -> f64 {
    let dz = if t.vertical_axis { 0.0 } else { p[2] - t.position[2] };
    ((p[0] - t.position[0]).powi(2) + (p[1] - t.position[1]).powi(2) + dz * dz).sqrt()
}

fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines.map(|l| header.iter().zip(l.split(',')).map(|(h, v)| (h.to_string(), v.to_string())).collect()).collect()
}

fn xyz(row: &BTreeMap<String, String>, prefix: &str) -> [f64; 3] {
    ["x", "y", "z"].map(|a| row[&format!("{prefix}{a}")].parse().unwrap())
}

#[test]
fn objects_sim_map_within_tolerance_and_count_matches_truth() {
    let sim = sim_dir();
    let out = sim.parent().unwrap().join("objects_out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("objects")
        .arg(sim.join("project.toml"))
        .arg("--detections")
        .arg(sim.join("detections"))
        .args(["--backend", "cpu", "--no-views", "--frame-origin", "45,7,250", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "objects: {}", String::from_utf8_lossy(&run.stderr));
    let truth = truth(sim);
    let objects: Vec<_> = csv_rows(&out.join("objects.csv")).into_iter().filter(|r| r["confirmed"] == "true").collect();
    let observations: Vec<_> =
        csv_rows(&out.join("observations.csv")).into_iter().filter(|r| r["status"] == "ok").collect();
    for class in ["tree", "pole", "traffic_light", "hydrant"] {
        let truths: Vec<&Truth> = truth.iter().filter(|t| t.class == class).collect();
        // True objects with at least two supported observations attributed to them.
        let mut attributed = vec![0usize; truths.len()];
        for o in observations.iter().filter(|o| o["class"] == class) {
            let p = xyz(o, "corrected_world_");
            if let Some((k, _)) = truths
                .iter()
                .enumerate()
                .map(|(k, t)| (k, error_m(t, p)))
                .filter(|(_, e)| *e < ATTRIBUTION_M)
                .min_by(|a, b| a.1.total_cmp(&b.1))
            {
                attributed[k] += 1;
            }
        }
        let expected = attributed.iter().filter(|&&n| n >= 2).count();
        let mine: Vec<_> = objects.iter().filter(|o| o["class"] == class).collect();
        let mut matched = std::collections::BTreeSet::new();
        for o in &mine {
            let p = xyz(o, "");
            let (k, e) =
                truths.iter().enumerate().map(|(k, t)| (k, error_m(t, p))).min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
            assert!(
                e <= MAX_ERROR_M,
                "{class} object at {p:?}: {e:.3} m from the nearest true {class} (bound {MAX_ERROR_M} m)"
            );
            assert!(
                matched.insert(k),
                "{class}: two confirmed objects for one true object at {:?}",
                truths[k].position
            );
        }
        assert_eq!(
            mine.len(),
            expected,
            "{class}: {} confirmed objects, {expected} true objects seen twice with LiDAR support",
            mine.len()
        );
        assert!(expected > 0 || class == "hydrant", "{class}: the corridor should map at least one");
    }
    // The GeoJSON holds the confirmed objects at the geodetic positions of their mapping-frame xyz.
    let geojson: Value = serde_json::from_str(&std::fs::read_to_string(out.join("objects.geojson")).unwrap()).unwrap();
    let features = geojson["features"].as_array().unwrap();
    assert_eq!(features.len(), objects.len());
    let enu = LocalEnu::new(Geodetic::from_degrees(45.0, 7.0, 250.0));
    for f in features {
        let xyz = f["properties"]["mapping_frame_xyz"].as_array().unwrap();
        let g = enu.geodetic_from_enu(glam::DVec3::new(
            xyz[0].as_f64().unwrap(),
            xyz[1].as_f64().unwrap(),
            xyz[2].as_f64().unwrap(),
        ));
        let c = f["geometry"]["coordinates"].as_array().unwrap();
        assert!((c[0].as_f64().unwrap() - g.longitude_rad.to_degrees()).abs() < 1e-8);
        assert!((c[1].as_f64().unwrap() - g.latitude_rad.to_degrees()).abs() < 1e-8);
        assert!((44.99..45.01).contains(&c[1].as_f64().unwrap()) && (7.0..7.01).contains(&c[0].as_f64().unwrap()));
    }
}

#[test]
fn objects_gpu_observations_match_cpu() {
    let sim = sim_dir();
    let project = Project::load(&sim.join("project.toml")).unwrap();
    let trajectory = project_trajectory(&project).unwrap();
    let loaded = load_detections(&sim.join("detections"), &LoadOptions::default()).unwrap();
    let opts = ObserveOptions::default();
    let cpu = observe_project(&project, &trajectory, &loaded, ResolvedBackend::cpu(), &opts).unwrap();
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let gpu = observe_project(&project, &trajectory, &loaded, ResolvedBackend::gpu(&ctx), &opts).unwrap();
    assert_eq!(cpu.observations.len(), gpu.observations.len());
    let supported = cpu.observations.iter().filter(|o| o.raw.is_some()).count();
    assert!(supported > 20, "only {supported} supported observations");
    for (c, g) in cpu.observations.iter().zip(&gpu.observations) {
        assert_eq!(c.raw.is_some(), g.raw.is_some(), "{}/{} {}: support differs", c.camera, c.image, c.class);
        if let (Some(a), Some(b)) = (c.corrected, g.corrected) {
            // Same f32 projection arithmetic on both: selections agree, positions are f64 medians.
            assert!(a.world.distance(b.world) < 1e-3, "{}/{}: CPU {:?} GPU {:?}", c.camera, c.image, a.world, b.world);
        }
    }
}

/// Errors held on the three real KITTI frames (label_2 boxes as detections, their 3D centres as
/// truth): measured 0.20 (Pedestrian), 0.63 / 0.71 (Car median / p90), 0.73 (Cyclist), 0.59 (Misc),
/// 2.09 m (Truck, 12 m long at 69 m); the bounds leave about 25 % margin.
#[test]
fn objects_kitti_errors_against_label_centres() {
    let Some(dir) = crate::common::shared_data("kitti_object_3frames") else { return };
    let loaded = label_detections(&dir, &kitti_frame_ids(&dir).unwrap()).unwrap();
    let (observations, warnings) =
        observe_kitti(&dir, &loaded, ResolvedBackend::cpu(), &Default::default(), 0.0).unwrap();
    assert_eq!(warnings.unknown_classes.get("DontCare"), Some(&4), "DontCare boxes are counted and skipped");
    assert_eq!(observations.len(), 6);
    let errors = kitti_errors(&dir, &observations).unwrap();
    let bounds = [
        ("Car", 0.8, 0.9),
        ("Cyclist", 0.9, 0.9),
        ("Misc", 0.75, 0.75),
        ("Pedestrian", 0.25, 0.25),
        ("Truck", 2.6, 2.6),
    ];
    for (class, median_bound, p90_bound) in bounds {
        let e = errors.iter().find(|e| e.class == class).unwrap_or_else(|| panic!("no {class} compared"));
        eprintln!(
            "KITTI {class}: n {} median {:.3} p90 {:.3} m (raw {:.3} / {:.3})",
            e.count, e.median_m, e.p90_m, e.raw_median_m, e.raw_p90_m
        );
        assert_eq!(e.without_support, 0, "{class}: a label box without LiDAR support");
        assert!(
            e.median_m <= median_bound && e.p90_m <= p90_bound,
            "{class}: median {:.3} p90 {:.3} m (bounds {median_bound}, {p90_bound})",
            e.median_m,
            e.p90_m
        );
    }
    // The class-size correction is what brings cars and trucks near their centres.
    for class in ["Car", "Truck"] {
        let e = errors.iter().find(|e| e.class == class).unwrap();
        assert!(
            e.median_m < 0.6 * e.raw_median_m,
            "{class}: corrected {:.3} vs raw {:.3} m",
            e.median_m,
            e.raw_median_m
        );
    }
}
