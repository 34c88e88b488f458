//! QC pictures people look at, all drawn on georay-render: snapshots, LiDAR overlays, QC panels,
//! 3D views, evaluation plots (later: HTML/PNG/JSON reports).

pub mod chart;
pub mod color_view;
pub mod depth_overlay;
pub mod draw;
pub mod eval_plots;
pub mod lanes_draw;
pub mod lanes_show;
pub mod lanes_snapshots;
pub mod qc_panel;
pub mod snapshots;
pub mod solution_view;
