//! `georay render JOB.toml`: every view kind rendered, shards that together write exactly what one
//! run writes (byte for byte), resumable reruns, the shard index from the environment, and a job
//! file with an unknown view kind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::report_cli::report_run;

const TILE_M: f64 = 20.0;

fn job_file(dir: &Path, project: &Path) -> PathBuf {
    let text = format!(
        r#"project = "{}"

[[views]]
kind = "top_tiles"
tile_m = {TILE_M}
size_px = [320, 180]

[[views]]
kind = "perspective"
every_m = 15.0
size_px = [320, 180]

[[views]]
kind = "flythrough"
frames = 3
size_px = [320, 180]

[[views]]
kind = "image_overlay"
images = ["front_left/000001.png"]
"#,
        project.display()
    );
    let path = dir.join("job.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn render(job: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> serde_json::Value {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_georay"));
    cmd.arg("render").arg(job).arg("--out").arg(out).arg("--json").args(extra);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "georay render {extra:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

pub fn pngs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect()
}

#[test]
fn shards_write_what_one_run_writes_and_reruns_resume() {
    let run = report_run();
    let dir = run.dir.join("render_jobs");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    let job = job_file(&dir, &run.sim.project);
    let one = dir.join("one");
    let s = render(&job, &one, &[], &[]);
    // Tiles counted independently from the delivered trajectory's extent.
    let tum = georay::trajectory::tum::read_tum(&run.dir.join("dataset/trajectory/trajectory.tum")).unwrap();
    let (lo, hi) = tum.poses().iter().fold((glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY), |(a, b), p| {
        (a.min(p.translation.truncate()), b.max(p.translation.truncate()))
    });
    let tiles = (((hi.x - lo.x) / TILE_M).ceil().max(1.0) * ((hi.y - lo.y) / TILE_M).ceil().max(1.0)) as usize;
    let length: f64 = tum.poses().windows(2).map(|w| (w[1].translation - w[0].translation).length()).sum();
    let perspectives = (length / 15.0).floor() as usize + 1;
    let total = tiles + perspectives + 3 + 1;
    assert_eq!(s["views_total"].as_u64().unwrap() as usize, total, "{s}");
    assert_eq!(s["rendered"].as_u64().unwrap() as usize, total, "{s}");
    let all = pngs(&one);
    assert_eq!(all.len(), total);
    for (name, bytes) in &all {
        let img = image::load_from_memory(bytes).unwrap().to_rgb8();
        let expected = if name.contains("overlay") { (640, 400) } else { (320, 180) };
        assert_eq!(img.dimensions(), expected, "{name}");
        let colors: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
        assert!(colors.len() > 20, "{name} looks empty ({} colours)", colors.len());
    }
    // Two shards (flag form and Kubernetes' variable) into one folder: the same files, same bytes.
    let split = dir.join("split");
    let a = render(&job, &split, &["--shard", "0/2"], &[]);
    let b = render(&job, &split, &["--count", "2"], &[("JOB_COMPLETION_INDEX", "1")]);
    assert_eq!(b["shard"]["source"], "kubernetes");
    assert_eq!(a["views_in_shard"].as_u64().unwrap() + b["views_in_shard"].as_u64().unwrap(), total as u64);
    assert!(pngs(&split) == all, "two shards together differ from one run");
    // A rerun renders nothing; a removed view is rendered again.
    let again = render(&job, &one, &[], &[]);
    assert_eq!((again["rendered"].as_u64(), again["skipped_existing"].as_u64()), (Some(0), Some(total as u64)));
    let victim = all.keys().next().unwrap();
    std::fs::remove_file(one.join(victim)).unwrap();
    let resumed = render(&job, &one, &[], &[]);
    assert_eq!(resumed["rendered"], 1);
    assert!(pngs(&one) == all, "the re-rendered view has the same bytes");
}

#[test]
fn unknown_view_kind_and_bad_shards_are_named_errors() {
    let run = report_run();
    let dir = run.dir.join("render_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let job = dir.join("bad.toml");
    let text =
        format!("project = \"{}\"\n\n[[views]]\nkind = \"panorama\"\nsize_px = [10, 10]\n", run.sim.project.display());
    std::fs::write(&job, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("render")
        .arg(&job)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("bad.toml") && stderr.contains("panorama") && stderr.contains("top_tiles"), "{stderr}");
    let good = job_file(&dir, &run.sim.project);
    for shard in ["2/2", "1", "x/3"] {
        let o = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("render")
            .arg(&good)
            .args(["--out", dir.join("out").to_str().unwrap(), "--shard", shard])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "--shard {shard}: {stderr}");
        assert!(stderr.contains("shard"), "{stderr}");
    }
}
