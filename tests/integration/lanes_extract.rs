//! Lane extraction on the simulated lanes scenario, scored against its exact truth; chunk size
//! does not change the answer; bad inputs are clear errors; real KITTI scans run through it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::apps::lanes::extract::{extract_lanes, Extraction};
use georay::apps::lanes::LaneOptions;
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::sim::lanes_score::{score_lanes, score_marking_points, LaneScore};
use georay::sim::lanes_truth::LanesTruth;
use georay::sim::{generate, SceneKind, SimConfig};

use crate::common::shared_data;

/// Thresholds a little below the figures measured on this 400 m road (seed 1, 1 cm range noise):
/// F1 98.8 %, median width error 6.8 mm, ROI recall 97.4 %, false ROI length 3.9 %.
const MIN_MARKING_F1: f64 = 0.97;
const MAX_MEDIAN_WIDTH_ERROR_M: f64 = 0.010;
const MIN_ROI_RECALL: f64 = 0.95;
const MAX_FALSE_ROI_FRACTION: f64 = 0.05;

pub(crate) struct LanesData {
    pub dir: PathBuf,
    pub project: PathBuf,
    pub truth: LanesTruth,
    pub extraction: Extraction,
    pub extraction_dir: PathBuf,
}

/// The lanes scenario (400 m) and its extraction with default options, made once.
pub(crate) fn lanes_data() -> &'static LanesData {
    static DATA: OnceLock<LanesData> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lanes_sim");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
        let cfg = SimConfig {
            scene: SceneKind::Lanes,
            length_m: 400.0,
            lidar_range_sigma_m: 0.01,
            kitti_sequence: false,
            ..SimConfig::default()
        };
        let project = generate(&cfg, &dir, &mut |_| {}).unwrap().project;
        let text = std::fs::read_to_string(dir.join("ground_truth/lanes_truth.json")).unwrap();
        let truth: LanesTruth = serde_json::from_str(&text).unwrap();
        let extraction_dir = dir.join("extract");
        let p = Project::load(&project).unwrap();
        let extraction = extract_lanes(&p, None, &extraction_dir, &LaneOptions::default(), &mut |_, _| {}).unwrap();
        LanesData { dir, project, truth, extraction, extraction_dir }
    })
}

fn score(data: &LanesData) -> LaneScore {
    let project = Project::load(&data.project).unwrap();
    let trajectory = project_trajectory(&project).unwrap();
    let body_from_lidar = project.lidars[0].mounting.mounting().body_from_sensor();
    let marking = score_marking_points(
        &data.truth,
        &data.dir.join("ground_truth/vlp16_truth.laz"),
        &data.extraction_dir.join("marking_points.laz"),
        &trajectory,
        &body_from_lidar,
        LaneOptions::default().max_range_m,
    )
    .unwrap();
    score_lanes(&data.truth, marking, &data.extraction.samples, &data.extraction.rois)
}

#[test]
fn lanes_extraction_scores_against_the_simulator_truth() {
    let data = lanes_data();
    let s = score(data);
    eprintln!("{s:#?}");
    assert!(s.marking_f1 >= MIN_MARKING_F1, "marking F1 {:.4} < {MIN_MARKING_F1}", s.marking_f1);
    assert!(
        s.median_width_error_m <= MAX_MEDIAN_WIDTH_ERROR_M,
        "median width error {:.4} m > {MAX_MEDIAN_WIDTH_ERROR_M}",
        s.median_width_error_m
    );
    assert!(s.roi_recall >= MIN_ROI_RECALL, "ROI recall {:.4} < {MIN_ROI_RECALL}", s.roi_recall);
    assert!(
        s.false_roi_fraction <= MAX_FALSE_ROI_FRACTION,
        "false ROI length {:.4} > {MAX_FALSE_ROI_FRACTION}",
        s.false_roi_fraction
    );
    assert_eq!(s.unmatched_width_samples, 0, "every lane sample lies on a true lane");
    // The four lanes are found (0 the driven one), and both kinds of ROI.
    assert_eq!(data.extraction.summary.lanes, vec![-1, 0, 1, 2]);
    assert!(data.extraction.summary.narrow_rois >= 4 && data.extraction.summary.ambiguous_rois >= 3);
}

#[test]
fn lanes_chunk_size_does_not_change_the_answer() {
    let data = lanes_data();
    let project = Project::load(&data.project).unwrap();
    let options = LaneOptions { chunk_points: 100_003, ..LaneOptions::default() };
    let other =
        extract_lanes(&project, None, &data.dir.join("extract_small_chunks"), &options, &mut |_, _| {}).unwrap();
    assert_eq!(other.rois, data.extraction.rois);
    assert_eq!(other.samples, data.extraction.samples);
    assert_eq!(other.summary.marking_points, data.extraction.summary.marking_points);
    let a = std::fs::read(data.extraction_dir.join("rois.json")).unwrap();
    let b = std::fs::read(data.dir.join("extract_small_chunks/rois.json")).unwrap();
    assert!(a == b, "rois.json differs between chunk sizes");
}

