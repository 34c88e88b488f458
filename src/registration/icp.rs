//! Single-scale ICP: point-to-plane Gauss-Newton on the 6-DoF twist, or point-to-point in closed form
//! (Horn), with an automatic fallback to point-to-point when the target's normals are not usable.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::gather::CpuSums;
use super::gpu_icp::GpuIcpStage;
use super::sums::{centroid, Accumulate, IterationSums, Sums};
use super::target::IcpTarget;
use super::RegistrationResult;
use crate::geometry::linalg::{horn_rotation, rotation_from_rotvec, solve_psd, symmetric_eigen};
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::kernels::icp_reduce::IcpReducePipeline;
use crate::{Error, Result};

/// The error metric of ICP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IcpMethod {
    /// Minimise `sum (n_q . (T p - q))^2` (Chen & Medioni 1992) by Gauss-Newton.
    PointToPlane,
    /// Minimise `sum |T p - q|^2` (Besl & McKay 1992), closed form per iteration (Horn 1987).
    PointToPoint,
}

/// Options of one ICP run at one scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpConfig {
    /// Requested metric; point-to-plane falls back to point-to-point when normals are not usable.
    pub method: IcpMethod,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Converged when the step moves the source centroid less than this, metres (the GPU path uses at
    /// least the f32 resolution of its resident clouds, see `registration::gpu_icp`)...
    pub convergence_translation_m: f64,
    /// ...and rotates less than this, radians (likewise).
    pub convergence_rotation_rad: f64,
    /// Huber kernel threshold on the residual, metres; None = plain least squares.
    pub huber_delta_m: Option<f64>,
    /// Fewer correspondences than this is an error (the pose would be unconstrained).
    pub min_correspondences: usize,
    /// Point-to-plane needs at least this fraction of target points with a valid normal.
    pub min_valid_normal_fraction: f64,
    /// Degenerate when `min eigenvalue < degenerate_eigen_ratio * max eigenvalue` of `J^T J`...
    pub degenerate_eigen_ratio: f64,
    /// ...or when the translation block of the point-to-plane information `sum n n^T` has
    /// `min / max eigenvalue` below this (a corridor: floor and two walls leave the axis free).
    pub degenerate_translation_ratio: f64,
    /// CPU only, speed only: reuse a correspondence while the voxel hash certifies it unchanged
    /// (`correspondence_cache`; identical answers, ~1.8x faster ICP iterations on the real pairs).
    pub reuse_certified_correspondences: bool,
}

impl Default for IcpConfig {
    fn default() -> Self {
        Self {
            method: IcpMethod::PointToPlane,
            max_iterations: 50,
            convergence_translation_m: 1e-4,
            convergence_rotation_rad: 1e-5,
            huber_delta_m: None,
            min_correspondences: 10,
            min_valid_normal_fraction: 0.5,
            degenerate_eigen_ratio: 1e-6,
            degenerate_translation_ratio: 1e-2,
            reuse_certified_correspondences: true,
        }
    }
}

impl IcpConfig {
    /// Every option in its valid range (an invalid one is an error before any work).
    pub fn validate(&self) -> Result<()> {
        if let Some(d) = self.huber_delta_m.filter(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(Error::InvalidInput(format!("the Huber threshold must be positive and finite, got {d} m")));
        }
        if self.max_iterations == 0 {
            return Err(Error::InvalidInput("at least one ICP iteration is needed".into()));
        }
        Ok(())
    }
}

/// The step `delta` (applied as `delta * pose`) from the sums, both metrics.
fn step(s: &Sums, anchor_m: DVec3, plane: bool, translation_floor: f64) -> Pose {
    let (rotation, translation_about_anchor) = if plane {
        // Gauss-Newton: (J^T W J) xi = -J^T W r, xi = (omega, v); truncated pseudo-inverse.
        let b = s.jtr.map(|x| -x);
        let jtj = s.jtj();
        let (xi, _) = solve_psd(&jtj, &b, 1e-12);
        let v = unconstrained_removed(&jtj, DVec3::new(xi[3], xi[4], xi[5]), translation_floor);
        (rotation_from_rotvec(DVec3::new(xi[0], xi[1], xi[2])), v)
    } else {
        // Horn: centred cross-covariance S = sum w p q^T - W p̄ q̄^T; then t = q̄ - R p̄.
        let (pm, qm) = (s.sum_p / s.weight, s.sum_q / s.weight);
        let mut cross = s.sum_pq;
        for i in 0..3 {
            for j in 0..3 {
                cross[i][j] -= s.weight * pm[i] * qm[j];
            }
        }
        let r = horn_rotation(&cross);
        (r, qm - r * pm)
    };
    // p'' = R (p' - a) + a + v  =>  delta = (R, a - R a + v).
    Pose::new(rotation, anchor_m - rotation * anchor_m + translation_about_anchor)
}

