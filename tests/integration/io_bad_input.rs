//! Truncated, corrupt and lying files of every format: each is a clear error naming the file,
//! never a panic or a huge allocation. NaN coordinates in PLY/PCD/KITTI are skipped and counted.

use std::path::{Path, PathBuf};

use georay::io::{
    open_point_cloud, read_exr_f32, read_image, read_kitti_bin, read_ply, write_kitti_bin, write_ply, ExtraField,
    ExtraValues, LasWriteOptions, LasWriter, PlyEncoding, PointChunk, RasterF32,
};
use georay::Error;
use glam::DVec3;

use crate::common::shared_data;

/// Reads every point of `path` through the dispatcher.
fn read_points(path: &Path) -> georay::Result<u64> {
    let mut r = open_point_cloud(path)?;
    let mut n = 0;
    while let Some(c) = r.next_chunk(100_000)? {
        n += c.len() as u64;
    }
    Ok(n)
}

/// Asserts `result` is an error whose message names `path`'s file.
#[track_caller]
fn assert_names_file<T: std::fmt::Debug>(result: georay::Result<T>, path: &Path, what: &str) -> Error {
    let err = result.expect_err(what);
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    assert!(err.to_string().contains(&name), "{what}: error {err} does not name {name}");
    err
}

fn copy_with(src: &Path, dir: &Path, name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let mut bytes = std::fs::read(src).unwrap();
    edit(&mut bytes);
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn las_samples() -> Option<PathBuf> {
    shared_data("pdal_las_sbet_samples").map(|d| d.join("las"))
}

#[test]
fn io_bad_las_truncated_and_lying_counts_error() {
    let Some(las) = las_samples() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let simple = las.join("simple.las");
    let truncated = copy_with(&simple, d, "truncated.las", |b| b.truncate(b.len() / 2));
    let e = assert_names_file(read_points(&truncated), &truncated, "truncated LAS");
    assert!(matches!(e, Error::Format { .. }), "{e}");
    let header_only = copy_with(&simple, d, "header_only.las", |b| b.truncate(100));
    assert_names_file(read_points(&header_only), &header_only, "LAS cut inside the header");
    // Legacy count u32::MAX: ~146 GB of records claimed.
    let huge12 = copy_with(&simple, d, "huge12.las", |b| b[107..111].copy_from_slice(&u32::MAX.to_le_bytes()));
    assert_names_file(read_points(&huge12), &huge12, "LAS 1.2 claiming 4e9 points");
    // LAS 1.4: legacy count 0, 64-bit count 1e12.
    let huge14 = copy_with(&las.join("test1_4.las"), d, "huge14.las", |b| {
        b[107..111].copy_from_slice(&0u32.to_le_bytes());
        b[247..255].copy_from_slice(&1_000_000_000_000u64.to_le_bytes());
    });
    let e = assert_names_file(read_points(&huge14), &huge14, "LAS 1.4 claiming 1e12 points");
    assert!(e.to_string().contains("1000000000000"), "{e}");
    // 64-bit count that overflows count * record length.
    let overflow = copy_with(&las.join("test1_4.las"), d, "overflow.las", |b| {
        b[107..111].copy_from_slice(&0u32.to_le_bytes());
        b[247..255].copy_from_slice(&u64::MAX.to_le_bytes());
    });
    assert_names_file(read_points(&overflow), &overflow, "LAS count overflowing u64");
    // EVLR claiming 2^60 bytes.
    let evlr = copy_with(&las.join("test1_4.las"), d, "evlr.las", |b| {
        let start = b.len() as u64 - 60;
        b[235..243].copy_from_slice(&start.to_le_bytes());
        b[243..247].copy_from_slice(&1u32.to_le_bytes());
        let at = start as usize + 20;
        b[at..at + 8].copy_from_slice(&(1u64 << 60).to_le_bytes());
    });
    assert_names_file(read_points(&evlr), &evlr, "EVLR length beyond the file");
}

#[test]
fn io_bad_las_point_formats_and_signature() {
    let Some(las) = las_samples() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let simple = las.join("simple.las");
    for id in [4u8, 5, 9, 10, 11, 42] {
        let p = copy_with(&simple, tmp.path(), &format!("pf{id}.las"), |b| b[104] = id);
        let e = assert_names_file(read_points(&p), &p, "unsupported point format");
        assert!(matches!(e, Error::Unsupported { .. }), "PF{id}: {e}");
    }
    let short =
        copy_with(&simple, tmp.path(), "short_record.las", |b| b[105..107].copy_from_slice(&20u16.to_le_bytes()));
    assert_names_file(read_points(&short), &short, "record length shorter than PF3");
    let sig = copy_with(&simple, tmp.path(), "sig.las", |b| b[0] = b'X');
    assert_names_file(read_points(&sig), &sig, "bad signature");
    let png_named_las = copy_with(&simple, tmp.path(), "empty.las", |b| b.clear());
    assert_names_file(read_points(&png_named_las), &png_named_las, "empty file");
    let missing = tmp.path().join("missing.laz");
    let e = assert_names_file(read_points(&missing), &missing, "missing file");
    assert!(matches!(e, Error::Io { .. }), "{e}");
}

#[test]
fn io_bad_laz_truncated_corrupt_and_lying_counts_error() {
    let Some(las) = las_samples() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let laz = las.join("autzen_trim.laz");
    let truncated = copy_with(&laz, d, "truncated.laz", |b| b.truncate(b.len() * 2 / 3));
    assert_names_file(read_points(&truncated), &truncated, "truncated LAZ");
    let table = copy_with(&laz, d, "table.laz", |b| {
        let at = u32::from_le_bytes([b[96], b[97], b[98], b[99]]) as usize;
        let beyond = b.len() as i64 * 4;
        b[at..at + 8].copy_from_slice(&beyond.to_le_bytes());
    });
    assert_names_file(read_points(&table), &table, "LAZ chunk table offset beyond the file");
    let huge =
        copy_with(&las.join("simple.laz"), d, "huge.laz", |b| b[107..111].copy_from_slice(&u32::MAX.to_le_bytes()));
    assert_names_file(read_points(&huge), &huge, "LAZ claiming 4e9 points");
}

#[test]
fn io_bad_ply_pcd_kitti_truncated_and_lying_headers_error() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let chunk = PointChunk { positions_m: (0..100).map(|i| DVec3::splat(i as f64)).collect(), ..Default::default() };
    let bin_ply = d.join("good_bin.ply");
    write_ply(&bin_ply, &chunk, PlyEncoding::BinaryLittleEndian).unwrap();
    let ascii_ply = d.join("good_ascii.ply");
    write_ply(&ascii_ply, &chunk, PlyEncoding::Ascii).unwrap();
    let t = copy_with(&bin_ply, d, "trunc_bin.ply", |b| b.truncate(b.len() - 10));
    assert_names_file(read_points(&t), &t, "truncated binary PLY");
    let t = copy_with(&ascii_ply, d, "trunc_ascii.ply", |b| b.truncate(b.len() * 2 / 3));
    assert_names_file(read_points(&t), &t, "truncated ascii PLY");
    let lie = |b: &mut Vec<u8>| {
        let text = String::from_utf8_lossy(b).replacen("element vertex 100", "element vertex 999999999999", 1);
        *b = text.into_bytes();
    };
    let t = copy_with(&ascii_ply, d, "huge_ascii.ply", lie);
    assert_names_file(read_points(&t), &t, "PLY header claiming 1e12 vertices");
    let t = copy_with(&ascii_ply, d, "garbage.ply", |b| b[40..60].fill(b'#'));
    assert_names_file(read_points(&t), &t, "garbled PLY header");
    let t = copy_with(&ascii_ply, d, "bad_number.ply", |b| {
        let n = b.len();
        b[n - 4] = b'q';
    });
    assert_names_file(read_points(&t), &t, "non-numeric PLY value");

    let kitti = d.join("good.bin");
    write_kitti_bin(&kitti, &chunk).unwrap();
    let t = copy_with(&kitti, d, "trunc.bin", |b| b.truncate(b.len() - 3));
    let e = assert_names_file(read_points(&t), &t, "KITTI size not a multiple of 16");
    assert!(matches!(e, Error::Format { record: Some(99), .. }), "{e}");

    let Some(koide) = shared_data("koide_gicp_pair") else {
        return;
    };
    let pcd = koide.join("fast_gicp_251370668.pcd");
    let t = copy_with(&pcd, d, "trunc.pcd", |b| b.truncate(b.len() / 2));
    assert_names_file(read_points(&t), &t, "truncated binary PCD");
    let t = copy_with(&pcd, d, "huge.pcd", |b| {
        let text = String::from_utf8_lossy(&b[..400]).to_string();
        let head = text.replace("WIDTH 69088", "WIDTH 10000000000000").replace("POINTS 69088", "POINTS 10000000000000");
        let end = text.find("DATA").unwrap();
        let mut out = head.as_bytes()[..head.find("DATA").unwrap()].to_vec();
        out.extend_from_slice(&b[end..]);
        *b = out;
    });
    assert_names_file(read_points(&t), &t, "PCD header claiming 1e13 points");
    let t = copy_with(&pcd, d, "garbage.pcd", |b| b[20..60].fill(b'?'));
    assert_names_file(read_points(&t), &t, "garbled PCD header");
    let t = copy_with(&koide.join("source.ply"), d, "trunc_real.ply", |b| b.truncate(b.len() - 1));
    assert_names_file(read_points(&t), &t, "real PLY missing its last byte");
}

