//! Properties of the CPU overlays: exact rectangles, anti-aliased lines, polygons, text, legend.

use georay_render::overlay::{
    draw_legend, draw_line, draw_marker, draw_polyline, draw_text, fill_polygon, fill_rect, stroke_polygon,
    stroke_rect, Font, Legend, Marker, Rect,
};
use georay_render::{ColorMap, RgbaImage};
use glam::Vec2;

use super::common::ink_pixels;

const BG: [u8; 4] = [0, 0, 0, 255];
const RED: [u8; 4] = [255, 0, 0, 255];

#[test]
fn filled_rectangle_covers_exactly_its_pixels() {
    let rect = Rect::new(3, 5, 7, 4);
    let mut image = RgbaImage::new(20, 12, BG);
    fill_rect(&mut image, rect, RED);
    let ink = ink_pixels(&image, BG);
    assert_eq!(ink.len(), 28);
    assert!(ink.iter().all(|&(x, y)| rect.contains(x as i32, y as i32) && image.pixel(x, y) == Some(RED)));
    // The same rectangle as a polygon on whole-pixel corners, and clipped at the image edge.
    let mut poly = RgbaImage::new(20, 12, BG);
    let corners = [Vec2::new(3.0, 5.0), Vec2::new(10.0, 5.0), Vec2::new(10.0, 9.0), Vec2::new(3.0, 9.0)];
    fill_polygon(&mut poly, &corners, RED);
    assert_eq!(poly, image, "polygon on pixel corners covers exactly the rectangle's pixels");
    let mut clipped = RgbaImage::new(4, 4, BG);
    fill_rect(&mut clipped, Rect::new(-2, 2, 10, 10), RED);
    assert_eq!(ink_pixels(&clipped, BG).len(), 8);
}

#[test]
fn stroked_rectangle_is_a_one_pixel_frame() {
    let mut image = RgbaImage::new(10, 10, BG);
    stroke_rect(&mut image, Rect::new(2, 2, 5, 4), 1, RED);
    assert_eq!(ink_pixels(&image, BG).len(), 2 * 5 + 2 * 2);
    assert_eq!(image.pixel(4, 3), Some(BG), "inside stays empty");
}

#[test]
fn half_transparent_fill_blends_source_over() {
    let mut image = RgbaImage::new(4, 4, [0, 0, 255, 255]);
    fill_polygon(
        &mut image,
        &[Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 4.0), Vec2::new(0.0, 4.0)],
        [255, 0, 0, 128],
    );
    assert_eq!(image.pixel(1, 1), Some([128, 0, 127, 255]));
}

#[test]
fn lines_are_anti_aliased_and_symmetric() {
    let mut image = RgbaImage::new(21, 21, BG);
    draw_line(&mut image, Vec2::new(2.0, 10.5), Vec2::new(19.0, 10.5), 1.0, [255; 4]);
    assert_eq!(image.pixel(10, 10), Some([255; 4]), "on the line: full coverage");
    assert_eq!(image.pixel(10, 9), Some(BG), "1 px away from a 1 px line: no coverage");
    let mut diag = RgbaImage::new(21, 21, BG);
    draw_line(&mut diag, Vec2::new(2.0, 2.0), Vec2::new(19.0, 19.0), 2.0, [255; 4]);
    let partial = diag.rgba.chunks_exact(4).filter(|p| p[0] > 0 && p[0] < 255).count();
    assert!(partial > 10, "a diagonal line has partially covered edge pixels ({partial})");
    for y in 0..21 {
        for x in 0..21 {
            assert_eq!(diag.pixel(x, y), diag.pixel(y, x), "mirror symmetry about the diagonal at ({x}, {y})");
        }
    }
    let mut poly = RgbaImage::new(21, 21, BG);
    let path = [Vec2::new(2.0, 2.0), Vec2::new(18.0, 2.0), Vec2::new(18.0, 18.0)];
    draw_polyline(&mut poly, &path, 3.0, [255, 255, 255, 128]);
    let corner = poly.pixel(18, 2).expect("inside");
    let edge = poly.pixel(10, 2).expect("inside");
    assert_eq!(corner, edge, "the joint is blended once, not twice");
}

