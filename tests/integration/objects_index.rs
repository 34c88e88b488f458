//! The association's building blocks against direct computation: the pixel index selects exactly
//! what a scan of every point selects; the letterbox places an image in a detector input and maps
//! boxes back.

use georay::kernels::project_points::ProjectedPoint;
use georay::objects::letterbox::{Letterbox, PAD_GREY};
use georay::objects::pixel_index::PixelIndex;
use image::RgbImage;

fn scan(projected: &[ProjectedPoint], [u0, u1, v0, v1]: [f64; 4]) -> Vec<usize> {
    (0..projected.len())
        .filter(|&i| {
            let p = &projected[i];
            let (u, v) = (f64::from(p.u_px), f64::from(p.v_px));
            p.code == 0 && u >= u0 && u < u1 && v >= v0 && v < v1
        })
        .collect()
}

/// Every region (inside, straddling and outside the points' bounds, edges on cell borders)
/// selects exactly the points a scan of all of them selects.
#[test]
fn objects_index_selects_what_a_full_scan_selects() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = |n: f64| {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * n
    };
    let projected: Vec<ProjectedPoint> = (0..5000)
        .map(|i| ProjectedPoint {
            u_px: (next(700.0) - 30.0).round() as f32 * if i % 7 == 0 { 1.0 } else { 0.5 },
            v_px: (next(500.0) - 10.0) as f32,
            depth_m: 10.0,
            code: u32::from(i % 11 == 0),
        })
        .collect();
    let index = PixelIndex::new(&projected);
    for _ in 0..300 {
        let (u0, v0) = (next(800.0) - 60.0, next(600.0) - 60.0);
        let region = [u0, u0 + next(200.0), v0, v0 + next(200.0)].map(|x| if next(1.0) < 0.2 { x.round() } else { x });
        assert_eq!(index.points_in(&projected, region), scan(&projected, region), "{region:?}");
    }
    assert_eq!(
        index.points_in(&projected, [-1e9, 1e9, -1e9, 1e9]).len(),
        scan(&projected, [-1e9, 1e9, -1e9, 1e9]).len()
    );
    assert!(PixelIndex::new(&[]).points_in(&[], [0.0, 10.0, 0.0, 10.0]).is_empty());
}

/// A 256 x 128 image in a 64 x 64 input: s = 1/4, 64 x 32 inside, 16 px border above and
/// below; the tensor holds the image there and grey elsewhere; boxes map back by (y - 16) * 4.
#[test]
fn objects_letterbox_places_and_maps_back() {
    let l = Letterbox::new([256, 128], [64, 64]);
    assert_eq!((l.scale, l.pad_px, l.inner_px), (0.25, [0.0, 16.0], [64, 32]));
    let image = RgbImage::from_pixel(256, 128, image::Rgb([255, 0, 51]));
    let t = l.input_tensor(&image);
    assert_eq!(t.len(), 3 * 64 * 64);
    let at = |c: usize, y: usize, x: usize| t[(c * 64 + y) * 64 + x];
    assert_eq!([at(0, 15, 10), at(1, 15, 10), at(0, 48, 63)], [PAD_GREY; 3]);
    assert_eq!([at(0, 16, 0), at(1, 30, 5), at(2, 47, 63)], [1.0, 0.0, 0.2]);
    assert_eq!(l.box_to_image([8.0, 20.0, 16.0, 40.0]), Some([32.0, 16.0, 64.0, 96.0]));
    assert_eq!(l.box_to_image([8.0, 0.0, 16.0, 10.0]), None, "entirely in the border");
    assert_eq!(l.box_to_image([-4.0, 40.0, 4.0, 60.0]), Some([0.0, 96.0, 16.0, 128.0]), "clipped");
    // Odd remainders: the extra pixel goes right / bottom.
    let odd = Letterbox::new([100, 33], [64, 64]);
    assert_eq!((odd.inner_px, odd.pad_px), ([64, 21], [0.0, 21.0]));
}
