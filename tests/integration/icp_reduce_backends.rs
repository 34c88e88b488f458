//! icp_reduce: WGSL kernels vs CPU twin vs f64 reference on random clouds at UTM coordinates (sizes 1,
//! 65 and ~3.9k), bit-identical reruns and chunkings, and the correspondences it sums vs the
//! `nn_voxel_hash` kernel and brute force.

use crate::common::Rng;
use georay::cpu::icp_reduce::{icp_reduce, point_about_anchor};
use georay::cpu::icp_reduce_partials::icp_reduce_partials;
use georay::geometry::voxel_hash_layout::{local_query, NnVoxelHashTables};
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::kernels::icp_reduce::{IcpParams, IcpReduceMode, IcpReducePipeline, IcpReduceResident, IcpSums};
use georay::kernels::nn_voxel_hash::{NnVoxelHashPipeline, NnVoxelHashTarget};
use georay::reference::icp_reduce::{icp_reduce_f64, IcpReduceInputsF64, IcpSumsF64};
use georay::reference::nearest::brute_force_nearest;
use glam::{DMat3, DQuat, DVec3, EulerRot};

/// Residuals are differences of f32 positions ~30 m from the local origin (ulp 3.8e-6 m): the f64
/// reference's magnitudes count every residual as `|r| + RESIDUAL_FLOOR_M`, so `REL * FLOOR` is the
/// absolute residual error allowed (GPU vs twin: 1e-5 m, ~3 ulp; twin vs f64: 2e-5 m, ~5 ulp).
const RESIDUAL_FLOOR_M: f64 = 0.1;
/// GPU vs CPU twin: same blocks, same tree, same formulas; FMA contraction and WGSL's 2.5-ulp division
/// may move single terms by an ulp or two (lavapipe: bit-identical).
const GPU_VS_TWIN_REL: f64 = 1e-4;
/// Twin (f32) vs reference (f64) on the same inputs: each term carries a few ulp of f32 rounding and the
/// sums add log2(n) roundings of their partial magnitudes (1.9e-5 measured).
const TWIN_VS_F64_REL: f64 = 2e-4;
const RADIUS_M: f64 = 0.5;

/// Target planes around a UTM position (some normals missing, some duplicated points), a source seen
/// from another pose (0.05 m noise, 200 points far from everything), and a pose near the truth.
struct Fixture {
    target_m: Vec<DVec3>,
    tables: NnVoxelHashTables,
    normals_sorted: Vec<[f32; 4]>,
    source_m: Vec<DVec3>,
    source_centroid_m: DVec3,
    pose: Pose,
}

fn fixture() -> Fixture {
    let utm = DVec3::new(512_345.678, 4_649_876.543, 102.25);
    let mut rng = Rng(41);
    let mut target_m = Vec::new();
    let mut normals = Vec::new();
    let planes = [(DVec3::Z, 0.0), (DVec3::X, 15.0), (DVec3::new(0.3, -1.0, 0.2).normalize(), 12.0)];
    for i in 0..6000 {
        let (n, offset) = planes[i % 3];
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        let p = n * offset + u * rng.range(-20.0, 20.0) + v * rng.range(-20.0, 20.0) + n * rng.range(-0.01, 0.01);
        target_m.push(utm + p);
        normals.push((i % 10 != 7).then_some(n));
    }
    target_m.extend_from_within(..30);
    normals.extend_from_within(..30);
    let origin_m = target_m.iter().sum::<DVec3>() / target_m.len() as f64;
    let tables = NnVoxelHashTables::build(&target_m, origin_m, RADIUS_M).expect("tables");
    let normals_sorted = tables.normals_sorted(&normals);
    let truth = Pose::new(DQuat::from_euler(EulerRot::ZYX, 0.04, -0.02, 0.01), utm + DVec3::new(0.3, -0.2, 0.1));
    let source_from_target = truth.inverse();
    let mut source_m: Vec<DVec3> = target_m
        .iter()
        .step_by(2)
        .map(|&p| source_from_target * (p + DVec3::new(rng.next(), rng.next(), rng.next()) * 0.1 - 0.05))
        .collect();
    source_m.extend((0..200).map(|i| DVec3::new(100.0 + i as f64, -80.0, 40.0)));
    let source_centroid_m = source_m.iter().sum::<DVec3>() / source_m.len() as f64;
    // A small error in the source frame (near its origin), so residuals are not zero.
    let nudge = Pose::new(DQuat::from_euler(EulerRot::ZYX, 0.003, 0.002, -0.001), DVec3::new(0.05, -0.03, 0.02));
    Fixture { target_m, tables, normals_sorted, source_m, source_centroid_m, pose: truth * nudge }
}

