//! Colorize inputs beside the image catalogue: decoded images (the camera's mask in alpha) on demand.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rayon::prelude::*;

use super::camera_mask::Mask;
use super::image_catalog::{CatalogCamera, ImageCatalog};
use crate::cpu::visibility_sample::sample_bilinear_rgba8;
use crate::io::read_image;
use crate::kernels::visibility_sample::pack_rgba8;

/// A decoded image as the `visibility_sample` kernel reads it: packed RGBA8 with the camera's mask
/// folded into alpha (0 = masked), and the exposure gain applied when sampling.
#[derive(Debug, Clone)]
pub struct LoadedImage {
    /// Width, pixels.
    pub width_px: u32,
    /// Height, pixels.
    pub height_px: u32,
    /// Row-major pixels, `kernels::visibility_sample::pack_rgba8` layout.
    pub rgba: Vec<u32>,
    /// Exposure gain multiplied into every sampled colour (1 = none).
    pub gain: f32,
}

impl LoadedImage {
    /// From 8-bit RGB; a pixel is usable where `mask` (of the same size) allows it, or everywhere.
    pub fn from_rgb8(img: &image::RgbImage, gain: f32, mask: Option<&Mask>) -> Self {
        let usable = |i: usize| mask.is_none_or(|m| m.allows_index(i));
        let rgba = img.pixels().enumerate().map(|(i, p)| pack_rgba8(p.0, usable(i))).collect();
        Self { width_px: img.width(), height_px: img.height(), rgba, gain }
    }

    /// Bilinear RGB times the gain at `(u_px, v_px)` (pixel centres at integers), edges clamped;
    /// the kernel's arithmetic (masking is not applied here).
    pub fn sample_bilinear(&self, u_px: f32, v_px: f32) -> [f32; 3] {
        sample_bilinear_rgba8(self.width_px, self.height_px, &self.rgba, u_px, v_px, self.gain)
    }
}

/// Mean luminance (Rec. 601) of an 8-bit image, 0..255.
fn mean_luma(img: &image::RgbImage) -> f64 {
    let n = (u64::from(img.width()) * u64::from(img.height())).max(1) as f64;
    img.pixels().map(|p| 0.299 * f64::from(p.0[0]) + 0.587 * f64::from(p.0[1]) + 0.114 * f64::from(p.0[2])).sum::<f64>()
        / n
}

/// Mean luminance exposure normalisation aims at (mid grey in sRGB).
pub const EXPOSURE_TARGET_LUMA: f64 = 118.0;

/// Decoded images kept while their time window overlaps the chunks being coloured.
#[derive(Debug, Default)]
pub struct ImageCache {
    loaded: BTreeMap<u32, LoadedImage>,
    failed: BTreeMap<u32, String>,
    /// Decoded by [`ImageCache::decode_ahead`], not asked for yet: the image or why it is unusable.
    ahead: BTreeMap<u32, Decoded>,
}

/// A decoded image, or the file and why it cannot be used.
type Decoded = Result<LoadedImage, Unusable>;

/// Why an image cannot be used: its file, the reason, and whether it failed to decode (else:
/// the wrong size).
type Unusable = (PathBuf, String, bool);

/// Decode image `id` of `catalog` (None: no such image or camera).
fn decode(catalog: &ImageCatalog, id: u32, normalize_exposure: bool) -> Option<Decoded> {
    let path = catalog.image_path(id as usize)?;
    let CatalogCamera { camera, mask, .. } = catalog.camera_of(id as usize)?;
    Some(match read_image(&path) {
        Ok(img) if img.width() == camera.width_px && img.height() == camera.height_px => {
            let gain = if normalize_exposure {
                (EXPOSURE_TARGET_LUMA / mean_luma(&img).max(1.0)).clamp(0.25, 4.0) as f32
            } else {
                1.0
            };
            Ok(LoadedImage::from_rgb8(&img, gain, mask.as_ref()))
        }
        Ok(img) => {
            let why =
                format!("{}x{} px, camera expects {}x{}", img.width(), img.height(), camera.width_px, camera.height_px);
            Err((path, why, false))
        }
        Err(e) => Err((path, e.to_string(), true)),
    })
}

impl ImageCache {
    /// The decoded image `id`, decoding it on first use; None (warned once, counted in
    /// [`Self::undecodable_count`]) when it cannot be read or has the wrong size.
    pub fn get(&mut self, catalog: &ImageCatalog, id: u32, normalize_exposure: bool) -> Option<&LoadedImage> {
        if self.failed.contains_key(&id) {
            return None;
        }
        if !self.loaded.contains_key(&id) {
            let decoded = match self.ahead.remove(&id) {
                Some(decoded) => decoded,
                None => decode(catalog, id, normalize_exposure)?,
            };
            match decoded {
                Ok(image) => {
                    self.loaded.insert(id, image);
                }
                Err((path, why, false)) => {
                    tracing::warn!(image = %path.display(), %why, "image skipped");
                    self.failed.insert(id, why);
                }
                Err((path, error, true)) => {
                    tracing::warn!(image = %path.display(), %error, "undecodable image skipped");
                    self.failed.insert(id, error);
                }
            }
        }
        self.loaded.get(&id)
    }

    /// Decode the images of `ids` not decoded yet, in parallel, ahead of [`Self::get`] (which
    /// then only moves them; warnings and the undecodable count still come from `get`).
    pub fn decode_ahead(&mut self, catalog: &ImageCatalog, ids: &[u32], normalize_exposure: bool) {
        let todo: Vec<u32> = ids
            .iter()
            .copied()
            .filter(|id| !self.loaded.contains_key(id) && !self.failed.contains_key(id) && !self.ahead.contains_key(id))
            .collect();
        let decoded: Vec<_> =
            todo.par_iter().filter_map(|&id| Some((id, decode(catalog, id, normalize_exposure)?))).collect();
        self.ahead.extend(decoded);
    }

    /// Drop decoded images whose id is not in `keep` (bounded memory along the corridor).
    pub fn retain(&mut self, keep: &[u32]) {
        self.loaded.retain(|id, _| keep.binary_search(id).is_ok());
        self.ahead.retain(|id, _| keep.binary_search(id).is_ok());
    }

    /// Images that could not be decoded (or had the wrong size), with the reason.
    pub fn undecodable(&self) -> &BTreeMap<u32, String> {
        &self.failed
    }

    /// How many images were skipped as undecodable.
    pub fn undecodable_count(&self) -> u64 {
        self.failed.len() as u64
    }
}
