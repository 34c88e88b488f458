//! The report's SBET accuracy part: an smrmsg file with known values gives the nearest-rank median,
//! 95th percentile and max per component; a project without one says so; a truncated file is an
//! error naming it.

use std::path::{Path, PathBuf};
use std::process::Command;

use georay::trajectory::smrmsg::{read_smrmsg, smrmsg_bytes, SmrmsgRecord};
use glam::DVec3;

use super::report_cli::report_run;

/// 100 records at 1 Hz: north 0.01 k m (k = 1..100), east 0.03 m, down 0.05 m, heading 2.5 arcmin.
fn records() -> Vec<SmrmsgRecord> {
    (1..=100)
        .map(|k| SmrmsgRecord {
            time_s: 345_600.0 + k as f64,
            position_rms_m: DVec3::new(0.01 * k as f64, 0.03, 0.05),
            velocity_rms_mps: DVec3::splat(0.002),
            attitude_rms_arcmin: DVec3::new(0.2, 0.3, 2.5),
        })
        .collect()
}

/// A copy of the shared dataset's project that names `accuracy` as its accuracy file.
fn project_with_accuracy(name: &str, accuracy: &Path) -> PathBuf {
    let project = &report_run().sim.project;
    let text = std::fs::read_to_string(project).unwrap();
    let line = format!("[trajectory]\naccuracy_path = {:?}\n", accuracy.to_str().unwrap());
    assert!(text.contains("[trajectory]\n"));
    let path = project.with_file_name(name);
    std::fs::write(&path, text.replacen("[trajectory]\n", &line, 1)).unwrap();
    path
}

fn report(project: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).arg("report").arg(project).arg("--out").arg(out).output().unwrap()
}

#[test]
fn report_summarises_the_accuracy_file_per_component() {
    let dir = report_run().dir.join("accuracy");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("smrmsg_test.out");
    std::fs::write(&file, smrmsg_bytes(&records())).unwrap();
    assert_eq!(read_smrmsg(&file).unwrap(), records(), "round trip");
    let project = project_with_accuracy("project_accuracy.toml", &file);
    let out = dir.join("report");
    let o = report(&project, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let a = &value["projects"][0]["sbet_accuracy"];
    let close = |x: &serde_json::Value, want: f64| (x.as_f64().unwrap() - want).abs() < 1e-12;
    assert_eq!(a["records"], 100);
    // Nearest rank: the 50th and 95th of 100 sorted values.
    assert!(close(&a["north_rms_m"]["median"], 0.50) && close(&a["north_rms_m"]["p95"], 0.95));
    assert!(close(&a["north_rms_m"]["max"], 1.00));
    assert!(close(&a["east_rms_m"]["max"], 0.03) && close(&a["down_rms_m"]["median"], 0.05));
    assert!(close(&a["horizontal_rms_m"]["median"], 0.50f64.hypot(0.03)));
    assert!(close(&a["heading_rms_arcmin"]["p95"], 2.5));
    assert!(close(&a["time_span_s"][0], 345_601.0) && close(&a["time_span_s"][1], 345_700.0));
    let figure = a["figure"]["file"].as_str().unwrap();
    let (w, h) = image::image_dimensions(out.join(figure)).unwrap();
    assert_eq!(
        (u64::from(w), u64::from(h)),
        (a["figure"]["width_px"].as_u64().unwrap(), a["figure"]["height_px"].as_u64().unwrap())
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("SBET accuracy") && html.contains(&format!("src=\"{figure}\"")));
}

#[test]
fn report_without_accuracy_file_says_so_and_a_truncated_one_is_named() {
    let run = report_run();
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.out.join("report.json")).unwrap()).unwrap();
    assert!(value["projects"][0]["sbet_accuracy"].is_null());
    assert!(value["projects"][0]["sbet_accuracy_note"].as_str().unwrap().contains("smrmsg"));
    let dir = run.dir.join("accuracy_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("smrmsg_cut.out");
    let mut bytes = smrmsg_bytes(&records());
    bytes.truncate(bytes.len() - 1);
    std::fs::write(&file, bytes).unwrap();
    let project = project_with_accuracy("project_accuracy_bad.toml", &file);
    let o = report(&project, &dir.join("report"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a truncated accuracy file must fail");
    assert!(stderr.contains("smrmsg_cut.out") && stderr.contains("80-byte"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
