//! The report's drawing kit on georay-render's overlay stack: colours, the font, labels, point
//! markers, image loading and PNG writing, and the mapping of render errors into georay's.

use std::path::Path;

use georay_render::overlay::{draw_line, draw_polyline, draw_text, fill_rect, Font, Rect};
use georay_render::RgbaImage;
use glam::{DVec2, Vec2};

use crate::{Error, Result};

/// A backprojected point.
pub const MAGENTA: [u8; 4] = [255, 0, 255, 255];
/// A measured pixel.
pub const RED: [u8; 4] = [255, 0, 0, 255];
/// A true pixel (QC).
pub const GREEN: [u8; 4] = [0, 230, 0, 255];
/// A re-projected solution.
pub const CYAN: [u8; 4] = [0, 230, 255, 255];
/// Error vectors.
pub const YELLOW: [u8; 4] = [255, 230, 0, 255];
/// Label text.
pub const WHITE: [u8; 4] = [255, 255, 255, 255];
/// Half-size of the point markers, pixels.
pub const MARKER_RADIUS_PX: f32 = 9.0;
/// Label text height, pixels.
pub const TEXT_PX: f32 = 13.0;

/// Maps a renderer error into georay's, keeping its kind: file errors stay [`Error::Io`] with the
/// path, font errors [`Error::Font`], bad arguments [`Error::InvalidInput`]; only device failures
/// are [`Error::Gpu`].
pub fn render_error(e: georay_render::Error) -> Error {
    use georay_render::Error as R;
    match e {
        R::Io { path, source } => Error::Io { path, cause: source },
        R::Encode { path, format, message } => {
            Error::Io { path, cause: std::io::Error::other(format!("encoding {format}: {message}")) }
        }
        R::Font(message) => Error::Font(message),
        R::InvalidInput(message) => Error::InvalidInput(format!("render: {message}")),
        R::Gpu(message) => Error::Gpu(format!("render: {message}")),
        other => Error::Gpu(format!("render: {other}")),
    }
}

/// The overlay font (DejaVu Sans, embedded).
pub fn font() -> Result<Font> {
    Font::dejavu_sans().map_err(render_error)
}

/// Decodes an image file, scaled by `scale` (1 = as is).
pub fn load_image(path: &Path, scale: f64) -> Result<RgbaImage> {
    let decoded = image::open(path).map_err(|e| Error::io(path, std::io::Error::other(e)))?;
    let mut rgba = decoded.to_rgba8();
    if scale != 1.0 {
        let w = ((f64::from(rgba.width()) * scale).round() as u32).max(1);
        let h = ((f64::from(rgba.height()) * scale).round() as u32).max(1);
        rgba = image::imageops::resize(&rgba, w, h, image::imageops::FilterType::Triangle);
    }
    let (w, h) = rgba.dimensions();
    RgbaImage::from_rgba(w, h, rgba.into_raw()).map_err(render_error)
}

/// Writes `image` as PNG, creating the folder.
pub fn save_png(path: &Path, image: &RgbaImage) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    // georay's atomic writer: an interrupted run removes the temporary PNG too.
    crate::io::write_atomically(path, |out| georay_render::encode_png(path, image, out).map_err(render_error))
}

/// Overlay coordinates of an OpenCV pixel (whose (0, 0) is the centre of the top-left pixel).
pub fn overlay_px(pixel: DVec2) -> Vec2 {
    Vec2::new(pixel.x as f32 + 0.5, pixel.y as f32 + 0.5)
}

/// Text on a translucent dark box, kept inside the image; returns the box.
pub fn draw_label(image: &mut RgbaImage, font: &Font, text: &str, top_left: Vec2, color: [u8; 4]) -> Rect {
    let (w, h) = font.measure(text, TEXT_PX);
    let max_x = (image.width as f32 - w - 3.0).max(2.0);
    let max_y = (image.height as f32 - h - 3.0).max(2.0);
    let at = Vec2::new(top_left.x.clamp(2.0, max_x), top_left.y.clamp(2.0, max_y));
    let backdrop = Rect::new(at.x as i32 - 2, at.y as i32 - 2, w.ceil() as u32 + 4, h.ceil() as u32 + 4);
    fill_rect(image, backdrop, [0, 0, 0, 170]);
    draw_text(image, font, text, at, TEXT_PX, color);
    backdrop
}

