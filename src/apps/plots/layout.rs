//! A plot layout in the mapping frame: plots with an id and a boundary ring, read from GeoJSON or a
//! corners CSV in WGS84, an EPSG CRS or the mapping frame, and validated (empty, self-intersecting
//! and duplicate-id plots are errors naming the feature).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::DVec2;

use super::layout_crs::LayoutConverter;
pub use super::plot::{LayoutCrs, Plot, RawPlot};
use super::polygon::{area_m2, boundary_distance_m, bounds, contains, self_intersection};
use crate::geometry::geodesy::MappingFrame;
use crate::{Error, Result};

/// A validated plot layout in the mapping frame.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The file it was read from.
    pub path: PathBuf,
    pub plots: Vec<Plot>,
    by_id: HashMap<String, usize>,
    index: super::index::PlotIndex,
}

/// Smallest plot area accepted, square metres (a smaller ring is reported as empty).
pub const MIN_PLOT_AREA_M2: f64 = 1e-4;

fn bad(path: &Path, location: &str, id: &str, message: impl std::fmt::Display) -> Error {
    let id = if id.is_empty() { String::new() } else { format!(" (plot_id \"{id}\")") };
    Error::InvalidInput(format!("{}: {location}{id}: {message}", path.display()))
}

/// Drops a closing vertex equal to the first and consecutive repeated vertices.
fn open_ring(ring: &[DVec2]) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(ring.len());
    for p in ring {
        if out.last() != Some(p) {
            out.push(*p);
        }
    }
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

impl Layout {
    /// Reads `path` (`.geojson` / `.json`: GeoJSON; `.csv`: corners) in `crs`, converts it into
    /// `frame` (needed unless `crs` is [`LayoutCrs::Mapping`]) and validates it.
    pub fn load(path: &Path, crs: LayoutCrs, frame: Option<MappingFrame>) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
        let raw = match ext.as_str() {
            "geojson" | "json" => super::layout_geojson::read_geojson(path, crs)?,
            "csv" => super::layout_csv::read_corners_csv(path)?,
            _ => {
                return Err(Error::Unsupported {
                    path: path.to_path_buf(),
                    message: "a plot layout is .geojson (or .json) or a corners .csv".into(),
                })
            }
        };
        let converter = LayoutConverter::new(path, crs, frame)?;
        let mut plots = Vec::with_capacity(raw.len());
        for r in raw {
            let ring: Vec<DVec2> = r
                .ring
                .iter()
                .map(|p| converter.mapping_from_layout(*p))
                .collect::<Result<_>>()
                .map_err(|e| bad(path, &r.location, &r.id, e))?;
            plots.push(RawPlot { ring, ..r });
        }
        Self::from_mapping_plots(path, plots)
    }

    /// Validates plots already in the mapping frame: non-empty ids, unique ids, at least three
    /// distinct vertices enclosing [`MIN_PLOT_AREA_M2`], no self-intersection. Rings are made
    /// counter-clockwise.
    pub fn from_mapping_plots(path: &Path, raw: Vec<RawPlot>) -> Result<Self> {
        if raw.is_empty() {
            return Err(Error::InvalidInput(format!("{}: the layout has no plot", path.display())));
        }
        let mut plots = Vec::with_capacity(raw.len());
        let mut by_id = HashMap::new();
        let mut locations: Vec<String> = Vec::new();
        for r in raw {
            if r.id.trim().is_empty() {
                return Err(bad(path, &r.location, "", "plot_id is missing or empty"));
            }
            let mut ring = open_ring(&r.ring);
            if ring.iter().any(|p| !p.is_finite()) {
                return Err(bad(path, &r.location, &r.id, "a coordinate is not finite"));
            }
            if let Some((i, j)) = (ring.len() >= 3).then(|| self_intersection(&ring)).flatten() {
                return Err(bad(path, &r.location, &r.id, format!("self-intersecting: edge {i} crosses edge {j}")));
            }
            if ring.len() < 3 || area_m2(&ring) < MIN_PLOT_AREA_M2 {
                return Err(bad(
                    path,
                    &r.location,
                    &r.id,
                    format!("empty plot: {} distinct vertices, area {:.6} m2", ring.len(), area_m2(&ring)),
                ));
            }
            if super::polygon::twice_signed_area_m2(&ring) < 0.0 {
                ring.reverse();
            }
            if let Some(&first) = by_id.get(&r.id) {
                let message = format!("duplicate plot_id (also {})", locations[first]);
                return Err(bad(path, &r.location, &r.id, message));
            }
            locations.push(r.location.clone());
            by_id.insert(r.id.clone(), plots.len());
            plots.push(Plot { id: r.id, area_m2: area_m2(&ring), ring_m: ring });
        }
        let index = super::index::PlotIndex::new(&plots);
        Ok(Self { path: path.to_path_buf(), plots, by_id, index })
    }

    /// The plot with this id.
    pub fn find(&self, id: &str) -> Option<usize> {
        self.by_id.get(id).copied()
    }

    /// The plot holding `xy` (the first in layout order where plots overlap).
    pub fn plot_at(&self, xy: DVec2) -> Option<usize> {
        self.index.candidates(xy).iter().map(|&i| i as usize).find(|&i| contains(&self.plots[i].ring_m, xy))
    }

    /// The plot whose boundary is nearest to `xy`, with the distance in metres.
    pub fn nearest(&self, xy: DVec2) -> Option<(usize, f64)> {
        self.plots
            .iter()
            .enumerate()
            .map(|(i, p)| (i, boundary_distance_m(&p.ring_m, xy)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Bounds (min, max) of every plot, metres.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        self.plots
            .iter()
            .map(|p| bounds(&p.ring_m))
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |a, b| (a.0.min(b.0), a.1.max(b.1)))
    }
}
