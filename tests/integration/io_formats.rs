//! PLY, PCD, KITTI .bin, image and EXR reading on the shared real data; write/read round trips of
//! every format, LAS/LAZ (each point format, extra bytes) included.

use std::path::Path;

use georay::io::{
    open_point_cloud, read_exr_f32, read_exr_info, read_image, read_image_info, read_kitti_bin, read_pcd,
    read_pcd_meta, read_ply, write_exr_f32, write_kitti_bin, write_ply, ExtraField, ExtraFieldSpec, ExtraType,
    ExtraValues, GpsTimeType, LasReader, LasWriteOptions, LasWriter, PlyEncoding, PointChunk, RasterF32,
    KITTI_RECORD_BYTES, REFLECTANCE,
};
use glam::DVec3;

use crate::common::shared_data;

fn cloud(n: usize) -> PointChunk {
    PointChunk {
        positions_m: (0..n)
            .map(|i| DVec3::new(i as f64 * 0.1 - 3.3, (i as f64).sin() * 7.0, 1e-3 * i as f64 + 123_456.789))
            .collect(),
        intensity: Some((0..n).map(|i| (i * 911 % 65536) as u16).collect()),
        rgb_u16: Some((0..n).map(|i| [(i % 256) as u16 * 257, 0, 65535]).collect()),
        extra: vec![ExtraField::new("range_m", ExtraValues::F32((0..n).map(|i| i as f32 * 0.25).collect()))],
        ..PointChunk::default()
    }
}

#[test]
fn io_ply_ascii_and_binary_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    // 1 point, and a size that is no multiple of anything.
    for n in [1, 1237] {
        let c = cloud(n);
        for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
            let path = dir.path().join(format!("c{n}_{enc:?}.ply"));
            write_ply(&path, &c, enc).unwrap();
            let (back, skipped) = read_ply(&path).unwrap();
            assert_eq!(skipped, 0);
            assert_eq!(back.positions_m, c.positions_m, "{enc:?}: doubles round-trip exactly");
            assert_eq!(back.intensity, c.intensity, "{enc:?}");
            assert_eq!(back.rgb_u16, c.rgb_u16, "{enc:?}: 8-bit colours x257 round-trip");
            assert_eq!(back.extra, c.extra, "{enc:?}: float property");
        }
    }
    let leftovers = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| e.as_ref().is_ok_and(|e| e.file_name().to_string_lossy().contains(georay::io::TEMP_MARKER)));
    assert_eq!(leftovers.count(), 0, "no temporary files left");
}

#[test]
fn io_write_point_cloud_picks_the_format_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let c = cloud(300);
    for (name, tol_m) in [("c.laz", 5e-4), ("c.las", 5e-4), ("c.ply", 0.0), ("c.bin", 0.01)] {
        let path = dir.path().join(name);
        georay::io::write_point_cloud(&path, &c).unwrap();
        let back = georay::io::read_point_cloud(&path).unwrap();
        assert_eq!(back.len(), c.len(), "{name}");
        let worst = back.positions_m.iter().zip(&c.positions_m).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
        assert!(worst <= tol_m, "{name}: {worst} m");
        if name.starts_with("c.la") {
            assert_eq!(back.rgb_u16, c.rgb_u16, "{name}");
            assert_eq!(back.extra_field("range_m").map(|f| &f.values), Some(&c.extra[0].values), "{name}");
        }
    }
    let pcd = dir.path().join("c.pcd");
    let err = georay::io::write_point_cloud(&pcd, &c).unwrap_err().to_string();
    assert!(err.contains("c.pcd") && !pcd.exists(), "{err}");
}

#[test]
fn io_ply_and_pcd_of_the_same_real_scan_agree() {
    let Some(dir) = shared_data("koide_gicp_pair") else {
        return;
    };
    // SOURCE.md: source.ply == fast_gicp_251371071.pcd (69792 pts), target.ply == 251370668.pcd (69088).
    for (ply, pcd, n) in
        [("source.ply", "fast_gicp_251371071.pcd", 69792), ("target.ply", "fast_gicp_251370668.pcd", 69088)]
    {
        let (p, skipped) = read_ply(&dir.join(ply)).unwrap();
        assert_eq!(skipped, 0);
        assert_eq!(p.len(), n, "{ply}: vertex count");
        assert!(p.extra_field("scalar_intensity").is_some(), "{ply}: float intensity kept as extra");
        let meta = read_pcd_meta(&dir.join(pcd)).unwrap();
        assert_eq!(meta.num_points, n as u64, "{pcd}: header POINTS");
        let (q, skipped) = read_pcd(&dir.join(pcd)).unwrap();
        assert_eq!(skipped, 0);
        assert_eq!(q.len() as u64, meta.num_points, "{pcd}: points read = header");
        let names: Vec<_> = q.extra.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["intensity"], "{pcd}: float intensity kept as extra");
        let mut a: Vec<[u64; 3]> =
            p.positions_m.iter().map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]).collect();
        let mut b: Vec<[u64; 3]> =
            q.positions_m.iter().map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]).collect();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "{ply} and {pcd} hold the same points (bit-exact, as sets)");
        // Through the dispatcher too.
        let mut r = open_point_cloud(&dir.join(pcd)).unwrap();
        assert_eq!(r.point_count(), n as u64);
        assert_eq!(r.next_chunk(1000).unwrap().unwrap().len(), 1000);
    }
}

