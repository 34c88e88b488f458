//! GPU nearest neighbours: the WGSL kernel vs its CPU twin vs the f64 grid, and whole registrations
//! with GPU neighbours vs CPU ones.

use georay::geometry::Pose;
use georay::registration::{MultiScaleConfig, VoxelHashGrid};
use glam::DVec3;

use super::{pose_error, synthetic_pair, Lcg};
use crate::common::shared_data;

/// GPU vs CPU twin: same f32 formulas; only FMA contraction may move a distance by an ulp or two.
const GPU_VS_CPU_DISTANCE_TOL_M2: f32 = 1e-6;
/// f32 twin vs f64 grid: local offsets up to ~60 m carry ~4e-6 m of f32 rounding per coordinate.
const F32_VS_F64_DISTANCE_TOL_M2: f64 = 1e-4;

#[test]
fn nn_voxel_hash_gpu_matches_cpu_twin_and_f64_grid_at_utm_coordinates() {
    use georay::cpu::nn_voxel_hash::nn_voxel_hash;
    use georay::geometry::voxel_hash_layout::{local_query, NnVoxelHashTables};
    use georay::kernels::nn_voxel_hash::{NnVoxelHashPipeline, NnVoxelHashTarget};
    let utm = DVec3::new(512_345.678, 4_649_876.543, 102.25);
    let (far, target, _) = synthetic_pair();
    let target: Vec<DVec3> = target.iter().map(|&p| p * 2.5 + utm).collect();
    // On-cloud, near (up to 0.3 m off), mostly-far (the source frame) queries, a NaN and a far one.
    let mut rng = Lcg(5);
    let mut source: Vec<DVec3> = target.iter().step_by(3).copied().collect();
    let jitter = |rng: &mut Lcg| DVec3::new(rng.next(), rng.next(), rng.next()) * 0.35 - 0.175;
    source.extend(target.iter().step_by(2).map(|&p| p + jitter(&mut rng)));
    source.extend(far.iter().map(|&p| p * 2.5 + utm));
    source.push(DVec3::new(f64::NAN, 0.0, 0.0));
    source.push(utm + DVec3::new(900.0, 0.0, 0.0));
    let radius_m = 0.5;
    let tables = NnVoxelHashTables::build(&target, target[0], radius_m).expect("tables");
    let grid = VoxelHashGrid::new(&target, radius_m).expect("grid");
    let ctx = georay::gpu::GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let pipeline = NnVoxelHashPipeline::new(&ctx).expect("pipeline");
    let resident = NnVoxelHashTarget::upload(&ctx, &tables).expect("upload");
    for n in [1, 257, source.len()] {
        let queries: Vec<[f32; 4]> =
            source[source.len() - n..].iter().map(|&p| local_query(p, tables.origin_m)).collect();
        let cpu = nn_voxel_hash(&tables, &queries);
        let gpu = pipeline.dispatch(&ctx, &resident, &queries).expect("dispatch");
        assert_eq!(gpu.len(), n);
        let exact = gpu.iter().zip(&cpu).filter(|(g, c)| g == c).count();
        eprintln!("nn_voxel_hash n={n}: {exact} GPU hits bit-identical to the CPU twin");
        for (i, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
            let close = (g.distance_sq_m2 - c.distance_sq_m2).abs() <= GPU_VS_CPU_DISTANCE_TOL_M2;
            assert!(
                g.index == c.index || close,
                "n={n} query {i}: gpu {g:?} vs cpu {c:?} (tol {GPU_VS_CPU_DISTANCE_TOL_M2} m2)"
            );
            assert!(close || g.index == u32::MAX, "n={n} query {i}: {g:?} vs {c:?}");
        }
        if n < source.len() {
            continue;
        }
        let (mut hits, mut misses, mut non_finite) = (0, 0, 0);
        for (i, (c, &p)) in cpu.iter().zip(&source).enumerate() {
            let f64_hit = grid.nearest(p);
            if !p.is_finite() {
                non_finite += 1;
                assert_eq!(c.index, u32::MAX, "query {i}: a NaN query has no neighbour");
                continue;
            }
            let boundary = |d_sq: f64| (d_sq - radius_m * radius_m).abs() < F32_VS_F64_DISTANCE_TOL_M2;
            match f64_hit {
                Some(h) if c.index == h.index => hits += 1,
                None if c.index == u32::MAX => misses += 1,
                Some(h) if c.index == u32::MAX => assert!(boundary(h.distance_sq_m2), "query {i}: {c:?} vs {h:?}"),
                Some(h) => {
                    let d_twin = (p - target[c.index as usize]).length_squared();
                    assert!(
                        (d_twin - h.distance_sq_m2).abs() < F32_VS_F64_DISTANCE_TOL_M2,
                        "query {i}: {c:?} vs {h:?}"
                    );
                }
                None => {
                    let ok = c.index == u32::MAX || boundary((p - target[c.index as usize]).length_squared());
                    assert!(ok, "query {i}: twin {c:?}, f64 grid none");
                }
            }
        }
        assert_eq!(non_finite, 1);
        assert!(hits + misses + 1 > source.len() * 999 / 1000, "{hits} + {misses} of {} as the f64 grid", source.len());
        assert!(hits > source.len() / 3 && misses > source.len() / 10, "{hits} hits, {misses} misses");
        eprintln!(
            "nn_voxel_hash: {hits} hits + {misses} misses of {} identical to the f64 grid; {} bytes resident",
            source.len(),
            resident.uploaded_bytes
        );
    }
}

/// GPU (`gpu_icp`: resident f32 voxel hash, f32 sums reduced on the device) vs CPU (f64) registration:
/// radius-boundary correspondences and f32 rounding of the sums move the optimum by far less than these.
const GPU_VS_CPU_TRANSLATION_TOL_M: f64 = 1e-4;
const GPU_VS_CPU_ROTATION_TOL_DEG: f64 = 1e-3;

#[test]
fn register_gpu_neighbours_agree_with_cpu() {
    use georay::gpu::ResolvedBackend;
    use georay::registration::register;
    let ctx = georay::gpu::GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let (source, target, _) = synthetic_pair();
    let mut pairs =
        vec![("synthetic", source, target, MultiScaleConfig { outliers: None, ..MultiScaleConfig::default() })];
    if let Some(dir) = shared_data("koide_gicp_pair") {
        let read = |name: &str| georay::io::read_point_cloud(&dir.join(name)).expect(name).positions_m;
        pairs.push(("koide", read("source.ply"), read("target.ply"), MultiScaleConfig::default()));
    }
    for (name, source, target, config) in pairs {
        let cpu = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("cpu").result;
        let gpu = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::gpu(&ctx)).expect("gpu").result;
        let (t_m, r_deg) = pose_error(&gpu.target_from_source, &cpu.target_from_source);
        eprintln!(
            "{name}: GPU vs CPU neighbours {t_m:e} m {r_deg:e} deg; {} vs {} correspondences",
            gpu.correspondences, cpu.correspondences
        );
        assert!(t_m < GPU_VS_CPU_TRANSLATION_TOL_M, "{name}: {t_m} m >= {GPU_VS_CPU_TRANSLATION_TOL_M} m");
        assert!(r_deg < GPU_VS_CPU_ROTATION_TOL_DEG, "{name}: {r_deg} deg >= {GPU_VS_CPU_ROTATION_TOL_DEG} deg");
        assert_eq!(gpu.method_used, cpu.method_used);
        assert!(gpu.converged, "{name}: {gpu:?}");
    }
}