#[test]
fn io_bad_nan_coordinates_are_skipped_and_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let mut chunk = PointChunk {
        positions_m: (0..10).map(|i| DVec3::splat(i as f64)).collect(),
        intensity: Some((0..10).collect()),
        extra: vec![ExtraField::new("range", ExtraValues::F32((0..10).map(|i| i as f32 * 1.5).collect()))],
        ..Default::default()
    };
    chunk.positions_m[3].y = f64::NAN;
    chunk.positions_m[7].z = f64::INFINITY;
    let p = tmp.path().join("nan_binary.ply");
    write_ply(&p, &chunk, PlyEncoding::BinaryLittleEndian).unwrap();
    let (c, skipped) = read_ply(&p).unwrap();
    assert_eq!((c.len(), skipped), (8, 2));
    // The other columns drop the same vertices.
    let kept = [0u16, 1, 2, 4, 5, 6, 8, 9];
    assert_eq!(c.intensity.as_deref(), Some(&kept[..]));
    let range: Vec<f32> = kept.iter().map(|&i| f32::from(i) * 1.5).collect();
    assert!(
        matches!(&c.extra[..], [f] if f.name == "range" && f.values == ExtraValues::F32(range.clone())),
        "{:?}",
        c.extra
    );
    let r = open_point_cloud(&p).unwrap();
    assert_eq!((r.point_count(), r.non_finite_skipped()), (8, 2), "via the dispatcher");
    // The ASCII writer refuses NaN; a file spelling "nan" (other tools write it) reads, skipping it.
    let p = tmp.path().join("nan_ascii.ply");
    let e = assert_names_file(write_ply(&p, &chunk, PlyEncoding::Ascii), &p, "NaN into ASCII PLY");
    assert!(matches!(e, Error::Format { record: Some(3), .. }), "{e}");
    let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 nan 1\n";
    std::fs::write(&p, text).unwrap();
    let (c, skipped) = read_ply(&p).unwrap();
    assert_eq!((c.positions_m, skipped), (vec![DVec3::ZERO], 1), "ASCII PLY with nan");
    let p = tmp.path().join("nan.bin");
    write_kitti_bin(&p, &chunk).unwrap();
    let (c, skipped) = read_kitti_bin(&p).unwrap();
    assert_eq!((c.len(), skipped), (8, 2));
    assert!(c.positions_m.iter().all(|p| p.is_finite()));
    // A LAS writer refuses them, naming the record.
    let las = tmp.path().join("nan.las");
    let mut w = LasWriter::create(&las, LasWriteOptions::default()).unwrap();
    let e = assert_names_file(w.write_chunk(&chunk), &las, "NaN into LAS");
    assert!(matches!(e, Error::Format { record: Some(3), .. }), "{e}");
    drop(w);
    assert!(!las.exists(), "no partial output");
    assert_eq!(
        std::fs::read_dir(tmp.path())
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(georay::io::TEMP_MARKER))
            .count(),
        0
    );
}

