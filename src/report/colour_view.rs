//! A perspective picture of a colourised cloud (the RGB georay colorize wrote), uncoloured points
//! in dark grey, looking along the cloud's long horizontal axis from above and behind.

use std::path::Path;

use georay_render::{PointCloudRenderer, PointColors, PointScene, View};
use glam::{DVec3, Vec3};

use super::snapshots::{render_error, save_png};
use crate::fusion::colorize::IMAGE_ID_FIELD;
use crate::fusion::colorize_blend::UNCOLOURED_IMAGE_ID;
use crate::gpu::GpuContext;
use crate::io::{read_point_cloud, ExtraValues};
use crate::{Error, Result};

/// Drawn colour of points no image saw.
pub const UNCOLOURED_GREY: [u8; 3] = [70, 70, 70];

/// What [`render_coloured_view`] drew.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ColouredView {
    /// The PNG.
    pub png: std::path::PathBuf,
    /// Points drawn (every `stride`-th of the file).
    pub points_drawn: usize,
    /// Of those, points without colour (drawn grey).
    pub uncoloured_drawn: usize,
}

/// Render `coloured_las` (georay colorize output) to `png`, `size_px`, every `stride`-th point.
pub fn render_coloured_view(
    ctx: &GpuContext,
    coloured_las: &Path,
    png: &Path,
    size_px: [u32; 2],
    stride: usize,
) -> Result<ColouredView> {
    let cloud = read_point_cloud(coloured_las)?;
    let rgb = cloud.rgb_u16.as_ref().ok_or_else(|| Error::format(coloured_las, None, "no RGB in the file"))?;
    let ids = cloud.extra.iter().find(|f| f.name == IMAGE_ID_FIELD).and_then(|f| match &f.values {
        ExtraValues::U32(v) => Some(v),
        _ => None,
    });
    if cloud.positions_m.is_empty() {
        return Err(Error::InvalidInput(format!("{}: no points to draw", coloured_las.display())));
    }
    // Framed on the coloured points (the cameras' reach), not on the LiDAR's far scan rings.
    let coloured = |i: usize| ids.is_none_or(|v| v[i] != UNCOLOURED_IMAGE_ID);
    let framed = (0..cloud.len()).filter(|&i| coloured(i)).map(|i| cloud.positions_m[i]);
    let (mut lo, mut hi) = framed.fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| (a.min(p), b.max(p)));
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = cloud.positions_m.iter().fold((lo, hi), |(a, b), p| (a.min(*p), b.max(*p)));
    }
    let centre = (lo + hi) * 0.5;
    let (mut positions, mut colours, mut uncoloured) = (Vec::new(), Vec::new(), 0);
    for i in (0..cloud.len()).step_by(stride.max(1)) {
        positions.push((cloud.positions_m[i] - centre).as_vec3().to_array());
        let seen = coloured(i);
        uncoloured += usize::from(!seen);
        colours.push(if seen { rgb[i].map(|c| (c >> 8) as u8) } else { UNCOLOURED_GREY });
    }
    // Eye behind the near end of the long axis, raised, looking at the centre.
    let extent = (hi - lo).as_vec3();
    let along = if extent.x >= extent.y { Vec3::X } else { Vec3::Y };
    let half_length = extent.x.max(extent.y) * 0.5;
    let eye =
        -along * (half_length * 0.75) + Vec3::Z * (half_length * 0.35) + along.cross(Vec3::Z) * (half_length * 0.2);
    let mut view = View::look_at(size_px[0], size_px[1], eye, Vec3::ZERO, Vec3::Z, 55f32.to_radians());
    view.point_size_px = 2.0;
    view.background = [18, 20, 26, 255];
    view.eye_dome = Some(Default::default());
    let scene = PointScene { positions: &positions, colors: PointColors::Rgb(&colours) };
    let renderer = PointCloudRenderer::new(&ctx.device);
    let image = renderer.render(&ctx.device, &ctx.queue, &scene, &view).map_err(render_error)?;
    save_png(png, &image)?;
    Ok(ColouredView { png: png.to_path_buf(), points_drawn: positions.len(), uncoloured_drawn: uncoloured })
}
