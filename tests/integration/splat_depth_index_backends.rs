//! splat_depth_index (u64 depth|index atomicMin): WGSL kernel = CPU twin = serial reference bit for
//! bit, its depth half = the u32 splat_depth map, ties to the lowest index, across dispatch chunks,
//! flat and sloped splats.

use crate::common::Rng;
use georay::cpu;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectedPoint;
use georay::kernels::splat_depth::{SplatDepthPipeline, SplatParams};
use georay::kernels::splat_depth_index::{
    key_depth_bits, key_point_index, SplatDepthIndexPipeline, SplatIndexParams, EMPTY_DEPTH_INDEX,
};
use georay::reference;

const W: u32 = 211;
const H: u32 = 97;

fn params(radius_px: u32) -> SplatIndexParams {
    SplatIndexParams::new(W, H, radius_px)
}

/// Random points, a third of them copies of an earlier point (same pixel, same depth bits: a tie),
/// some rejected, some with non-finite or non-positive depth.
fn points(n: usize, seed: u64) -> Vec<ProjectedPoint> {
    let mut rng = Rng(seed);
    let mut out: Vec<ProjectedPoint> = Vec::with_capacity(n);
    for i in 0..n {
        let p = if i % 3 == 2 && i > 10 {
            out[(rng.next() * i as f64) as usize]
        } else {
            ProjectedPoint {
                u_px: rng.range(-0.5, f64::from(W) - 0.5) as f32,
                v_px: rng.range(-0.5, f64::from(H) - 0.5) as f32,
                // Coarse depths so distinct points tie too.
                depth_m: (rng.range(1.0, 40.0) * 4.0).round() as f32 / 4.0,
                code: u32::from(i % 17 == 16) * 2,
            }
        };
        let p = match i % 101 {
            50 => ProjectedPoint { depth_m: f32::NAN, ..p },
            51 => ProjectedPoint { depth_m: f32::INFINITY, ..p },
            52 => ProjectedPoint { depth_m: -1.0, ..p },
            _ => p,
        };
        out.push(p);
    }
    out
}

fn twin(params: &SplatIndexParams, projected: &[ProjectedPoint]) -> Vec<u64> {
    let keys = cpu::splat_depth_index::empty_depth_index(params);
    cpu::splat_depth_index::splat_depth_index(params, projected, &keys);
    keys.into_iter().map(|k| k.into_inner()).collect()
}

/// The kernel on this adapter; None (said on stderr) only where the adapter lacks 64-bit atomic
/// min/max, and then `new` must have refused cleanly. No adapter at all fails the test.
fn gpu() -> Option<(GpuContext, SplatDepthIndexPipeline)> {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    match SplatDepthIndexPipeline::new(&ctx) {
        Ok(p) => Some((ctx, p)),
        Err(e) => {
            assert!(!ctx.adapter.has_int64_atomic_min_max, "adapter has 64-bit atomics but the kernel failed: {e}");
            eprintln!("{}: no 64-bit atomic min/max ({e}); only twin = reference checked", ctx.adapter.name);
            None
        }
    }
}

fn bit_exact_all_backends(n: usize, radius_px: u32, points_per_dispatch: Option<usize>) {
    bit_exact_all_backends_sloped(n, radius_px, 0.0, points_per_dispatch);
}

fn bit_exact_all_backends_sloped(n: usize, radius_px: u32, growth: f32, points_per_dispatch: Option<usize>) {
    let p = params(radius_px).with_depth_growth(growth);
    let projected = points(n, n as u64 * 3 + u64::from(radius_px));
    let oracle = reference::splat_depth_index::splat_depth_index(&p, &projected);
    let on_cpu = twin(&p, &projected);
    assert!(on_cpu == oracle, "CPU twin differs from the serial reference (n = {n}, r = {radius_px})");
    let u32_params = SplatParams::new(W, H, radius_px).with_depth_growth(growth);
    let cells = cpu::splat_depth::empty_depth_bits(&u32_params);
    cpu::splat_depth::splat_depth(&u32_params, &projected, &cells);
    let u32_map: Vec<u32> = cells.into_iter().map(|c| c.into_inner()).collect();
    let depth_half: Vec<u32> = on_cpu.iter().map(|&k| key_depth_bits(k)).collect();
    assert!(depth_half == u32_map, "depth half differs from the u32 splat_depth map (n = {n})");
    if n > 0 {
        assert!(on_cpu.iter().any(|&k| k != EMPTY_DEPTH_INDEX), "nothing splatted");
    }
    let Some((ctx, pipeline)) = gpu() else { return };
    let pipeline = match points_per_dispatch {
        Some(k) => pipeline.with_max_points_per_dispatch(k),
        None => pipeline,
    };
    let on_gpu = pipeline.dispatch(&ctx, &p, &projected).unwrap();
    let mismatches = on_gpu.iter().zip(&oracle).filter(|(a, b)| a != b).count();
    assert_eq!(mismatches, 0, "GPU differs from the reference on {mismatches} pixels (n = {n}, r = {radius_px})");
    let gpu_u32 = SplatDepthPipeline::new(&ctx).unwrap().dispatch(&ctx, &u32_params, &projected).unwrap();
    assert!(gpu_u32 == depth_half, "GPU u32 splat_depth map differs from the u64 map's depth half");
}

#[test]
fn splat_depth_index_single_point_bit_exact_vs_reference() {
    bit_exact_all_backends(1, 2, None);
}

#[test]
fn splat_depth_index_non_multiple_of_workgroup_bit_exact_vs_reference() {
    bit_exact_all_backends(1000, 1, None);
    bit_exact_all_backends(77_777, 0, None);
}

#[test]
fn splat_depth_index_across_dispatch_chunks_bit_exact_vs_reference() {
    // Chunks of 4999 points: the index must continue across dispatches (first_index).
    bit_exact_all_backends(30_001, 2, Some(4999));
}

#[test]
fn splat_depth_index_sloped_bit_exact_vs_reference() {
    // g = tan(87 deg) / 397 px, the corridor cameras' default, and a steep 0.3 per pixel.
    bit_exact_all_backends_sloped(20_000, 3, 0.048, None);
    bit_exact_all_backends_sloped(5_003, 5, 0.3, Some(1999));
}

#[test]
fn splat_depth_index_equal_depths_go_to_the_lowest_index() {
    let p = params(0);
    let at = |depth_m: f32| ProjectedPoint { u_px: 10.2, v_px: 20.4, depth_m, code: 0 };
    // Indices 0..5 on one pixel: 5.0, 3.0, 3.0, 4.0, 3.0 (rejected), 3.0.
    let projected = vec![at(5.0), at(3.0), at(3.0), at(4.0), ProjectedPoint { code: 1, ..at(1.0) }, at(3.0)];
    let pixel = (20 * W + 10) as usize;
    let mut maps = vec![
        ("reference", reference::splat_depth_index::splat_depth_index(&p, &projected)),
        ("cpu", twin(&p, &projected)),
    ];
    if let Some((ctx, pipeline)) = gpu() {
        // One point per dispatch: six dispatches, indices from first_index.
        maps.push(("gpu", pipeline.with_max_points_per_dispatch(1).dispatch(&ctx, &p, &projected).unwrap()));
    }
    for (name, map) in maps {
        assert_eq!(key_depth_bits(map[pixel]), 3f32.to_bits(), "{name}: nearest depth");
        assert_eq!(key_point_index(map[pixel]), 1, "{name}: lowest index among equal depths");
        assert_eq!(map.iter().filter(|&&k| k != EMPTY_DEPTH_INDEX).count(), 1, "{name}: radius 0 writes one pixel");
    }
}
