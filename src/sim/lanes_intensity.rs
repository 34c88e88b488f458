//! LiDAR intensity of the lanes scenario: reflectivity with range and incidence falloff and
//! multiplicative noise, so that markings far away read darker than asphalt close by (as on real
//! scanners) and extraction has to normalise.

use serde::Serialize;

use super::noise::gaussian;

/// Noise stream of the intensity (kept apart from the range noise).
const INTENSITY_SEED_XOR: u64 = 0x1A7E_5171_0000_0003;

/// `I = 65535 * rho * (a + (1 - a) cos(incidence)) * min(1, (r0 / r)^2) * (1 + sigma n)`, clamped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RangeFalloff {
    /// Range below which the return does not weaken with distance, metres.
    pub reference_range_m: f64,
    /// The part of the return independent of the incidence angle (retro-reflection), 0..1.
    pub incidence_floor: f64,
    /// 1-sigma multiplicative noise.
    pub noise_sigma: f64,
}

impl Default for RangeFalloff {
    fn default() -> Self {
        Self { reference_range_m: 6.0, incidence_floor: 0.35, noise_sigma: 0.08 }
    }
}

impl RangeFalloff {
    /// The 16-bit intensity of a return.
    pub fn intensity(
        &self,
        reflectivity: f64,
        cos_incidence: f64,
        range_m: f64,
        seed: u64,
        firing: u64,
        beam: u64,
    ) -> u16 {
        let falloff = (self.reference_range_m / range_m.max(1e-3)).powi(2).min(1.0);
        let angular = self.incidence_floor + (1.0 - self.incidence_floor) * cos_incidence;
        let noise = 1.0 + self.noise_sigma * gaussian(seed ^ INTENSITY_SEED_XOR, firing, beam);
        (65535.0 * reflectivity * angular * falloff * noise).round().clamp(0.0, 65535.0) as u16
    }
}
