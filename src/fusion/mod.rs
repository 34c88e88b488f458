//! Fusion of the 3D and 2D modalities through the sensor model: projection, later colorization,
//! backprojection queries and multi-ray intersection.

pub mod projection;
pub mod sensors;