impl Fixture {
    fn source_local(&self, n: usize) -> Vec<[f32; 4]> {
        self.source_m[..n].iter().map(|&p| local_query(p, self.source_centroid_m)).collect()
    }

    fn params(&self, mode: IcpReduceMode, huber_delta_m: Option<f64>) -> IcpParams {
        let anchor_local_m = self.pose.transform_point(self.source_centroid_m) - self.tables.origin_m;
        IcpParams::new(self.pose.rotation, anchor_local_m, self.tables.params, mode, huber_delta_m)
    }

    fn upload(
        &self,
        ctx: &GpuContext,
        pipeline: &IcpReducePipeline,
        n: usize,
        chunk: Option<usize>,
    ) -> IcpReduceResident {
        let target = NnVoxelHashTarget::upload(ctx, &self.tables).expect("target upload");
        IcpReduceResident::upload(ctx, pipeline, target, &self.normals_sorted, &self.source_local(n), chunk)
            .expect("icp_reduce upload")
    }

    /// The f64 reference on the kernel's own inputs (f32 values promoted) and the given correspondences.
    fn reference(&self, n: usize, params: &IcpParams, mode: IcpReduceMode, used: &[u32]) -> IcpSumsF64 {
        let promote = |v: [f32; 4]| DVec3::new(v[0].into(), v[1].into(), v[2].into());
        let mut target_local_m = vec![DVec3::ZERO; self.target_m.len()];
        let mut target_normals = vec![None; self.target_m.len()];
        for (k, &i) in self.tables.indices.iter().enumerate() {
            target_local_m[i as usize] = promote(self.tables.points_local[k]);
            let n = self.normals_sorted[k];
            target_normals[i as usize] = (n[3] == 1.0).then(|| promote(n));
        }
        let source_local_m: Vec<DVec3> = self.source_local(n).into_iter().map(promote).collect();
        // The kernel's rotation and anchor are hi + lo f32 pairs: their f64 sums are its exact inputs.
        let hi_plus_lo = |hi, lo| promote(hi) + promote(lo);
        let [c0, c1, c2] = std::array::from_fn(|k| hi_plus_lo(params.rotation_cols[k], params.rotation_lo_cols[k]));
        let inputs = IcpReduceInputsF64 {
            target_local_m: &target_local_m,
            target_normals: &target_normals,
            source_local_m: &source_local_m,
            rotation: DMat3::from_cols(c0, c1, c2),
            anchor_local_m: hi_plus_lo(params.anchor_local_m, params.anchor_local_lo_m),
            mode,
            huber_delta_m: (params.use_huber == 1).then_some(params.huber_delta_m.into()),
        };
        let used: Vec<Option<u32>> = used.iter().map(|&i| (i != u32::MAX).then_some(i)).collect();
        icp_reduce_f64(&inputs, &used, RESIDUAL_FLOOR_M)
    }
}

