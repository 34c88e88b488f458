//! Interrupted runs leave nothing behind: SIGINT / SIGTERM remove temporaries, kill -9 leftovers are swept.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use georay::io::TEMP_MARKER;

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return found };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            found.extend(temporaries(&p));
        } else if e.file_name().to_string_lossy().contains(TEMP_MARKER) {
            found.push(p);
        }
    }
    found
}

/// A long `georay sim` (a 2 km drive) stopped once its LiDAR output is being written.
fn sim_writing_lidar(out: &Path) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_georay"))
        .args(["sim", "--length-m", "2000", "--image-size-px", "16", "16", "--no-kitti", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the georay binary runs");
    // A deadline only against a hang; the LiDAR temporary appears within seconds.
    for _ in 0..6000 {
        if temporaries(&out.join("lidar")).iter().any(|p| p.to_string_lossy().contains(".laz")) {
            return child;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("sim ended ({status}) before its LiDAR output was started");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    panic!("no LiDAR temporary appeared in {}", out.display());
}

fn interrupt_with(signal: &str, expected_code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let child = sim_writing_lidar(&out);
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success(), "kill {signal}");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(expected_code), "{signal}: {stderr}");
    assert!(stderr.contains("unfinished output"), "{stderr}");
    assert_eq!(temporaries(&out), Vec::<PathBuf>::new(), "{signal} left temporaries");
    assert!(!out.join("lidar/vlp16.laz").exists(), "no partial LiDAR output under its final name");
}

#[test]
fn sigint_removes_temporaries_and_exits_130() {
    interrupt_with("-INT", 130);
}

#[test]
fn sigterm_removes_temporaries_and_exits_143() {
    interrupt_with("-TERM", 143);
}

#[test]
fn a_kill_9_leftover_is_swept_by_the_next_write_in_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let mut child = sim_writing_lidar(&out);
    child.kill().unwrap(); // SIGKILL: no handler runs
    child.wait().unwrap();
    let left = temporaries(&out.join("lidar"));
    assert!(!left.is_empty(), "kill -9 leaves the temporary (the case to sweep)");
    // A file a user put there with a similar name is not georay's and stays.
    let foreign = out.join("lidar/notes.georay-tmp.txt");
    std::fs::write(&foreign, "mine").unwrap();
    georay::io::write_atomically(&out.join("lidar/next.txt"), |f| {
        std::io::Write::write_all(f, b"x").map_err(|e| georay::Error::io("next.txt", e))
    })
    .unwrap();
    for p in &left {
        assert!(!p.exists(), "{} of a dead process was not swept", p.display());
    }
    assert!(foreign.exists());
    assert_eq!(std::fs::read(out.join("lidar/next.txt")).unwrap(), b"x");
}

#[test]
fn a_live_process_temporary_is_not_swept() {
    let dir = tempfile::tempdir().unwrap();
    // pid 1 always runs; its (pretend) temporary must survive a sweep.
    let live = dir.path().join(format!(".out.las{TEMP_MARKER}1.0"));
    std::fs::write(&live, "x").unwrap();
    assert!(georay::io::remove_stale_temporaries(dir.path()).is_empty());
    assert!(live.exists());
}

#[test]
fn outputs_get_the_umask_permissions_not_0600() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "umask 027 && exec {} sim --length-m 20 --image-size-px 16 16 --no-kitti --out {}",
            env!("CARGO_BIN_EXE_georay"),
            out.display()
        ))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["lidar/vlp16.laz", "project.toml", "trajectory/sbet.out"] {
        let path = out.join(f);
        let mode = std::fs::metadata(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).permissions().mode();
        assert_eq!(mode & 0o777, 0o640, "{f}: mode {:o}", mode & 0o777);
    }
}