#[test]
fn markers_are_centred() {
    for marker in [Marker::Cross, Marker::DiagonalCross, Marker::Circle, Marker::Disc] {
        let mut image = RgbaImage::new(21, 21, BG);
        draw_marker(&mut image, Vec2::new(10.5, 10.5), marker, 11.0, [255; 4]);
        let ink = ink_pixels(&image, BG);
        assert!(!ink.is_empty(), "{marker:?} drew nothing");
        let (sx, sy) = ink.iter().fold((0.0, 0.0), |(sx, sy), &(x, y)| (sx + x as f64, sy + y as f64));
        let n = ink.len() as f64;
        assert!((sx / n - 10.0).abs() < 0.01 && (sy / n - 10.0).abs() < 0.01, "{marker:?} centroid off");
        assert!(ink.iter().all(|&(x, y)| (4..=16).contains(&x) && (4..=16).contains(&y)), "{marker:?} too big");
        if marker == Marker::Circle {
            assert_eq!(image.pixel(10, 10), Some(BG), "a circle is hollow");
        }
    }
}

#[test]
fn text_renders_ink_inside_its_box() {
    let font = Font::dejavu_sans().expect("shipped font parses");
    let mut image = RgbaImage::new(120, 40, BG);
    let rect = draw_text(&mut image, &font, "georay 42 m", Vec2::new(5.0, 8.0), 16.0, [255; 4]);
    let ink = ink_pixels(&image, BG);
    assert!(ink.len() > 100, "only {} ink pixels", ink.len());
    let grown = Rect::new(rect.x - 1, rect.y - 1, rect.width + 2, rect.height + 2);
    assert!(ink.iter().all(|&(x, y)| grown.contains(x as i32, y as i32)), "ink outside {rect:?}");
    assert!(rect.width > 60 && rect.width < 110 && (16..=20).contains(&rect.height), "box {rect:?}");
    let (w1, h1) = font.measure("a\nbb", 10.0);
    let (w2, h2) = font.measure("bb", 10.0);
    assert_eq!(w1, w2);
    assert!(h1 > 1.9 * h2);
}

#[test]
fn legend_bar_runs_from_max_at_top_to_min_at_bottom() {
    let font = Font::dejavu_sans().expect("font");
    let mut image = RgbaImage::new(80, 100, [40, 40, 40, 255]);
    let legend = Legend {
        map: ColorMap::Viridis,
        min: -2.0,
        max: 15.5,
        unit: " m".into(),
        title: Some("height".into()),
        ..Legend::default()
    };
    let bar = Rect::new(6, 25, 10, 64);
    let outer = draw_legend(&mut image, &font, &legend, bar);
    assert_eq!(image.pixel(10, 25), Some(ColorMap::Viridis.map(1.0 - 0.5 / 64.0, 0.0, 1.0)));
    assert_eq!(image.pixel(10, 88), Some(ColorMap::Viridis.map(0.5 / 64.0, 0.0, 1.0)));
    let labels = ink_pixels(&image, [40, 40, 40, 255]).into_iter().filter(|&(x, _)| x > 20).count();
    assert!(labels > 50, "min/max labels drawn beside the bar");
    assert!(outer.contains(5, 10) && outer.contains(40, 92));
}

#[test]
fn polygon_outline_and_fill_stay_inside_their_bounds() {
    let mut image = RgbaImage::new(30, 30, BG);
    let tri = [Vec2::new(5.0, 5.0), Vec2::new(25.0, 8.0), Vec2::new(12.0, 24.0)];
    fill_polygon(&mut image, &tri, [0, 255, 0, 100]);
    stroke_polygon(&mut image, &tri, 1.5, [255; 4]);
    let ink = ink_pixels(&image, BG);
    assert!(ink.iter().all(|&(x, y)| (3..28).contains(&x) && (3..27).contains(&y)));
    assert_ne!(image.pixel(14, 12), Some(BG), "interior filled");
}
