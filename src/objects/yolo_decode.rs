//! Decoding a YOLO-style detector output tensor into detections: the layout checked against the
//! class count (YOLOv8 `[1, 4 + C, N]` or `[1, N, 4 + C]`, YOLOv5 `[1, N, 5 + C]` with objectness),
//! boxes scaled from the model input to the image, per-class greedy non-maximum suppression.

use super::detections::Detection;
use crate::{Error, Result};

/// Decoding settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodeOptions {
    /// Candidates below this score are dropped.
    pub score_threshold: f32,
    /// Boxes of a class overlapping a better one by more than this IoU are suppressed.
    pub iou_threshold: f32,
    /// Model input size (the boxes' pixel space), width and height.
    pub input_size_px: [u32; 2],
    /// Image size the boxes are scaled to (the image was resized to the input), width and height.
    pub image_size_px: [u32; 2],
}

/// Which layout an output tensor has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// `[1, 4 + C, N]`: attributes first (YOLOv8 export).
    AttributesFirst,
    /// `[1, N, 4 + C]`: candidates first, class scores without objectness.
    CandidatesFirst,
    /// `[1, N, 5 + C]`: YOLOv5, objectness before the class scores.
    WithObjectness,
}

fn layout(shape: &[usize], classes: usize) -> Result<(Layout, usize)> {
    let bad = || {
        Error::InvalidInput(format!(
            "model output shape {shape:?} is not a YOLO detector's: expected [1, {}, N], [1, N, {}] or \
             [1, N, {}] for {classes} classes",
            4 + classes,
            4 + classes,
            5 + classes
        ))
    };
    match *shape {
        [1, a, n] if a == 4 + classes && classes > 0 => Ok((Layout::AttributesFirst, n)),
        [1, n, a] if a == 4 + classes && classes > 0 => Ok((Layout::CandidatesFirst, n)),
        [1, n, a] if a == 5 + classes && classes > 0 => Ok((Layout::WithObjectness, n)),
        _ => Err(bad()),
    }
}

/// Ok when an output of `shape` decodes for `classes` classes (the error says which shapes would).
pub fn check_output_shape(shape: &[usize], classes: usize) -> Result<()> {
    layout(shape, classes).map(|_| ())
}

fn iou(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: &[f32; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 {
        inter / union
    } else {
        0.0
    }
}

/// Detections of one output tensor (`data` row-major in `shape`), classes named by `names`.
/// Candidates are (cx, cy, w, h) in input pixels; each keeps its best class. Sorted by score
/// (descending, ties by candidate index), NMS per class; the result is deterministic.
pub fn decode_yolo(shape: &[usize], data: &[f32], names: &[String], options: &DecodeOptions) -> Result<Vec<Detection>> {
    let (layout, n) = layout(shape, names.len())?;
    if data.len() != shape.iter().product::<usize>() {
        return Err(Error::InvalidInput(format!(
            "model output holds {} values, its shape {shape:?} says otherwise",
            data.len()
        )));
    }
    let attributes = data.len() / n.max(1);
    let at = |candidate: usize, attribute: usize| match layout {
        Layout::AttributesFirst => data[attribute * n + candidate],
        Layout::CandidatesFirst | Layout::WithObjectness => data[candidate * attributes + attribute],
    };
    let first_class = if layout == Layout::WithObjectness { 5 } else { 4 };
    let sx = options.image_size_px[0] as f32 / options.input_size_px[0].max(1) as f32;
    let sy = options.image_size_px[1] as f32 / options.input_size_px[1].max(1) as f32;
    let mut candidates: Vec<(usize, usize, f32, [f32; 4])> = Vec::new();
    for c in 0..n {
        let objectness = if layout == Layout::WithObjectness { at(c, 4) } else { 1.0 };
        let (class, score) = (0..names.len())
            .map(|k| (k, at(c, first_class + k) * objectness))
            .fold((0, f32::NEG_INFINITY), |best, x| if x.1 > best.1 { x } else { best });
        if score.is_nan() || score < options.score_threshold {
            continue;
        }
        let (cx, cy, w, h) = (at(c, 0), at(c, 1), at(c, 2), at(c, 3));
        let r = [(cx - 0.5 * w) * sx, (cy - 0.5 * h) * sy, (cx + 0.5 * w) * sx, (cy + 0.5 * h) * sy];
        if r.iter().all(|v| v.is_finite()) {
            candidates.push((c, class, score, r));
        }
    }
    candidates.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut kept: Vec<(usize, usize, f32, [f32; 4])> = Vec::new();
    for cand in candidates {
        if kept.iter().all(|k| k.1 != cand.1 || iou(&k.3, &cand.3) <= options.iou_threshold) {
            kept.push(cand);
        }
    }
    Ok(kept
        .into_iter()
        .map(|(_, class, score, r)| Detection {
            class: names[class].clone(),
            confidence: f64::from(score.clamp(0.0, 1.0)),
            box_px: r.map(f64::from),
        })
        .collect())
}
