//! Test modules and the shared device.

mod common;
mod golden;
mod output;
mod overlay;
mod points;
mod shaders;
