//! `georay register`: JSON and text output, and clean failures on bad input.

use georay::geometry::pose_from_matrix_text;
use glam::DVec3;

use super::{pose_error, synthetic_pair};

#[test]
fn register_cli_prints_the_transform_and_fails_cleanly_on_bad_input() {
    use georay::io::{write_ply, PlyEncoding, PointChunk};
    let dir = tempfile::tempdir().expect("tempdir");
    let (source, target, truth) = synthetic_pair();
    let write = |name: &str, points: &[DVec3]| {
        let path = dir.path().join(name);
        let chunk = PointChunk { positions_m: points.to_vec(), ..PointChunk::default() };
        write_ply(&path, &chunk, PlyEncoding::BinaryLittleEndian).expect(name);
        path
    };
    let (src, tgt) = (write("source.ply", &source), write("target.ply", &target));
    let init = dir.path().join("init.txt");
    std::fs::write(&init, "1 0 0 0.2\n0 1 0 -0.1\n0 0 1 0\n0 0 0 1\n").expect("init");
    let georay = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_georay")).arg("register").args(args).output().expect("runs")
    };
    for method in ["plane", "point"] {
        let out = georay(&[
            src.as_os_str(),
            tgt.as_os_str(),
            "--init".as_ref(),
            init.as_os_str(),
            "--method".as_ref(),
            method.as_ref(),
            "--voxel-m".as_ref(),
            "0.2".as_ref(),
            "--backend".as_ref(),
            "cpu".as_ref(),
            "--json".as_ref(),
        ]);
        assert!(out.status.success(), "{method}: {}", String::from_utf8_lossy(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let rows: Vec<Vec<f64>> = serde_json::from_value(json["target_from_source_matrix"].clone()).expect("matrix");
        let text: String = rows.iter().map(|r| r.iter().map(|v| format!("{v} ")).collect::<String>() + "\n").collect();
        let estimate = pose_from_matrix_text(&text).expect("a rigid matrix");
        let (t_m, r_deg) = pose_error(&estimate, &truth);
        assert!(t_m < 5e-3 && r_deg < 5e-2, "{method}: {t_m} m {r_deg} deg");
        assert_eq!(json["result"]["converged"], true, "{method}: {json}");
    }
    // The aligned source: every point moved by the printed transform, written by extension; never
    // over an input.
    let aligned = dir.path().join("aligned.ply");
    let out =
        georay(&[src.as_os_str(), tgt.as_os_str(), "--aligned-out".as_ref(), aligned.as_os_str(), "--json".as_ref()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let rows: Vec<Vec<f64>> = serde_json::from_value(json["target_from_source_matrix"].clone()).expect("matrix");
    let text: String = rows.iter().map(|r| r.iter().map(|v| format!("{v} ")).collect::<String>() + "\n").collect();
    let estimate = pose_from_matrix_text(&text).expect("a rigid matrix");
    let (back, _) = georay::io::read_ply(&aligned).expect("aligned PLY");
    assert_eq!(back.positions_m.len(), source.len());
    for (i, (a, &p)) in back.positions_m.iter().zip(&source).enumerate() {
        // The printed matrix has 9 decimals: 1e-6 m over the scene's ~15 m lever arms.
        assert!((*a - estimate.transform_point(p)).length() < 1e-6, "point {i}: {a:?}");
        assert!((*a - truth.transform_point(p)).length() < 1e-2, "point {i} vs truth: {a:?}");
    }
    let before = std::fs::read(&src).expect("source bytes");
    let pcd = dir.path().join("aligned.pcd");
    for bad in [src.as_os_str(), pcd.as_os_str()] {
        let out = georay(&[src.as_os_str(), tgt.as_os_str(), "--aligned-out".as_ref(), bad]);
        assert!(!out.status.success(), "--aligned-out {bad:?} must fail");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--aligned-out"), "{bad:?}");
    }
    assert_eq!(std::fs::read(&src).expect("source bytes"), before, "the source is untouched");
    let text_out = georay(&[src.as_os_str(), tgt.as_os_str(), "--backend".as_ref(), "cpu".as_ref()]);
    assert!(String::from_utf8_lossy(&text_out.stdout).starts_with("target_from_source\n"));
    let empty = write("empty.ply", &[]);
    let missing = dir.path().join("missing.ply");
    for bad in [[empty.as_os_str(), tgt.as_os_str()], [src.as_os_str(), missing.as_os_str()]] {
        let out = georay(&[bad[0], bad[1], "--backend".as_ref(), "cpu".as_ref()]);
        assert!(!out.status.success() && out.stdout.is_empty(), "{bad:?} must fail without output");
        assert!(String::from_utf8_lossy(&out.stderr).contains("error:"), "{bad:?}");
    }
}
