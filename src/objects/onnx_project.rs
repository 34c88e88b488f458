//! `georay objects --model`: the ONNX detector (feature `onnx`) run on every posed image of a
//! project, giving a detection file of georay's format for the association to read.

use super::detections::{DetectionFile, ImageDetections};
use super::onnx_detector::OnnxDetector;
use crate::fusion::image_catalog::ImageCatalog;
use crate::{Error, Result};

/// Detect in every image of `catalog` (catalogue order); `progress` is called after each image.
/// An image that cannot be read is an error naming the file.
pub fn detect_catalog(
    detector: &OnnxDetector,
    catalog: &ImageCatalog,
    mut progress: impl FnMut(usize),
) -> Result<DetectionFile> {
    let mut images = Vec::with_capacity(catalog.images.len());
    for (i, entry) in catalog.images.iter().enumerate() {
        let camera = &catalog.cameras[entry.camera_index];
        let path = camera.images_dir.join(&entry.image);
        let rgb = image::open(&path)
            .map_err(|e| Error::format(&path, None, format!("cannot read the image for the detector: {e}")))?
            .to_rgb8();
        images.push(ImageDetections {
            camera: Some(camera.name.clone()),
            image: Some(entry.image.clone()),
            width_px: Some(rgb.width()),
            height_px: Some(rgb.height()),
            detections: detector.detect(&rgb)?,
            ..Default::default()
        });
        progress(i + 1);
    }
    Ok(DetectionFile::new(images))
}
