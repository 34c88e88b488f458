//! visibility_sample: WGSL kernel vs CPU twin vs f64 reference on random and edge-case points
//! (image edges, masked pixels, empty depth, both sides of the occlusion tolerance, non-finite
//! input), sizes 1, non-multiples of the workgroup and several dispatch chunks.

use crate::common::Rng;
use georay::cpu;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectedPoint;
use georay::kernels::splat_depth::EMPTY_DEPTH_BITS;
use georay::kernels::visibility_sample::{
    pack_rgba8, VisibilityParams, VisibilitySample, VisibilitySamplePipeline, STATUS_MASKED, STATUS_NOT_IN_IMAGE,
    STATUS_OCCLUDED, STATUS_VISIBLE,
};
use georay::reference;
use georay::reference::visibility_sample::ReferenceSample;

/// RGB agreement, 8-bit units, GPU vs twin and twin vs f64: the f32 path rounds 3 lerps of values
/// up to 255 * gain (< 1024, f32 ulp <= 6.1e-5) and the GPU may contract them into FMAs, so they
/// differ by a few 1e-4 at most; 1e-3 is 1/1000 of an 8-bit step.
const RGB_TOL_8BIT: f64 = 1e-3;
/// Points whose f64 occlusion margin is within this fraction of their depth (plus 1e-6 m) sit on
/// the f32 rounding of `nearest + tolerance` and may fall either way; their codes are not compared.
const BOUNDARY_BAND_REL: f64 = 1e-5;
/// Side of the boundary the deliberate near-boundary points are placed at, as a fraction of depth.
const BOUNDARY_OFFSET_REL: f64 = 2e-4;

const W: u32 = 97;
const H: u32 = 61;

struct Scene {
    image: Vec<u32>,
    depth_bits: Vec<u32>,
    points: Vec<ProjectedPoint>,
}

fn params(gain: f32, depth_test: bool) -> VisibilityParams {
    VisibilityParams {
        width_px: W,
        height_px: H,
        tolerance_absolute_m: 0.2,
        tolerance_relative: 0.05,
        gain,
        depth_test: u32::from(depth_test),
        point_count: 0,
        depth_words_per_pixel: 1,
    }
}

fn ok(u: f32, v: f32, depth_m: f32) -> ProjectedPoint {
    ProjectedPoint { u_px: u, v_px: v, depth_m, code: 0 }
}

fn nearest_pixel(u: f32, v: f32) -> usize {
    ((v + 0.5).floor() as usize) * W as usize + (u + 0.5).floor() as usize
}

/// An image with ~12 % masked pixels (any non-zero alpha is usable), a depth map with ~30 % empty
/// pixels, and `n` points: random in-image ones, image-edge ones, points just in front of and just
/// behind the tolerance boundary, rejected ones and non-finite ones.
fn scene(n: usize, seed: u64) -> Scene {
    let mut rng = Rng(seed);
    let pixels = (W * H) as usize;
    let byte = |rng: &mut Rng| (rng.next() * 256.0) as u8;
    let image: Vec<u32> = (0..pixels)
        .map(|_| {
            let rgb = [byte(&mut rng), byte(&mut rng), byte(&mut rng)];
            let px = pack_rgba8(rgb, rng.next() >= 0.12);
            if px >> 24 != 0 {
                (px & 0x00FF_FFFF) | u32::from(byte(&mut rng).max(1)) << 24
            } else {
                px
            }
        })
        .collect();
    let depth_bits: Vec<u32> = (0..pixels)
        .map(|_| if rng.next() < 0.3 { EMPTY_DEPTH_BITS } else { (rng.range(1.0, 80.0) as f32).to_bits() })
        .collect();
    let (wf, hf) = (W as f32, H as f32);
    // The largest f32 below a positive x: the last coordinate still inside the image.
    let below = |x: f32| f32::from_bits(x.to_bits() - 1);
    let edge_u = [-0.5, 0.0, 0.5, wf - 1.0, below(wf - 0.5), wf - 1.5];
    let edge_v = [-0.5, 0.0, 0.49, hf - 1.0, below(hf - 0.5)];
    let mut points = Vec::with_capacity(n);
    let mut i = 0usize;
    while points.len() < n {
        i += 1;
        let u = rng.range(-0.5, f64::from(W) - 0.5) as f32;
        let v = rng.range(-0.5, f64::from(H) - 0.5) as f32;
        let p = match i % 16 {
            0 => ok(edge_u[i / 16 % edge_u.len()], edge_v[i / 16 / edge_u.len() % edge_v.len()], 10.0),
            1 | 2 => {
                // Just in front of (1) / behind (2) the boundary depth = nearest + 0.2 + 0.05 depth.
                let bits = depth_bits[nearest_pixel(u, v)];
                let nearest = if bits == EMPTY_DEPTH_BITS { 30.0 } else { f64::from(f32::from_bits(bits)) };
                let boundary = (nearest + 0.2) / (1.0 - 0.05);
                let side = if i % 16 == 1 { -1.0 } else { 1.0 };
                ok(u, v, (boundary * (1.0 + side * BOUNDARY_OFFSET_REL)) as f32)
            }
            3 => ProjectedPoint { u_px: u, v_px: v, depth_m: 10.0, code: 1 + (i / 16 % 5) as u32 },
            4 => match i / 16 % 6 {
                0 => ok(f32::NAN, v, 10.0),
                1 => ok(u, f32::INFINITY, 10.0),
                2 => ok(u, v, f32::NAN),
                3 => ok(u, v, f32::INFINITY),
                4 => ok(-0.6, v, 10.0),
                _ => ok(u, hf - 0.5, 10.0),
            },
            _ => ok(u, v, rng.range(0.5, 100.0) as f32),
        };
        points.push(p);
    }
    Scene { image, depth_bits, points }
}

