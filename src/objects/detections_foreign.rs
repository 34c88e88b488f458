//! Foreign detection formats: YOLO txt (normalised `class cx cy w h [conf]`, class ids named by a
//! names file) and COCO results JSON (`[{image_id, category_id, bbox: [x, y, w, h], score}]`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::detections::{check_detection, Detection, ImageDetections};
use crate::{Error, Result};

/// Detections as read, before they meet a camera: YOLO boxes are normalised to 0..1 until the
/// matched camera's size scales them.
#[derive(Debug, Clone, PartialEq)]
pub struct RawImageDetections {
    /// The image and its boxes (normalised when `normalized`).
    pub entry: ImageDetections,
    /// Boxes are fractions of the image size (YOLO).
    pub normalized: bool,
    /// The file they came from.
    pub source: std::path::PathBuf,
}

/// Class names, one per line (YOLO `classes.txt` / `obj.names`); line i names class id i.
pub fn read_names(path: &Path) -> Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let names: Vec<String> = text.lines().map(|l| l.trim().to_string()).filter(|l| !l.is_empty()).collect();
    if names.is_empty() {
        return Err(Error::format(path, None, "names file lists no class"));
    }
    Ok(names)
}

/// One YOLO txt file (`stem.txt` for image `stem.*`): lines `class_id cx cy w h [confidence]`,
/// normalised. A class id beyond `names` is counted in `unknown_class_ids` and skipped (a counted
/// warning, as the caller reports); a malformed line is an error naming the file and line.
pub fn read_yolo_txt(
    path: &Path,
    camera: Option<&str>,
    names: &[String],
    unknown_class_ids: &mut BTreeMap<u64, u64>,
) -> Result<RawImageDetections> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut detections = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |m: String| Error::format(path, Some(i as u64 + 1), m);
        let fields: Vec<&str> = line.split_whitespace().collect();
        if !(5..=6).contains(&fields.len()) {
            return Err(bad(format!("expected 'class cx cy w h [confidence]', got {} fields", fields.len())));
        }
        let class_id: u64 =
            fields[0].parse().map_err(|_| bad(format!("class id {:?} is not an integer", fields[0])))?;
        let mut v = [0.0f64; 5];
        for (k, f) in fields[1..].iter().enumerate() {
            v[k] = f.parse().map_err(|_| bad(format!("{f:?} is not a number")))?;
        }
        let confidence = if fields.len() == 6 { v[4] } else { 1.0 };
        let Some(class) = names.get(class_id as usize) else {
            *unknown_class_ids.entry(class_id).or_default() += 1;
            continue;
        };
        let (cx, cy, w, h) = (v[0], v[1], v[2], v[3]);
        let d = Detection {
            class: class.clone(),
            confidence,
            box_px: [cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h],
        };
        check_detection(&d).map_err(bad)?;
        detections.push(d);
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
    Ok(RawImageDetections {
        entry: ImageDetections {
            camera: camera.map(str::to_string),
            frame: Some(stem),
            detections,
            ..Default::default()
        },
        normalized: true,
        source: path.to_path_buf(),
    })
}

#[derive(Deserialize)]
struct CocoResult {
    image_id: serde_json::Value,
    category_id: u64,
    bbox: [f64; 4],
    score: f64,
}

#[derive(Deserialize)]
struct CocoImage {
    id: serde_json::Value,
    file_name: String,
}

#[derive(Deserialize)]
struct CocoCategory {
    id: u64,
    name: String,
}

/// A COCO annotations file's image list and categories (what results refer to by id).
#[derive(Deserialize, Default)]
pub struct CocoIndex {
    #[serde(default)]
    images: Vec<CocoImage>,
    #[serde(default)]
    categories: Vec<CocoCategory>,
}

impl CocoIndex {
    /// Parse a COCO annotations (or categories-only) file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::format(path, None, format!("not a COCO annotations file: {e}")))
    }

    /// Whether the file says anything results need.
    pub fn is_empty(&self) -> bool {
        self.images.is_empty() && self.categories.is_empty()
    }
}

fn id_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// COCO results JSON. Image ids are resolved through `index.images` (`file_name` "camera/image" or
/// "image") when it lists them, else taken as frame ids (numeric: 7 matches "000007"). Category ids
/// name classes through `index.categories`, else through `names` (id i = line i); an unknown id is
/// counted in `unknown_class_ids` and skipped.
pub fn read_coco_results(
    path: &Path,
    text: &str,
    index: &CocoIndex,
    names: Option<&[String]>,
    unknown_class_ids: &mut BTreeMap<u64, u64>,
) -> Result<Vec<RawImageDetections>> {
    let results: Vec<CocoResult> =
        serde_json::from_str(text).map_err(|e| Error::format(path, None, format!("not a COCO results list: {e}")))?;
    let files: BTreeMap<String, &str> =
        index.images.iter().map(|im| (id_text(&im.id), im.file_name.as_str())).collect();
    let categories: BTreeMap<u64, &str> = index.categories.iter().map(|c| (c.id, c.name.as_str())).collect();
    let mut by_image: BTreeMap<String, Vec<Detection>> = BTreeMap::new();
    for (i, r) in results.iter().enumerate() {
        let class = if categories.is_empty() {
            names.and_then(|n| n.get(r.category_id as usize)).map(String::as_str)
        } else {
            categories.get(&r.category_id).copied()
        };
        let Some(class) = class else {
            *unknown_class_ids.entry(r.category_id).or_default() += 1;
            continue;
        };
        let [x, y, w, h] = r.bbox;
        let d = Detection { class: class.to_string(), confidence: r.score, box_px: [x, y, x + w, y + h] };
        check_detection(&d).map_err(|m| Error::format(path, Some(i as u64), m))?;
        by_image.entry(id_text(&r.image_id)).or_default().push(d);
    }
    Ok(by_image
        .into_iter()
        .map(|(id, detections)| {
            let entry = match files.get(&id) {
                Some(file_name) => {
                    let p = Path::new(file_name);
                    let camera = p.parent().and_then(|c| c.to_str()).filter(|c| !c.is_empty()).map(str::to_string);
                    let image = p.file_name().and_then(|n| n.to_str()).map(str::to_string);
                    ImageDetections { camera, image, detections, ..Default::default() }
                }
                None => ImageDetections { frame: Some(id), detections, ..Default::default() },
            };
            RawImageDetections { entry, normalized: false, source: path.to_path_buf() }
        })
        .collect())
}