#[test]
fn io_kitti_bin_real_scan_count_and_round_trip() {
    let Some(dir) = shared_data("kitti_overlapnet_pair") else {
        return;
    };
    for (name, n) in [("000000.bin", 124_668), ("000001.bin", 124_605)] {
        let path = dir.join(name);
        let size = std::fs::metadata(&path).unwrap().len() as usize;
        let (c, skipped) = read_kitti_bin(&path).unwrap();
        assert_eq!(skipped, 0);
        assert_eq!(c.len(), size / KITTI_RECORD_BYTES, "{name}: count = file size / 16");
        assert_eq!(c.len(), n, "{name}: count in SOURCE.md");
        let Some(ExtraValues::F32(refl)) = c.extra_field(REFLECTANCE).map(|f| &f.values) else { panic!() };
        assert!(refl.iter().all(|r| (0.0..=1.0).contains(r)), "{name}: reflectance in [0, 1]");
        let ranges_m: Vec<f64> = c.positions_m.iter().map(|p| p.length()).collect();
        let max_range_m = ranges_m.iter().copied().fold(0.0, f64::max);
        assert!(max_range_m > 50.0 && max_range_m < 130.0, "{name}: HDL-64 max range {max_range_m} m");
        let out = tempfile::tempdir().unwrap();
        let copy = out.path().join("copy.bin");
        write_kitti_bin(&copy, &c).unwrap();
        assert_eq!(std::fs::read(&copy).unwrap(), std::fs::read(&path).unwrap(), "{name}: byte-identical rewrite");
    }
}

#[test]
fn io_real_images_decode_to_rgb8() {
    let Some(dir) = shared_data("kitti_object_3frames") else {
        return;
    };
    // SOURCE.md: 1224x370 (000000), 1242x375 (000001, 000002), 8-bit RGB.
    for (name, w, h) in [("000000.png", 1224, 370), ("000001.png", 1242, 375), ("000002.png", 1242, 375)] {
        let path = dir.join("image_2").join(name);
        let img = read_image(&path).unwrap();
        assert_eq!(img.dimensions(), (w, h), "{name}");
        let info = read_image_info(&path).unwrap();
        assert_eq!((info.width_px, info.height_px, info.color_type.as_str()), (w, h, "Rgb8"), "{name}");
    }
}

#[test]
fn io_exr_f32_round_trip_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [(1, 1), (37, 13)] {
        let values: Vec<f32> = (0..w * h)
            .map(|i| match i % 5 {
                0 => f32::NAN,
                1 => -0.0,
                2 => f32::MIN_POSITIVE,
                _ => i as f32 * 1.000_001 + 1e6,
            })
            .collect();
        let raster = RasterF32 { width_px: w, height_px: h, channel: "depth_m".into(), values };
        let path = dir.path().join(format!("d{w}x{h}.exr"));
        write_exr_f32(&path, &raster).unwrap();
        let back = read_exr_f32(&path, None).unwrap();
        assert_eq!((back.width_px, back.height_px, back.channel.as_str()), (w, h, "depth_m"));
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.values), bits(&raster.values), "{w}x{h}: bit-exact");
        let (iw, ih, ch) = read_exr_info(&path).unwrap();
        assert_eq!((iw, ih, ch.len()), (w, h, 1));
        assert_eq!(ch[0].nan_count, raster.values.iter().filter(|v| v.is_nan()).count() as u64);
    }
}

fn synthetic(n: usize, gps: bool, rgb: bool) -> PointChunk {
    let base = DVec3::new(500_123.456_7, 4_200_987.654_3, 123.25);
    PointChunk {
        positions_m: (0..n)
            .map(|i| base + DVec3::new(i as f64 * 0.731, -(i as f64) * 0.117, (i % 7) as f64 * 0.5))
            .collect(),
        intensity: Some((0..n).map(|i| (i * 37 % 65536) as u16).collect()),
        gps_time_s: gps.then(|| (0..n).map(|i| 345_600.0 + i as f64 * 1e-5).collect()),
        rgb_u16: rgb.then(|| (0..n).map(|i| [(i * 3) as u16, (i * 5) as u16, 65535 - i as u16]).collect()),
        classification: Some((0..n).map(|i| (i % 19) as u8).collect()),
        return_number: Some((0..n).map(|i| (i % 3 + 1) as u8).collect()),
        number_of_returns: Some(vec![3; n]),
        extra: Vec::new(),
    }
}

