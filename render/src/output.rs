//! Image files: PNG (RGBA8) and single-channel f32 EXR depth, written atomically.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::image::{DepthImage, RgbaImage};
use crate::{Error, Result};

/// Writes `image` as an 8-bit RGBA PNG, atomically (temporary file beside `path`, then rename).
pub fn write_png(path: &Path, image: &RgbaImage) -> Result<()> {
    check_png(path, image)?;
    write_atomically(path, |out| encode_png(path, image, out))
}

/// Encodes `image` as an 8-bit RGBA PNG into `out` (for callers with their own atomic writer);
/// `path` names the output in errors.
pub fn encode_png<W: Write>(path: &Path, image: &RgbaImage, out: W) -> Result<()> {
    check_png(path, image)?;
    let encoder = ::image::codecs::png::PngEncoder::new(out);
    ::image::ImageEncoder::write_image(
        encoder,
        &image.rgba,
        image.width,
        image.height,
        ::image::ExtendedColorType::Rgba8,
    )
    .map_err(|e| Error::Encode { path: path.to_path_buf(), format: "PNG", message: e.to_string() })
}

fn check_png(path: &Path, image: &RgbaImage) -> Result<()> {
    let expected = image.width as usize * image.height as usize * 4;
    if image.width == 0 || image.height == 0 || image.rgba.len() != expected {
        return Err(Error::InvalidInput(format!(
            "{}: {} x {} image with {} bytes cannot be written",
            path.display(),
            image.width,
            image.height,
            image.rgba.len()
        )));
    }
    Ok(())
}

/// Writes `depth` as a one-channel ("Z") f32 EXR, atomically; infinite depths stay infinite.
pub fn write_depth_exr(path: &Path, depth: &DepthImage) -> Result<()> {
    let (w, h) = (depth.width as usize, depth.height as usize);
    if w == 0 || h == 0 || depth.depth_m.len() != w * h {
        return Err(Error::InvalidInput(format!(
            "{}: {w} x {h} depth image with {} values cannot be written",
            path.display(),
            depth.depth_m.len()
        )));
    }
    let channel = exr::prelude::SpecificChannels::build()
        .with_channel("Z")
        .with_pixel_fn(|pos: exr::math::Vec2<usize>| (depth.depth_m[pos.y() * w + pos.x()],));
    let image = exr::prelude::Image::from_channels((w, h), channel);
    write_atomically(path, |out| {
        exr::prelude::WritableImage::write(&image).non_parallel().to_buffered(out).map_err(|e| Error::Encode {
            path: path.to_path_buf(),
            format: "EXR",
            message: e.to_string(),
        })
    })
}

/// Calls `write` on a buffered temporary file in `path`'s folder and renames it onto `path` when
/// it succeeds; on failure the temporary file is removed and `path` is untouched.
fn write_atomically<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    let temp = temp_path(path)?;
    let io_err = |p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    let result = (|| {
        let file = File::create(&temp).map_err(io_err(&temp))?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        out.flush().map_err(io_err(&temp))?;
        let file = out.into_inner().map_err(|e| Error::Io { path: temp.clone(), source: e.into_error() })?;
        file.sync_all().map_err(io_err(&temp))?;
        std::fs::rename(&temp, path).map_err(io_err(path))
    })();
    if result.is_err() {
        // The write's own error is returned; a temporary file that cannot be removed is hidden
        // (`.name.tmp`) and never renamed onto `path`.
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// A hidden, unique name beside `path`: `.<name>.georay-tmp.<pid>.<n>` (georay sweeps those of dead processes).
fn temp_path(path: &Path) -> Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| Error::InvalidInput(format!("{}: not a file path", path.display())))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp_name = format!(".{}.georay-tmp.{}.{n}", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(temp_name))
}
