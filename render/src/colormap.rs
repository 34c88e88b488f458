//! Colour maps for scalar fields (height, intensity, time, ...): 256-entry tables, linear in value.

use crate::colormap_tables::{TURBO, VIRIDIS};

/// A colour map from a normalised value in [0, 1] to sRGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Google's Turbo (rainbow-like, high contrast); the default.
    #[default]
    Turbo,
    /// matplotlib's viridis (perceptually uniform, colour-blind friendly).
    Viridis,
    /// Black to white.
    Gray,
}

impl ColorMap {
    /// Entry `index` of the 256-entry table, opaque.
    pub fn entry(self, index: u8) -> [u8; 4] {
        let i = usize::from(index);
        let [r, g, b] = match self {
            ColorMap::Turbo => TURBO[i],
            ColorMap::Viridis => VIRIDIS[i],
            ColorMap::Gray => [index, index, index],
        };
        [r, g, b, 255]
    }

    /// The colour of `value` between `min` and `max` (clamped; NaN maps to `min`'s colour).
    /// Uses the same nearest-entry rule as the point shader.
    pub fn map(self, value: f32, min: f32, max: f32) -> [u8; 4] {
        self.entry(table_index(value, min, inv_range(min, max)))
    }

    /// The table as 256 RGBA floats in [0, 1] (the shader's look-up table).
    pub fn lut_rgba_f32(self) -> [[f32; 4]; 256] {
        let mut lut = [[0.0; 4]; 256];
        for (i, e) in lut.iter_mut().enumerate() {
            let c = self.entry(i as u8);
            *e = c.map(|v| f32::from(v) / 255.0);
        }
        lut
    }
}

/// `1 / (max - min)`, or 0 for an empty or inverted range (everything maps to entry 0).
pub(crate) fn inv_range(min: f32, max: f32) -> f32 {
    let range = max - min;
    if range > 0.0 && range.is_finite() {
        1.0 / range
    } else {
        0.0
    }
}

/// Nearest table entry; mirrors `lut_index` in render/shaders/points.wgsl.
pub(crate) fn table_index(value: f32, min: f32, inv_range: f32) -> u8 {
    let t = ((value - min) * inv_range).clamp(0.0, 1.0);
    if t.is_nan() {
        return 0;
    }
    (t * 255.0 + 0.5).min(255.0) as u8
}