#[test]
fn io_bad_images_and_rasters_error() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let missing = d.join("missing.png");
    let e = assert_names_file(read_image(&missing), &missing, "missing image");
    assert!(matches!(e, Error::Io { .. }), "{e}");
    let text = d.join("notes.png");
    std::fs::write(&text, "this is not an image\n").unwrap();
    let e = assert_names_file(read_image(&text), &text, "text named .png");
    assert!(matches!(e, Error::Format { .. }), "{e}");
    let exr = d.join("good.exr");
    georay::io::write_exr_f32(
        &exr,
        &RasterF32 { width_px: 64, height_px: 64, channel: "Z".into(), values: vec![1.5; 4096] },
    )
    .unwrap();
    let t = copy_with(&exr, d, "trunc.exr", |b| b.truncate(b.len() / 2));
    assert_names_file(read_exr_f32(&t, None), &t, "truncated EXR");
    let t = copy_with(&exr, d, "zero.exr", |b| b[8..].fill(0));
    assert_names_file(read_exr_f32(&t, None), &t, "zeroed EXR header");
    assert_names_file(read_exr_f32(&exr, Some("depth")), &exr, "missing EXR channel");
    assert_names_file(
        read_exr_f32(&missing.with_extension("exr"), None),
        &missing.with_extension("exr"),
        "missing EXR",
    );
    if let Some(kitti) = shared_data("kitti_object_3frames") {
        let png = kitti.join("image_2/000000.png");
        let t = copy_with(&png, d, "trunc.png", |b| b.truncate(b.len() / 2));
        assert_names_file(read_image(&t), &t, "truncated PNG");
        let t = copy_with(&png, d, "corrupt.png", |b| {
            let n = b.len();
            b[n / 3..n / 3 + 64].fill(0xA5);
        });
        assert_names_file(read_image(&t), &t, "corrupt PNG");
    }
    // Writing into a folder that does not exist names the output.
    let out = d.join("no/such/dir/out.ply");
    assert_names_file(write_ply(&out, &PointChunk::default(), PlyEncoding::Ascii), &out, "unwritable output");
}
