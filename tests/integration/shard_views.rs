//! `georay plan --views JOB.toml`: run-shard renders each tile's views beside its points. Every
//! view of the job lands in exactly one tile, and the tasks together write the PNGs one
//! `georay render JOB.toml` writes, byte for byte; markers record them (a deleted view makes its
//! tile redo); a job edited since planning, or no GPU context, is refused.

use georay::fusion::colorize::ColorizeOptions;
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::project::shard_index::ShardIndex;
use georay::render_jobs::{run_render_job, RenderJob};
use georay::shard::{make_plan, run_shard, run_shard_with_views, LoadedPlan, PlanOptions};
use georay::sim::{generate, SimConfig};

use super::render_jobs_cli::pngs;

#[test]
fn shard_views_are_the_render_jobs_views_each_in_one_tile() {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let cfg = SimConfig { length_m: 40.0, kitti_sequence: false, image_size_px: [64, 40], ..SimConfig::default() };
    generate(&cfg, root, &mut |_| {}).unwrap();
    let project_path = root.join("project.toml");
    let job_path = root.join("views.toml");
    let job_text = format!(
        "project = \"{}\"\n\n[[views]]\nkind = \"top_tiles\"\ntile_m = 12.0\nsize_px = [48, 48]\n\n\
         [[views]]\nkind = \"perspective\"\nevery_m = 8.0\nsize_px = [48, 32]\n\n\
         [[views]]\nkind = \"image_overlay\"\nimages = [\"front_left/000002.png\"]\n",
        project_path.display()
    );
    std::fs::write(&job_path, &job_text).unwrap();

    let plan_path = root.join("jobs/plan.json");
    std::fs::create_dir_all(root.join("jobs")).unwrap();
    let colorize = ColorizeOptions {
        time_window_s: 0.4,
        occluder_window_s: 0.2,
        chunk_points: 20_000,
        ..ColorizeOptions::default()
    };
    let options = PlanOptions {
        tile_m: 8.0,
        buffer_m: 2.0,
        tasks: Some(2),
        colorize,
        views: Some(job_path.clone()),
        ..PlanOptions::default()
    };
    let plan = make_plan(&project_path, &options, &plan_path).unwrap();
    let loaded = LoadedPlan::read(&plan_path).unwrap();
    let cpu = ResolvedBackend::cpu();

    // No GPU context: refused, naming the job (a task with views).
    let with_views = plan.tiles.iter().find(|t| !t.views.is_empty()).expect("a tile with views");
    let task = plan.tasks.iter().position(|ids| ids.contains(&with_views.id)).unwrap() as u32;
    let err = run_shard(&loaded, task, cpu, &mut |_, _| {}).unwrap_err().to_string();
    assert!(err.contains("GPU") && err.contains("views.toml"), "{err}");

    for task in 0..2 {
        run_shard_with_views(&loaded, task, cpu, Some(&ctx), &mut |_, _| {}).unwrap();
    }
    // The single batch render of the same job, independently.
    let one = root.join("one");
    let job = RenderJob::read(&job_path).unwrap();
    let single = run_render_job(&ctx, &job, ShardIndex::SINGLE, &one, &mut |_, _| {}).unwrap();
    let (sharded, whole) = (pngs(&loaded.views_dir()), pngs(&one));
    assert_eq!(sharded.len(), single.views_total, "views rendered by the tasks");
    assert!(whole.len() >= 6, "{} views in the job", whole.len());
    assert_eq!(sharded.keys().collect::<Vec<_>>(), whole.keys().collect::<Vec<_>>());
    for (name, bytes) in &whole {
        assert!(&sharded[name] == bytes, "{name} differs from georay render's");
    }
    // Every view in exactly one tile, spread over several tiles; markers record each view.
    let mut assigned: Vec<&String> = plan.tiles.iter().flat_map(|t| &t.views).collect();
    assigned.sort();
    assert_eq!(assigned, whole.keys().collect::<Vec<_>>(), "each view in exactly one tile");
    assert!(plan.tiles.iter().filter(|t| !t.views.is_empty()).count() >= 2, "views not spread over tiles");
    let marker: serde_json::Value =
        serde_json::from_slice(&std::fs::read(loaded.tile_marker(with_views.id)).unwrap()).unwrap();
    let names: Vec<&str> = marker["views"].as_array().unwrap().iter().map(|v| v["name"].as_str().unwrap()).collect();
    assert_eq!(names, with_views.views.iter().map(String::as_str).collect::<Vec<_>>());

    // A deleted view invalidates its tile's marker: the rerun redoes that tile, same bytes.
    let victim = loaded.views_dir().join(&with_views.views[0]);
    std::fs::remove_file(&victim).unwrap();
    let again = run_shard_with_views(&loaded, task, cpu, Some(&ctx), &mut |_, _| {}).unwrap();
    assert_eq!(again.colorized, vec![with_views.id], "{again:?}");
    assert!(std::fs::read(&victim).unwrap() == whole[&with_views.views[0]]);

    // The job edited after planning: refused, naming it.
    std::fs::write(&job_path, job_text.replace("every_m = 8.0", "every_m = 9.0")).unwrap();
    std::fs::remove_file(loaded.tile_marker(with_views.id)).unwrap();
    let err = run_shard_with_views(&loaded, task, cpu, Some(&ctx), &mut |_, _| {}).unwrap_err().to_string();
    assert!(err.contains("views.toml") && err.contains("changed since"), "{err}");
}
