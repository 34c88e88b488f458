//! Relative pose error over frame or path-length deltas, with evo's consecutive-pair selection.

use serde::Serialize;

use super::poses::PoseMatrix;
use super::relation::PoseRelation;
use super::stats::Stats;
use crate::{Error, Result};

/// Unit of the RPE delta (evo's `--delta_unit f|m`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaUnit {
    /// Frames (pose pairs of the association).
    #[default]
    Frames,
    /// Metres of the estimate's travelled path.
    Metres,
}

/// RPE settings; the defaults are evo's (1 frame, translation part).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RpeOptions {
    /// Delta between the two poses of a pair, in `unit`.
    pub delta: f64,
    /// Unit of `delta`.
    pub unit: DeltaUnit,
}

impl Default for RpeOptions {
    fn default() -> Self {
        Self { delta: 1.0, unit: DeltaUnit::Frames }
    }
}

/// Pair ids and errors (kept for plots).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RpeSeries {
    /// `(i, j)` indices into the associated poses.
    pub pairs: Vec<(usize, usize)>,
    /// Error of each pair.
    pub errors: Vec<f64>,
}

/// RPE summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RpeSummary {
    /// The delta used.
    pub delta: RpeOptions,
    /// The relation the statistics are of.
    pub pose_relation: PoseRelation,
    /// Unit of `stats`.
    pub unit: &'static str,
    /// Statistics of the errors.
    pub stats: Stats,
}

/// evo's consecutive pairs (`all_pairs = false`), ids from the estimate: every `delta` frames from
/// 0; or, in metres, index 0 and then each index where the path accumulated since the previous
/// chosen index (summed pose-to-pose distances) reaches `delta`.
pub fn rpe_pairs(estimate: &[PoseMatrix], options: &RpeOptions) -> Result<Vec<(usize, usize)>> {
    let ids: Vec<usize> = match options.unit {
        DeltaUnit::Frames => {
            if options.delta.is_nan() || options.delta < 1.0 || options.delta.fract() != 0.0 {
                return Err(Error::InvalidInput(format!(
                    "RPE delta {} frames must be a whole number >= 1",
                    options.delta
                )));
            }
            (0..estimate.len()).step_by(options.delta as usize).collect()
        }
        DeltaUnit::Metres => {
            if !options.delta.is_finite() || options.delta <= 0.0 {
                return Err(Error::InvalidInput(format!("RPE delta {} m must be positive", options.delta)));
            }
            let mut ids = vec![0];
            let mut path_m = 0.0;
            for i in 1..estimate.len() {
                path_m += (estimate[i].translation - estimate[i - 1].translation).length();
                if path_m >= options.delta {
                    ids.push(i);
                    path_m = 0.0;
                }
            }
            ids
        }
    };
    Ok(ids.windows(2).map(|w| (w[0], w[1])).collect())
}

/// RPE of paired poses: `E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)` (rigid inverses), then the relation.
pub fn rpe(
    reference: &[PoseMatrix],
    estimate: &[PoseMatrix],
    relation: PoseRelation,
    options: &RpeOptions,
) -> Result<(RpeSeries, RpeSummary)> {
    let pairs = rpe_pairs(estimate, options)?;
    if pairs.is_empty() {
        return Err(Error::InvalidInput(format!(
            "no RPE pose pair {} {} apart in {} associated poses",
            options.delta,
            match options.unit {
                DeltaUnit::Frames => "frames",
                DeltaUnit::Metres => "m",
            },
            estimate.len()
        )));
    }
    let errors: Vec<f64> = pairs
        .iter()
        .map(|&(i, j)| {
            let q_rel = reference[i].inverse_rigid().compose(&reference[j]);
            let p_rel = estimate[i].inverse_rigid().compose(&estimate[j]);
            relation.error(&q_rel.inverse_rigid().compose(&p_rel))
        })
        .collect();
    let summary =
        RpeSummary { delta: *options, pose_relation: relation, unit: relation.unit(), stats: Stats::of(&errors) };
    Ok((RpeSeries { pairs, errors }, summary))
}
