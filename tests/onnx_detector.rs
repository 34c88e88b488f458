//! The optional ONNX detector (its own test target, built only with `--features onnx`: CI runs
//! `cargo test --release --features onnx --test onnx_detector`): the committed tiny model
//! (tests/data/onnx/make_tiny_model.py documents its fixed output) loaded by tract, run on
//! synthetic images, letterboxed and decoded to the boxes its candidates give by hand; models that
//! are not detectors are clear errors naming the file; `georay objects --model` writes the
//! detections and places them. (Without the feature, `--model` saying how to get it is tested in
//! the integration binary's objects_onnx.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/onnx").join(name)
}

// The integration binary's helpers (`tiny_sim`: a 20 m corridor with 16 x 16 px images); this
// target uses only that one.
#[allow(dead_code)]
#[path = "integration/common.rs"]
mod common;
use common::tiny_sim;

use georay::objects::onnx_detector::{DetectorOptions, OnnxDetector};

fn names() -> Vec<String> {
    vec!["tree".into(), "pole".into()]
}

fn boxes(detector: &OnnxDetector, w: u32, h: u32) -> Vec<(String, f64, [f64; 4])> {
    let image = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x % 256) as u8, (y % 256) as u8, 90]));
    detector.detect(&image).unwrap().into_iter().map(|d| (d.class, d.confidence, d.box_px)).collect()
}

fn close(a: &[(String, f64, [f64; 4])], b: &[(&str, f64, [f64; 4])]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.0 == y.0 && (x.1 - y.1).abs() < 1e-6 && x.2.iter().zip(&y.2).all(|(p, q)| (p - q).abs() < 1e-4)
        })
}

/// Candidates in the 64 x 64 input (the generator's docstring): pole 0.9 (16, 12)-(24, 28),
/// its 0.8 duplicate suppressed by NMS, a 0.1 candidate below the threshold, tree 0.7
/// (7, 44)-(13, 56). A 128 x 128 image is scaled by 1/2 (boxes x 2); a 256 x 128 image by 1/4
/// with a 16 px border above and below (y' = (y - 16) * 4, clipped to the image).
#[test]
fn objects_onnx_tiny_model_decodes_to_the_known_boxes() {
    let detector = OnnxDetector::load(&model("tiny_yolo.onnx"), names(), DetectorOptions::default()).unwrap();
    assert_eq!(detector.input_px(), [64, 64]);
    let square = boxes(&detector, 128, 128);
    let expected = [("pole", 0.9, [32.0, 24.0, 48.0, 56.0]), ("tree", 0.7, [14.0, 88.0, 26.0, 112.0])];
    assert!(close(&square, &expected), "{square:?}");
    let wide = boxes(&detector, 256, 128);
    let expected = [("pole", 0.9, [64.0, 0.0, 96.0, 48.0]), ("tree", 0.7, [28.0, 112.0, 52.0, 128.0])];
    assert!(close(&wide, &expected), "{wide:?}");
    // Thresholds are the caller's: at IoU 0.9 the duplicate survives, at score 0.75 the tree goes.
    let loose = OnnxDetector::load(
        &model("tiny_yolo.onnx"),
        names(),
        DetectorOptions { iou_threshold: 0.9, ..Default::default() },
    )
    .unwrap();
    let classes: Vec<String> = boxes(&loose, 128, 128).into_iter().map(|b| b.0).collect();
    assert_eq!(classes, ["pole", "pole", "tree"]);
    let strict = OnnxDetector::load(
        &model("tiny_yolo.onnx"),
        names(),
        DetectorOptions { score_threshold: 0.75, ..Default::default() },
    )
    .unwrap();
    assert_eq!(boxes(&strict, 128, 128).len(), 1);
}

#[test]
fn objects_onnx_models_that_are_not_detectors_are_clear_errors() {
    let check = |path: std::path::PathBuf, names: Vec<String>, options: DetectorOptions, what: &str| {
        let e = OnnxDetector::load(&path, names, options).err().expect("an error").to_string();
        assert!(e.contains(path.file_name().unwrap().to_str().unwrap()) && e.contains(what), "{e}");
    };
    let defaults = DetectorOptions::default();
    check(model("tiny_classifier.onnx"), names(), defaults, "not a YOLO detector");
    check(model("tiny_gray.onnx"), names(), defaults, "input shape [1, 1, 64, 64]");
    // Three class names for a 2-class output: the shape says otherwise.
    check(model("tiny_yolo.onnx"), vec!["a".into(), "b".into(), "c".into()], defaults, "[1, 7, N]");
    check(model("tiny_yolo.onnx"), vec![], defaults, "no class names");
    let fixed = DetectorOptions { input_px: Some([640, 640]), ..defaults };
    check(model("tiny_yolo.onnx"), names(), fixed, "fixed at 64 x 64");
    let tmp = tempfile::tempdir().unwrap();
    let garbage = tmp.path().join("garbage.onnx");
    std::fs::write(&garbage, b"not a protobuf at all").unwrap();
    check(garbage, names(), defaults, "ONNX model");
    check(tmp.path().join("missing.onnx"), names(), defaults, "ONNX model");
}

/// `georay objects --model` on a simulated project: every posed image gets the model's two
/// boxes, scaled from the 64 x 64 input to the 16 x 16 images (x 1/4), in OUT/detections.json.
#[test]
fn objects_onnx_cli_writes_the_model_detections() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = tiny_sim(tmp.path());
    let names_file = tmp.path().join("names.txt");
    std::fs::write(&names_file, "tree\npole\n").unwrap();
    let out = tmp.path().join("objects");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("objects")
        .arg(sim.join("project.toml"))
        .arg("--model")
        .arg(model("tiny_yolo.onnx"))
        .arg("--names")
        .arg(&names_file)
        .args(["--backend", "cpu", "--no-views", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("detections.json")).expect(&stderr)).unwrap();
    let images = file["images"].as_array().unwrap();
    let cameras: std::collections::BTreeSet<&str> = images.iter().map(|i| i["camera"].as_str().unwrap()).collect();
    assert_eq!(cameras.into_iter().collect::<Vec<_>>(), ["front_left", "front_right", "rear"]);
    for image in images {
        let d = image["detections"].as_array().unwrap();
        assert_eq!(d.len(), 2, "{image}");
        assert_eq!(d[0]["class"], "pole");
        let b: Vec<f64> = d[0]["box"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(b, [4.0, 3.0, 6.0, 7.0]);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["model_images"].as_u64(), Some(images.len() as u64));
    assert_eq!(summary["observations"].as_u64(), Some(2 * images.len() as u64), "{summary}");
}
