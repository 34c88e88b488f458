//! `georay inspect`: a readable (and JSON) summary of any supported file.

mod point_cloud;
mod summary;
mod trajectory_summary;

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Value};

pub use summary::Summary;
pub use trajectory_summary::summarize_trajectory;

use crate::io;
use crate::{Error, Result};

/// Summarises `path`, choosing by extension: point clouds (.las .laz .ply .pcd .bin), images
/// (.png .jpg .jpeg), EXR rasters, and trajectory/calibration/project files (.sbet .out .txt
/// .tum .csv .toml, through [`summarize_trajectory`]).
pub fn inspect(path: &Path) -> Result<Summary> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "las" | "laz" | "ply" | "pcd" | "bin" => point_cloud::inspect_point_cloud(path),
        "png" | "jpg" | "jpeg" => inspect_image(path),
        "exr" => inspect_exr(path),
        "sbet" | "out" | "txt" | "tum" | "csv" | "toml" => summarize_trajectory(path),
        _ => Err(Error::Unsupported {
            path: path.to_path_buf(),
            message:
                "file type for inspect (expected .las .laz .ply .pcd .bin .png .jpg .exr .sbet .out .txt .tum .csv .toml)"
                    .into(),
        }),
    }
}

fn inspect_image(path: &Path) -> Result<Summary> {
    let info = io::read_image_info(path)?;
    let mut facts = BTreeMap::new();
    facts.insert("width_px".into(), json!(info.width_px));
    facts.insert("height_px".into(), json!(info.height_px));
    facts.insert("color_type".into(), json!(info.color_type));
    Ok(Summary { path: path.to_path_buf(), format: format!("{} image", info.format), facts })
}

fn inspect_exr(path: &Path) -> Result<Summary> {
    let (w, h, channels) = io::read_exr_info(path)?;
    let mut facts = BTreeMap::new();
    facts.insert("width_px".into(), json!(w));
    facts.insert("height_px".into(), json!(h));
    let ch: Vec<Value> = channels
        .iter()
        .map(|c| json!({"name": c.name, "type": c.sample_type, "min": c.min, "max": c.max, "nan_count": c.nan_count}))
        .collect();
    facts.insert("channels".into(), Value::Array(ch));
    Ok(Summary { path: path.to_path_buf(), format: "OpenEXR".into(), facts })
}
