//! A perspective picture of a colourised cloud (the RGB georay colorize wrote), uncoloured points
//! in dark grey, looking along the cloud's long horizontal axis from above and behind.

use std::path::Path;

use georay_render::{PointCloudRenderer, PointColors, PointScene, View};
use glam::{DVec3, Vec3};

use super::draw::{render_error, save_png};
use crate::fusion::colorize::IMAGE_ID_FIELD;
use crate::fusion::colorize_blend::UNCOLORED_IMAGE_ID;
use crate::gpu::GpuContext;
use crate::io::{open_point_cloud, ExtraValues};
use crate::{Error, Result};

/// Drawn colour of points no image saw.
pub const UNCOLORED_GREY: [u8; 3] = [70, 70, 70];

/// Points read per chunk.
const CHUNK_POINTS: usize = 1 << 20;

/// What [`render_colored_view`] drew.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ColoredView {
    /// The PNG.
    pub png: std::path::PathBuf,
    /// Points drawn (every `stride`-th of the file).
    pub points_drawn: usize,
    /// Of those, points without colour (drawn grey).
    #[serde(rename = "uncoloured_drawn")]
    pub uncolored_drawn: usize,
}

/// Render `colored_las` (georay colorize output) to `png`, `size_px`, every `stride`-th point.
pub fn render_colored_view(
    ctx: &GpuContext,
    colored_las: &Path,
    png: &Path,
    size_px: [u32; 2],
    stride: usize,
) -> Result<ColoredView> {
    // Streamed chunk by chunk: memory holds the drawn points only, not the whole file.
    let mut reader = open_point_cloud(colored_las)?;
    let (mut kept_m, mut colors, mut uncolored, mut seen_points) = (Vec::new(), Vec::new(), 0, 0usize);
    // Framed on the coloured points (the cameras' reach), not on the LiDAR's far scan rings.
    let empty = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    let (mut framed, mut all) = (empty, empty);
    while let Some(chunk) = reader.next_chunk(CHUNK_POINTS)? {
        let rgb = chunk.rgb_u16.as_ref().ok_or_else(|| Error::format(colored_las, None, "no RGB in the file"))?;
        let ids = chunk.extra.iter().find(|f| f.name == IMAGE_ID_FIELD).and_then(|f| match &f.values {
            ExtraValues::U32(v) => Some(v),
            _ => None,
        });
        for (i, &p) in chunk.positions_m.iter().enumerate() {
            let colored = ids.is_none_or(|v| v[i] != UNCOLORED_IMAGE_ID);
            all = (all.0.min(p), all.1.max(p));
            if colored {
                framed = (framed.0.min(p), framed.1.max(p));
            }
            if (seen_points + i) % stride.max(1) == 0 {
                kept_m.push(p);
                uncolored += usize::from(!colored);
                colors.push(if colored { rgb[i].map(|c| (c >> 8) as u8) } else { UNCOLORED_GREY });
            }
        }
        seen_points += chunk.len();
    }
    if seen_points == 0 {
        return Err(Error::InvalidInput(format!("{}: no points to draw", colored_las.display())));
    }
    let (lo, hi) = if framed.0.is_finite() && framed.1.is_finite() { framed } else { all };
    let centre = (lo + hi) * 0.5;
    let positions: Vec<[f32; 3]> = kept_m.iter().map(|&p| (p - centre).as_vec3().to_array()).collect();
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
    let scene = PointScene { positions: &positions, colors: PointColors::Rgb(&colors) };
    let renderer = PointCloudRenderer::new(&ctx.device);
    let image = renderer.render(&ctx.device, &ctx.queue, &scene, &view).map_err(render_error)?;
    save_png(png, &image)?;
    Ok(ColoredView { png: png.to_path_buf(), points_drawn: positions.len(), uncolored_drawn: uncolored })
}
