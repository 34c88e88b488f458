//! Lane QC for road corridors: markings from LiDAR intensity, lane widths every 20 cm, regions of
//! interest (narrow lanes, ambiguous markings) and the ROI file format.
//!
//! Pipeline: stream the LAZ in chunks into station tiles (a tile is processed once the platform is
//! past it, so memory holds a few tiles whatever the corridor length) -> ground segmentation ->
//! intensity normalised by the tile's asphalt per (range, incidence) bin -> marking points ->
//! per-20-cm-slice clusters -> lines (dashes chained) -> lanes and widths -> ROIs.

pub mod extract;
pub mod ground;
pub mod lines;
pub mod roi_file;
pub mod rois;
pub mod station;
pub mod tiles;
pub mod visibility;
pub mod widths;

use serde::Serialize;

/// 11 ft in metres, the default narrow-lane threshold.
pub const ELEVEN_FT_M: f64 = 11.0 * 0.3048;

/// Extraction settings. Chunk size and thread count never change the answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LaneOptions {
    /// Points read per chunk (memory only).
    pub chunk_points: usize,
    /// Station length of a tile, metres (a multiple of `slice_m`).
    pub tile_length_m: f64,
    /// Only returns within this range of the LiDAR are used, metres.
    pub max_range_m: f64,
    /// Only points within this offset of the trajectory are used, metres.
    pub max_offset_m: f64,
    /// Station step of the width samples, metres.
    pub slice_m: f64,
    /// Lanes narrower than this are narrow-lane ROIs, metres.
    pub narrow_threshold_m: f64,
    /// A ground point is a marking point when its normalised intensity reaches this (asphalt = 1).
    pub marking_threshold: f64,
    /// Points within this height of the local ground are road surface, metres.
    pub ground_tolerance_m: f64,
    /// Narrowest and widest interval between two lines that is a lane, metres.
    pub lane_width_range_m: [f64; 2],
    /// Observations of a line this far apart (or closer) are chained (dash gaps), metres.
    pub max_chain_gap_m: f64,
    /// A boundary unobserved over more than this is a missing stretch (ambiguous), metres.
    pub missing_gap_m: f64,
    /// Extra (dropped) paint at least this far inside both boundaries makes a lane ambiguous, metres.
    pub extra_line_margin_m: f64,
    /// ROI runs closer than this are merged, shorter ones dropped, metres.
    pub roi_merge_gap_m: f64,
    pub roi_min_length_m: f64,
}

impl Default for LaneOptions {
    fn default() -> Self {
        Self {
            chunk_points: 1 << 20,
            tile_length_m: 20.0,
            max_range_m: 30.0,
            max_offset_m: 12.0,
            slice_m: 0.2,
            narrow_threshold_m: ELEVEN_FT_M,
            marking_threshold: 2.0,
            ground_tolerance_m: 0.12,
            lane_width_range_m: [2.4, 5.5],
            max_chain_gap_m: 25.0,
            missing_gap_m: 12.0,
            extra_line_margin_m: 0.3,
            roi_merge_gap_m: 1.0,
            roi_min_length_m: 1.0,
        }
    }
}

impl LaneOptions {
    /// Checks the values; the message names the setting.
    pub fn validate(&self) -> crate::Result<()> {
        let positive = [
            ("chunk_points", self.chunk_points as f64),
            ("tile_length_m", self.tile_length_m),
            ("max_range_m", self.max_range_m),
            ("max_offset_m", self.max_offset_m),
            ("slice_m", self.slice_m),
            ("narrow_threshold_m", self.narrow_threshold_m),
            ("marking_threshold", self.marking_threshold),
            ("ground_tolerance_m", self.ground_tolerance_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::Error::InvalidInput(format!("{name} must be positive, got {v}")));
            }
        }
        let tiles = self.tile_length_m / self.slice_m;
        if (tiles - tiles.round()).abs() > 1e-9 {
            return Err(crate::Error::InvalidInput("tile_length_m must be a multiple of slice_m".into()));
        }
        Ok(())
    }

    /// Slices per tile.
    pub fn slices_per_tile(&self) -> i64 {
        (self.tile_length_m / self.slice_m).round() as i64
    }
}
