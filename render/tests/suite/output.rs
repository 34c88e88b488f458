//! PNG and EXR outputs: round trips and atomic writes.

use georay_render::{write_depth_exr, write_png, DepthImage, RgbaImage};

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("georay-render-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn png_round_trips_bit_exact_and_leaves_no_temporary_file() {
    let dir = temp_dir("png");
    let mut image = RgbaImage::new(5, 3, [1, 2, 3, 4]);
    image.set_pixel(4, 2, [250, 128, 0, 255]);
    let path = dir.join("out.png");
    write_png(&path, &image).expect("write");
    let back = image::open(&path).expect("read").to_rgba8();
    assert_eq!((back.width(), back.height()), (5, 3));
    assert_eq!(back.into_raw(), image.rgba);
    let names: Vec<_> = std::fs::read_dir(&dir).expect("list").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("out.png")]);
    let bad = RgbaImage { width: 5, height: 3, rgba: vec![0; 7] };
    assert!(write_png(&dir.join("bad.png"), &bad).is_err());
    assert!(!dir.join("bad.png").exists());
    assert!(write_png(&dir.join("missing/x.png"), &image).is_err(), "missing folder is an error");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn depth_exr_round_trips_f32_bit_exact() {
    let dir = temp_dir("exr");
    let depth_m = vec![0.5, 1.25, f32::INFINITY, 1234.567, 0.0, 7.0];
    let depth = DepthImage { width: 3, height: 2, depth_m: depth_m.clone() };
    let path = dir.join("depth.exr");
    write_depth_exr(&path, &depth).expect("write");
    let image = exr::prelude::read_first_flat_layer_from_file(&path).expect("read exr");
    let channel = &image.layer_data.channel_data.list[0];
    assert_eq!(channel.name.to_string(), "Z");
    let values: Vec<f32> = channel.sample_data.values_as_f32().collect();
    assert_eq!(
        values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        depth_m.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
}
