//! A plot as a layout file gives it (id, location in the file, ring in the file's CRS) and as
//! validated in the mapping frame, and the CRS names of layout files.

use glam::DVec2;
use serde::Serialize;

/// The coordinate reference system of a layout file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LayoutCrs {
    /// WGS84 longitude, latitude in degrees (RFC 7946 GeoJSON).
    Wgs84,
    /// A projected (or geographic) CRS by EPSG code, converted with proj4rs.
    Epsg(u16),
    /// Already in the datasets' mapping frame (x, y metres).
    Mapping,
}

/// A plot as read, before conversion: its id, where it was in the file, its ring in the file's
/// coordinates (closing vertex removed).
#[derive(Debug, Clone, PartialEq)]
pub struct RawPlot {
    pub id: String,
    /// "feature 3" (GeoJSON, 0-based) or "line 5" (CSV, 1-based): for error messages.
    pub location: String,
    pub ring: Vec<DVec2>,
}

/// One plot in the mapping frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plot {
    pub id: String,
    /// Boundary vertices (x, y) in the mapping frame, metres, counter-clockwise, not closed.
    pub ring_m: Vec<DVec2>,
    pub area_m2: f64,
}
