//! `georay report --odometry DIR`: a `georay odometry` run on a short simulated drive, read back
//! into the report: counts equal the per-scan log, the path length is the true drive's, the charts
//! are PNGs on the page; a folder that is not an odometry output is named.

use std::path::Path;
use std::process::Command;

use super::odometry_fixture::{write_sequence, Drive};
use super::report_cli::{figures, report_run};

const BIN: &str = env!("CARGO_BIN_EXE_georay");

fn report(odometry: &Path, out: &Path) -> std::process::Output {
    Command::new(BIN)
        .arg("report")
        .arg(&report_run().sim.project)
        .arg("--out")
        .arg(out)
        .arg("--odometry")
        .arg(odometry)
        .output()
        .unwrap()
}

#[test]
fn report_odometry_section_counts_every_scan_and_measures_the_true_path() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq");
    let truth = write_sequence(&seq, &Drive { scans: 12, ..Drive::default() });
    let odo = dir.path().join("odo");
    let o = Command::new(BIN).arg("odometry").arg(&seq).arg("--out").arg(&odo).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("report");
    let o = report(&odo, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let s = &value["odometry"];
    let log = std::fs::read_to_string(odo.join("scans.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = log.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(s["scans"].as_u64().unwrap() as usize, lines.len());
    let n = |k: &str| s[k].as_u64().unwrap();
    assert_eq!(n("accepted") + n("rejected") + n("skipped"), lines.len() as u64);
    let accepted = lines.iter().filter(|l| l["status"] == "accepted" || l["status"] == "first").count();
    assert_eq!(n("accepted") as usize, accepted);
    // Path length against the true drive (horizontal), within 2 %.
    let true_length: f64 = truth
        .windows(2)
        .map(|w| (w[1].translation.x - w[0].translation.x).hypot(w[1].translation.y - w[0].translation.y))
        .sum();
    let length = s["path_length_m"].as_f64().unwrap();
    assert!((length - true_length).abs() < 0.02 * true_length, "path {length} m vs true {true_length} m");
    let mut list = Vec::new();
    figures(s, &mut list);
    assert_eq!(list.len(), 3);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for f in &list {
        let file = f["file"].as_str().unwrap();
        let (w, h) = image::image_dimensions(out.join(file)).unwrap();
        assert_eq!(u64::from(w), f["width_px"].as_u64().unwrap());
        assert_eq!(u64::from(h), f["height_px"].as_u64().unwrap());
        assert!(html.contains(&format!("src=\"{file}\"")), "{file}");
    }
    assert!(html.contains("<h2>Odometry</h2>"));
}

#[test]
fn report_odometry_of_a_folder_without_a_scan_log_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = report(dir.path(), &dir.path().join("report"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("scans.jsonl"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
