//! GPU faults on lavapipe: a device opened without 64-bit atomics (as an adapter lacking them), a
//! device with a smaller storage binding than its work needs, and a device lost mid-job. Each is an
//! automatic fallback to the same answer (the portable u32 splat, smaller dispatches) or a clear
//! error naming what to do; none panics.

use std::process::Command;
use std::sync::atomic::AtomicU32;

use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use georay::gpu::{
    ComputeKernel, GpuContext, GpuOptions, ResolvedBackend, ENV_MAX_BINDING_BYTES, ENV_NO_INT64_ATOMICS,
};
use georay::kernels::project_points::ProjectPointsPipeline;
use georay::kernels::splat_depth::{SplatDepthPipeline, SplatParams};
use georay::kernels::splat_depth_index::{self, SplatDepthIndexPipeline};
use georay::registration::{register, MultiScaleConfig};
use georay::Error;
use glam::DVec3;

use crate::common::Rng;

/// A storage binding of 1 MiB: 65,536 projected points (16 B each) per dispatch at most.
const SMALL_BINDING_BYTES: u64 = 1 << 20;

fn device(options: GpuOptions) -> GpuContext {
    GpuContext::with_options(&options).expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)")
}

fn camera() -> Camera {
    Camera::pinhole(640, 480, Intrinsics { fx: 500.0, fy: 500.0, cx: 320.0, cy: 240.0 }, BrownConrady::default())
}

/// `n` points 2-60 m in front of an identity camera (z forward), most inside the image.
fn points(n: usize) -> Vec<DVec3> {
    let mut rng = Rng(7);
    (0..n)
        .map(|_| {
            let z = rng.range(2.0, 60.0);
            DVec3::new(rng.range(-0.7, 0.7) * z, rng.range(-0.5, 0.5) * z, z)
        })
        .collect()
}

#[test]
fn gpu_without_int64_atomics_refuses_the_u64_kernel_clearly_and_the_portable_splat_gives_the_same_map() {
    let full = device(GpuOptions::default());
    let reduced = device(GpuOptions { without_int64_atomics: true, ..Default::default() });
    assert!(full.has_int64_atomics(), "lavapipe offers 64-bit atomic min/max: {:?}", full.adapter);
    assert!(!reduced.has_int64_atomics());
    assert!(!reduced.device.features().contains(wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX));
    match SplatDepthIndexPipeline::new(&reduced) {
        Err(Error::Gpu(m)) => assert!(m.contains("SHADER_INT64_ATOMIC_MIN_MAX"), "{m}"),
        other => panic!("expected a clear Error::Gpu, got {:?}", other.map(|_| ())),
    }
    // Even compiled directly, the u64 shader is a validation error on such a device, not a panic.
    assert!(matches!(ComputeKernel::new(&reduced, "splat_depth_index", splat_depth_index::WGSL), Err(Error::Gpu(_))));
    // The portable u32 splat (what colorize uses) gives the same depth map on both devices and
    // equals the CPU twin bit for bit.
    let pts = points(20_000);
    let params = SplatParams::new(640, 480, 1);
    let projected = project_world_points(None, &camera(), &Pose::IDENTITY, &pts).unwrap();
    let on_full = SplatDepthPipeline::new(&full).unwrap().dispatch(&full, &params, &projected).unwrap();
    let on_reduced = SplatDepthPipeline::new(&reduced).unwrap().dispatch(&reduced, &params, &projected).unwrap();
    let cpu: Vec<AtomicU32> = (0..640 * 480).map(|_| AtomicU32::new(u32::MAX)).collect();
    georay::cpu::splat_depth::splat_depth(&params, &projected, &cpu);
    let cpu: Vec<u32> = cpu.into_iter().map(AtomicU32::into_inner).collect();
    assert!(on_reduced.iter().any(|&d| d != u32::MAX), "the splat wrote something");
    assert_eq!(on_reduced, on_full, "without 64-bit atomics the depth map is unchanged");
    assert_eq!(on_reduced, cpu, "and equals the CPU twin");
}

