//! A detections folder (or file) in any supported format: georay JSON, YOLO txt (flat or one
//! sub-folder per camera, with a names file), COCO results JSON (with an optional annotations file).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::detections::DetectionFile;
use super::detections_foreign::{read_coco_results, read_names, read_yolo_txt, CocoIndex, RawImageDetections};
use crate::{Error, Result};

/// Where class names and COCO image ids come from when the folder does not say.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Class names, one per line (YOLO ids, COCO category ids without an annotations file).
    pub names: Option<PathBuf>,
    /// A COCO annotations file (images with file names, categories).
    pub coco_annotations: Option<PathBuf>,
}

/// What a folder held.
#[derive(Debug, Clone, Default)]
pub struct LoadedDetections {
    /// Every image entry, in file order (files sorted by name).
    pub images: Vec<RawImageDetections>,
    /// Class ids no names file names, with how many boxes carried them (skipped, counted).
    pub unknown_class_ids: BTreeMap<u64, u64>,
    /// Files read.
    pub files_read: usize,
}

enum Kind {
    Georay,
    CocoResults,
    CocoIndex,
    Yolo,
    Names,
}

fn kind_of(path: &Path) -> Result<Option<Kind>> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_ascii_lowercase();
    if name == "classes.txt" || name.ends_with(".names") {
        return Ok(Some(Kind::Names));
    }
    if name.ends_with(".txt") {
        return Ok(Some(Kind::Yolo));
    }
    if !name.ends_with(".json") {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::format(path, None, format!("not JSON: {e}")))?;
    Ok(Some(match &value {
        serde_json::Value::Array(_) => Kind::CocoResults,
        serde_json::Value::Object(o) if o.contains_key("format") => Kind::Georay,
        serde_json::Value::Object(o) if o.contains_key("categories") || o.contains_key("annotations") => {
            Kind::CocoIndex
        }
        _ => {
            return Err(Error::format(
                path,
                None,
                "JSON is neither a georay-detections file, a COCO results list nor a COCO annotations file",
            ))
        }
    }))
}

fn sorted_entries(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .map(|e| e.map(|e| e.path()).map_err(|e| Error::io(dir, e)))
        .collect::<Result<_>>()?;
    out.sort();
    Ok(out)
}

/// Read every detection file under `path` (a file, or a folder and its camera sub-folders).
pub fn load_detections(path: &Path, options: &LoadOptions) -> Result<LoadedDetections> {
    // (file, camera from its sub-folder)
    let mut files: Vec<(PathBuf, Option<String>)> = Vec::new();
    if path.is_file() {
        files.push((path.to_path_buf(), None));
    } else if path.is_dir() {
        for entry in sorted_entries(path)? {
            if entry.is_dir() {
                let camera = entry.file_name().and_then(|n| n.to_str()).map(str::to_string);
                files.extend(sorted_entries(&entry)?.into_iter().filter(|p| p.is_file()).map(|p| (p, camera.clone())));
            } else {
                files.push((entry, None));
            }
        }
    } else {
        return Err(Error::InvalidInput(format!("detections: {} is neither a file nor a folder", path.display())));
    }
    let mut kinds = Vec::new();
    for (file, camera) in files {
        if let Some(kind) = kind_of(&file)? {
            kinds.push((file, camera, kind));
        }
    }
    let names_file = options.names.clone().or_else(|| {
        kinds.iter().find(|(_, camera, k)| camera.is_none() && matches!(k, Kind::Names)).map(|(f, _, _)| f.clone())
    });
    let names = names_file.as_deref().map(read_names).transpose()?;
    let mut index = match &options.coco_annotations {
        Some(p) => CocoIndex::read(p)?,
        None => CocoIndex::default(),
    };
    if index.is_empty() {
        if let Some((f, _, _)) = kinds.iter().find(|(_, _, k)| matches!(k, Kind::CocoIndex)) {
            index = CocoIndex::read(f)?;
        }
    }
    let mut out = LoadedDetections::default();
    for (file, camera, kind) in &kinds {
        match kind {
            Kind::Names | Kind::CocoIndex => continue,
            Kind::Georay => {
                let parsed = DetectionFile::read(file)?;
                out.images.extend(parsed.images.into_iter().map(|mut entry| {
                    if entry.camera.is_none() {
                        entry.camera.clone_from(camera);
                    }
                    RawImageDetections { entry, normalized: false, source: file.clone() }
                }));
            }
            Kind::CocoResults => {
                let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
                let mut images = read_coco_results(file, &text, &index, names.as_deref(), &mut out.unknown_class_ids)?;
                for image in &mut images {
                    if image.entry.camera.is_none() {
                        image.entry.camera.clone_from(camera);
                    }
                }
                out.images.extend(images);
            }
            Kind::Yolo => {
                let names = names.as_deref().ok_or_else(|| {
                    Error::format(
                        file,
                        None,
                        "YOLO txt needs class names: put classes.txt or obj.names beside it, or pass --names",
                    )
                })?;
                out.images.push(read_yolo_txt(file, camera.as_deref(), names, &mut out.unknown_class_ids)?);
            }
        }
        out.files_read += 1;
    }
    if out.files_read == 0 {
        return Err(Error::InvalidInput(format!(
            "detections: no detection file (georay .json, YOLO .txt, COCO results .json) in {}",
            path.display()
        )));
    }
    Ok(out)
}