fn gpu() -> (GpuContext, VisibilitySamplePipeline) {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let pipeline = VisibilitySamplePipeline::new(&ctx).unwrap();
    (ctx, pipeline)
}

fn twin(p: &VisibilityParams, s: &Scene) -> Vec<VisibilitySample> {
    let mut out = vec![VisibilitySample { rgb: [f32::NAN; 3], status: u32::MAX }; s.points.len()];
    cpu::visibility_sample::visibility_sample(p, &s.points, &s.depth_bits, &s.image, &mut out);
    out
}

/// Whether the reference puts `p` inside the f32 rounding band of the occlusion boundary.
fn on_boundary(r: &ReferenceSample, p: &ProjectedPoint) -> bool {
    r.occlusion_margin_m.is_some_and(|m| m.abs() <= BOUNDARY_BAND_REL * f64::from(p.depth_m).abs() + 1e-6)
}

#[derive(Debug, Default)]
struct Agreement {
    compared: usize,
    on_boundary: usize,
    code_mismatches: usize,
    max_rgb_diff_gpu_twin: f64,
    max_rgb_diff_twin_ref: f64,
    per_status: [usize; 4],
}

fn agreement(
    gpu: &[VisibilitySample],
    twin: &[VisibilitySample],
    oracle: &[ReferenceSample],
    points: &[ProjectedPoint],
) -> Agreement {
    let mut a = Agreement::default();
    for (((g, t), r), p) in gpu.iter().zip(twin).zip(oracle).zip(points) {
        if on_boundary(r, p) {
            a.on_boundary += 1;
            continue;
        }
        a.compared += 1;
        if g.status != t.status || t.status != r.status {
            a.code_mismatches += 1;
            eprintln!("code mismatch at {p:?}: gpu {} twin {} reference {r:?}", g.status, t.status);
            continue;
        }
        a.per_status[t.status as usize] += 1;
        if t.status != STATUS_VISIBLE {
            assert!(g.rgb == [0.0; 3] && t.rgb == [0.0; 3], "rgb of a non-visible point must be 0: {g:?} {t:?}");
        }
        for k in 0..3 {
            let (gk, tk) = (f64::from(g.rgb[k]), f64::from(t.rgb[k]));
            a.max_rgb_diff_gpu_twin = a.max_rgb_diff_gpu_twin.max((gk - tk).abs());
            a.max_rgb_diff_twin_ref = a.max_rgb_diff_twin_ref.max((tk - r.rgb[k]).abs());
        }
    }
    a
}

