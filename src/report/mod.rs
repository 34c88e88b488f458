//! QC pictures people look at, all drawn on georay-render: snapshots, LiDAR overlays, QC panels,
//! 3D views, evaluation plots, and the HTML/PNG/JSON QC report (`html_report`).

pub mod chart;
pub mod color_view;
pub mod depth_overlay;
pub mod draw;
pub mod eval_plots;
pub mod html_page;
pub mod html_report;
pub mod html_sections;
pub mod lanes_draw;
pub mod lanes_show;
pub mod lanes_snapshots;
pub mod objects_views;
pub mod plots_grid;
pub mod plots_report;
pub mod plots_snapshots;
pub mod plots_view3d;
pub mod qc_panel;
pub mod report_accuracy;
pub mod report_dataset;
pub mod report_figure;
pub mod report_lanes;
pub mod report_maps;
pub mod report_odometry;
pub mod report_outputs;
pub mod report_plots;
pub mod report_qc;
pub mod snapshots;
pub mod solution_view;
