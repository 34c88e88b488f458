//! What `georay objects` writes besides the views, shared by the CLI and the bindings: the map
//! files (objects.csv, objects.geojson when the mapping frame is known), observations.csv and the
//! summary (the CLI's `--json` object, summary.json).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::matching::Warnings;
use super::object_map::MapObject;
use super::observe::Observation;
use super::outputs::{objects_csv, objects_geojson, observations_csv, write_text, GeodeticFromWorld};
use super::project_run::ObserveOptions;
use crate::geometry::geodesy::MappingFrame;
use crate::Result;

/// objects.csv and, with a mapping frame, objects.geojson (WGS84) in `out`; the written files and
/// the summary's extra keys (why the GeoJSON was left out).
pub fn write_map_files(
    out: &Path,
    objects: &[MapObject],
    frame: Option<MappingFrame>,
) -> Result<(Vec<PathBuf>, Value)> {
    let geo = frame.map(GeodeticFromWorld::new).transpose()?;
    let mut files = vec![write_text(out, "objects.csv", &objects_csv(objects, geo.as_ref())?)?];
    let mut extra = json!({});
    match &geo {
        Some(g) => files.push(write_text(out, "objects.geojson", &objects_geojson(objects, g)?)?),
        None => {
            tracing::warn!(
                "objects.geojson not written: the project's mapping frame is as_stored; pass a frame origin"
            );
            extra["geojson_skipped"] =
                json!("the project's [trajectory] frame is as_stored and no frame origin was given");
        }
    }
    Ok((files, extra))
}

/// Everything a run reports.
pub struct RunReport<'a> {
    pub observations: &'a [Observation],
    pub objects: &'a [MapObject],
    pub warnings: &'a Warnings,
    /// The backend that ran ("Cpu" / "Gpu").
    pub backend: String,
    pub options: &'a ObserveOptions,
}

/// Write observations.csv and summary.json into `out` (after `files`, which the summary lists
/// with them); `extra` keys are added to the summary. Returns the summary.
pub fn write_summary(out: &Path, report: &RunReport<'_>, mut files: Vec<PathBuf>, extra: &Value) -> Result<Value> {
    files.push(write_text(out, "observations.csv", &observations_csv(report.observations))?);
    let supported = report.observations.iter().filter(|o| o.raw.is_some()).count();
    let confirmed = report.objects.iter().filter(|o| o.confirmed).count();
    let mut per_class = BTreeMap::<String, usize>::new();
    for o in report.objects.iter().filter(|o| o.confirmed) {
        *per_class.entry(o.class.clone()).or_default() += 1;
    }
    let mut summary = json!({
        "observations": report.observations.len(),
        "with_lidar_support": supported,
        "no_lidar_support": report.observations.len() - supported,
        "objects": report.objects.len(),
        "confirmed_objects": confirmed,
        "confirmed_per_class": per_class,
        "warnings": report.warnings,
        "warnings_total": report.warnings.total(),
        "backend": report.backend,
        "options": report.options,
        "files": files,
    });
    if let (Some(s), Some(e)) = (summary.as_object_mut(), extra.as_object()) {
        s.extend(e.clone());
    }
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| crate::Error::InvalidInput(format!("cannot serialise the summary: {e}")))?;
    write_text(out, "summary.json", &text)?;
    Ok(summary)
}
