//! `georay objects --model` in a build without the `onnx` feature says how to get it. The
//! detector itself is tested by the `onnx_detector` test target (`--features onnx`).

use std::path::Path;

#[cfg(not(feature = "onnx"))]
#[test]
fn objects_model_without_the_feature_says_how_to_get_it() {
    let tmp = tempfile::tempdir().unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("objects")
        .arg(tmp.path().join("project.toml"))
        .arg("--model")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/onnx/tiny_yolo.onnx"))
        .arg("--out")
        .arg(tmp.path().join("out"))
        .output()
        .unwrap();
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("--features onnx") && stderr.contains("tiny_yolo.onnx"), "{stderr}");
}
