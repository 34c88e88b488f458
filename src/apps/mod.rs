//! Application layers over fusion and the camera model: lane-width QC for road corridors, plot/row
//! boundaries and plot statistics.

pub mod lanes;
pub mod plots;
