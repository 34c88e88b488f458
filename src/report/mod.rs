//! QC pictures people look at, all drawn on georay-render: snapshots, LiDAR overlays, QC panels,
//! 3D views (later: HTML/PNG/JSON reports).

pub mod color_view;
pub mod depth_overlay;
pub mod draw;
pub mod qc_panel;
pub mod snapshots;
pub mod solution_view;
