//! A user-supplied ONNX detection model run with tract (pure Rust, cargo feature `onnx`): the input
//! `[1, 3, H, W]` f32 taken from the model (or given when it is symbolic), the image letterboxed
//! into it, the output decoded as YOLO with per-class NMS, boxes mapped back to the image.

use std::path::{Path, PathBuf};

use tract_onnx::prelude::*;

use super::detections::Detection;
use super::letterbox::Letterbox;
use super::yolo_decode::{check_output_shape, decode_yolo, DecodeOptions};
use crate::{Error, Result};

/// Thresholds and the input size for a model whose input is not fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorOptions {
    /// Candidates below this score are dropped.
    pub score_threshold: f32,
    /// Same-class boxes overlapping a better one by more than this IoU are suppressed.
    pub iou_threshold: f32,
    /// Input width and height when the model leaves them symbolic (640 x 640 is YOLO's); must
    /// equal the model's when it fixes them.
    pub input_px: Option<[u32; 2]>,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        Self { score_threshold: 0.25, iou_threshold: 0.45, input_px: None }
    }
}

/// A loaded, optimised model.
pub struct OnnxDetector {
    path: PathBuf,
    plan: TypedRunnableModel<TypedModel>,
    input_px: [u32; 2],
    names: Vec<String>,
    options: DetectorOptions,
}

fn model_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::format(path, None, format!("ONNX model: {e}"))
}

/// The model's input width and height: `[1, 3, H, W]` with H, W from the model when it fixes its
/// shape, else `given` (or 640 x 640); a symbolic input is checked when the model is typed.
fn input_size(path: &Path, model: &InferenceModel, given: Option<[u32; 2]>) -> Result<[u32; 2]> {
    let bad = |what: String| model_error(path, format!("input {what}: a detector takes one [1, 3, H, W] image"));
    if model.inputs.len() != 1 {
        return Err(bad(format!("count {}", model.inputs.len())));
    }
    let fact = model.input_fact(0).map_err(|e| model_error(path, e))?;
    let Some(dims) = fact.shape.as_concrete_finite().map_err(|e| model_error(path, e))? else {
        return Ok(given.unwrap_or([640, 640]));
    };
    if dims.len() != 4 || dims[0] != 1 || dims[1] != 3 {
        return Err(bad(format!("shape {:?}", dims.as_slice())));
    }
    let fixed = [dims[3] as u32, dims[2] as u32];
    match given {
        Some(g) if g != fixed => Err(model_error(
            path,
            format!("input is fixed at {} x {} pixels, {} x {} was asked for", fixed[0], fixed[1], g[0], g[1]),
        )),
        _ => Ok(fixed),
    }
}

impl OnnxDetector {
    /// Load the model at `path` for classes `names`; its output shape is checked against a YOLO
    /// detector's for that many classes (a clear error naming the file otherwise).
    pub fn load(path: &Path, names: Vec<String>, options: DetectorOptions) -> Result<Self> {
        if names.is_empty() {
            return Err(model_error(path, "no class names given (one a line, in the model's class order)"));
        }
        if let Some([w, h]) = options.input_px {
            if w == 0 || h == 0 {
                return Err(Error::InvalidInput(format!("model input size {w} x {h} must be positive")));
            }
        }
        let model = tract_onnx::onnx().model_for_path(path).map_err(|e| model_error(path, format!("{e:#}")))?;
        let [w, h] = input_size(path, &model, options.input_px)?;
        let typed = model
            .with_input_fact(0, f32::fact([1, 3, h as usize, w as usize]).into())
            .and_then(|m| m.into_optimized())
            .map_err(|e| model_error(path, format!("{e:#}")))?;
        if typed.outputs.is_empty() {
            return Err(model_error(path, "the model has no output"));
        }
        let out = typed.output_fact(0).map_err(|e| model_error(path, e))?;
        if let Some(shape) = out.shape.as_concrete() {
            check_output_shape(shape, names.len()).map_err(|e| model_error(path, e))?;
        }
        let plan = typed.into_runnable().map_err(|e| model_error(path, format!("{e:#}")))?;
        Ok(Self { path: path.to_path_buf(), plan, input_px: [w, h], names, options })
    }

    /// The model input, width and height.
    pub fn input_px(&self) -> [u32; 2] {
        self.input_px
    }

    /// The class names, in the model's order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Detections in `image`, boxes in its pixels (pixel-edge coordinates, clipped to the image;
    /// boxes entirely outside it are dropped).
    pub fn detect(&self, image: &image::RgbImage) -> Result<Vec<Detection>> {
        let [w, h] = self.input_px;
        let letterbox = Letterbox::new([image.width(), image.height()], self.input_px);
        let input = Tensor::from_shape(&[1, 3, h as usize, w as usize], &letterbox.input_tensor(image))
            .map_err(|e| model_error(&self.path, e))?;
        let outputs = self.plan.run(tvec!(input.into())).map_err(|e| model_error(&self.path, format!("{e:#}")))?;
        let output = outputs.first().ok_or_else(|| model_error(&self.path, "the model has no output"))?;
        let view = output.to_array_view::<f32>().map_err(|e| model_error(&self.path, e))?;
        let shape = view.shape().to_vec();
        let data: Vec<f32> = view.iter().copied().collect();
        // Decoded in input pixels (NMS is unchanged by the letterbox's uniform scale and shift).
        let decode = DecodeOptions {
            score_threshold: self.options.score_threshold,
            iou_threshold: self.options.iou_threshold,
            input_size_px: self.input_px,
            image_size_px: self.input_px,
        };
        let in_input = decode_yolo(&shape, &data, &self.names, &decode).map_err(|e| model_error(&self.path, e))?;
        Ok(in_input
            .into_iter()
            .filter_map(|d| letterbox.box_to_image(d.box_px).map(|box_px| Detection { box_px, ..d }))
            .collect())
    }
}
