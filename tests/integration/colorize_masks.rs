//! `georay colorize` with camera masks: a masked image half never colours a point, a mask of the
//! wrong size is an error naming it, and mask files are read at their own bit depth.

use std::path::Path;

use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::projection::project_world_points;
use georay::fusion::sensors::project_trajectory;
use georay::io::read_point_cloud;
use georay::project::Project;

use crate::colorize_cli::{
    check_output, colorize, georay, s, sim_copy, stderr, SIM_IMAGES, SIM_IMAGE_H, SIM_IMAGE_W, UNCOLORED,
};

fn write_mask(path: &Path, w: u32, h: u32, usable_rows: u32) {
    let img = image::GrayImage::from_fn(w, h, |_, y| image::Luma([if y < usable_rows { 255 } else { 0 }]));
    img.save(path).unwrap();
}

#[test]
fn colorize_cli_mask_blanks_bottom_half() {
    let dir = sim_copy();
    let project_path = dir.path().join("project.toml");
    let input = read_point_cloud(&dir.path().join("lidar/vlp16.laz")).unwrap();
    let (_, unmasked) = colorize(&project_path, &dir.path().join("unmasked.laz"), &[]);

    let mut project = Project::load(&project_path).unwrap();
    std::fs::create_dir(dir.path().join("masks")).unwrap();
    let half = SIM_IMAGE_H / 2;
    for cam in &mut project.cameras {
        let mask = dir.path().join("masks").join(format!("{}.png", cam.name));
        write_mask(&mask, SIM_IMAGE_W, SIM_IMAGE_H, half);
        cam.mask = Some(mask);
    }
    project.save(&project_path).unwrap();
    let (summary, masked) = colorize(&project_path, &dir.path().join("masked.laz"), &[]);
    check_output(&summary, &masked, &input, SIM_IMAGES);

    // Every coloured point projects, in its colour image, into the upper (usable) half.
    let project = Project::load(&project_path).unwrap();
    let catalogue = ImageCatalog::for_colorize(&project, &project_trajectory(&project).unwrap()).unwrap();
    let mut colored = 0usize;
    for (i, &id) in masked.image_id.iter().enumerate() {
        if id == UNCOLORED {
            continue;
        }
        colored += 1;
        let im = &catalogue.images[id as usize];
        let p = project_world_points(
            None,
            &catalogue.cameras[im.camera_index].camera,
            &im.camera_from_world,
            &input.positions_m[i..=i],
        )
        .unwrap()[0];
        assert_eq!(p.code, 0, "point {i} coloured by image {id} that does not see it");
        let row = (p.v_px + 0.5).floor();
        assert!(row < half as f32, "point {i} coloured from masked row {row} of image {id}");
    }
    // The mask can only remove views.
    for i in 0..input.len() {
        assert!(masked.view_count[i] <= unmasked.view_count[i], "point {i}: mask added a view");
    }
    let unmasked_colored = unmasked.image_id.iter().filter(|&&id| id != UNCOLORED).count();
    eprintln!("mask bottom half: {colored} coloured vs {unmasked_colored} unmasked");
    assert!(colored > 0 && colored < unmasked_colored * 9 / 10, "{colored} vs {unmasked_colored}");

    // A mask of the wrong size is an error naming it.
    let mut project = project;
    let bad = dir.path().join("masks/wrong_size.png");
    write_mask(&bad, SIM_IMAGE_W / 2, SIM_IMAGE_H / 2, 10);
    project.cameras[1].mask = Some(bad.clone());
    project.save(&project_path).unwrap();
    let run = georay(&["colorize", s(&project_path), "--out", s(&dir.path().join("bad.laz")), "--backend", "cpu"]);
    assert!(!run.status.success(), "wrong-size mask accepted");
    assert!(stderr(&run).contains("wrong_size.png"), "error does not name the mask: {}", stderr(&run));
    assert!(!dir.path().join("bad.laz").exists(), "failed run left an output");
}

#[test]
fn colorize_mask_is_nonzero_at_file_bit_depth_and_false_outside() {
    use georay::fusion::camera_mask::read_mask;
    let dir = tempfile::tempdir().unwrap();
    let camera = Camera::pinhole(4, 2, Intrinsics { fx: 4.0, fy: 4.0, cx: 2.0, cy: 1.0 }, BrownConrady::default());
    // 16-bit mask: value 1 is non-zero (usable) although it rounds to 0 in 8 bits; last column 0.
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(4, 2, |x, _| image::Luma([u16::from(x < 3)]));
    let path = dir.path().join("mask16.png");
    img.save(&path).unwrap();
    let mask = read_mask(&path, &camera).unwrap();
    assert!(mask.allows(0.0, 0.0) && mask.allows(2.0, 1.0), "16-bit value 1 read as masked");
    assert!(!mask.allows(3.0, 0.0), "zero pixel usable");
    // Past the right edge of row 0 must not read row 1's first (usable) pixel; nor negative clamp.
    assert!(!mask.allows(3.6, 0.0), "column 4 wrapped onto the next row");
    assert!(!mask.allows(-3.0, 0.0), "negative column clamped onto column 0");
    assert!(!mask.allows(0.0, 1.6), "row below the mask usable");
    // Not an image: an error naming the file.
    let junk = dir.path().join("junk_mask.png");
    std::fs::write(&junk, b"junk").unwrap();
    let e = read_mask(&junk, &camera).unwrap_err().to_string();
    assert!(e.contains("junk_mask.png"), "{e}");
}
