//! QC outputs people look at: image overlays, colour maps, evaluation plots (later: HTML/PNG/JSON reports).

pub mod chart;
pub mod colormap;
pub mod colour_view;
pub mod eval_plots;
pub mod overlay;
pub mod snapshots;
