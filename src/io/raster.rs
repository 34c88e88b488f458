//! Camera images (PNG/JPEG to RGB8) and single-channel f32 EXR rasters (depth maps, residuals).

use std::path::Path;

use exr::prelude::{FlatSamples, ReadChannels, ReadLayers, WritableImage};

use super::write_atomically;
use crate::{Error, Result};

fn image_error(path: &Path, e: image::ImageError) -> Error {
    match e {
        image::ImageError::IoError(io) => Error::io(path, io),
        other => Error::format(path, None, format!("expected a PNG or JPEG image: {other}")),
    }
}

/// Decodes an image file (PNG, JPEG) into 8-bit RGB; the image crate's default limits apply, so a
/// header claiming a huge size errors instead of allocating.
pub fn read_image(path: &Path) -> Result<image::RgbImage> {
    let reader = image::ImageReader::open(path).map_err(|e| Error::io(path, e))?;
    let reader = reader.with_guessed_format().map_err(|e| Error::io(path, e))?;
    if reader.format().is_none() {
        return Err(Error::format(path, None, "not a recognised image (expected PNG or JPEG content)"));
    }
    // into_rgb8 moves the pixels of an 8-bit RGB image (the usual case) instead of copying them.
    Ok(reader.decode().map_err(|e| image_error(path, e))?.into_rgb8())
}

/// Header facts of an image file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImageInfo {
    pub width_px: u32,
    pub height_px: u32,
    /// The image crate's colour type name, e.g. "Rgb8".
    pub color_type: String,
    /// "Png", "Jpeg"...
    pub format: String,
}

/// Reads an image's header (size, colour type) without decoding the pixels.
pub fn read_image_info(path: &Path) -> Result<ImageInfo> {
    use image::ImageDecoder;
    let reader = image::ImageReader::open(path).map_err(|e| Error::io(path, e))?;
    let reader = reader.with_guessed_format().map_err(|e| Error::io(path, e))?;
    let format = reader
        .format()
        .ok_or_else(|| Error::format(path, None, "not a recognised image (expected PNG or JPEG content)"))?;
    let decoder = reader.into_decoder().map_err(|e| image_error(path, e))?;
    let (width_px, height_px) = decoder.dimensions();
    Ok(ImageInfo {
        width_px,
        height_px,
        color_type: format!("{:?}", decoder.color_type()),
        format: format!("{format:?}"),
    })
}

/// A single-channel f32 raster, row-major from the top-left pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct RasterF32 {
    pub width_px: usize,
    pub height_px: usize,
    /// Channel name in the EXR file.
    pub channel: String,
    pub values: Vec<f32>,
}

impl RasterF32 {
    /// Value at pixel (x, y); None outside.
    pub fn get(&self, x: usize, y: usize) -> Option<f32> {
        (x < self.width_px && y < self.height_px).then(|| self.values[y * self.width_px + x])
    }
}

/// One channel of an EXR file with its value range (NaN values ignored).
#[derive(Debug, Clone, PartialEq)]
pub struct ExrChannelInfo {
    pub name: String,
    /// "f16", "f32" or "u32".
    pub sample_type: String,
    pub min: f64,
    pub max: f64,
    pub nan_count: u64,
}

fn exr_error(path: &Path, e: exr::error::Error) -> Error {
    match e {
        exr::error::Error::Io(io) => Error::io(path, io),
        other => Error::format(path, None, format!("EXR: {other}")),
    }
}

fn read_first_layer(path: &Path) -> Result<exr::image::FlatImage> {
    // Single-threaded: a corrupt block then fails in this thread, with the path in the error.
    exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_file(path)
        .map_err(|e| exr_error(path, e))
        .map(|img| exr::image::Image { attributes: img.attributes, layer_data: smallvec::smallvec![img.layer_data] })
}

/// Size and channels of an EXR file (first layer).
pub fn read_exr_info(path: &Path) -> Result<(usize, usize, Vec<ExrChannelInfo>)> {
    let img = read_first_layer(path)?;
    let layer = img.layer_data.first().ok_or_else(|| Error::format(path, None, "EXR has no layer"))?;
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let (sample_type, values): (&str, Vec<f64>) = match &c.sample_data {
                FlatSamples::F16(v) => ("f16", v.iter().map(|x| f64::from(x.to_f32())).collect()),
                FlatSamples::F32(v) => ("f32", v.iter().map(|&x| f64::from(x)).collect()),
                FlatSamples::U32(v) => ("u32", v.iter().map(|&x| f64::from(x)).collect()),
            };
            let nan_count = values.iter().filter(|v| v.is_nan()).count() as u64;
            let finite = values.iter().copied().filter(|v| !v.is_nan());
            let (min, max) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            ExrChannelInfo { name: c.name.to_string(), sample_type: sample_type.into(), min, max, nan_count }
        })
        .collect();
    Ok((layer.size.width(), layer.size.height(), channels))
}

/// Reads one f32 channel of an EXR file: `channel` by name, or the only channel when None.
pub fn read_exr_f32(path: &Path, channel: Option<&str>) -> Result<RasterF32> {
    let img = read_first_layer(path)?;
    let layer = img.layer_data.first().ok_or_else(|| Error::format(path, None, "EXR has no layer"))?;
    let list = &layer.channel_data.list;
    let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
    let chosen = match channel {
        Some(name) => list.iter().find(|c| c.name.to_string() == name),
        None if list.len() == 1 => list.first(),
        None => None,
    }
    .ok_or_else(|| Error::format(path, None, format!("expected channel {channel:?}, the EXR has {names:?}")))?;
    let FlatSamples::F32(values) = &chosen.sample_data else {
        return Err(Error::format(path, None, format!("EXR channel {} is not f32", chosen.name)));
    };
    Ok(RasterF32 {
        width_px: layer.size.width(),
        height_px: layer.size.height(),
        channel: chosen.name.to_string(),
        values: values.clone(),
    })
}

/// Writes a single-channel f32 EXR atomically (bit-exact on read back).
pub fn write_exr_f32(path: &Path, raster: &RasterF32) -> Result<()> {
    let (w, h) = (raster.width_px, raster.height_px);
    if w == 0 || h == 0 || raster.values.len() != w * h {
        return Err(Error::InvalidInput(format!(
            "raster {} x {} needs {} values, has {}",
            w,
            h,
            w * h,
            raster.values.len()
        )));
    }
    let channel = exr::prelude::SpecificChannels::build()
        .with_channel(raster.channel.as_str())
        .with_pixel_fn(|pos: exr::math::Vec2<usize>| (raster.values[pos.y() * w + pos.x()],));
    let image = exr::prelude::Image::from_channels((w, h), channel);
    write_atomically(path, |out| image.write().non_parallel().to_buffered(out).map_err(|e| exr_error(path, e)))
}
