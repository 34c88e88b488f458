//! Properties of the point renderer: projection, depth test, top view, colours, determinism.

use georay_render::{ColorMap, EyeDomeLighting, PointColors, PointScene, View};
use glam::{Mat4, Vec2, Vec3};

use super::common::{gpu, ink_pixels};

const BLACK: [u8; 4] = [0, 0, 0, 255];

fn render(scene: &PointScene, view: &View) -> georay_render::RgbaImage {
    let g = gpu();
    g.renderer.render(&g.device, &g.queue, scene, view).expect("render")
}

fn block(x0: u32, y0: u32, side: u32) -> Vec<(u32, u32)> {
    (y0..y0 + side).flat_map(|y| (x0..x0 + side).map(move |x| (x, y))).collect()
}

/// 64 x 64, 90 degree vertical field of view, eye at the origin looking down -z.
fn identity_perspective() -> View {
    View::perspective(64, 64, Mat4::IDENTITY, std::f32::consts::FRAC_PI_2, 0.1, 100.0)
}

#[test]
fn point_at_known_position_lands_on_expected_pixel() {
    // tan(45 deg) = 1: ndc = (x, y) / -z; pixel centre (48.5, 24.5) is ndc (0.515625, 0.234375).
    let view = View { point_size_px: 3.0, ..identity_perspective() };
    let positions = [[0.515625 * 2.0, 0.234375 * 2.0, -2.0]];
    let image = render(&PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) }, &view);
    assert_eq!(ink_pixels(&image, BLACK), block(47, 23, 3));
    assert_eq!(image.pixel(48, 24), Some([255; 4]));
    let (px, _) = view.project_px(Vec3::from(positions[0])).expect("in front");
    assert!((px - Vec2::new(48.5, 24.5)).length() < 1e-3, "project_px gave {px}");
}

#[test]
fn point_behind_eye_is_not_drawn() {
    let positions = [[0.0, 0.0, 2.0]];
    let image =
        render(&PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) }, &identity_perspective());
    assert!(ink_pixels(&image, BLACK).is_empty());
}

#[test]
fn nearer_points_occlude_farther_ones_in_any_order() {
    let near = [0.0, 0.0, -2.0];
    let far = [0.0, 0.0, -5.0];
    let view = View { point_size_px: 5.0, ..identity_perspective() };
    for (positions, colors) in [([near, far], [[255, 0, 0], [0, 0, 255]]), ([far, near], [[0, 0, 255], [255, 0, 0]])] {
        let image = render(&PointScene { positions: &positions, colors: PointColors::Rgb(&colors) }, &view);
        assert_eq!(image.pixel(32, 32), Some([255, 0, 0, 255]), "near red point must win the depth test");
    }
}

#[test]
fn top_orthographic_view_maps_xy_linearly() {
    let (center, m_per_px) = (Vec2::new(100.0, -50.0), 0.5);
    let view = View { point_size_px: 1.0, ..View::top_orthographic(80, 60, center, m_per_px, -5.0, 20.0) };
    for (i, j) in [(3u32, 7u32), (40, 30), (79, 0), (0, 59), (55, 12)] {
        // Pixel centre (i + 0.5, j + 0.5) back to the ground.
        let x = center.x + (i as f32 + 0.5 - 40.0) * m_per_px;
        let y = center.y - (j as f32 + 0.5 - 30.0) * m_per_px;
        for z in [-5.0, 0.0, 20.0] {
            let positions = [[x, y, z]];
            let image =
                render(&PointScene { positions: &positions, colors: PointColors::Uniform([9, 99, 199, 255]) }, &view);
            assert_eq!(ink_pixels(&image, BLACK), vec![(i, j)], "point ({x}, {y}, {z})");
        }
    }
}

#[test]
fn rgb_and_scalar_colours_are_exact() {
    let view = View { point_size_px: 1.0, ..View::top_orthographic(8, 1, Vec2::new(4.0, 0.5), 1.0, 0.0, 1.0) };
    let positions: Vec<[f32; 3]> = (0..8).map(|i| [i as f32 + 0.5, 0.5, 0.0]).collect();
    let rgb: Vec<[u8; 3]> = (0..8).map(|i| [i * 30, 255 - i * 30, 7]).collect();
    let image = render(&PointScene { positions: &positions, colors: PointColors::Rgb(&rgb) }, &view);
    for (i, c) in rgb.iter().enumerate() {
        assert_eq!(image.pixel(i as u32, 0), Some([c[0], c[1], c[2], 255]));
    }
    let values = [-10.0, 0.0, 0.25, 0.5, 0.75, 1.0, 99.0, f32::NAN];
    for map in [ColorMap::Turbo, ColorMap::Viridis, ColorMap::Gray] {
        let colors = PointColors::Scalar { values: &values, map, min: 0.0, max: 1.0 };
        let image = render(&PointScene { positions: &positions, colors }, &view);
        for (i, v) in values.iter().enumerate().take(7) {
            assert_eq!(image.pixel(i as u32, 0), Some(map.map(*v, 0.0, 1.0)), "{map:?} value {v}");
        }
        assert_eq!(image.pixel(7, 0), Some(BLACK), "NaN values are not drawn");
    }
    assert_eq!(ColorMap::Turbo.map(0.0, 0.0, 1.0), [48, 18, 59, 255]);
    assert_eq!(ColorMap::Viridis.map(1.0, 0.0, 1.0), [253, 231, 37, 255]);
}