/// Largest `|a - b| / magnitude` over the columns (a zero magnitude requires both to be zero).
fn worst_ratio(a: &IcpSums, b: &[f64], magnitude: &[f64]) -> f64 {
    a.values().iter().zip(b).zip(magnitude).fold(0.0, |worst: f64, ((&a, &b), &m)| {
        let d = (f64::from(a) - b).abs();
        worst.max(if m > 0.0 {
            d / m
        } else if d == 0.0 {
            0.0
        } else {
            f64::INFINITY
        })
    })
}

const MODES: [(IcpReduceMode, Option<f64>); 4] = [
    (IcpReduceMode::PointToPlane, None),
    (IcpReduceMode::PointToPlane, Some(0.05)),
    (IcpReduceMode::PointToPoint, None),
    (IcpReduceMode::PointToPointWithJtj, Some(0.05)),
];

#[test]
fn icp_reduce_gpu_matches_cpu_twin_and_f64_reference_at_utm_coordinates() {
    let f = fixture();
    let ctx = GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let pipeline = IcpReducePipeline::new(&ctx).expect("pipeline");
    for n in [1, 65, f.source_m.len()] {
        let resident = f.upload(&ctx, &pipeline, n, None);
        for (mode, huber) in MODES {
            let params = f.params(mode, huber);
            let gpu = pipeline.dispatch(&ctx, &resident, &params).expect("dispatch");
            let gpu_used = resident.read_correspondences(&ctx).expect("correspondences");
            let twin_out = icp_reduce(&f.tables, &f.normals_sorted, &f.source_local(n), &params);
            let twin = icp_reduce_partials(&twin_out.partials);
            let what = format!("n={n} {mode:?} Huber {huber:?}");
            assert_eq!(gpu_used, twin_out.correspondences, "{what}: correspondences");
            assert_eq!(gpu.count, twin.count, "{what}: count");
            let reference = f.reference(n, &params, mode, &twin_out.correspondences);
            assert_eq!(reference.count, twin.count as usize, "{what}: reference count");
            let twin_f64: Vec<f64> = twin.values().iter().map(|&v| v.into()).collect();
            let gpu_vs_twin = worst_ratio(&gpu, &twin_f64, &reference.magnitude);
            let twin_vs_f64 = worst_ratio(&twin, &reference.values, &reference.magnitude);
            eprintln!(
                "icp_reduce {what}: {} correspondences; |GPU - twin| <= {gpu_vs_twin:.1e}, |twin - f64| <= \
                 {twin_vs_f64:.1e} of the column magnitudes; GPU bit-identical to twin: {}",
                twin.count,
                gpu == twin
            );
            assert!(gpu_vs_twin <= GPU_VS_TWIN_REL, "{what}: GPU vs twin {gpu_vs_twin:e} > {GPU_VS_TWIN_REL:e}");
            assert!(twin_vs_f64 <= TWIN_VS_F64_REL, "{what}: twin vs f64 {twin_vs_f64:e} > {TWIN_VS_F64_REL:e}");
            if n == f.source_m.len() {
                assert!(twin.count as usize > n / 3, "{what}: only {} correspondences", twin.count);
            }
        }
    }
}

#[test]
fn icp_reduce_is_bit_identical_across_runs_chunkings_and_thread_counts() {
    let f = fixture();
    let n = f.source_m.len();
    let ctx = GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let pipeline = IcpReducePipeline::new(&ctx).expect("pipeline");
    let whole = f.upload(&ctx, &pipeline, n, None);
    let chunked = f.upload(&ctx, &pipeline, n, Some(640));
    for (mode, huber) in MODES {
        let params = f.params(mode, huber);
        let first = pipeline.dispatch(&ctx, &whole, &params).expect("dispatch");
        let second = pipeline.dispatch(&ctx, &whole, &params).expect("dispatch");
        let in_chunks = pipeline.dispatch(&ctx, &chunked, &params).expect("dispatch");
        let bits = |s: &IcpSums| bytemuck::bytes_of(s).to_vec();
        assert_eq!(bits(&first), bits(&second), "{mode:?}: two GPU runs");
        assert_eq!(bits(&first), bits(&in_chunks), "{mode:?}: 640-point chunks vs one");
        let twin = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| {
                icp_reduce_partials(&icp_reduce(&f.tables, &f.normals_sorted, &f.source_local(n), &params).partials)
            })
        };
        assert_eq!(bits(&twin(1)), bits(&twin(2)), "{mode:?}: twin on 1 and 2 threads");
    }
}

