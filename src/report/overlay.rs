//! Image overlays: projected points as depth-coloured dots drawn far-to-near.

use crate::kernels::project_points::ProjectedPoint;

use super::colormap::turbo;

/// Draw every projected point (code 0) as a `dot_px` square coloured by depth between
/// `near_m` and `far_m`; nearer points are drawn last so they stay on top. Returns the count drawn.
pub fn draw_depth_dots(
    image: &mut image::RgbImage,
    projected: &[ProjectedPoint],
    near_m: f32,
    far_m: f32,
    dot_px: u32,
) -> usize {
    let mut visible: Vec<&ProjectedPoint> = projected.iter().filter(|p| p.code == 0).collect();
    visible.sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m));
    let (w, h) = image.dimensions();
    let half = dot_px as i64 / 2;
    for p in &visible {
        let t = f64::from((p.depth_m - near_m) / (far_m - near_m).max(1e-6));
        let rgb = image::Rgb(turbo(t));
        let (cu, cv) = (p.u_px.round() as i64, p.v_px.round() as i64);
        for dv in -half..(dot_px as i64 - half) {
            for du in -half..(dot_px as i64 - half) {
                let (x, y) = (cu + du, cv + dv);
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    image.put_pixel(x as u32, y as u32, rgb);
                }
            }
        }
    }
    visible.len()
}
