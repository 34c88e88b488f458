//! 2D detections (class, confidence, box) per image, and georay's own detection JSON format.
//!
//! The format (`georay-detections`, version 1) is one JSON file holding any number of images:
//!
//! ```json
//! {"format": "georay-detections", "version": 1,
//!  "images": [{"camera": "front_left", "image": "000003.png", "time_s": 302401.25,
//!              "width_px": 640, "height_px": 400,
//!              "detections": [{"class": "tree", "confidence": 0.91, "box": [x1, y1, x2, y2]}]}]}
//! ```
//!
//! An image is named by `camera` + `image` (file name), or by `frame` (the image's file stem, e.g.
//! KITTI's "000001"), or by `time_s` (trajectory clock); at least one of them. Boxes are in pixel-edge
//! coordinates as detectors write them: the image spans `[0, width] x [0, height]`, `x1 < x2`,
//! `y1 < y2` (the projection's pixel centres sit at `edge - 0.5`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::io::write_bytes_atomically;
use crate::{Error, Result};

/// The `format` value of georay's detection files.
pub const FORMAT_NAME: &str = "georay-detections";

/// One box found by a detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detection {
    /// Class name (e.g. "tree", "pole", "traffic_light", "hydrant", "Car").
    pub class: String,
    /// Detector confidence, 0..1.
    pub confidence: f64,
    /// `[x1, y1, x2, y2]`, pixel-edge coordinates.
    #[serde(rename = "box")]
    pub box_px: [f64; 4],
}

impl Detection {
    /// Box width and height, pixels.
    pub fn size_px(&self) -> [f64; 2] {
        [self.box_px[2] - self.box_px[0], self.box_px[3] - self.box_px[1]]
    }
}

/// The detections of one image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ImageDetections {
    /// Camera name (project cameras).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<String>,
    /// Image file name, relative to the camera's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<String>,
    /// Frame id: the image's file stem (KITTI "000001").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// Capture time on the trajectory clock, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    /// Image size the boxes refer to (checked against the camera when given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_px: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_px: Option<u32>,
    /// The boxes.
    #[serde(default)]
    pub detections: Vec<Detection>,
}

impl ImageDetections {
    /// A short name for messages: camera/image, frame or time.
    pub fn label(&self) -> String {
        match (&self.camera, &self.image, &self.frame, self.time_s) {
            (Some(c), Some(i), _, _) => format!("{c}/{i}"),
            (None, Some(i), _, _) => i.clone(),
            (c, None, Some(f), _) => format!("{}frame {f}", c.as_ref().map_or(String::new(), |c| format!("{c}/"))),
            (c, None, None, Some(t)) => {
                format!("{}t = {t:.6} s", c.as_ref().map_or(String::new(), |c| format!("{c}/")))
            }
            _ => "(unnamed image)".into(),
        }
    }
}

/// A whole detection file of georay's format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionFile {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// Always 1.
    pub version: u32,
    /// The images.
    pub images: Vec<ImageDetections>,
}

impl DetectionFile {
    /// A file of `images`.
    pub fn new(images: Vec<ImageDetections>) -> Self {
        Self { format: FORMAT_NAME.into(), version: 1, images }
    }

    /// Parse `text` (read from `path`, named in errors); every image must be named and every box
    /// finite with a confidence in 0..1 (boxes outside the image or of zero area are checked
    /// later, against the camera, and counted there).
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let file: DetectionFile = serde_json::from_str(text)
            .map_err(|e| Error::format(path, None, format!("not a {FORMAT_NAME} file: {e}")))?;
        if file.format != FORMAT_NAME || file.version != 1 {
            return Err(Error::format(
                path,
                None,
                format!("format {:?} version {}: expected {FORMAT_NAME:?} version 1", file.format, file.version),
            ));
        }
        for (i, image) in file.images.iter().enumerate() {
            if image.image.is_none() && image.frame.is_none() && image.time_s.is_none() {
                return Err(Error::format(path, Some(i as u64), "image entry names no image, frame or time_s"));
            }
            for (j, d) in image.detections.iter().enumerate() {
                check_detection(d).map_err(|m| {
                    Error::format(path, Some(i as u64), format!("{}: detection {j}: {m}", image.label()))
                })?;
            }
        }
        Ok(file)
    }

    /// Read a file of this format.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(path, &text)
    }

    /// Write pretty JSON atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| Error::InvalidInput(format!("{}: cannot serialise detections: {e}", path.display())))?;
        write_bytes_atomically(path, text.as_bytes())
    }
}

/// Finite box, non-empty class, confidence in 0..1.
pub fn check_detection(d: &Detection) -> std::result::Result<(), String> {
    if d.class.trim().is_empty() {
        return Err("empty class name".into());
    }
    if !d.box_px.iter().all(|v| v.is_finite()) {
        return Err(format!("box {:?} is not finite", d.box_px));
    }
    if !(d.confidence.is_finite() && (0.0..=1.0).contains(&d.confidence)) {
        return Err(format!("confidence {} is not in 0..1", d.confidence));
    }
    Ok(())
}
