//! GPU-resident ICP (`registration::gpu_icp`, sums reduced on the device): recovers known transforms,
//! and registers the real koide pair to the CPU path's pose.

use georay::geometry::{pose_from_matrix_text, Pose};
use georay::gpu::ResolvedBackend;
use georay::registration::{
    estimate_normals, icp, register, IcpConfig, IcpMethod, IcpTarget, MultiScaleConfig, NormalConfig,
};

use super::{check_recovered, pose_error, synthetic_pair, KOIDE_ROTATION_TOL_DEG, KOIDE_TRANSLATION_TOL_M};
use crate::common::shared_data;

/// GPU (f32 sums) vs CPU (f64 sums) ICP on the same synthetic clouds: both converge onto the exact
/// answer; f32 rounding of the moved points leaves ~5e-7 m of bias at most (2.3e-7 m measured).
const SYNTHETIC_GPU_VS_CPU_TRANSLATION_TOL_M: f64 = 1e-5;
const SYNTHETIC_GPU_VS_CPU_ROTATION_TOL_DEG: f64 = 1e-4;
/// On the real koide pair (0.2 m RMS residuals), the same bound (3.4e-7 m measured): f32 rounding of
/// the sums moves the optimum by far less than the 0.019 m / 0.23 deg between the published references.
const KOIDE_GPU_VS_CPU_TRANSLATION_TOL_M: f64 = 1e-5;
const KOIDE_GPU_VS_CPU_ROTATION_TOL_DEG: f64 = 1e-4;

#[test]
fn gpu_icp_recovers_known_transform_point_to_plane_huber_and_point_to_point_fallback() {
    let ctx = georay::gpu::GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let (source, target, truth) = synthetic_pair();
    let normals = estimate_normals(&target, &NormalConfig::default()).expect("normals");
    let with_normals = IcpTarget::new(target.clone(), normals, 1.0).expect("target");
    let without_normals = IcpTarget::new(target, Vec::new(), 1.0).expect("target");
    let cases = [
        ("point-to-plane", &with_normals, IcpConfig::default()),
        (
            "point-to-plane, Huber 0.05 m",
            &with_normals,
            IcpConfig { huber_delta_m: Some(0.05), ..IcpConfig::default() },
        ),
        ("point-to-point fallback", &without_normals, IcpConfig { max_iterations: 200, ..IcpConfig::default() }),
    ];
    for (what, indexed, config) in cases {
        let gpu = icp(&source, indexed, Pose::IDENTITY, &config, ResolvedBackend::gpu(&ctx)).expect("gpu icp");
        let cpu = icp(&source, indexed, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("cpu icp");
        let (t_m, r_deg) = pose_error(&gpu.target_from_source, &cpu.target_from_source);
        let (truth_t_m, truth_r_deg) = pose_error(&gpu.target_from_source, &truth);
        eprintln!(
            "GPU ICP {what}: vs truth {truth_t_m:.1e} m {truth_r_deg:.1e} deg; vs CPU {t_m:.1e} m {r_deg:.1e} deg; \
             {} vs {} iterations, converged {} vs {}",
            gpu.iterations, cpu.iterations, gpu.converged, cpu.converged
        );
        check_recovered(&gpu.target_from_source, &truth, &format!("GPU {what}"));
        assert_eq!(gpu.method_used, cpu.method_used, "{what}");
        assert!(!gpu.degenerate && gpu.fitness > 0.99, "{what}: {gpu:?}");
        assert_eq!(gpu.correspondences, cpu.correspondences, "{what}");
        assert!(t_m < SYNTHETIC_GPU_VS_CPU_TRANSLATION_TOL_M, "{what}: GPU vs CPU {t_m} m");
        assert!(r_deg < SYNTHETIC_GPU_VS_CPU_ROTATION_TOL_DEG, "{what}: GPU vs CPU {r_deg} deg");
    }
    assert_eq!(
        icp(&source, &without_normals, Pose::IDENTITY, &IcpConfig::default(), ResolvedBackend::gpu(&ctx))
            .unwrap()
            .method_used,
        IcpMethod::PointToPoint
    );
}

#[test]
fn gpu_icp_registers_koide_pair_to_the_cpu_pose() {
    let Some(dir) = shared_data("koide_gicp_pair") else { return };
    let ctx = georay::gpu::GpuContext::new().expect("a GPU adapter (lavapipe in CI)");
    let read = |name: &str| georay::io::read_point_cloud(&dir.join(name)).expect(name).positions_m;
    let (source, target) = (read("source.ply"), read("target.ply"));
    let text = std::fs::read_to_string(dir.join("T_target_source.txt")).expect("T_target_source");
    let reference = pose_from_matrix_text(&text).expect("T_target_source");
    for method in [IcpMethod::PointToPlane, IcpMethod::PointToPoint] {
        let config =
            MultiScaleConfig { icp: IcpConfig { method, ..IcpConfig::default() }, ..MultiScaleConfig::default() };
        let cpu = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu()).expect("cpu").result;
        let gpu = register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::gpu(&ctx)).expect("gpu").result;
        let (t_m, r_deg) = pose_error(&gpu.target_from_source, &cpu.target_from_source);
        let (ref_t_m, ref_r_deg) = pose_error(&gpu.target_from_source, &reference);
        eprintln!(
            "koide {method:?}: GPU vs CPU {t_m:.1e} m {r_deg:.1e} deg; GPU vs T_target_source {ref_t_m:.4} m \
             {ref_r_deg:.3} deg; {} vs {} iterations; {} vs {} correspondences; rmse {:.6} vs {:.6} m",
            gpu.iterations,
            cpu.iterations,
            gpu.correspondences,
            cpu.correspondences,
            gpu.inlier_rmse_m,
            cpu.inlier_rmse_m
        );
        assert!(
            t_m < KOIDE_GPU_VS_CPU_TRANSLATION_TOL_M,
            "{method:?}: {t_m} m >= {KOIDE_GPU_VS_CPU_TRANSLATION_TOL_M}"
        );
        assert!(
            r_deg < KOIDE_GPU_VS_CPU_ROTATION_TOL_DEG,
            "{method:?}: {r_deg} deg >= {KOIDE_GPU_VS_CPU_ROTATION_TOL_DEG}"
        );
        assert!(ref_t_m < KOIDE_TRANSLATION_TOL_M && ref_r_deg < KOIDE_ROTATION_TOL_DEG, "{method:?}: {gpu:?}");
        assert_eq!(gpu.method_used, cpu.method_used);
        assert!(gpu.converged && !gpu.degenerate, "{method:?}: {gpu:?}");
    }
}
