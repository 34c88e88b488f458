//! Surface appearance: albedo (view-independent, so it is the "true colour") and LiDAR reflectivity.

use glam::DVec3;
use serde::Serialize;

/// Procedural pattern modulating a base albedo.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Pattern {
    /// Uniform colour.
    Solid,
    /// Brick-like rows on vertical walls (1 m x 0.5 m), mortar darker.
    Bricks,
    /// Fine value noise (asphalt, foliage, soil), amplitude 0..1.
    Speckle(f32),
}

/// A material: base colour, pattern, LiDAR reflectivity in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Material {
    pub albedo_rgb: [u8; 3],
    pub pattern: Pattern,
    pub reflectivity: f32,
}

impl Material {
    pub const fn solid(albedo_rgb: [u8; 3], reflectivity: f32) -> Self {
        Self { albedo_rgb, pattern: Pattern::Solid, reflectivity }
    }

    /// The surface colour at a world point: a pure function of position, never of the viewer.
    pub fn color_at(&self, p: DVec3) -> [u8; 3] {
        let factor = match self.pattern {
            Pattern::Solid => 1.0,
            Pattern::Bricks => {
                let row = (p.z / 0.5).floor();
                let along = p.x + p.y + if row as i64 % 2 == 0 { 0.0 } else { 0.5 };
                let in_mortar = (p.z / 0.5).fract() < 0.08 || along.rem_euclid(1.0) < 0.05;
                if in_mortar {
                    0.6
                } else {
                    0.9 + 0.2 * hash3(p.x.floor() as i64 + row as i64 * 7919, row as i64, 11)
                }
            }
            Pattern::Speckle(amplitude) => {
                let cell = (p * 8.0).floor();
                1.0 - f64::from(amplitude) * 0.5
                    + f64::from(amplitude) * hash3(cell.x as i64, cell.y as i64, cell.z as i64)
            }
        };
        self.albedo_rgb.map(|c| (f64::from(c) * factor).round().clamp(0.0, 255.0) as u8)
    }
}

/// Deterministic hash of an integer lattice cell to [0, 1).
pub fn hash3(x: i64, y: i64, z: i64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 32;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// Colour of rays that hit nothing.
pub const SKY_RGB: [u8; 3] = [170, 200, 235];

pub const ASPHALT: Material = Material { albedo_rgb: [70, 70, 74], pattern: Pattern::Speckle(0.3), reflectivity: 0.08 };
pub const WHITE_PAINT: Material = Material::solid([235, 235, 228], 0.85);
pub const YELLOW_PAINT: Material = Material::solid([230, 190, 40], 0.75);
pub const ORANGE_PAINT: Material = Material::solid([240, 120, 30], 0.8);
pub const FADED_PAINT: Material = Material::solid([150, 150, 145], 0.35);
pub const CONCRETE: Material =
    Material { albedo_rgb: [180, 178, 170], pattern: Pattern::Speckle(0.15), reflectivity: 0.3 };
pub const GRASS: Material = Material { albedo_rgb: [80, 140, 60], pattern: Pattern::Speckle(0.4), reflectivity: 0.4 };
pub const SOIL: Material = Material { albedo_rgb: [120, 90, 60], pattern: Pattern::Speckle(0.3), reflectivity: 0.25 };
pub const METAL_GREY: Material = Material::solid([120, 125, 130], 0.5);
pub const BARK: Material = Material::solid([90, 60, 40], 0.2);
pub const FOLIAGE: Material =
    Material { albedo_rgb: [40, 110, 45], pattern: Pattern::Speckle(0.5), reflectivity: 0.45 };
pub const HYDRANT_RED: Material = Material::solid([200, 30, 30], 0.6);
pub const SIGNAL_BLACK: Material = Material::solid([25, 25, 25], 0.1);
pub const CROP_GREEN: Material =
    Material { albedo_rgb: [60, 160, 50], pattern: Pattern::Speckle(0.3), reflectivity: 0.5 };

/// Facade colours, picked per building by hash.
pub const FACADE_COLORS: [[u8; 3]; 5] =
    [[170, 90, 70], [200, 180, 150], [140, 140, 150], [190, 150, 110], [110, 120, 140]];
