//! One evaluation of an estimate against a reference: associate, align, APE, RPE, KITTI metric.

use serde::Serialize;

use super::align::{align, AlignMode, Alignment, GravityAxis};
use super::ape::{ape, ApeSeries, ApeSummary};
use super::associate::{associate, Associated, AssociationKind, AssociationOptions};
use super::kitti_metric::{kitti_metric, KittiMetric};
use super::poses::{PoseMatrix, PoseSeries};
use super::relation::PoseRelation;
use super::rpe::{rpe, RpeOptions, RpeSeries, RpeSummary};
use crate::{Error, Result};

/// What to compute; the defaults are evo's (no alignment, translation part, RPE over 1 frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvalOptions {
    /// Alignment of the estimate.
    pub align: AlignMode,
    /// Align on the first N pairs only (evo's `--n_to_align`); None = all.
    pub n_align: Option<usize>,
    /// Time association.
    pub association: AssociationOptions,
    /// Relation of the APE and RPE statistics.
    pub relation: PoseRelation,
    /// RPE delta.
    pub rpe: RpeOptions,
    /// Also compute the KITTI odometry metric.
    pub kitti_metric: bool,
    /// Vertical axis for 4-DoF alignment and yaw / pitch / roll.
    pub gravity: GravityAxis,
}

/// The machine-readable result of one estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalSummary {
    /// Reference file.
    pub reference: String,
    /// Estimate file.
    pub estimate: String,
    /// How poses were paired.
    pub association: AssociationKind,
    /// Poses in the reference file.
    pub reference_poses: usize,
    /// Poses in the estimate file.
    pub estimate_poses: usize,
    /// Associated pairs.
    pub pairs: usize,
    /// Path length of the associated reference, metres.
    pub reference_path_m: f64,
    /// The alignment applied (`ref_from_est`).
    pub alignment: Alignment,
    /// Its rotation about the gravity axis, degrees.
    pub alignment_yaw_deg: f64,
    /// Absolute pose error (ATE).
    pub ape: ApeSummary,
    /// Relative pose error.
    pub rpe: RpeSummary,
    /// KITTI odometry metric, when asked for.
    pub kitti: Option<KittiMetric>,
}

/// Everything an evaluation computed, per pair included (for plots and the aligned output).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The summary.
    pub summary: EvalSummary,
    /// The pairs, with the estimate as read.
    pub associated: Associated,
    /// The estimate poses of the pairs after alignment.
    pub aligned_estimate: Vec<PoseMatrix>,
    /// Per-pair APE.
    pub ape: ApeSeries,
    /// Per-pair RPE.
    pub rpe: RpeSeries,
}

/// An error of a computation step, named by the estimate file.
fn named(estimate: &PoseSeries, error: Error) -> Error {
    match error {
        Error::InvalidInput(m) | Error::Degenerate(m) => Error::format(&estimate.path, None, m),
        other => other,
    }
}

/// Evaluate `estimate` against `reference`.
pub fn evaluate(reference: &PoseSeries, estimate: &PoseSeries, options: &EvalOptions) -> Result<Evaluation> {
    let associated = associate(reference, estimate, &options.association)?;
    let alignment = align(options.align, &associated.reference, &associated.estimate, options.n_align, options.gravity)
        .map_err(|e| named(estimate, e))?;
    let aligned: Vec<PoseMatrix> = associated.estimate.iter().map(|p| alignment.apply(p)).collect();
    if let Some(i) = aligned.iter().position(|p| !p.is_finite()) {
        return Err(Error::format(
            &estimate.path,
            Some(associated.est_indices[i] as u64),
            "pose is not finite after alignment",
        ));
    }
    // APE and RPE are independent: one core each (each is a fixed sequential loop, so the result
    // does not depend on the thread count).
    let ((ape_series, ape_summary), rpe_result) = rayon::join(
        || ape(&associated.reference, &aligned, options.relation, options.gravity),
        || rpe(&associated.reference, &aligned, options.relation, &options.rpe),
    );
    let (rpe_series, rpe_summary) = rpe_result.map_err(|e| named(estimate, e))?;
    let kitti = if options.kitti_metric {
        Some(kitti_metric(&associated.reference, &aligned).map_err(|e| named(estimate, e))?)
    } else {
        None
    };
    let reference_path_m =
        associated.reference.windows(2).map(|w| (w[1].translation - w[0].translation).length()).sum();
    let summary = EvalSummary {
        reference: reference.path.display().to_string(),
        estimate: estimate.path.display().to_string(),
        association: associated.kind,
        reference_poses: reference.len(),
        estimate_poses: estimate.len(),
        pairs: associated.len(),
        reference_path_m,
        alignment,
        alignment_yaw_deg: alignment.yaw_rad(options.gravity).to_degrees(),
        ape: ape_summary,
        rpe: rpe_summary,
        kitti,
    };
    Ok(Evaluation { summary, associated, aligned_estimate: aligned, ape: ape_series, rpe: rpe_series })
}
