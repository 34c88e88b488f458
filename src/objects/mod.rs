//! Objects from 2D detections and LiDAR: detection files, association of each box with the
//! synchronised scan (median depth, tolerance, coordinate-wise median), the merged object map.

pub mod associate;
pub mod classes;
pub mod detections;
pub mod detections_foreign;
pub mod detections_load;
pub mod kitti_frames;
pub mod letterbox;
pub mod matching;
pub mod object_map;
pub mod observe;
#[cfg(feature = "onnx")]
pub mod onnx_detector;
#[cfg(feature = "onnx")]
pub mod onnx_project;
pub mod outputs;
pub mod pixel_index;
pub mod project_run;
pub mod summary;
pub mod sync_scans;
pub mod yolo_decode;
