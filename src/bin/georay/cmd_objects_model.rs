//! `georay objects --model MODEL.onnx`: the optional detector (cargo feature `onnx`) run on the
//! project's images, its boxes written to OUT/detections.json (georay's format) for the association.

use std::path::{Path, PathBuf};

use georay::project::Project;
use georay::trajectory::Trajectory;

/// The detector's settings from the command line (read only with the `onnx` feature).
#[cfg_attr(not(feature = "onnx"), allow(dead_code))]
pub struct ModelArgs<'a> {
    pub model: &'a Path,
    pub names: Option<&'a Path>,
    pub confidence: f32,
    pub iou: f32,
    pub input_px: Option<&'a [u32]>,
}

fn unavailable(model: &Path) -> anyhow::Error {
    anyhow::anyhow!(
        "--model {}: this georay was built without the ONNX detector; rebuild with `cargo build --release --features onnx`",
        model.display()
    )
}

/// Ok when this build has the detector (checked before any work).
pub fn check_available(model: &Path) -> anyhow::Result<()> {
    if cfg!(feature = "onnx") {
        Ok(())
    } else {
        Err(unavailable(model))
    }
}

/// Detect in every posed image; returns the written `OUT/detections.json` and the image count.
pub fn detect_project(
    project: &Project,
    trajectory: &Trajectory,
    args: &ModelArgs<'_>,
    out: &Path,
    show_progress: bool,
) -> anyhow::Result<(PathBuf, usize)> {
    #[cfg(not(feature = "onnx"))]
    {
        let _ = (project, trajectory, out, show_progress);
        Err(unavailable(args.model))
    }
    #[cfg(feature = "onnx")]
    {
        use anyhow::Context;
        use georay::fusion::image_catalog::ImageCatalog;
        use georay::objects::detections_foreign::read_names;
        use georay::objects::onnx_detector::{DetectorOptions, OnnxDetector};
        use georay::objects::onnx_project::detect_catalog;

        let names =
            args.names.context("--model needs --names FILE: the model's class names, one a line, in its order")?;
        anyhow::ensure!((0.0..=1.0).contains(&args.confidence), "--model-confidence must be in 0..1");
        anyhow::ensure!((0.0..=1.0).contains(&args.iou), "--model-iou must be in 0..1");
        let input_px = match args.input_px {
            Some([w, h]) if *w > 0 && *h > 0 => Some([*w, *h]),
            Some(_) => anyhow::bail!("--model-input-px takes W,H (positive)"),
            None => None,
        };
        let options = DetectorOptions { score_threshold: args.confidence, iou_threshold: args.iou, input_px };
        let detector = OnnxDetector::load(args.model, read_names(names)?, options)?;
        let catalog = ImageCatalog::from_project(project, trajectory)?;
        let (bar, total) = (crate::progress::spinner(show_progress), catalog.images.len());
        let file =
            detect_catalog(&detector, &catalog, |done| bar.set_message(format!("detecting: image {done}/{total}")))?;
        bar.finish_and_clear();
        let path = out.join("detections.json");
        file.write(&path)?;
        Ok((path, catalog.images.len()))
    }
}
