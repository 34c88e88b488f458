//! Corridor jobs in shards: plan -> run-shard per task -> merge gives the single-process colorize
//! output byte for byte (tiles that read only part of the corridor: short colorize windows); reruns
//! skip done tiles, a killed tile (garbage output, no marker) is redone to the same bytes; bad
//! input: an index out of range, a missing tile at merge, an input changed since planning.

use std::path::Path;
use std::process::Command;

use georay::fusion::colorize::{colorize_file, ColorizeOptions};
use georay::gpu::ResolvedBackend;
use georay::project::Project;
use georay::shard::{make_plan, merge_plan, plan_status, run_shard, LoadedPlan, PlanOptions};
use georay::sim::{generate, SimConfig};

const BIN: &str = env!("CARGO_BIN_EXE_georay");

/// Short windows (0.4 s of images, 0.2 s of occluders: 6 m of driving at 10 m/s) so the 6 m tiles
/// of the 37 m drive of a 50 m corridor each read a strict part of it (measured: 7 tiles, 33 % of
/// the points coloured); 20,000-point chunks so colorize's chunking and the tiles' differ.
fn options() -> ColorizeOptions {
    ColorizeOptions { time_window_s: 0.4, occluder_window_s: 0.2, chunk_points: 20_000, ..ColorizeOptions::default() }
}

fn georay(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(BIN).args(args).output().expect("the georay binary runs")
}

#[test]
fn shard_plan_run_merge_equals_single_process_colorize_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let cfg = SimConfig { length_m: 50.0, kitti_sequence: false, image_size_px: [320, 200], ..SimConfig::default() };
    generate(&cfg, root, &mut |_| {}).unwrap();
    let project_path = root.join("project.toml");
    let project = Project::load(&project_path).unwrap();
    let single = root.join("single.laz");
    let input = root.join("lidar/vlp16.laz");
    let cpu = ResolvedBackend::cpu();
    let summary = colorize_file(&project, &input, &single, &options(), cpu, &mut |_, _| {}).unwrap();
    assert!(summary.points_colored * 5 > summary.points_in, "too few points coloured: {summary:?}");

    let plan_path = root.join("jobs/plan.json");
    std::fs::create_dir_all(root.join("jobs")).unwrap();
    let plan_options =
        PlanOptions { tile_m: 6.0, buffer_m: 2.0, tasks: Some(3), colorize: options(), ..PlanOptions::default() };
    let plan = make_plan(&project_path, &plan_options, &plan_path).unwrap();
    let n = plan.point_count;
    assert_eq!(n, summary.points_in);
    assert!(plan.tiles.len() >= 4, "{} tiles", plan.tiles.len());
    // The owned runs partition the input; some tile reads a strict inner part of it.
    assert_eq!(plan.tiles.first().unwrap().points[0], 0);
    assert_eq!(plan.tiles.last().unwrap().points[1], n);
    assert!(plan.tiles.windows(2).all(|w| w[0].points[1] == w[1].points[0]));
    assert!(
        plan.tiles.iter().any(|t| t.context_points[0] > 0 && t.context_points[1] < n),
        "no tile reads a strict part"
    );
    assert!(plan.tiles.iter().all(|t| t.context_points[0] <= t.points[0] && t.context_points[1] >= t.points[1]));
    assert!(plan.tiles.iter().all(|t| !t.images.is_empty()), "a tile without images");
    assert_eq!(plan.tasks.len(), 3);

    let loaded = LoadedPlan::read(&plan_path).unwrap();
    for task in 0..3 {
        run_shard(&loaded, task, cpu, &mut |_, _| {}).unwrap();
    }
    let merged = root.join("merged.laz");
    merge_plan(&loaded, &merged, Some(&root.join("tiles.json"))).unwrap();
    let single_bytes = std::fs::read(&single).unwrap();
    assert!(std::fs::read(&merged).unwrap() == single_bytes, "merged tiles differ from the single-process output");
    assert!(loaded.tiles_dir().ends_with("jobs/plan.tiles"));

    // Rerun: every tile already done. Kill a tile (garbage output, no marker): rerun redoes it.
    let again = run_shard(&loaded, 0, cpu, &mut |_, _| {}).unwrap();
    assert_eq!(again.skipped_done, again.tiles);
    assert!(again.colorized.is_empty());
    let victim = loaded.plan.tasks[1][0];
    let victim_bytes = std::fs::read(loaded.tile_output(victim)).unwrap();
    std::fs::remove_file(loaded.tile_marker(victim)).unwrap();
    std::fs::write(loaded.tile_output(victim), b"half a tile").unwrap();
    let status = plan_status(&loaded);
    assert_eq!((status.done, status.pending), (status.tiles.len() - 1, 1));
    let redo = run_shard(&loaded, 1, cpu, &mut |_, _| {}).unwrap();
    assert_eq!(redo.colorized, vec![victim]);
    assert!(std::fs::read(loaded.tile_output(victim)).unwrap() == victim_bytes, "a rerun gave other bytes");

    // Bad input 1: an index out of range (exit 3, names the plan and its task count).
    let out = georay(&["run-shard".as_ref(), plan_path.as_os_str(), "--index".as_ref(), "3".as_ref()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("plan.json") && err.contains("3 tasks") && err.contains("below the count"), "{err}");
    // The same index from Slurm's variable goes through the same resolver.
    let out = Command::new(BIN)
        .args(["run-shard".as_ref(), plan_path.as_os_str()])
        .env("SLURM_ARRAY_TASK_ID", "9")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));

    // Bad input 2: a missing tile output at merge names the tile and the file.
    let gone = loaded.plan.tiles[2].id;
    std::fs::remove_file(loaded.tile_output(gone)).unwrap();
    let out = georay(&["merge".as_ref(), plan_path.as_os_str(), "--out".as_ref(), root.join("m2.laz").as_os_str()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains(&format!("tile {gone} ")) && err.contains(&format!("tile_{gone:05}.laz")), "{err}");
    assert!(!root.join("m2.laz").exists(), "a partial merge was left behind");

    // Bad input 3: the project changed since planning (hash mismatch) is refused before any work.
    let mut text = std::fs::read_to_string(&project_path).unwrap();
    text.push_str("\n# edited after planning\n");
    std::fs::write(&project_path, text).unwrap();
    let task = loaded.plan.tasks.iter().position(|t| t.contains(&gone)).unwrap();
    let out = georay(&["run-shard".as_ref(), plan_path.as_os_str(), "--index".as_ref(), task.to_string().as_ref()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("project.toml") && err.contains("changed since") && err.contains("Plan again"), "{err}");
    assert!(!loaded.tile_output(gone).exists());
    check_lidar_change_is_refused(&loaded, &input);
}

/// A changed byte inside a tile's chunks is refused by that tile's hash.
fn check_lidar_change_is_refused(loaded: &LoadedPlan, input: &Path) {
    let tile = &loaded.plan.tiles[1];
    let mut bytes = std::fs::read(input).unwrap();
    let at = ((tile.bytes[0] + tile.bytes[1]) / 2) as usize;
    bytes[at] ^= 0x5a;
    std::fs::write(input, bytes).unwrap();
    let err = loaded.verify_tile_bytes(tile).unwrap_err().to_string();
    assert!(
        err.contains("vlp16.laz") && err.contains(&format!("tile {}", tile.id)) && err.contains("changed since"),
        "{err}"
    );
}
