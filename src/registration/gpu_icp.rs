//! GPU-resident ICP iterations: a scale's source and target stay on the device (`icp_reduce`); each
//! iteration uploads one transform (160 B), runs one dispatch sequence and reads back 204 B of sums,
//! then takes the step on the CPU exactly as the CPU path does (`solve_psd` or Horn).

use glam::DVec3;

use super::sums::{centroid, Accumulate, IterationSums, Sums};
use super::target::IcpTarget;
use crate::geometry::voxel_hash_layout::{local_query, NnParams, NnVoxelHashTables};
use crate::geometry::Pose;
use crate::gpu::GpuContext;
use crate::kernels::icp_reduce::{IcpParams, IcpReduceMode, IcpReducePipeline, IcpReduceResident, IcpSums};
use crate::kernels::nn_voxel_hash::NnVoxelHashTarget;
use crate::{Error, Result};

/// One scale's source and target on the device, ready for any number of iterations.
pub struct GpuIcpStage<'a> {
    ctx: &'a GpuContext,
    pipeline: &'a IcpReducePipeline,
    resident: IcpReduceResident,
    grid: NnParams,
    /// The resident source is `source - source_centroid_m` (f32), so f32 never holds a far coordinate.
    source_centroid_m: DVec3,
    /// The target's local origin (its centroid), subtracted in f64 before the f32 upload.
    target_origin_m: DVec3,
    /// RMS distance of the target points from that origin, metres.
    target_rms_m: f64,
}

impl<'a> GpuIcpStage<'a> {
    /// Build the target's tables (same radius) and upload them with its normals and `source_m`.
    pub fn new(
        ctx: &'a GpuContext,
        pipeline: &'a IcpReducePipeline,
        source_m: &[DVec3],
        target: &IcpTarget,
    ) -> Result<Self> {
        if source_m.is_empty() {
            return Err(Error::InvalidInput("the source cloud is empty".into()));
        }
        if let Some(i) = source_m.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidInput(format!("source point {i} is not finite: {:?}", source_m[i])));
        }
        // The descent anchors every iteration at pose * centroid(source): the same centroid here.
        let source_centroid_m = centroid(source_m);
        let target_origin_m = centroid(target.points_m());
        let tables = NnVoxelHashTables::build(target.points_m(), target_origin_m, target.max_correspondence_m())?;
        let normals_sorted = tables.normals_sorted(target.normals());
        let source_local: Vec<[f32; 4]> = source_m.iter().map(|&p| local_query(p, source_centroid_m)).collect();
        let nn_target = NnVoxelHashTarget::upload(ctx, &tables)?;
        let resident = IcpReduceResident::upload(ctx, pipeline, nn_target, &normals_sorted, &source_local, None)?;
        tracing::debug!(
            uploaded_bytes = resident.uploaded_bytes,
            bytes_per_iteration = resident.bytes_per_iteration,
            "GPU ICP stage resident"
        );
        let sum_sq: f64 =
            tables.points_local.iter().map(|p| p[..3].iter().map(|&c| f64::from(c).powi(2)).sum::<f64>()).sum();
        let target_rms_m = (sum_sq / tables.points_local.len() as f64).sqrt();
        Ok(Self { ctx, pipeline, resident, grid: tables.params, source_centroid_m, target_origin_m, target_rms_m })
    }
}

/// The CPU path's [`Sums`] from the packed f32 ones: Horn's `sum w q = sum_p + sum_e` and
/// `sum w p q^T = sum_pp + sum_pe` (the symmetric `sum_pp` mirrored from its upper triangle).
fn sums_from_packed(s: &IcpSums) -> Sums {
    let f = f64::from;
    let mut out = Sums { count: s.count as usize, sum_sq_m2: f(s.sum_sq_m2), weight: f(s.weight), ..Sums::default() };
    let mut u = 0;
    for i in 0..6 {
        out.jtr[i] = f(s.jtr[i]);
        for j in i..6 {
            out.jtj_upper[i][j] = f(s.jtj_upper[u]);
            u += 1;
        }
    }
    let vec = |v: [f32; 3]| DVec3::new(f(v[0]), f(v[1]), f(v[2]));
    out.sum_p = vec(s.sum_p);
    out.sum_q = out.sum_p + vec(s.sum_e);
    let mut u = 0;
    for i in 0..3 {
        for j in i..3 {
            out.sum_pq[i][j] += f(s.sum_pp_upper[u]);
            if j != i {
                out.sum_pq[j][i] += f(s.sum_pp_upper[u]);
            }
            u += 1;
        }
    }
    for (i, row) in out.sum_pq.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell += f(s.sum_pe[3 * i + j]);
        }
    }
    out
}

impl IterationSums for GpuIcpStage<'_> {
    fn sums(&self, pose: &Pose, anchor_m: DVec3, mode: Accumulate, huber_delta_m: Option<f64>) -> Result<Sums> {
        // The kernel places the source about the anchor: it must be the image of the resident centroid.
        let expected_m = pose.transform_point(self.source_centroid_m);
        if (expected_m - anchor_m).length() > 1e-6 {
            return Err(Error::InvalidInput(format!(
                "GPU ICP anchor {anchor_m:?} is not pose * centroid {expected_m:?}"
            )));
        }
        let mode = match mode {
            Accumulate::Plane => IcpReduceMode::PointToPlane,
            Accumulate::Horn => IcpReduceMode::PointToPoint,
            Accumulate::HornAndJtj => IcpReduceMode::PointToPointWithJtj,
        };
        let params = IcpParams::new(pose.rotation, anchor_m - self.target_origin_m, self.grid, mode, huber_delta_m);
        let packed = self.pipeline.dispatch(self.ctx, &self.resident, &params)?;
        Ok(sums_from_packed(&packed))
    }

    /// Moved points are f32 coordinates ~RMS from the origin, each rounded by up to half an ulp
    /// (<= EPSILON / 2 relative) per axis. On flat, axis-aligned surfaces those roundings agree in sign,
    /// so the step is biased, not averaged: ~5e-7 m measured on the synthetic 10 m room (RMS 7 m).
    /// Below 2 EPSILON x RMS (and 2 EPSILON rad) a step is rounding, not progress.
    fn resolution(&self) -> (f64, f64) {
        let eps = f64::from(f32::EPSILON);
        (2.0 * eps * self.target_rms_m, 2.0 * eps)
    }
}