/// The translation step `v` without its components along the directions the translation block of
/// `J^T J` hardly constrains (eigenvalue below `floor` times the largest): in a corridor (a floor
/// and two walls) the step along the axis is noise, and taking it drifts the solution (the
/// solution remapping of Zhang, Kaess and Singh 2016, "On degeneracy of optimization-based state
/// estimation problems", applied to the translation block).
fn unconstrained_removed(jtj: &[[f64; 6]; 6], v: DVec3, floor: f64) -> DVec3 {
    let block: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| jtj[3 + i][3 + j]));
    let (values, vectors) = symmetric_eigen(&block);
    let mut out = v;
    for k in 0..3 {
        if values[k].is_nan() || values[k] < floor * values[2] {
            let axis = DVec3::from_array(vectors[k]);
            out -= axis * axis.dot(out);
        }
    }
    out
}

/// Single-scale ICP of `source_m` onto `target` from `target_from_source_init`: on the CPU (f64
/// gather over the target's voxel hash) or, when `backend` computes on the GPU, with every iteration
/// resident on the device (`gpu_icp`).
pub fn icp(
    source_m: &[DVec3],
    target: &IcpTarget,
    target_from_source_init: Pose,
    config: &IcpConfig,
    backend: ResolvedBackend,
) -> Result<RegistrationResult> {
    config.validate()?;
    let run = |sums: &dyn IterationSums| -> Result<RegistrationResult> {
        let descent = descend(source_m, target, sums, target_from_source_init, config)?;
        summarise(source_m, target, sums, &descent, config)
    };
    match backend.kernel_device() {
        Some(ctx) => {
            let pipeline = IcpReducePipeline::new(ctx)?;
            run(&GpuIcpStage::new(ctx, &pipeline, source_m, target)?)
        }
        None => run(&CpuSums::new(source_m, target, config.reuse_certified_correspondences)),
    }
}

/// The iterations of one ICP run, before the final fitness / degeneracy pass.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Descent {
    pub target_from_source: Pose,
    pub iterations: usize,
    pub converged: bool,
    pub method: IcpMethod,
    /// The last iteration's sums, taken at the pose before its step.
    pub last_sums: Option<Sums>,
}

/// Iterate ICP from `target_from_source_init` until converged or out of iterations.
pub(crate) fn descend(
    source_m: &[DVec3],
    target: &IcpTarget,
    backend: &dyn IterationSums,
    target_from_source_init: Pose,
    config: &IcpConfig,
) -> Result<Descent> {
    if source_m.is_empty() {
        return Err(Error::InvalidInput("the source cloud is empty".into()));
    }
    if let Some(i) = source_m.iter().position(|p| !p.is_finite()) {
        return Err(Error::InvalidInput(format!("source point {i} is not finite: {:?}", source_m[i])));
    }
    if !target_from_source_init.is_finite() {
        return Err(Error::InvalidInput("the initial transform is not finite".into()));
    }
    let method = match config.method {
        IcpMethod::PointToPlane if target.valid_normal_fraction() >= config.min_valid_normal_fraction => {
            IcpMethod::PointToPlane
        }
        _ => IcpMethod::PointToPoint,
    };
    let plane = method == IcpMethod::PointToPlane;
    let mode = if plane { Accumulate::Plane } else { Accumulate::Horn };
    let centroid_m = centroid(source_m);
    let (resolution_m, resolution_rad) = backend.resolution();
    let converged_m = config.convergence_translation_m.max(resolution_m);
    let converged_rad = config.convergence_rotation_rad.max(resolution_rad);
    let mut pose = target_from_source_init;
    let mut converged = false;
    let mut iterations = 0;
    let mut last_sums = None;
    while iterations < config.max_iterations {
        let anchor_m = pose.transform_point(centroid_m);
        let sums = backend.sums(&pose, anchor_m, mode, config.huber_delta_m)?;
        if sums.count < config.min_correspondences.max(3) {
            return Err(Error::Degenerate(format!(
                "{} correspondences within {} m (need {}) at iteration {iterations}",
                sums.count,
                target.max_correspondence_m(),
                config.min_correspondences
            )));
        }
        let delta = step(&sums, anchor_m, plane, config.degenerate_translation_ratio);
        last_sums = Some(sums);
        let next = delta * pose;
        if !next.is_finite() {
            return Err(Error::Degenerate(format!("non-finite ICP step at iteration {iterations}")));
        }
        pose = next;
        iterations += 1;
        let moved_m = (delta.transform_point(anchor_m) - anchor_m).length();
        tracing::trace!(
            iterations,
            moved_m,
            rotated_rad = delta.rotation.angle_between(DQuat::IDENTITY),
            correspondences = sums.count,
            "ICP step"
        );
        if moved_m < converged_m && delta.rotation.angle_between(DQuat::IDENTITY) < converged_rad {
            converged = true;
            break;
        }
    }
    Ok(Descent { target_from_source: pose, iterations, converged, method, last_sums })
}

