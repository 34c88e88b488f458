//! Application layers over fusion and the camera model: lane-width ROIs, plot/row boundaries.

pub mod plots;
