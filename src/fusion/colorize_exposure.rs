//! Exposure normalisation by least squares: one gain per image from the log-luminance differences
//! of points several images see (`--solve-exposure`, issue 13 item 3).
//!
//! Model: the luminance image i records for point p is `L_pi = g_i a_p` (gain times the point's
//! albedo), so `y_pi = ln L_pi = x_i + ln a_p` with `x_i = ln g_i`. A point seen by images i and j
//! gives one measurement of `x_i - x_j = y_pi - y_pj`, free of the albedo. Each pair of images keeps
//! the median of its measurements (robust to occluded or mis-registered observations); the log
//! gains then minimise `sum w_ij (x_i - x_j - m_ij)^2` (w_ij = measurements of the pair, Huber
//! reweighted), a graph Laplacian system solved by conjugate gradients from 0, which leaves every
//! connected group of images at mean log gain 0 (the gauge: the mean image is not changed).

use std::collections::BTreeMap;

/// Every this many points (by index in the input) feed the solve.
pub const SAMPLE_EVERY_POINTS: u64 = 4;
/// A pair of images needs this many shared points to count.
pub const MIN_PAIR_POINTS: usize = 20;
/// Samples with a channel above this (clipped highlights) or a luminance below
/// [`MIN_LUMA`] (quantisation dominates) do not count.
pub const MAX_CHANNEL: f32 = 250.0;
/// See [`MAX_CHANNEL`].
pub const MIN_LUMA: f32 = 10.0;
/// Huber threshold on a pair's residual, natural-log units (about 3 %).
const HUBER_LOG: f64 = 0.03;
/// Reweighting rounds after the first solve.
const IRLS_ROUNDS: usize = 4;

/// Rec. 601 luminance of an RGB sample (0..255), None where it should not count.
pub fn usable_luma(rgb: [f32; 3]) -> Option<f32> {
    let luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
    (rgb.iter().all(|c| c.is_finite() && *c <= MAX_CHANNEL) && luma >= MIN_LUMA).then_some(luma)
}

/// One sampled point's observation: its index in the input, the image, the luminance there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumaObservation {
    pub point: u64,
    pub image_id: u32,
    pub luma: f32,
}

/// Pairwise log-luminance differences, gathered chunk by chunk and reduced to medians as soon as a
/// pair is complete, so memory follows the images in use, not the input's length.
#[derive(Debug, Default)]
pub struct ExposurePairs {
    open: BTreeMap<(u32, u32), Vec<f32>>,
    done: BTreeMap<(u32, u32), (f64, usize)>,
}

impl ExposurePairs {
    /// Add a chunk's observations (any order: they are sorted by point, then image): each point's
    /// consecutive images (by id) give one difference `ln L_i - ln L_j`, i < j.
    pub fn add(&mut self, mut obs: Vec<LumaObservation>) {
        obs.sort_by_key(|a| (a.point, a.image_id));
        for w in obs.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.point == b.point && a.image_id != b.image_id {
                let d = a.luma.ln() - b.luma.ln();
                self.open.entry((a.image_id, b.image_id)).or_default().push(d);
            }
        }
    }

    /// Reduce the pairs with an image not in `in_use` (sorted ascending): no later point can
    /// add to them (time-ordered input: an image that left the window does not come back).
    pub fn close_unused(&mut self, in_use: &[u32]) {
        let closed: Vec<(u32, u32)> = self
            .open
            .keys()
            .filter(|(i, j)| in_use.binary_search(i).is_err() || in_use.binary_search(j).is_err())
            .copied()
            .collect();
        for key in closed {
            if let Some(d) = self.open.remove(&key) {
                self.close(key, d);
            }
        }
    }

    fn close(&mut self, key: (u32, u32), mut d: Vec<f32>) {
        if d.len() >= MIN_PAIR_POINTS {
            d.sort_by(f32::total_cmp);
            let mid = d.len() / 2;
            let median =
                if d.len() % 2 == 1 { f64::from(d[mid]) } else { 0.5 * (f64::from(d[mid - 1]) + f64::from(d[mid])) };
            self.done.insert(key, (median, d.len()));
        }
    }

    /// Close every pair and solve: the gain of each image that shares enough points with another
    /// (`gains[id]`; 1 for the others), to divide its colours by.
    pub fn solve(mut self, image_count: usize) -> ExposureSolution {
        let open = std::mem::take(&mut self.open);
        for (key, d) in open {
            self.close(key, d);
        }
        let edges: Vec<(usize, usize, f64, f64)> = self
            .done
            .iter()
            .filter(|((i, j), _)| (*i as usize) < image_count && (*j as usize) < image_count)
            .map(|(&(i, j), &(m, n))| (i as usize, j as usize, m, n as f64))
            .collect();
        let log_gains = solve_log_gains(image_count, &edges);
        let mut solved = vec![false; image_count];
        for &(i, j, _, _) in &edges {
            solved[i] = true;
            solved[j] = true;
        }
        ExposureSolution {
            gains: log_gains.iter().map(|x| x.exp()).collect(),
            solved,
            pairs: edges.len(),
            images: Vec::new(),
        }
    }
}

/// The solved gains.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ExposureSolution {
    /// Per image id: its exposure gain relative to its group's geometric mean (1 where unsolved).
    pub gains: Vec<f64>,
    /// Per image id: whether it shared enough points with another image.
    pub solved: Vec<bool>,
    /// Image pairs used.
    pub pairs: usize,
    /// Per image id: "camera/image file".
    pub images: Vec<String>,
}

