//! The report's sections on long jobs' outputs given as flags: colorization coverage of a colored
//! LAS/LAZ (fraction coloured, per-image use, a picture) and a trajectory evaluation's JSON.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::color_view::render_colored_view;
use super::draw::load_image;
use super::report_figure::Figure;
use crate::fusion::colorize::IMAGE_ID_FIELD;
use crate::fusion::colorize_blend::UNCOLORED_IMAGE_ID;
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::GpuContext;
use crate::io::{open_point_cloud, ExtraValues};
use crate::{Error, Result};

/// Images listed by name in the coverage table (all are in `images_used`).
pub const IMAGES_LISTED: usize = 15;

/// Points one image coloured.
#[derive(Debug, Clone, Serialize)]
pub struct ImageUse {
    /// Colorize's image id (the catalogue index).
    pub image_id: u32,
    /// `camera/image` of the first project's catalogue, when it has that id.
    pub image: Option<String>,
    pub points: u64,
}

/// Colorization coverage of a coloured cloud.
#[derive(Debug, Clone, Serialize)]
pub struct ColorizationCoverage {
    pub file: PathBuf,
    pub points: u64,
    pub points_colored: u64,
    pub fraction_colored: f64,
    /// Images that coloured at least one point.
    pub images_used: usize,
    /// Per image, most points first.
    pub per_image: Vec<ImageUse>,
    pub figure: Option<Figure>,
}

/// Coverage of `colored` (georay colorize output: RGB and the image-id field), image names from
/// `catalog`; a picture when there is a device.
pub fn colorization_coverage(
    ctx: Option<&GpuContext>,
    colored: &Path,
    catalog: Option<&ImageCatalog>,
    out: &Path,
) -> Result<ColorizationCoverage> {
    let mut reader = open_point_cloud(colored)?;
    let (mut points, mut colored_points) = (0u64, 0u64);
    let mut per: BTreeMap<u32, u64> = BTreeMap::new();
    while let Some(chunk) = reader.next_chunk(1 << 20)? {
        let ids = chunk.extra.iter().find(|f| f.name == IMAGE_ID_FIELD).and_then(|f| match &f.values {
            ExtraValues::U32(v) => Some(v),
            _ => None,
        });
        let ids = ids.ok_or_else(|| {
            Error::format(colored, None, format!("no {IMAGE_ID_FIELD} field: not a georay colorize output"))
        })?;
        points += chunk.len() as u64;
        for &id in ids {
            if id != UNCOLORED_IMAGE_ID {
                colored_points += 1;
                *per.entry(id).or_default() += 1;
            }
        }
    }
    let mut per_image: Vec<ImageUse> = per
        .into_iter()
        .map(|(id, n)| ImageUse {
            image_id: id,
            image: catalog.and_then(|c| {
                let im = c.images.get(id as usize)?;
                Some(format!("{}/{}", c.cameras[im.camera_index].name, im.image))
            }),
            points: n,
        })
        .collect();
    per_image.sort_by(|a, b| b.points.cmp(&a.points).then(a.image_id.cmp(&b.image_id)));
    let fraction = if points == 0 { 0.0 } else { colored_points as f64 / points as f64 };
    let figure = match ctx {
        Some(ctx) => {
            let file = "figures/colorized.png";
            let view = render_colored_view(ctx, colored, &out.join(file), [1400, 800], 1)?;
            let image = load_image(&view.png, 1.0)?;
            let caption = format!(
                "Colorized cloud: {} of {} points coloured ({:.1} %) from {} images; grey: no image saw the point.",
                colored_points,
                points,
                100.0 * fraction,
                per_image.len()
            );
            Some(Figure::new(file, caption, &image))
        }
        None => None,
    };
    Ok(ColorizationCoverage {
        file: colored.to_path_buf(),
        points,
        points_colored: colored_points,
        fraction_colored: fraction,
        images_used: per_image.len(),
        per_image,
        figure,
    })
}

/// A trajectory evaluation (`georay eval --json` output: one summary or a list) as given.
#[derive(Debug, Clone, Serialize)]
pub struct EvaluationSection {
    pub file: PathBuf,
    /// The summaries, each as `georay eval` wrote it.
    pub summaries: Vec<serde_json::Value>,
}

/// Read `georay eval --json` output; anything else is an error naming the file.
pub fn evaluation_section(path: &Path) -> Result<EvaluationSection> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::format(path, Some(e.line() as u64), format!("line {}: {e}", e.line())))?;
    let summaries = match value {
        serde_json::Value::Array(list) => list,
        one => vec![one],
    };
    for s in &summaries {
        if s.get("ape").is_none() || s.get("rpe").is_none() {
            return Err(Error::format(path, None, "not `georay eval --json` output (no ape / rpe)"));
        }
    }
    Ok(EvaluationSection { file: path.to_path_buf(), summaries })
}