/// A few thousand points on a wavy surface, coloured by height.
fn wavy_surface() -> (Vec<[f32; 3]>, Vec<f32>) {
    let mut positions = Vec::new();
    for i in 0..60 {
        for j in 0..60 {
            let (x, y) = (i as f32 * 0.2 - 6.0, j as f32 * 0.2 - 6.0);
            positions.push([x, y, (x * 0.8).sin() * (y * 0.6).cos()]);
        }
    }
    let heights = positions.iter().map(|p| p[2]).collect();
    (positions, heights)
}

#[test]
fn rendering_is_deterministic_and_chunking_does_not_change_the_image() {
    let g = gpu();
    let (positions, heights) = wavy_surface();
    let scene = PointScene {
        positions: &positions,
        colors: PointColors::Scalar { values: &heights, map: ColorMap::Turbo, min: -1.0, max: 1.0 },
    };
    let view = View {
        eye_dome: Some(EyeDomeLighting::default()),
        ..View::look_at(96, 64, Vec3::new(0.0, -12.0, 6.0), Vec3::ZERO, Vec3::Z, 0.9)
    };
    let first = g.renderer.render_frame(&g.device, &g.queue, &scene, &view).expect("render");
    let second = g.renderer.render_frame(&g.device, &g.queue, &scene, &view).expect("render again");
    assert_eq!(first.color, second.color, "same input, same bytes");
    assert_eq!(first.depth, second.depth);
    assert!(ink_pixels(&first.color, BLACK).len() > 1000);
    let chunked = georay_render::PointCloudRenderer::new(&g.device).with_max_points_per_chunk(1000);
    assert_eq!(chunked.max_points_per_chunk(), 1000);
    let third = chunked.render_frame(&g.device, &g.queue, &scene, &view).expect("chunked render");
    assert_eq!(first.color, third.color, "4 chunks of 1000 points draw the same image as one");
}

#[test]
fn depth_frame_holds_metres_along_the_view_direction() {
    let g = gpu();
    let positions = [[0.0, 0.0, -7.5]];
    let scene = PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) };
    let frame = g.renderer.render_frame(&g.device, &g.queue, &scene, &identity_perspective()).expect("render");
    let d = frame.depth.at(32, 32).expect("inside");
    assert!((d - 7.5).abs() < 1e-3, "depth {d} m, expected 7.5 m within 1 mm");
    assert_eq!(frame.depth.at(0, 0), Some(f32::INFINITY));
}

#[test]
fn eye_dome_lighting_darkens_the_far_side_of_a_depth_edge_only() {
    // A near square in front of a far plane, both white, seen from above.
    let mut positions = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            let (x, y) = (i as f32 + 0.5, j as f32 + 0.5);
            let near = (10..30).contains(&i) && (10..30).contains(&j);
            positions.push([x, y, if near { 10.0 } else { 0.0 }]);
        }
    }
    let plain = View { point_size_px: 1.0, ..View::top_orthographic(40, 40, Vec2::new(20.0, 20.0), 1.0, 0.0, 10.0) };
    let lit = View { eye_dome: Some(EyeDomeLighting { strength: 1.0, radius_px: 1.0 }), ..plain };
    let scene = PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) };
    let unlit_image = render(&scene, &plain);
    assert!(unlit_image.rgba.iter().all(|&b| b == 255), "without EDL every pixel is white");
    let image = render(&scene, &lit);
    assert_eq!(image.pixel(20, 20), Some([255; 4]), "flat interior unshaded");
    assert_eq!(image.pixel(2, 2), Some([255; 4]), "flat far plane unshaded");
    let far_edge = image.pixel(9, 20).expect("inside")[0];
    assert!(far_edge < 128, "far pixel beside the near square must darken, got {far_edge}");
    assert_eq!(image.pixel(10, 20), Some([255; 4]), "near side of the edge stays lit");
}

#[test]
fn bad_inputs_are_errors_and_empty_scenes_clear() {
    let g = gpu();
    let positions = [[0.0, 0.0, -1.0]; 3];
    let rgb = [[1, 2, 3]; 2];
    let view = identity_perspective();
    let bad = PointScene { positions: &positions, colors: PointColors::Rgb(&rgb) };
    assert!(g.renderer.render(&g.device, &g.queue, &bad, &view).is_err());
    let zero = View { width_px: 0, ..view };
    let ok = PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) };
    assert!(g.renderer.render(&g.device, &g.queue, &ok, &zero).is_err());
    let empty = PointScene { positions: &[], colors: PointColors::Uniform([255; 4]) };
    let image = render(&empty, &View { background: [10, 20, 30, 255], ..view });
    assert!(image.rgba.chunks_exact(4).all(|p| p == [10, 20, 30, 255]));
}

#[test]
fn odd_image_sizes_read_back_without_row_padding() {
    // 65 px rows are 260 bytes, padded to 512 on the GPU; 1 x 1 is the smallest image.
    for (w, h) in [(65u32, 3u32), (1, 1), (1, 7), (300, 2)] {
        let view = View {
            point_size_px: 1.0,
            ..View::top_orthographic(w, h, Vec2::new(w as f32 * 0.5, h as f32 * 0.5), 1.0, 0.0, 1.0)
        };
        let positions = [[w as f32 - 0.5, 0.5, 0.0]];
        let image = render(&PointScene { positions: &positions, colors: PointColors::Uniform([255; 4]) }, &view);
        assert_eq!((image.width, image.height, image.rgba.len()), (w, h, (w * h * 4) as usize));
        assert_eq!(ink_pixels(&image, BLACK), vec![(w - 1, h - 1)], "{w} x {h}: bottom-right pixel only");
    }
}
