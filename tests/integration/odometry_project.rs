//! `georay odometry PROJECT.toml`: a project file naming a KITTI-style sequence's scans gives the
//! same trajectory as the sequence folder; bad project files are clear errors naming the file.

use std::path::Path;
use std::process::{Command, Output};

use super::odometry_fixture::{write_sequence, Drive};

const BIN: &str = env!("CARGO_BIN_EXE_georay");

fn odometry(input: &Path, out: &Path) -> Output {
    Command::new(BIN).arg("odometry").arg(input).arg("--out").arg(out).arg("--json").output().unwrap()
}

/// A project file for the sequence in `dir`: its scans, and the mounting `sequence.json` gives
/// (as lever arm and base rotation), `format` and `lever_arm` as given.
fn project_toml(dir: &Path, format: &str, lever_shift_m: f64) -> String {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sequence.json")).unwrap()).unwrap();
    let b = &json["body_from_lidar"];
    let t: Vec<f64> = b["translation_m"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let q: Vec<f64> = b["rotation_xyzw"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    std::fs::write(dir.join("trajectory.tum"), "0 0 0 0 0 0 0 1\n").unwrap();
    format!(
        "[trajectory]\npath = \"trajectory.tum\"\nformat = \"tum\"\n\n[[lidars]]\nname = \"vlp16\"\n\
         paths = [\"velodyne/*.bin\"]\nformat = \"{format}\"\nclock_offset_s = 0.0\n\n[lidars.mounting]\n\
         lever_arm_m = [{:?}, {:?}, {:?}]\nbase_rotation_xyzw = [{:?}, {:?}, {:?}, {:?}]\n",
        t[0] + lever_shift_m,
        t[1],
        t[2],
        q[0],
        q[1],
        q[2],
        q[3]
    )
}

#[test]
fn odometry_of_a_project_file_matches_the_sequence_folder_and_bad_projects_are_named() {
    let seq = tempfile::tempdir().unwrap();
    write_sequence(seq.path(), &Drive { scans: 8, ..Drive::default() });
    let toml = seq.path().join("project.toml");
    std::fs::write(&toml, project_toml(seq.path(), "kitti_bin", 0.0)).unwrap();
    let (from_dir, from_project) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for (input, out) in [(seq.path(), from_dir.path()), (toml.as_path(), from_project.path())] {
        let o = odometry(input, out);
        assert!(o.status.success(), "{}: {}", input.display(), String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!((summary["scans"].as_u64(), summary["mode"].as_str()), (Some(8), Some("lidar_inertial")));
    }
    for name in ["trajectory.kitti.txt", "trajectory.tum", "scans.jsonl"] {
        let a = std::fs::read(from_dir.path().join(name)).unwrap();
        assert!(a == std::fs::read(from_project.path().join(name)).unwrap(), "{name} differs between the inputs");
    }
    // Bad project files: each a non-zero exit whose message names the file and the fault.
    let cases = [
        ("not toml [[", ""),
        (&project_toml(seq.path(), "laz", 0.0)[..], "kitti_bin"),
        (&project_toml(seq.path(), "kitti_bin", 0.5)[..], "disagree"),
    ];
    for (k, (text, what)) in cases.iter().enumerate() {
        let bad = seq.path().join(format!("bad{k}.toml"));
        std::fs::write(&bad, text).unwrap();
        let out = tempfile::tempdir().unwrap();
        let o = odometry(&bad, out.path());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "case {k} succeeded");
        assert!(stderr.contains(&format!("bad{k}.toml")) && stderr.contains(what), "case {k}: {stderr}");
        assert!(!stderr.contains("panicked"), "case {k}: {stderr}");
    }
}
