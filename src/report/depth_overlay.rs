//! LiDAR over an image: projected points as depth-coloured square dots drawn far to near, in
//! georay-render's Turbo colour map.

use georay_render::overlay::{fill_rect, Rect};
use georay_render::{ColorMap, RgbaImage};

use crate::kernels::project_points::ProjectedPoint;

/// Draws every projected point (code 0) as a `dot_px` square coloured by depth between `near_m`
/// and `far_m`; nearer points are drawn last so they stay on top. Returns the count drawn.
pub fn draw_depth_dots(
    image: &mut RgbaImage,
    projected: &[ProjectedPoint],
    near_m: f32,
    far_m: f32,
    dot_px: u32,
) -> usize {
    let mut visible: Vec<&ProjectedPoint> = projected.iter().filter(|p| p.code == 0).collect();
    visible.sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m));
    let half = dot_px as i32 / 2;
    for p in &visible {
        let color = ColorMap::Turbo.map(p.depth_m, near_m, far_m);
        let (cu, cv) = (p.u_px.round() as i32, p.v_px.round() as i32);
        fill_rect(image, Rect::new(cu - half, cv - half, dot_px, dot_px), color);
    }
    visible.len()
}