/// A cross and a circle centred on `center` (overlay coordinates), 2 px lines on a dark outline
/// for contrast on any background.
pub fn draw_point_marker(image: &mut RgbaImage, center: Vec2, radius_px: f32, color: [u8; 4]) {
    let circle: Vec<Vec2> =
        (0..=48).map(|k| center + radius_px * Vec2::from_angle(k as f32 * std::f32::consts::TAU / 48.0)).collect();
    let arms = [
        (Vec2::new(-radius_px, 0.0), Vec2::new(radius_px, 0.0)),
        (Vec2::new(0.0, -radius_px), Vec2::new(0.0, radius_px)),
    ];
    for (width_px, c) in [(4.0, [0, 0, 0, 150]), (2.0, color)] {
        draw_polyline(image, &circle, width_px, c);
        for (a, b) in arms {
            draw_line(image, center + a, center + b, width_px, c);
        }
    }
}

/// A marker with a label beside it (right and above, flipped to stay inside the image); returns
/// the label's box.
pub fn mark_labelled(image: &mut RgbaImage, font: &Font, center: Vec2, color: [u8; 4], text: &str) -> Rect {
    draw_point_marker(image, center, MARKER_RADIUS_PX, color);
    let (w, h) = font.measure(text, TEXT_PX);
    let right = center.x + MARKER_RADIUS_PX + 4.0;
    let x = if right + w < image.width as f32 { right } else { center.x - MARKER_RADIUS_PX - 4.0 - w };
    let above = center.y - MARKER_RADIUS_PX - h - 2.0;
    let y = if above > 2.0 { above } else { center.y + MARKER_RADIUS_PX + 2.0 };
    draw_label(image, font, text, Vec2::new(x, y), color)
}

/// Copies `tile` into `canvas` with its top-left corner at (x0, y0); pixels outside are dropped.
pub fn paste(canvas: &mut RgbaImage, tile: &RgbaImage, x0: u32, y0: u32) {
    for y in 0..tile.height {
        for x in 0..tile.width {
            if let Some(p) = tile.pixel(x, y) {
                canvas.set_pixel(x0 + x, y0 + y, p);
            }
        }
    }
}

/// Tiles left to right on a dark background, `gap_px` apart.
pub fn side_by_side(tiles: &[RgbaImage], gap_px: u32) -> RgbaImage {
    let width = tiles.iter().map(|t| t.width + gap_px).sum::<u32>().saturating_sub(gap_px).max(1);
    let height = tiles.iter().map(|t| t.height).max().unwrap_or(1);
    let mut out = RgbaImage::new(width, height, [30, 30, 30, 255]);
    let mut x0 = 0;
    for tile in tiles {
        paste(&mut out, tile, x0, 0);
        x0 += tile.width + gap_px;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_errors_keep_their_kind() {
        let path = std::path::PathBuf::from("/no/such/dir/x.png");
        let io = std::io::Error::new(std::io::ErrorKind::PermissionDenied, "denied");
        let e = render_error(georay_render::Error::Io { path: path.clone(), source: io });
        assert!(matches!(&e, Error::Io { path: p, .. } if *p == path), "{e:?}");
        let e = render_error(georay_render::Error::Encode { path: path.clone(), format: "PNG", message: "x".into() });
        assert!(matches!(&e, Error::Io { path: p, .. } if *p == path), "{e:?}");
        assert!(matches!(render_error(georay_render::Error::Font("bad".into())), Error::Font(_)));
        assert!(matches!(render_error(georay_render::Error::InvalidInput("0 px".into())), Error::InvalidInput(_)));
        assert!(matches!(render_error(georay_render::Error::Gpu("lost".into())), Error::Gpu(_)));
    }

    #[test]
    fn save_png_into_an_unwritable_place_is_an_io_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        // The "folder" is a file: writing beside it fails with the path named.
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, b"").unwrap();
        let png = blocker.join("x.png");
        let e = save_png(&png, &RgbaImage::new(2, 2, [0, 0, 0, 255])).unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e:?}");
        assert!(e.to_string().contains("file"), "{e}");
    }
}
