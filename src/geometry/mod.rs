//! Poses, rotation conventions, sensor mounting (lever arm + boresight) and local origins, all f64.

pub mod geodesy;
pub mod key_packing;
pub mod linalg;
mod local_origin;
mod mounting;
mod pose;
mod rotation;
pub mod voxel_hash_layout;

pub use local_origin::LocalOrigin;
pub use mounting::Mounting;
pub use pose::{matrix_text, pose_from_matrix_text, Pose};
pub use rotation::{
    enu_from_ned, quat_from_opk_rad, quat_from_roll_pitch_heading_rad, roll_pitch_heading_rad_from_quat,
    CAMERA_CV_FROM_PHOTOGRAMMETRIC,
};
