//! Valid files read (ASCII PLY with nan/inf, the simulator's .tum, empty LAZ); bad LAS scales and corrupt LAZ chunks named.

use std::path::Path;
use std::process::{Command, Output};

use georay::io::{open_point_cloud, read_point_cloud, LasWriteOptions, LasWriter, PointChunk};

use crate::common::shared_data;

fn georay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().expect("the georay binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn io_ascii_ply_nan_and_inf_are_skipped_and_counted_without_ansi_in_a_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let ply = dir.path().join("holes.ply");
    let body = "1 2 3 7\nnan 1 1 8\n4 5 inf 9\n-inf 0 0 1\n6 7 8 2\n";
    let header = "ply\nformat ascii 1.0\ncomment scanner holes\nelement vertex 5\nproperty float x\nproperty float y\nproperty double z\nproperty uchar label\nend_header\n";
    std::fs::write(&ply, format!("{header}{body}")).unwrap();
    let reader = open_point_cloud(&ply).unwrap();
    assert_eq!(reader.non_finite_skipped(), 3);
    let c = read_point_cloud(&ply).unwrap();
    assert_eq!(c.positions_m, vec![glam::DVec3::new(1.0, 2.0, 3.0), glam::DVec3::new(6.0, 7.0, 8.0)]);
    assert_eq!(c.extra_field("label").unwrap().values, georay::io::ExtraValues::U8(vec![7, 2]));
    // The warning goes to a pipe here: plain text, no colour codes.
    let out = georay(&["inspect", s(&ply)]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("skipped 3 vertices"), "{stderr}");
    assert!(!stderr.contains('\u{1b}'), "ANSI codes in a pipe: {stderr:?}");
    // A bad token names the vertex and the line.
    let two = header.replace("element vertex 5", "element vertex 2");
    std::fs::write(&ply, format!("{two}1 2 3 4\n1 two 3 4\n")).unwrap();
    let e = read_point_cloud(&ply).unwrap_err().to_string();
    assert!(e.contains("holes.ply (record 1)") && e.contains("line 11") && e.contains("'two'"), "{e}");
}

#[test]
fn io_inspect_reads_the_simulators_own_tum_files() {
    let dir = tempfile::tempdir().unwrap();
    let sim = crate::common::tiny_sim(dir.path());
    for tum in ["trajectory/trajectory.tum", "ground_truth/trajectory_true.tum"] {
        let out = georay(&["inspect", "--json", s(&sim.join(tum))]);
        assert!(out.status.success(), "{tum}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("TUM trajectory"), "{tum}: {text}");
    }
}

#[test]
fn io_laz_and_las_with_zero_points_read_back() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["empty.laz", "empty.las"] {
        let path = dir.path().join(name);
        let written = LasWriter::create(&path, LasWriteOptions::default()).unwrap().finish().unwrap();
        assert_eq!(written, 0);
        let mut reader = open_point_cloud(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(reader.point_count(), 0);
        assert!(reader.next_chunk(1000).unwrap().is_none(), "{name}");
        let out = georay(&["inspect", s(&path)]);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn io_las_scale_zero_or_nan_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.las");
    let chunk = PointChunk { positions_m: vec![glam::DVec3::new(1.0, 2.0, 3.0); 10], ..Default::default() };
    let mut w = LasWriter::create(&good, LasWriteOptions::default()).unwrap();
    w.write_chunk(&chunk).unwrap();
    w.finish().unwrap();
    for (at, value, what) in [
        (131, 0.0, "x scale 0"),
        (139, f64::NAN, "y scale NaN"),
        (147, -0.01, "z scale < 0"),
        (155, f64::INFINITY, "x offset inf"),
    ] {
        let mut bytes = std::fs::read(&good).unwrap();
        bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
        let bad = dir.path().join("bad.las");
        std::fs::write(&bad, bytes).unwrap();
        let e = read_point_cloud(&bad).expect_err(what).to_string();
        assert!(e.contains("bad.las") && e.contains("positive finite scale"), "{what}: {e}");
    }
}

#[test]
fn io_corrupt_laz_chunk_is_named_with_its_byte_offset() {
    let Some(las) = shared_data("pdal_las_sbet_samples/las") else { return };
    let mut bytes = std::fs::read(las.join("autzen_trim.laz")).unwrap();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 2000] {
        *b = b.wrapping_mul(7).wrapping_add(13);
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("corrupt.laz");
    std::fs::write(&bad, bytes).unwrap();
    let e = read_point_cloud(&bad).unwrap_err().to_string();
    // autzen_trim.laz: 50 000-point chunks; the second starts at byte 285 651 and spans the damage.
    assert!(e.contains("corrupt.laz") && e.contains("LAZ chunk 1 (points 50000..100000) at byte 285651"), "{e}");
}

#[test]
fn io_crs_records_of_the_input_are_carried_into_las_and_laz_written() {
    let Some(las) = shared_data("pdal_las_sbet_samples/las") else { return };
    let dir = tempfile::tempdir().unwrap();
    for (input, kinds) in [("autzen_trim.las", "WKT and GeoTIFF"), ("4_6_crop.las", "GeoTIFF"), ("test1_4.las", "WKT")]
    {
        let mut reader = open_point_cloud(&las.join(input)).unwrap();
        let crs = reader.las_info().unwrap().crs_vlrs.clone();
        assert!(!crs.is_empty(), "{input} carries {kinds} records");
        let chunk = reader.next_chunk(1000).unwrap().unwrap();
        for ext in ["las", "laz"] {
            let out = dir.path().join(format!("copy.{ext}"));
            georay::io::write_point_cloud_with_crs(&out, &chunk, &crs).unwrap();
            let back = open_point_cloud(&out).unwrap();
            let info = back.las_info().unwrap();
            assert_eq!(info.crs_vlrs, crs, "{input} -> {ext}: the same records, byte for byte");
            assert_eq!(info.has_wkt_crs, kinds.contains("WKT"), "{input} -> {ext}");
            assert_eq!(info.has_geotiff_crs, kinds.contains("GeoTIFF"), "{input} -> {ext}");
        }
    }
    // register --aligned-out: the aligned source is in the target's frame and gets its CRS.
    let src = las.join("autzen_trim.las");
    let aligned = dir.path().join("aligned.laz");
    let out =
        georay(&["register", s(&src), s(&src), "--aligned-out", s(&aligned), "--backend", "cpu", "--voxel-m", "5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let want = open_point_cloud(&src).unwrap().las_info().unwrap().crs_vlrs.clone();
    assert_eq!(open_point_cloud(&aligned).unwrap().las_info().unwrap().crs_vlrs, want);
}
