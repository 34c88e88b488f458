//! Summary statistics of an error series: evo's set (rmse, mean, median, std, min, max, sse) and MAE.

use serde::Serialize;

/// Statistics of a series of errors (evo's definitions: population std, median of the middle two).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Stats {
    /// Number of values.
    pub count: usize,
    /// sqrt(mean(e^2)).
    pub rmse: f64,
    /// mean(e).
    pub mean: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Population standard deviation, sqrt(mean((e - mean)^2)).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Sum of squares.
    pub sse: f64,
    /// mean(|e|) (equals `mean` for non-negative errors).
    pub mae: f64,
}

impl Stats {
    /// Statistics of `values`; all zero for an empty series.
    pub fn of(values: &[f64]) -> Self {
        let count = values.len();
        if count == 0 {
            return Self::default();
        }
        let n = count as f64;
        let sse: f64 = values.iter().map(|v| v * v).sum();
        let mean = values.iter().sum::<f64>() / n;
        let mae = values.iter().map(|v| v.abs()).sum::<f64>() / n;
        let std = (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt();
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if count % 2 == 1 { sorted[count / 2] } else { 0.5 * (sorted[count / 2 - 1] + sorted[count / 2]) };
        Self { count, rmse: (sse / n).sqrt(), mean, median, std, min: sorted[0], max: sorted[count - 1], sse, mae }
    }
}

/// RMSE and MAE of a signed series (per-axis and attitude errors).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct RmseMae {
    /// sqrt(mean(e^2)).
    pub rmse: f64,
    /// mean(|e|).
    pub mae: f64,
}

impl RmseMae {
    /// Of `values`; zero for an empty series.
    pub fn of(values: impl Iterator<Item = f64>) -> Self {
        let (mut n, mut sq, mut abs) = (0usize, 0.0, 0.0);
        for v in values {
            n += 1;
            sq += v * v;
            abs += v.abs();
        }
        if n == 0 {
            return Self::default();
        }
        Self { rmse: (sq / n as f64).sqrt(), mae: abs / n as f64 }
    }
}
