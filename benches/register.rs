//! Multi-scale registration of real scan pairs, preprocessing included (downsampling, outliers,
//! normals, indexing, ICP), on the CPU path and on the GPU-resident path (`gpu_icp`; lavapipe here).

use std::path::PathBuf;

use criterion::Criterion;
use georay::geometry::Pose;
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::registration::{register, MultiScaleConfig};
use glam::DVec3;

/// `GEORAY_DATA`, else `../shared/data` beside the checkout.
fn shared_data(subfolder: &str) -> Option<PathBuf> {
    let root = std::env::var_os("GEORAY_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let dir = root.join(subfolder);
    dir.is_dir().then_some(dir)
}

/// `(name, source, target)` of every pair present: koide (source.ply -> target.ply) and the KITTI
/// odometry pair (000001.bin -> 000000.bin), as benches/registration_vs_peers.py registers them.
fn pairs() -> Vec<(&'static str, Vec<DVec3>, Vec<DVec3>)> {
    let read = |path: PathBuf| georay::io::read_point_cloud(&path).unwrap().positions_m;
    let mut out = Vec::new();
    match shared_data("koide_gicp_pair") {
        Some(d) => out.push(("koide", read(d.join("source.ply")), read(d.join("target.ply")))),
        None => eprintln!("register bench: koide_gicp_pair not found (set GEORAY_DATA)"),
    }
    match shared_data("kitti_overlapnet_pair") {
        Some(d) => out.push(("kitti", read(d.join("000001.bin")), read(d.join("000000.bin")))),
        None => eprintln!("register bench: kitti_overlapnet_pair not found (set GEORAY_DATA)"),
    }
    out
}

pub fn bench(c: &mut Criterion) {
    let config = MultiScaleConfig::default();
    let uncached = MultiScaleConfig {
        icp: georay::registration::IcpConfig { reuse_certified_correspondences: false, ..config.icp },
        ..config.clone()
    };
    let gpu = match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("register bench GPU: {} ({})", ctx.adapter.name, ctx.adapter.device_type);
            Some(ctx)
        }
        Err(e) => {
            eprintln!("register bench: GPU path not run: {e}");
            None
        }
    };
    let mut group = c.benchmark_group("register");
    group.sample_size(10);
    for (name, source, target) in pairs() {
        eprintln!("register bench {name}: {} source, {} target points", source.len(), target.len());
        group.bench_function(format!("{name}_cpu"), |b| {
            b.iter(|| register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::cpu()).unwrap())
        });
        // What the correspondence cache buys (same answers, see registration/correspondence_cache.rs).
        group.bench_function(format!("{name}_cpu_no_cache"), |b| {
            b.iter(|| register(&source, &target, Pose::IDENTITY, &uncached, ResolvedBackend::cpu()).unwrap())
        });
        if let Some(ctx) = &gpu {
            group.bench_function(format!("{name}_gpu"), |b| {
                b.iter(|| register(&source, &target, Pose::IDENTITY, &config, ResolvedBackend::gpu(ctx)).unwrap())
            });
        }
    }
    group.finish();
}