/// Writes `chunk` in two calls and reads it back whole.
fn round_trip(path: &Path, chunk: &PointChunk, options: LasWriteOptions) -> (LasReader, PointChunk) {
    let mut w = LasWriter::create(path, options).unwrap();
    let half = chunk.len() / 2;
    w.write_chunk(&chunk.slice(0..half)).unwrap();
    assert!(!path.exists(), "output must not appear before finish");
    w.write_chunk(&chunk.slice(half..chunk.len())).unwrap();
    assert_eq!(w.finish().unwrap(), chunk.len() as u64);
    let mut r = LasReader::open(path).unwrap();
    let back = r.next_chunk(chunk.len() + 10).unwrap().unwrap();
    assert!(r.next_chunk(10).unwrap().is_none());
    (r, back)
}

fn assert_same_points(want: &PointChunk, got: &PointChunk, scale_m: f64, ctx: &str) {
    assert_eq!(want.len(), got.len(), "{ctx}: count");
    for (i, (a, b)) in want.positions_m.iter().zip(&got.positions_m).enumerate() {
        assert!((*a - *b).abs().max_element() <= scale_m / 2.0 + 1e-9, "{ctx} record {i}: {a} vs {b} (tol scale/2)");
    }
    assert_eq!(want.intensity, got.intensity, "{ctx}: intensity");
    assert_eq!(want.classification, got.classification, "{ctx}: classification");
    assert_eq!(want.return_number, got.return_number, "{ctx}: return number");
    assert_eq!(want.number_of_returns, got.number_of_returns, "{ctx}: number of returns");
    if want.gps_time_s.is_some() {
        assert_eq!(want.gps_time_s, got.gps_time_s, "{ctx}: GPS time bit-exact");
    }
    if want.rgb_u16.is_some() {
        assert_eq!(want.rgb_u16, got.rgb_u16, "{ctx}: RGB");
    }
}

#[test]
fn io_las_write_read_round_trip_every_point_format() {
    let dir = tempfile::tempdir().unwrap();
    for (format, gps, rgb) in [
        (0, false, false),
        (1, true, false),
        (2, false, true),
        (3, true, true),
        (6, true, false),
        (7, true, true),
        (8, true, true),
    ] {
        for ext in ["las", "laz"] {
            let path = dir.path().join(format!("pf{format}.{ext}"));
            let chunk = synthetic(1001, gps, rgb);
            let explicit = if format >= 6 { Some(format) } else { None };
            let opts = LasWriteOptions {
                point_format: explicit,
                gps_time_type: GpsTimeType::AdjustedStandard,
                ..Default::default()
            };
            let (r, back) = round_trip(&path, &chunk, opts);
            let ctx = format!("PF{format} .{ext}");
            assert_eq!(r.info().point_format_id, format, "{ctx}: point format chosen");
            assert_eq!(r.info().compressed, ext == "laz", "{ctx}");
            assert_eq!(r.info().gps_time_type, GpsTimeType::AdjustedStandard, "{ctx}");
            assert_eq!(r.info().scale_m, DVec3::splat(0.001), "{ctx}: scale");
            // The offset comes from the first chunk written (points 0..500).
            assert_eq!(r.info().offset_m, DVec3::new(500_123.0, 4_200_929.0, 123.0), "{ctx}: offset = floored min");
            assert_same_points(&chunk, &back, 0.001, &ctx);
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_name().to_string_lossy().contains(georay::io::TEMP_MARKER))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn io_las_extra_bytes_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let n = 777;
    let mut chunk = synthetic(n, true, true);
    chunk.extra.push(ExtraField::new("image_id", ExtraValues::U32((0..n as u32).map(|i| i * 100_003).collect())));
    chunk.extra.push(ExtraField::new("view_count", ExtraValues::U8((0..n).map(|i| (i % 251) as u8).collect())));
    chunk.extra.push(ExtraField::new("hits", ExtraValues::U16((0..n).map(|i| (i * 77) as u16).collect())));
    let spec = |name: &str, t| ExtraFieldSpec { name: name.into(), data_type: t, description: format!("{name} test") };
    let opts = LasWriteOptions {
        extra_fields: vec![
            spec("image_id", ExtraType::U32),
            spec("view_count", ExtraType::U8),
            spec("hits", ExtraType::U16),
        ],
        ..Default::default()
    };
    for ext in ["las", "laz"] {
        let path = dir.path().join(format!("extra.{ext}"));
        let (r, back) = round_trip(&path, &chunk, opts.clone());
        assert_eq!(r.info().point_format_id, 3);
        assert_eq!(r.info().record_len, 34 + 4 + 1 + 2, ".{ext}: record length");
        let d = &r.info().extra_bytes;
        assert_eq!(
            d.iter().map(|d| (d.name.as_str(), d.data_type)).collect::<Vec<_>>(),
            [("image_id", 5), ("view_count", 1), ("hits", 3)]
        );
        assert_eq!(d[0].description, "image_id test");
        assert_same_points(&chunk, &back, 0.001, ext);
        assert_eq!(back.extra, chunk.extra, ".{ext}: extra fields");
    }
}
