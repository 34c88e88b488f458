//! Colour maps for scalar fields (depth, height, intensity).

/// Turbo (Google's perceptual rainbow) sampled at t = 0, 0.1, ..., 1.
const TURBO_STOPS: [[u8; 3]; 11] = [
    [48, 18, 59],
    [65, 69, 171],
    [70, 117, 237],
    [57, 162, 252],
    [27, 207, 212],
    [36, 236, 166],
    [97, 252, 108],
    [164, 252, 59],
    [225, 220, 55],
    [254, 155, 45],
    [122, 4, 3],
];

/// Turbo colour map by linear interpolation between its stops, `t` in [0, 1] (clamped).
pub fn turbo(t: f64) -> [u8; 3] {
    let x = if t.is_finite() { t.clamp(0.0, 1.0) * 10.0 } else { 0.0 };
    let i = (x.floor() as usize).min(9);
    let f = x - i as f64;
    let (a, b) = (TURBO_STOPS[i], TURBO_STOPS[i + 1]);
    [0, 1, 2].map(|c| (f64::from(a[c]) * (1.0 - f) + f64::from(b[c]) * f).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_dark_blue_and_dark_red() {
        let lo = turbo(0.0);
        let hi = turbo(1.0);
        assert!(lo[2] > lo[0], "low end is blue-ish: {lo:?}");
        assert!(hi[0] > hi[2], "high end is red-ish: {hi:?}");
    }
}
