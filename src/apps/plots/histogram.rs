//! Fixed-bin height histograms: bounded memory per plot whatever the point count, percentiles
//! within half a bin of the exact nearest-rank value.

use serde::Serialize;

/// Counts of heights in `[k * bin_m, (k + 1) * bin_m)`, heights above the top in the last bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeightHistogram {
    pub bin_m: f64,
    pub counts: Vec<u32>,
    pub total: u64,
}

impl HeightHistogram {
    /// `bins` bins of `bin_m` from 0.
    pub fn new(bin_m: f64, bins: usize) -> Self {
        Self { bin_m, counts: vec![0; bins.max(1)], total: 0 }
    }

    /// The bin of a height (negative heights in bin 0, beyond the top in the last bin).
    pub fn bin_of(&self, height_m: f64) -> usize {
        ((height_m / self.bin_m).floor().max(0.0) as usize).min(self.counts.len() - 1)
    }

    /// Counts one height.
    pub fn add(&mut self, height_m: f64) {
        let b = self.bin_of(height_m);
        self.add_bin(b);
    }

    /// Counts one height by its bin.
    pub fn add_bin(&mut self, bin: usize) {
        let b = bin.min(self.counts.len() - 1);
        self.counts[b] = self.counts[b].saturating_add(1);
        self.total += 1;
    }

    /// Nearest-rank percentile `q` in (0, 1]: the centre of the bin holding the `ceil(q * n)`-th
    /// smallest height; None when empty.
    pub fn percentile_m(&self, q: f64) -> Option<f64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0u64;
        for (k, &c) in self.counts.iter().enumerate() {
            seen += u64::from(c);
            if seen >= rank {
                return Some((k as f64 + 0.5) * self.bin_m);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_within_half_a_bin_of_the_sorted_values() {
        let mut h = HeightHistogram::new(0.005, 2000);
        let mut values: Vec<f64> = (0..997).map(|i| ((i * 7919) % 997) as f64 * 0.0013).collect();
        for v in &values {
            h.add(*v);
        }
        values.sort_by(f64::total_cmp);
        for q in [0.5, 0.9, 0.95, 0.99, 1.0] {
            let exact = values[((q * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
            let got = h.percentile_m(q).unwrap();
            assert!((got - exact).abs() <= 0.0025 + 1e-12, "q {q}: {got} vs {exact}");
        }
        assert_eq!(HeightHistogram::new(0.01, 10).percentile_m(0.5), None);
    }
}
