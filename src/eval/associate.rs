//! Pairing reference and estimate poses as evo does: nearest stamp for timed files, by index for
//! two index-only KITTI files.

use serde::Serialize;

use super::poses::{PoseMatrix, PoseSeries};
use crate::{Error, Result};

/// Association settings (evo's `--t_max_diff`, `--t_offset`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssociationOptions {
    /// Largest accepted |t_ref - (t_est + offset)|, seconds.
    pub max_diff_s: f64,
    /// Added to every estimate time before matching, seconds.
    pub est_offset_s: f64,
}

impl Default for AssociationOptions {
    fn default() -> Self {
        Self { max_diff_s: 0.01, est_offset_s: 0.0 }
    }
}

/// How the pairs were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AssociationKind {
    /// Nearest time within the tolerance.
    Time,
    /// Same index (index-only KITTI files of equal length).
    Index,
}

/// Matched poses, in the order of the shorter trajectory (evo's rule).
#[derive(Debug, Clone, PartialEq)]
pub struct Associated {
    /// How the pairs were found.
    pub kind: AssociationKind,
    /// Reference poses of the pairs.
    pub reference: Vec<PoseMatrix>,
    /// Estimate poses of the pairs.
    pub estimate: Vec<PoseMatrix>,
    /// Estimate times of the pairs (its own time base), seconds; None when by index.
    pub est_times_s: Option<Vec<f64>>,
    /// Index of each pair in the estimate file's poses.
    pub est_indices: Vec<usize>,
}

impl Associated {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// True when nothing matched.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }
}

/// Pair the poses of `reference` and `estimate`.
pub fn associate(reference: &PoseSeries, estimate: &PoseSeries, options: &AssociationOptions) -> Result<Associated> {
    match (&reference.times_s, &estimate.times_s) {
        (None, None) => {
            if reference.len() != estimate.len() {
                return Err(Error::format(
                    &estimate.path,
                    None,
                    format!(
                        "{} poses but the reference {} has {} (index-only KITTI files are paired by index and \
                         must have equal counts; give times with --ref-times/--est-times or a times.txt)",
                        estimate.len(),
                        reference.path.display(),
                        reference.len()
                    ),
                ));
            }
            Ok(Associated {
                kind: AssociationKind::Index,
                reference: reference.poses.clone(),
                estimate: estimate.poses.clone(),
                est_times_s: None,
                est_indices: (0..estimate.len()).collect(),
            })
        }
        (Some(ref_times), Some(est_times)) => associate_by_time(reference, ref_times, estimate, est_times, options),
        (None, Some(_)) => Err(index_only_error(reference, estimate)),
        (Some(_), None) => Err(index_only_error(estimate, reference)),
    }
}

fn index_only_error(index_only: &PoseSeries, timed: &PoseSeries) -> Error {
    Error::format(
        &index_only.path,
        None,
        format!(
            "KITTI poses without times cannot be paired with the timed {} (give its times with \
             --ref-times/--est-times or a times.txt beside it)",
            timed.path.display()
        ),
    )
}

fn associate_by_time(
    reference: &PoseSeries,
    ref_times: &[f64],
    estimate: &PoseSeries,
    est_times: &[f64],
    options: &AssociationOptions,
) -> Result<Associated> {
    let AssociationOptions { max_diff_s, est_offset_s } = *options;
    // evo: iterate the shorter trajectory (the estimate on a tie) and shift the longer one's
    // stamps by the offset (negated when the longer one is the reference).
    let est_longer = estimate.len() > reference.len();
    let (short, long, offset) =
        if est_longer { (ref_times, est_times, est_offset_s) } else { (est_times, ref_times, -est_offset_s) };
    let shifted: Vec<f64> = long.iter().map(|t| t + offset).collect();
    let pairs = nearest_stamps(short, &shifted, max_diff_s);
    if pairs.is_empty() {
        let span = |t: &[f64]| format!("[{:.6}, {:.6}] s", t[0], t[t.len() - 1]);
        return Err(Error::format(
            &estimate.path,
            None,
            format!(
                "no pose time within {max_diff_s} s of the reference {} (estimate {} with offset {est_offset_s} s, \
                 reference {})",
                reference.path.display(),
                span(est_times),
                span(ref_times)
            ),
        ));
    }
    let (ref_ids, est_ids): (Vec<usize>, Vec<usize>) =
        if est_longer { pairs.into_iter().unzip() } else { pairs.into_iter().map(|(s, l)| (l, s)).unzip() };
    Ok(Associated {
        kind: AssociationKind::Time,
        reference: ref_ids.iter().map(|&i| reference.poses[i]).collect(),
        estimate: est_ids.iter().map(|&i| estimate.poses[i]).collect(),
        est_times_s: Some(est_ids.iter().map(|&i| est_times[i]).collect()),
        est_indices: est_ids,
    })
}

/// For each stamp of `short`, the nearest stamp of sorted `long` within `max_diff_s`, as evo's
/// `matching_time_indices` finds it (binary search, the upper neighbour on an exact tie only when
/// it is strictly nearer). Returns `(index in short, index in long)` pairs.
pub fn nearest_stamps(short: &[f64], long: &[f64], max_diff_s: f64) -> Vec<(usize, usize)> {
    let mut pairs = Vec::with_capacity(short.len());
    let (Some(&first), Some(&last)) = (long.first(), long.last()) else { return pairs };
    for (i, &t) in short.iter().enumerate() {
        if t < first - max_diff_s || t > last + max_diff_s {
            continue;
        }
        // First index whose stamp is > t (numpy searchsorted side="right"), clamped.
        let upper = long.partition_point(|&s| s <= t).min(long.len() - 1);
        let diff_upper = long[upper] - t;
        let diff_lower = if upper > 0 { t - long[upper - 1] } else { f64::INFINITY };
        if diff_upper <= max_diff_s && diff_upper < diff_lower {
            pairs.push((i, upper));
        } else if diff_lower <= max_diff_s && diff_lower <= diff_upper {
            pairs.push((i, upper - 1));
        }
    }
    pairs
}
