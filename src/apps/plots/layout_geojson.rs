//! GeoJSON plot layouts: a FeatureCollection of Polygons (or single-part MultiPolygons) with a
//! `plot_id` property. RFC 7946 coordinates are WGS84 longitude, latitude; a file in another CRS
//! (an old-style `crs` member, or coordinates that cannot be degrees) needs its EPSG code.

use std::path::Path;

use glam::DVec2;
use serde_json::Value;

use super::plot::{LayoutCrs, RawPlot};
use crate::{Error, Result};

fn format_error(path: &Path, record: Option<u64>, message: impl Into<String>) -> Error {
    Error::format(path, record, message)
}

/// The EPSG code an old-style (GeoJSON 2008) `crs` member names, e.g.
/// `urn:ogc:def:crs:EPSG::32632` or `EPSG:32632`; Some(4326) for `urn:ogc:def:crs:OGC:1.3:CRS84`.
pub fn declared_epsg(root: &Value) -> Option<Result<u16, String>> {
    let name = root.get("crs")?.get("properties")?.get("name")?.as_str()?.to_string();
    if name.to_ascii_uppercase().ends_with("CRS84") {
        return Some(Ok(4326));
    }
    let code = name.rsplit(':').next().unwrap_or("").trim();
    Some(code.parse::<u16>().map_err(|_| name.clone()))
}

fn plot_id(properties: Option<&Value>) -> String {
    match properties.and_then(|p| p.get("plot_id")) {
        Some(Value::String(s)) => s.trim().to_string(),
        Some(Value::Number(n)) => n.to_string(),
        _ => String::new(),
    }
}

fn ring_of(coords: &Value) -> Option<Vec<DVec2>> {
    coords
        .as_array()?
        .iter()
        .map(|p| {
            let p = p.as_array()?;
            Some(DVec2::new(p.first()?.as_f64()?, p.get(1)?.as_f64()?))
        })
        .collect()
}

/// Reads the plots of a GeoJSON FeatureCollection, coordinates as stored; checks the file's
/// declared CRS against `crs` and, for WGS84, that coordinates are degrees.
pub fn read_geojson(path: &Path, crs: LayoutCrs) -> Result<Vec<RawPlot>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let root: Value = serde_json::from_str(&text).map_err(|e| format_error(path, None, format!("not JSON: {e}")))?;
    if root.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err(format_error(path, None, "expected a GeoJSON FeatureCollection"));
    }
    match (declared_epsg(&root), crs) {
        (Some(Ok(4326)), LayoutCrs::Wgs84) | (None, _) | (Some(_), LayoutCrs::Mapping) => {}
        (Some(Ok(code)), LayoutCrs::Wgs84) => {
            return Err(Error::InvalidInput(format!(
                "{}: the file declares EPSG:{code}, but RFC 7946 GeoJSON is WGS84 longitude/latitude: pass --layout-epsg {code}",
                path.display()
            )))
        }
        (Some(Ok(code)), LayoutCrs::Epsg(given)) if code != given && code != 4326 => {
            return Err(Error::InvalidInput(format!(
                "{}: the file declares EPSG:{code} but --layout-epsg {given} was given",
                path.display()
            )))
        }
        (Some(Ok(_)), LayoutCrs::Epsg(_)) => {}
        (Some(Err(name)), LayoutCrs::Wgs84 | LayoutCrs::Epsg(_)) => {
            return Err(Error::InvalidInput(format!(
                "{}: the file declares the CRS '{name}', which has no EPSG code georay can read: pass --layout-epsg CODE \
                 or convert it to WGS84 longitude/latitude",
                path.display()
            )))
        }
    }
    let features = root
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| format_error(path, None, "a FeatureCollection needs a 'features' array"))?;
    let mut out = Vec::with_capacity(features.len());
    for (k, feature) in features.iter().enumerate() {
        let id = plot_id(feature.get("properties"));
        let location = format!("feature {k}");
        let named = |message: &str| {
            let id = if id.is_empty() { String::new() } else { format!(" (plot_id \"{id}\")") };
            Error::InvalidInput(format!("{}: {location}{id}: {message}", path.display()))
        };
        let geometry = feature.get("geometry").filter(|g| !g.is_null());
        let (kind, coordinates) = match geometry {
            None => return Err(named("empty plot: no geometry")),
            Some(g) => (g.get("type").and_then(Value::as_str).unwrap_or(""), g.get("coordinates")),
        };
        let rings = match (kind, coordinates.and_then(Value::as_array)) {
            ("Polygon", Some(rings)) => rings.clone(),
            ("MultiPolygon", Some(parts)) if parts.len() <= 1 => {
                parts.first().and_then(Value::as_array).cloned().unwrap_or_default()
            }
            ("MultiPolygon", Some(parts)) => {
                return Err(named(&format!("a MultiPolygon of {} parts: a plot is one polygon", parts.len())))
            }
            ("Polygon" | "MultiPolygon", None) => return Err(named("geometry has no coordinates array")),
            (other, _) => return Err(named(&format!("geometry type '{other}': a plot is a Polygon"))),
        };
        if rings.len() > 1 {
            return Err(named(&format!("a polygon with {} holes: plots have none", rings.len() - 1)));
        }
        let ring = match rings.first() {
            None => Vec::new(),
            Some(r) => ring_of(r).ok_or_else(|| named("coordinates are not [x, y] number pairs"))?,
        };
        if crs == LayoutCrs::Wgs84 {
            if let Some(p) = ring.iter().find(|p| !(p.x.abs() <= 180.0 && p.y.abs() <= 90.0)) {
                return Err(named(&format!(
                    "coordinate ({}, {}) is not WGS84 longitude/latitude: a layout in another CRS needs \
                     --layout-epsg CODE (or --layout-frame mapping for the datasets' mapping frame)",
                    p.x, p.y
                )));
            }
        }
        out.push(RawPlot { id, location, ring });
    }
    Ok(out)
}