#[test]
fn icp_reduce_sums_the_correspondences_of_nn_voxel_hash_and_brute_force() {
    let f = fixture();
    let n = f.source_m.len();
    let ctx = GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let pipeline = IcpReducePipeline::new(&ctx).expect("pipeline");
    let resident = f.upload(&ctx, &pipeline, n, None);
    let used = |mode| {
        pipeline.dispatch(&ctx, &resident, &f.params(mode, None)).expect("dispatch");
        resident.read_correspondences(&ctx).expect("correspondences")
    };
    let point = used(IcpReduceMode::PointToPoint);
    let plane = used(IcpReduceMode::PointToPlane);
    // The nn_voxel_hash kernel on the same f32 moved points (the twin's formula: anchor + R x).
    let params = f.params(IcpReduceMode::PointToPoint, None);
    let (a, a_lo) = (params.anchor_local_m, params.anchor_local_lo_m);
    let queries: Vec<[f32; 4]> = f
        .source_local(n)
        .iter()
        .map(|&s| {
            let p = point_about_anchor(&params, s);
            [(a[0] + p[0]) + a_lo[0], (a[1] + p[1]) + a_lo[1], (a[2] + p[2]) + a_lo[2], s[3]]
        })
        .collect();
    let nn = NnVoxelHashPipeline::new(&ctx).expect("nn pipeline");
    let nn_target = NnVoxelHashTarget::upload(&ctx, &f.tables).expect("nn upload");
    let hits = nn.dispatch(&ctx, &nn_target, &queries).expect("nn dispatch");
    let mut has_normal = vec![false; f.target_m.len()];
    for (nm, &k) in f.normals_sorted.iter().zip(&f.tables.indices) {
        has_normal[k as usize] = nm[3] == 1.0;
    }
    let (mut boundary, mut matched) = (0, 0);
    for i in 0..n {
        assert_eq!(point[i], hits[i].index, "source point {i}: icp_reduce vs nn_voxel_hash");
        let normal = point[i] != u32::MAX && has_normal[point[i] as usize];
        let want = if normal { point[i] } else { u32::MAX };
        assert_eq!(plane[i], want, "source point {i}: point-to-plane uses only targets with a normal");
        // f64 brute force on the f64 moved point: equal but for radius-boundary cases.
        let moved_m = f.pose.transform_point(f.source_m[i]);
        match (brute_force_nearest(&f.target_m, moved_m, RADIUS_M), point[i]) {
            (Some(b), k) if k == b.index => matched += 1,
            (None, u32::MAX) => matched += 1,
            (b, k) => {
                let d_sq = |j: u32| (moved_m - f.target_m[j as usize]).length_squared();
                let near_boundary = |d: f64| (d - RADIUS_M * RADIUS_M).abs() < 1e-4;
                let tie = b.is_some_and(|b| k != u32::MAX && (d_sq(k) - b.distance_sq_m2).abs() < 1e-5);
                assert!(
                    tie || b.is_some_and(|b| near_boundary(b.distance_sq_m2))
                        || (k != u32::MAX && near_boundary(d_sq(k))),
                    "source point {i}: brute force {b:?} vs {k}"
                );
                boundary += 1;
            }
        }
    }
    eprintln!("icp_reduce correspondences: {n} identical to nn_voxel_hash; {matched} to f64 brute force, {boundary} boundary/tie cases");
    assert!(boundary <= n / 1000 + 1, "{boundary} boundary cases");
    assert!(point.iter().filter(|&&k| k != u32::MAX).count() > n / 3);
}
