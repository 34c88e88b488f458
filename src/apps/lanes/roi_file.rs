//! The ROI files: `rois.json` (schema in README "Lane QC") and `rois.geojson`, written atomically;
//! hand-edited ROI files are read back and validated, with errors naming the file, ROI and point.

use std::path::Path;

use glam::DVec2;
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::rois::{CenterlinePair, Roi, RoiKind};
use super::station::StationLine;
use crate::io::write_bytes_atomically;
use crate::{Error, Result};

/// A width in `widths_m` may differ from its pair's distance by this much (slope correction), metres.
pub const WIDTH_TOLERANCE_M: f64 = 0.05;

/// `rois.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoiFile {
    pub rois: Vec<Roi>,
}

/// Write `rois.json` and `rois.geojson` into `dir`.
pub fn write_roi_files(dir: &Path, rois: &[Roi]) -> Result<()> {
    let file = RoiFile { rois: rois.to_vec() };
    let text = serde_json::to_string_pretty(&file).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(&dir.join("rois.json"), text.as_bytes())?;
    let features: Vec<serde_json::Value> = rois
        .iter()
        .map(|r| {
            let mut ring = r.polygon();
            if let Some(&first) = ring.first() {
                ring.push(first);
            }
            let min_width = r.widths_m.iter().copied().fold(f64::INFINITY, f64::min);
            json!({
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": [ring]},
                "properties": {
                    "id": r.id, "kind": r.kind.name(), "lane": r.lane, "station_m": r.station_m,
                    "min_width_m": if min_width.is_finite() { Some(min_width) } else { None },
                    "length_m": r.station_m[1] - r.station_m[0],
                },
            })
        })
        .collect();
    let collection = json!({
        "type": "FeatureCollection",
        "georay_coordinates": "the project's mapping frame, metres (not WGS 84)",
        "features": features,
    });
    let text = serde_json::to_string_pretty(&collection).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(&dir.join("rois.geojson"), text.as_bytes())
}

/// The loose shape of a record as read (sizes checked after, with clear messages).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoi {
    id: u32,
    kind: String,
    #[serde(default)]
    lane: Option<i32>,
    start_pair: Vec<Vec<f64>>,
    end_pair: Vec<Vec<f64>>,
    centerline: Vec<RawPair>,
    widths_m: Vec<f64>,
    station_m: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPair {
    left: Vec<f64>,
    right: Vec<f64>,
    measured: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    rois: Vec<RawRoi>,
}

fn point(path: &Path, id: u32, what: &str, v: &[f64]) -> Result<[f64; 3]> {
    match v {
        &[x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok([x, y, z]),
        _ => Err(bad(path, id, format!("{what} must be three finite numbers [x, y, z], got {v:?}"))),
    }
}

fn bad(path: &Path, id: u32, message: String) -> Error {
    Error::Config { path: path.to_path_buf(), message: format!("ROI {id}: {message}") }
}

fn pair(path: &Path, id: u32, what: &str, v: &[Vec<f64>]) -> Result<[[f64; 3]; 2]> {
    if v.len() != 2 {
        return Err(bad(path, id, format!("{what} has {} points, expected 2 (left, right)", v.len())));
    }
    Ok([point(path, id, &format!("{what}[0]"), &v[0])?, point(path, id, &format!("{what}[1]"), &v[1])?])
}

/// Read and validate an ROI file: every size, kind and number checked; ids unique; widths match
/// their pairs within [`WIDTH_TOLERANCE_M`]; every point within `max_offset_m` of the station line
/// (the road the trajectory drove).
pub fn read_roi_file(path: &Path, station: &StationLine, max_offset_m: f64) -> Result<Vec<Roi>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let raw: RawFile = serde_json::from_str(&text).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        record: None,
        message: format!("not an ROI file (line {}, column {}): {e}", e.line(), e.column()),
    })?;
    let mut rois = Vec::with_capacity(raw.rois.len());
    let mut ids = std::collections::BTreeSet::new();
    for r in raw.rois {
        let id = r.id;
        if !ids.insert(id) {
            return Err(bad(path, id, "the id is used twice".into()));
        }
        let kind = match r.kind.as_str() {
            "narrow_lane" => RoiKind::NarrowLane,
            "ambiguous_marking" => RoiKind::AmbiguousMarking,
            other => {
                return Err(bad(
                    path,
                    id,
                    format!("unknown kind \"{other}\", expected narrow_lane or ambiguous_marking"),
                ))
            }
        };
        let start_pair = pair(path, id, "start_pair", &r.start_pair)?;
        let end_pair = pair(path, id, "end_pair", &r.end_pair)?;
        if r.centerline.is_empty() {
            return Err(bad(path, id, "the centerline has no point pair".into()));
        }
        if r.widths_m.len() != r.centerline.len() {
            return Err(bad(
                path,
                id,
                format!("widths_m has {} values for {} centerline pairs", r.widths_m.len(), r.centerline.len()),
            ));
        }
        let station_m = match r.station_m.as_slice() {
            &[a, b] if a.is_finite() && b.is_finite() && a <= b => [a, b],
            other => {
                return Err(bad(path, id, format!("station_m must be [start, end] with start <= end, got {other:?}")))
            }
        };
        let mut centerline = Vec::with_capacity(r.centerline.len());
        for (k, p) in r.centerline.iter().enumerate() {
            let c = CenterlinePair {
                left: point(path, id, &format!("centerline[{k}].left"), &p.left)?,
                right: point(path, id, &format!("centerline[{k}].right"), &p.right)?,
                measured: p.measured,
            };
            let w = r.widths_m[k];
            if !w.is_finite() || (w - c.width_m()).abs() > WIDTH_TOLERANCE_M {
                return Err(bad(
                    path,
                    id,
                    format!("widths_m[{k}] = {w} but centerline pair {k} is {:.3} m apart", c.width_m()),
                ));
            }
            centerline.push(c);
        }
        let roi = Roi { id, kind, lane: r.lane, start_pair, end_pair, centerline, widths_m: r.widths_m, station_m };
        for (k, p) in roi.points().chain(start_pair).chain(end_pair).enumerate() {
            let near = station.locate(DVec2::new(p[0], p[1])).is_some_and(|so| so.offset_m.abs() <= max_offset_m);
            if !near {
                return Err(bad(
                    path,
                    id,
                    format!(
                        "point {k} ({:.2}, {:.2}, {:.2}) is more than {max_offset_m} m from the road the trajectory drove",
                        p[0], p[1], p[2]
                    ),
                ));
            }
        }
        rois.push(roi);
    }
    Ok(rois)
}