fn all_backends_agree(n: usize, pipeline_points_per_dispatch: Option<usize>) {
    let (ctx, pipeline) = gpu();
    let pipeline = match pipeline_points_per_dispatch {
        Some(k) => pipeline.with_max_points_per_dispatch(k),
        None => pipeline,
    };
    let s = scene(n, n as u64 + 11);
    for (gain, depth_test) in [(1.0, true), (1.7, true), (0.6, false)] {
        let p = params(gain, depth_test);
        let depth = depth_test.then_some(s.depth_bits.as_slice());
        let on_gpu = pipeline.dispatch_host_maps(&ctx, &p, &s.points, depth, &s.image).unwrap();
        let on_cpu = twin(&p, &s);
        let oracle = reference::visibility_sample::visibility_sample(&p, &s.points, &s.depth_bits, &s.image);
        assert_eq!(on_gpu.len(), n);
        let a = agreement(&on_gpu, &on_cpu, &oracle, &s.points);
        eprintln!("n = {n}, gain {gain}, depth test {depth_test}: {a:?}");
        assert_eq!(a.code_mismatches, 0, "status codes differ (n = {n}, gain {gain}): {a:?}");
        assert!(a.on_boundary * 10_000 <= n.max(1), "too many points on the f32 boundary band: {a:?}");
        assert!(
            a.max_rgb_diff_gpu_twin <= RGB_TOL_8BIT,
            "GPU vs twin RGB {} > {RGB_TOL_8BIT}",
            a.max_rgb_diff_gpu_twin
        );
        assert!(
            a.max_rgb_diff_twin_ref <= RGB_TOL_8BIT,
            "twin vs f64 RGB {} > {RGB_TOL_8BIT}",
            a.max_rgb_diff_twin_ref
        );
        if n >= 1000 {
            let occluded = if depth_test { a.per_status[STATUS_OCCLUDED as usize] } else { 1 };
            assert!(
                [STATUS_VISIBLE, STATUS_NOT_IN_IMAGE, STATUS_MASKED].iter().all(|&c| a.per_status[c as usize] > 0)
                    && occluded > 0,
                "every status must be exercised: {a:?}"
            );
        }
        if !depth_test {
            assert_eq!(a.per_status[STATUS_OCCLUDED as usize], 0, "no occlusion without the depth test");
        }
    }
}

#[test]
fn visibility_sample_single_point_gpu_twin_reference_agree() {
    all_backends_agree(1, None);
}

#[test]
fn visibility_sample_non_multiple_of_workgroup_gpu_twin_reference_agree() {
    all_backends_agree(1000, None);
    all_backends_agree(100_003, None);
}

#[test]
fn visibility_sample_across_dispatch_chunks_gpu_twin_reference_agree() {
    all_backends_agree(20_011, Some(4096));
}

/// Hand-checked cases on a 3x2 image, run through every backend.
#[test]
fn visibility_sample_hand_checked_cases_on_every_backend() {
    let (ctx, pipeline) = gpu();
    // Row 0: 0, 100, 200; row 1: 50, 150 (masked), 250. Green = red / 2, blue = 7.
    let reds = [0u8, 100, 200, 50, 150, 250];
    let image: Vec<u32> = reds.iter().enumerate().map(|(i, &r)| pack_rgba8([r, r / 2, 7], i != 4)).collect();
    let e = EMPTY_DEPTH_BITS;
    let depth_bits = vec![10f32.to_bits(), e, 10f32.to_bits(), e, e, 5f32.to_bits()];
    let p = VisibilityParams { width_px: 3, height_px: 2, ..params(1.0, true) };
    let points = [
        ok(0.5, 0.5, 10.6),                                             // nearest pixel (1, 1): masked
        ok(0.25, 0.25, 10.65),                                          // pixel 0: 10.65 <= 10 + 0.2 + 0.5325: visible
        ok(0.25, 0.25, 11.0),                                           // 11 > 10 + 0.2 + 0.55: occluded
        ok(-0.5, -0.5, 3.0),                                            // corner, clamped: pixel 0 colour
        ok(1.0, 0.0, 99.0),                                             // empty depth pixel: visible
        ok(2.49, 1.0, 5.0),                                             // right edge, clamped
        ProjectedPoint { u_px: 1.0, v_px: 0.0, depth_m: 1.0, code: 2 }, // rejected
        ok(3.1, 0.0, 1.0),                                              // outside with code 0
    ];
    let expected: [(u32, [f32; 3]); 8] = [
        (STATUS_MASKED, [0.0; 3]),
        (STATUS_VISIBLE, [37.5, 18.75, 7.0]),
        (STATUS_OCCLUDED, [0.0; 3]),
        (STATUS_VISIBLE, [0.0, 0.0, 7.0]),
        (STATUS_VISIBLE, [100.0, 50.0, 7.0]),
        (STATUS_VISIBLE, [250.0, 125.0, 7.0]),
        (STATUS_NOT_IN_IMAGE, [0.0; 3]),
        (STATUS_NOT_IN_IMAGE, [0.0; 3]),
    ];
    let on_gpu = pipeline.dispatch_host_maps(&ctx, &p, &points, Some(&depth_bits), &image).unwrap();
    let mut on_cpu = vec![VisibilitySample { rgb: [0.0; 3], status: u32::MAX }; points.len()];
    cpu::visibility_sample::visibility_sample(&p, &points, &depth_bits, &image, &mut on_cpu);
    let oracle = reference::visibility_sample::visibility_sample(&p, &points, &depth_bits, &image);
    for (k, (status, rgb)) in expected.iter().enumerate() {
        let r = oracle[k];
        let backends = [
            ("gpu", on_gpu[k].status, on_gpu[k].rgb.map(f64::from)),
            ("cpu", on_cpu[k].status, on_cpu[k].rgb.map(f64::from)),
            ("f64", r.status, r.rgb),
        ];
        for (name, got_status, got_rgb) in backends {
            assert_eq!(got_status, *status, "{name}: point {k} {:?}", points[k]);
            for c in 0..3 {
                let diff = (got_rgb[c] - f64::from(rgb[c])).abs();
                assert!(diff <= RGB_TOL_8BIT, "{name}: point {k} channel {c}: {got_rgb:?} vs {rgb:?}");
            }
        }
    }
}