/// Fitness, RMSE and degeneracy of the result of `descent`.
///
/// A converged point-to-plane descent without a robust kernel reports them from its last iteration's
/// sums, taken at the pose before the final step, which moved the source by less than the
/// convergence thresholds (correspondences and `J^T J` change by far less than their meaning);
/// otherwise one more pass evaluates them at the final pose.
///
/// Degeneracy is judged on the point-to-plane information wherever the target has normals (for a
/// point-to-point run too: one extra pass), since point-to-point rows constrain every translation
/// equally whatever the geometry.
pub(crate) fn summarise(
    source_m: &[DVec3],
    target: &IcpTarget,
    backend: &dyn IterationSums,
    descent: &Descent,
    config: &IcpConfig,
) -> Result<RegistrationResult> {
    let pose = descent.target_from_source;
    let plane = descent.method == IcpMethod::PointToPlane;
    let anchor_m = || pose.transform_point(centroid(source_m));
    // Point-to-point with target normals takes its information from a plane pass, so its own pass
    // needs no `J^T J` (Horn's sums give the count and the RMSE).
    let plane_information = plane || target.valid_normal_fraction() > 0.0;
    let reusable = descent.last_sums.filter(|_| descent.converged && plane && config.huber_delta_m.is_none());
    let last = match reusable {
        Some(sums) => sums,
        None => {
            let mode = match (plane, plane_information) {
                (true, _) => Accumulate::Plane,
                (false, true) => Accumulate::Horn,
                (false, false) => Accumulate::HornAndJtj,
            };
            backend.sums(&pose, anchor_m(), mode, None)?
        }
    };
    let information =
        if plane || !plane_information { last } else { backend.sums(&pose, anchor_m(), Accumulate::Plane, None)? };
    let jtj = information.jtj();
    let (values, _) = symmetric_eigen(&jtj);
    // Translation block (rows / columns 3..6, metres): its conditioning, unit-free.
    let block: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| jtj[3 + i][3 + j]));
    let (t_values, t_vectors) = symmetric_eigen(&block);
    let translation_condition = if t_values[2] > 0.0 { (t_values[0] / t_values[2]).max(0.0) } else { 0.0 };
    // NaN counts as degenerate: it fails both `>=` tests.
    let well_posed = values[0] > config.degenerate_eigen_ratio * values[5].max(0.0)
        && translation_condition >= config.degenerate_translation_ratio;
    let degenerate = !well_posed;
    Ok(RegistrationResult {
        target_from_source: pose,
        fitness: last.count as f64 / source_m.len() as f64,
        inlier_rmse_m: if last.count > 0 { (last.sum_sq_m2 / last.count as f64).sqrt() } else { 0.0 },
        iterations: descent.iterations,
        correspondences: last.count,
        converged: descent.converged,
        degeneracy_min_eigenvalue: values[0],
        translation_condition,
        weakest_translation_axis: DVec3::from_array(t_vectors[0]),
        degenerate,
        method_used: descent.method,
    })
}
