//! Agricultural plot trials: plot layouts (GeoJSON / corners CSV in WGS84, an EPSG CRS or the
//! mapping frame), the plot holding a point, per-plot canopy statistics streamed from the LiDAR,
//! and plot boundaries projected into images.

pub mod datasets;
pub mod ground;
pub mod histogram;
pub mod image_polygon;
pub mod index;
pub mod layout;
pub mod layout_crs;
pub mod layout_csv;
pub mod layout_geojson;
pub mod plot;
pub mod polygon;
pub mod selection;
pub mod stats;
pub mod stats_output;