#[test]
fn visibility_sample_depth_test_without_a_map_is_an_error() {
    let (ctx, pipeline) = gpu();
    let image = vec![pack_rgba8([1, 2, 3], true); (W * H) as usize];
    let err = pipeline.dispatch_host_maps(&ctx, &params(1.0, true), &[ok(1.0, 1.0, 1.0)], None, &image).unwrap_err();
    assert!(err.to_string().contains("depth"), "{err}");
}

/// The u64 depth|index map (`splat_depth_index`, 2 words per pixel, depth bits in the high word)
/// gives the same samples as the u32 map of the same depths, on every backend.
#[test]
fn visibility_sample_reads_u64_depth_index_maps_like_u32_maps() {
    let (ctx, pipeline) = gpu();
    let s = scene(20_011, 5);
    // Little-endian u64 keys as u32 words: [point index, depth bits]; empty pixels u64::MAX.
    let keyed: Vec<u32> = s
        .depth_bits
        .iter()
        .enumerate()
        .flat_map(|(i, &b)| if b == EMPTY_DEPTH_BITS { [u32::MAX, u32::MAX] } else { [i as u32 * 7 + 3, b] })
        .collect();
    let flat = params(1.3, true);
    let wide = VisibilityParams { depth_words_per_pixel: 2, ..flat };
    let gpu_flat = pipeline.dispatch_host_maps(&ctx, &flat, &s.points, Some(&s.depth_bits), &s.image).unwrap();
    let gpu_wide = pipeline.dispatch_host_maps(&ctx, &wide, &s.points, Some(&keyed), &s.image).unwrap();
    assert_eq!(gpu_flat, gpu_wide, "GPU: u64 map differs from the u32 map");
    let twin_flat = twin(&flat, &s);
    let mut twin_wide = vec![VisibilitySample { rgb: [f32::NAN; 3], status: u32::MAX }; s.points.len()];
    cpu::visibility_sample::visibility_sample(&wide, &s.points, &keyed, &s.image, &mut twin_wide);
    assert_eq!(twin_flat, twin_wide, "twin: u64 map differs from the u32 map");
    let ref_flat = reference::visibility_sample::visibility_sample(&flat, &s.points, &s.depth_bits, &s.image);
    let ref_wide = reference::visibility_sample::visibility_sample(&wide, &s.points, &keyed, &s.image);
    assert!(ref_flat.iter().zip(&ref_wide).all(|(a, b)| a.status == b.status && a.rgb == b.rgb));
    let occluded = gpu_wide.iter().filter(|x| x.status == STATUS_OCCLUDED).count();
    assert!(occluded > 100, "the depth test must bite: {occluded} occluded");
}
