//! Applications over fusion: lane-width QC for road corridors.

pub mod lanes;
