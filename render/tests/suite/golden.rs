//! Golden images (render/tests/golden/*.png): small scenes compared by mean absolute difference.

use georay_render::overlay::{
    draw_legend, draw_line, draw_marker, draw_polyline, draw_text, fill_polygon, fill_rect, stroke_polygon, Font,
    Legend, Marker, Rect,
};
use georay_render::{ColorMap, EyeDomeLighting, PointColors, PointScene, RgbaImage, View};
use glam::{Vec2, Vec3};

use super::common::{check_golden, gpu};

/// A street-like scene in a local frame: wavy ground, a wall, two poles (x east, y north, z up).
fn street() -> Vec<[f32; 3]> {
    let mut p = Vec::new();
    for i in 0..80 {
        for j in 0..60 {
            let (x, y) = (i as f32 * 0.25 - 10.0, j as f32 * 0.25 - 5.0);
            p.push([x, y, 0.15 * (x * 0.7).sin() + 0.1 * (y * 1.3).cos()]);
        }
    }
    for i in 0..80 {
        for k in 0..24 {
            p.push([i as f32 * 0.25 - 10.0, 10.0, k as f32 * 0.25]);
        }
    }
    for (px, py) in [(-4.0, 2.0), (5.0, 3.0)] {
        for k in 0..40 {
            for a in 0..8 {
                let t = a as f32 * std::f32::consts::FRAC_PI_4;
                p.push([px + 0.15 * t.cos(), py + 0.15 * t.sin(), k as f32 * 0.12]);
            }
        }
    }
    p
}

#[test]
fn golden_perspective_height_turbo_with_eye_dome() {
    let g = gpu();
    let positions = street();
    let heights: Vec<f32> = positions.iter().map(|p| p[2]).collect();
    let scene = PointScene {
        positions: &positions,
        colors: PointColors::Scalar { values: &heights, map: ColorMap::Turbo, min: -1.0, max: 6.0 },
    };
    let view = View {
        point_size_px: 2.0,
        eye_dome: Some(EyeDomeLighting::default()),
        background: [20, 20, 30, 255],
        ..View::look_at(128, 96, Vec3::new(0.0, -14.0, 5.0), Vec3::new(0.0, 2.0, 1.0), Vec3::Z, 0.9)
    };
    let image = g.renderer.render(&g.device, &g.queue, &scene, &view).expect("render");
    check_golden("perspective_turbo_edl", &image);
}

#[test]
fn golden_top_view_viridis_round_points() {
    let g = gpu();
    let positions = street();
    let heights: Vec<f32> = positions.iter().map(|p| p[2]).collect();
    let scene = PointScene {
        positions: &positions,
        colors: PointColors::Scalar { values: &heights, map: ColorMap::Viridis, min: -0.3, max: 5.0 },
    };
    let view = View {
        point_size_px: 3.0,
        round_points: true,
        background: [255, 255, 255, 255],
        ..View::top_orthographic(96, 96, Vec2::new(0.0, 2.5), 0.25, -1.0, 6.0)
    };
    let image = g.renderer.render(&g.device, &g.queue, &scene, &view).expect("render");
    check_golden("top_viridis_round", &image);
}

#[test]
fn golden_overlays() {
    let font = Font::dejavu_sans().expect("font");
    let mut image = RgbaImage::new(160, 100, [60, 70, 80, 255]);
    fill_rect(&mut image, Rect::new(8, 8, 30, 20), [230, 80, 40, 255]);
    let plot = [Vec2::new(50.0, 10.0), Vec2::new(90.0, 14.0), Vec2::new(84.0, 40.0), Vec2::new(55.0, 34.0)];
    fill_polygon(&mut image, &plot, [80, 220, 80, 110]);
    stroke_polygon(&mut image, &plot, 1.5, [80, 255, 80, 255]);
    draw_line(&mut image, Vec2::new(8.0, 90.0), Vec2::new(100.0, 50.0), 2.0, [255, 255, 0, 255]);
    let lane = [Vec2::new(10.0, 60.0), Vec2::new(30.0, 70.0), Vec2::new(50.0, 62.0), Vec2::new(70.0, 80.0)];
    draw_polyline(&mut image, &lane, 1.0, [0, 200, 255, 255]);
    draw_marker(&mut image, Vec2::new(20.0, 45.0), Marker::Cross, 9.0, [255; 4]);
    draw_marker(&mut image, Vec2::new(35.0, 45.0), Marker::DiagonalCross, 9.0, [255; 4]);
    draw_marker(&mut image, Vec2::new(50.0, 48.0), Marker::Circle, 11.0, [255, 0, 255, 255]);
    draw_marker(&mut image, Vec2::new(65.0, 48.0), Marker::Disc, 7.0, [255, 0, 255, 255]);
    draw_text(&mut image, &font, "pole 3.2 m", Vec2::new(40.0, 84.0), 12.0, [255; 4]);
    let legend = Legend {
        min: -0.3,
        max: 5.0,
        unit: " m".into(),
        title: Some("z".into()),
        text_size_px: 10.0,
        ..Legend::default()
    };
    draw_legend(&mut image, &font, &legend, Rect::new(108, 22, 8, 60));
    check_golden("overlays", &image);
}
