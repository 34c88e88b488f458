//! Deterministic noise: a counter-based generator, so every sample depends only on (seed, stream,
//! index) and results are identical whatever the thread count.

/// Hash of (seed, stream, index) to a uniform in [0, 1).
pub fn uniform(seed: u64, stream: u64, index: u64) -> f64 {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(stream.wrapping_mul(0xD1B5_4A32_D192_ED03))
        .wrapping_add(index.wrapping_mul(0x8CB9_2BA7_2F3D_8DD7));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Standard normal sample (Box-Muller on two uniforms of the same index).
pub fn gaussian(seed: u64, stream: u64, index: u64) -> f64 {
    let u1 = uniform(seed, stream, 2 * index).max(1e-300);
    let u2 = uniform(seed, stream, 2 * index + 1);
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// A random walk sampled at unit steps: w[k] = sum_{j<k} sigma_per_step * n_j (n_j ~ N(0,1)).
pub fn random_walk(seed: u64, stream: u64, steps: usize, sigma_per_step: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(steps);
    let mut w = 0.0;
    for k in 0..steps {
        out.push(w);
        w += sigma_per_step * gaussian(seed, stream, k as u64);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_variance() {
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|i| gaussian(7, 1, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.02, "mean {mean} var {var}");
    }
}
