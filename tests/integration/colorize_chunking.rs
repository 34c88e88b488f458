//! Colorize answers do not depend on the chunk size or the thread count: byte-identical LAZ from
//! one chunk on two threads, 20,000-point chunks on one thread and 7,777-point chunks on two, on the
//! CPU backend and (separately) on the GPU backend, on a 40 m simulated corridor.

use std::path::Path;

use georay::fusion::colorize::{colorize_file, ColorizeOptions};
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::io::read_point_cloud;
use georay::project::Project;
use georay::sim::{generate, SimConfig};

/// Measured ~37 % of the corridor's points coloured; a floor well under it, so an all-uncoloured
/// output (trivially identical) fails.
const MIN_COLORED_FRACTION: f64 = 0.2;

fn corridor() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let cfg = SimConfig { length_m: 40.0, kitti_sequence: false, ..SimConfig::default() };
    generate(&cfg, dir.path(), &mut |_| {}).unwrap();
    dir
}

/// Colorize with `chunk_points` on `threads` threads; the output's bytes and the chunk count.
fn colorize(root: &Path, backend: ResolvedBackend, chunk_points: usize, threads: usize) -> (Vec<u8>, u64) {
    let project = Project::load(&root.join("project.toml")).unwrap();
    let options = ColorizeOptions { chunk_points, ..ColorizeOptions::default() };
    let out = root.join(format!("out_{}_{chunk_points}_{threads}.laz", backend.kernel_device().is_some()));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let input = root.join("lidar/vlp16.laz");
    let summary = pool.install(|| colorize_file(&project, &input, &out, &options, backend, &mut |_, _| {})).unwrap();
    let colored = summary.points_colored as f64 / summary.points_in as f64;
    assert!(colored > MIN_COLORED_FRACTION, "only {colored:.3} of the points coloured");
    assert_eq!(read_point_cloud(&out).unwrap().len() as u64, summary.points_in);
    (std::fs::read(&out).unwrap(), summary.chunks)
}

fn check(backend: ResolvedBackend) {
    let dir = corridor();
    let (one, one_chunks) = colorize(dir.path(), backend, 1 << 22, 2);
    assert_eq!(one_chunks, 1);
    for (chunk_points, threads) in [(20_000, 1), (7_777, 2)] {
        let (other, chunks) = colorize(dir.path(), backend, chunk_points, threads);
        assert!(chunks > 10, "{chunk_points}-point chunks: only {chunks} chunks");
        assert!(one == other, "{chunk_points}-point chunks on {threads} threads changed the output bytes");
    }
}

#[test]
fn colorize_chunk_size_and_threads_do_not_change_the_cpu_output() {
    check(ResolvedBackend::cpu());
}

#[test]
fn colorize_chunk_size_and_threads_do_not_change_the_gpu_output() {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    check(ResolvedBackend::gpu(&ctx));
}