fn georay(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().unwrap()
}

#[test]
fn lanes_extract_a_laz_without_intensity_is_a_clear_error() {
    let data = lanes_data();
    let dir = data.dir.join("no_intensity");
    std::fs::create_dir_all(&dir).unwrap();
    let mut reader = georay::io::open_point_cloud(&data.dir.join("lidar/vlp16.laz")).unwrap();
    let mut chunk = reader.next_chunk(50_000).unwrap().unwrap();
    chunk.intensity = Some(vec![0; chunk.len()]);
    let laz = dir.join("dark.laz");
    let mut w = georay::io::LasWriter::create(&laz, Default::default()).unwrap();
    w.write_chunk(&chunk).unwrap();
    w.finish().unwrap();
    let mut project = Project::load(&data.project).unwrap();
    project.lidars[0].paths = vec![laz.clone()];
    let toml = dir.join("project.toml");
    project.save(&toml).unwrap();
    let out = georay(&["lanes", "extract", toml.to_str().unwrap(), "--out", dir.join("x").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("dark.laz") && stderr.contains("no intensity"), "{stderr}");
    assert!(!dir.join("x/rois.json").exists(), "no ROI file from a failed run");
}

/// Real KITTI (HDL-64E, reflectance 0..1 as intensity): runs through extraction without error;
/// what it finds is printed for the record and its marking points lie on the road surface.
#[test]
fn lanes_extract_runs_on_real_kitti_scans() {
    let Some(data) = shared_data("kitti_object_3frames") else { return };
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("trajectory.tum"), "0.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n").unwrap();
    for frame in ["000000", "000001", "000002"] {
        let (mut scan, _) = georay::io::read_kitti_bin(&data.join(format!("velodyne/{frame}.bin"))).unwrap();
        let reflectance = match &scan.extra[0].values {
            georay::io::ExtraValues::F32(v) => v.clone(),
            other => panic!("reflectance is {other:?}"),
        };
        scan.intensity = Some(reflectance.iter().map(|r| (r.clamp(0.0, 1.0) * 65535.0).round() as u16).collect());
        scan.extra.clear();
        scan.gps_time_s = Some(vec![0.5; scan.len()]);
        let las = dir.path().join(format!("{frame}.las"));
        let mut w = georay::io::LasWriter::create(&las, Default::default()).unwrap();
        w.write_chunk(&scan).unwrap();
        w.finish().unwrap();
        let project = Project {
            trajectory: georay::project::TrajectorySpec {
                path: dir.path().join("trajectory.tum"),
                format: georay::trajectory::TrajectoryFormat::Tum,
                ..Default::default()
            },
            lidars: vec![georay::project::LidarSpec {
                name: "hdl64".into(),
                paths: vec![las],
                format: "las".into(),
                ..Default::default()
            }],
            ..Default::default()
        };
        let out = dir.path().join(frame);
        let found = extract_lanes(&project, None, &out, &LaneOptions::default(), &mut |_, _| {}).unwrap();
        let s = &found.summary;
        eprintln!(
            "KITTI {frame}: {} points, {} road surface, {} marking points, {} lines, lanes {:?}, {} samples, {} ROIs ({} narrow, {} ambiguous); widths {:?}",
            s.stream.points_read,
            s.ground_points,
            s.marking_points,
            s.lines,
            s.lanes,
            s.lane_samples,
            s.rois,
            s.narrow_rois,
            s.ambiguous_rois,
            width_range(&found)
        );
        assert!(s.ground_points > 10_000, "KITTI {frame}: the road surface is found ({} points)", s.ground_points);
        // Velodyne 1.73 m above the road: marking points lie on it.
        let markings = georay::io::read_point_cloud(&out.join("marking_points.laz")).unwrap();
        for p in &markings.positions_m {
            assert!((-2.3..=-1.2).contains(&p.z), "KITTI {frame}: marking point at z {}", p.z);
        }
    }
}

fn width_range(found: &Extraction) -> Option<(f64, f64)> {
    let w: Vec<f64> = found.samples.iter().map(|s| s.width_m).collect();
    (!w.is_empty()).then(|| (w.iter().copied().fold(f64::INFINITY, f64::min), w.iter().copied().fold(0.0, f64::max)))
}