#[test]
fn gpu_with_a_small_storage_binding_chunks_to_the_same_answer_and_refuses_oversized_maps_clearly() {
    let full = device(GpuOptions::default());
    let small = device(GpuOptions { max_storage_binding_bytes: Some(SMALL_BINDING_BYTES), ..Default::default() });
    assert_eq!(small.max_binding_bytes(), SMALL_BINDING_BYTES);
    // 200k points project in >= 4 dispatches of the small device: the same bits as one dispatch.
    let pts = points(200_000);
    let (pf, ps) = (ProjectPointsPipeline::new(&full).unwrap(), ProjectPointsPipeline::new(&small).unwrap());
    assert!(ps.max_points_per_dispatch() * 3 < pts.len(), "{} per dispatch", ps.max_points_per_dispatch());
    let a = project_world_points(Some((&full, &pf)), &camera(), &Pose::IDENTITY, &pts).unwrap();
    let b = project_world_points(Some((&small, &ps)), &camera(), &Pose::IDENTITY, &pts).unwrap();
    let bits = |p: &[georay::kernels::project_points::ProjectedPoint]| bytemuck::cast_slice::<_, u8>(p).to_vec();
    assert!(bits(&a) == bits(&b), "chunking by the binding limit changed the projection");
    // A depth map larger than one binding is a clear error naming the sizes: 1024 x 512 x 4 B on
    // the small device, 6000 x 6000 x 4 B = 144 MB over lavapipe's own 128 MiB.
    let projected = &a[..1000];
    for (ctx, w, h) in [(&small, 1024, 512), (&full, 6000, 6000)] {
        let params = SplatParams::new(w, h, 0);
        match SplatDepthPipeline::new(ctx).unwrap().dispatch(ctx, &params, projected) {
            Err(Error::InvalidInput(m)) => {
                assert!(m.contains(&ctx.max_binding_bytes().to_string()), "names the limit: {m}")
            }
            other => {
                panic!("{w}x{h} on a {}-byte binding: expected a clear error, got {other:?}", ctx.max_binding_bytes())
            }
        }
    }
}

#[test]
fn gpu_device_lost_mid_job_is_a_clear_error_not_a_panic_and_the_cpu_twin_still_answers() {
    let ctx = device(GpuOptions::default());
    let pipeline = ProjectPointsPipeline::new(&ctx).unwrap();
    let pts = points(5_000);
    let before = project_world_points(Some((&ctx, &pipeline)), &camera(), &Pose::IDENTITY, &pts).unwrap();
    ctx.check_healthy().unwrap();
    // The job's pipeline and the registration below were set up on a working device; it goes away.
    ctx.device.destroy();
    match project_world_points(Some((&ctx, &pipeline)), &camera(), &Pose::IDENTITY, &pts) {
        Err(Error::Gpu(m)) => assert!(m.contains("lost") && m.contains("--backend cpu"), "says what happened: {m}"),
        other => panic!("expected a clear Error::Gpu after the loss, got {:?}", other.map(|p| p.len())),
    }
    match ctx.check_healthy() {
        Err(Error::Gpu(m)) => assert!(m.contains("Destroyed"), "{m}"),
        other => panic!("a destroyed device reports itself lost, got {other:?}"),
    }
    // A registration sent to the lost device fails the same way.
    let cloud: Vec<DVec3> = points(3_000).into_iter().map(|p| p * 0.2).collect();
    let config = MultiScaleConfig { voxel_m: 0.5, ..Default::default() };
    match register(&cloud, &cloud, Pose::IDENTITY, &config, ResolvedBackend::gpu(&ctx)) {
        Err(Error::Gpu(m)) => assert!(m.contains("lost") || m.contains("invalid"), "{m}"),
        other => panic!("expected Error::Gpu from a lost device, got {:?}", other.map(|r| r.timings.stages.len())),
    }
    // The CPU twin gives what the device gave before it was lost.
    let cpu = project_world_points(None, &camera(), &Pose::IDENTITY, &pts).unwrap();
    let worst_px = before
        .iter()
        .zip(&cpu)
        .map(|(g, c)| (g.u_px - c.u_px).abs().max((g.v_px - c.v_px).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst_px < 5e-3, "GPU before the loss vs CPU twin: {worst_px} px");
}

#[test]
fn gpu_fault_flags_from_the_environment_reach_gpu_info_and_bad_values_are_refused() {
    let run = |env: &[(&str, &str)]| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_georay"));
        cmd.args(["gpu-info", "--json"]).env_remove(ENV_NO_INT64_ATOMICS).env_remove(ENV_MAX_BINDING_BYTES);
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd.output().unwrap()
    };
    let json = |out: &std::process::Output| -> serde_json::Value {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let plain = json(&run(&[]));
    let flagged = json(&run(&[(ENV_NO_INT64_ATOMICS, "1"), (ENV_MAX_BINDING_BYTES, "1048576")]));
    let find = |v: &serde_json::Value, key: &str| -> serde_json::Value {
        v.get(key).or_else(|| v.get("adapter").and_then(|a| a.get(key))).cloned().unwrap_or_default()
    };
    assert_eq!(find(&plain, "has_int64_atomic_min_max"), serde_json::json!(true), "{plain}");
    assert_eq!(find(&flagged, "has_int64_atomic_min_max"), serde_json::json!(false), "{flagged}");
    assert_eq!(find(&flagged, "max_storage_buffer_binding_size"), serde_json::json!(1_048_576), "{flagged}");
    let bad = run(&[(ENV_MAX_BINDING_BYTES, "lots")]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && stderr.contains(ENV_MAX_BINDING_BYTES), "{stderr}");
}