/// Log gains minimising `sum w (x_i - x_j - m)^2` over `edges` (i, j, m, w), Huber reweighted;
/// each connected group at mean 0, images without edges at 0.
pub fn solve_log_gains(n: usize, edges: &[(usize, usize, f64, f64)]) -> Vec<f64> {
    let mut weights: Vec<f64> = edges.iter().map(|e| e.3).collect();
    let mut x = laplacian_solve(n, edges, &weights);
    for _ in 0..IRLS_ROUNDS {
        weights = edges
            .iter()
            .map(|&(i, j, m, w)| {
                let r = (x[i] - x[j] - m).abs();
                if r <= HUBER_LOG {
                    w
                } else {
                    w * HUBER_LOG / r
                }
            })
            .collect();
        x = laplacian_solve(n, edges, &weights);
    }
    x
}

/// Conjugate gradients on `L x = b`, `L = sum w (e_i - e_j)(e_i - e_j)^T`, `b = sum w m (e_i - e_j)`,
/// from x = 0: `b` is orthogonal to each connected group's constant vector (L's null space), so the
/// iterates stay in L's range and converge to the solution with every group at mean 0.
fn laplacian_solve(n: usize, edges: &[(usize, usize, f64, f64)], weights: &[f64]) -> Vec<f64> {
    let apply = |v: &[f64]| {
        let mut out = vec![0.0; n];
        for (&(i, j, _, _), &w) in edges.iter().zip(weights) {
            let d = w * (v[i] - v[j]);
            out[i] += d;
            out[j] -= d;
        }
        out
    };
    let mut b = vec![0.0; n];
    for (&(i, j, m, _), &w) in edges.iter().zip(weights) {
        b[i] += w * m;
        b[j] -= w * m;
    }
    let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(x, y)| x * y).sum::<f64>();
    let mut x = vec![0.0; n];
    let mut r = b.clone();
    let mut p = r.clone();
    let mut rr = dot(&r, &r);
    let stop = 1e-24 * rr.max(1e-300);
    for _ in 0..(4 * n + 16) {
        if rr <= stop {
            break;
        }
        let lp = apply(&p);
        let plp = dot(&p, &lp);
        if plp <= 0.0 || !plp.is_finite() {
            break;
        }
        let alpha = rr / plp;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * lp[k];
        }
        let rr_next = dot(&r, &r);
        let beta = rr_next / rr;
        rr = rr_next;
        for k in 0..n {
            p[k] = r[k] + beta * p[k];
        }
    }
    x
}

/// The exposure stage of a pass: none, gathering pairs (first pass), applying solved gains.
pub enum Exposure {
    /// No exposure correction (or the mean-luma one of `normalize_exposure`).
    Off,
    /// First pass: gathering the pairs.
    Collect(ExposurePairs),
    /// Second pass: each image's colours divided by its solved gain.
    Apply(ExposureSolution),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact pairwise differences of known log gains (two groups, one outlier pair): the solve
    /// returns them, each group at mean 0, and Huber weights ignore the outlier.
    #[test]
    fn recovers_known_log_gains() {
        let truth = [0.1, -0.2, 0.3, 0.05, -0.25, 0.4, -0.4];
        // Group A = 0..5 (chain plus a skip), group B = 5..7.
        let mut edges: Vec<(usize, usize, f64, f64)> = [(0, 1), (1, 2), (2, 3), (3, 4), (0, 2), (5, 6)]
            .iter()
            .map(|&(i, j)| (i, j, truth[i] - truth[j], 50.0))
            .collect();
        edges.push((1, 3, 1.0, 5.0));
        let x = solve_log_gains(8, &edges);
        let mean_a = truth[..5].iter().sum::<f64>() / 5.0;
        for k in 0..5 {
            assert!((x[k] - (truth[k] - mean_a)).abs() < 0.01, "image {k}: {} vs {}", x[k], truth[k] - mean_a);
        }
        assert!((x[5] - 0.4).abs() < 1e-9 && (x[6] + 0.4).abs() < 1e-9, "{x:?}");
        assert_eq!(x[7], 0.0);
    }

    /// Observations from point albedos times known gains: pair medians, then gains within 1e-4.
    #[test]
    fn pairs_from_observations() {
        let gains = [1.3f32, 0.8, 1.0];
        let mut obs = Vec::new();
        for p in 0..100u64 {
            let albedo = 40.0 + (p as f32 * 7.3) % 120.0;
            for (id, g) in gains.iter().enumerate() {
                obs.push(LumaObservation { point: p, image_id: id as u32, luma: albedo * g });
            }
        }
        let mut pairs = ExposurePairs::default();
        pairs.add(obs);
        pairs.close_unused(&[2]);
        let s = pairs.solve(3);
        let mean_log = gains.iter().map(|g| f64::from(*g).ln()).sum::<f64>() / 3.0;
        for (k, g) in gains.iter().enumerate() {
            let want = (f64::from(*g).ln() - mean_log).exp();
            assert!((s.gains[k] - want).abs() < 1e-4, "image {k}: {} vs {want}", s.gains[k]);
        }
        assert_eq!(s.pairs, 2);
    }
}
