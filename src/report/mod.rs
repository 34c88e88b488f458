//! QC outputs people look at: image overlays, colour maps (later: HTML/PNG/JSON reports).

pub mod colormap;
pub mod colour_view;
pub mod overlay;
pub mod snapshots;
