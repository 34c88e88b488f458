//! The fuzzed readers: one target per file format, how a target reads a file through and through,
//! and the verdict on what happened (no panic; an error names the file and where in it the problem
//! is). Shared by the corpus replay test (`fuzz_replay.rs`), the bad-input corpus test and the
//! mutation driver (`examples/fuzz_readers.rs`, run by `scripts/fuzz.sh`).
#![allow(dead_code, reason = "shared with the fuzz driver, which uses other parts of it")]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use georay::trajectory::Trajectory;
use georay::Error;

/// One fuzzed reader.
pub struct Target {
    /// Corpus folder name under `tests/data/fuzz/` and `tests/data/bad_input/`.
    pub name: &'static str,
    /// Name the driver gives its inputs (the extension picks the reader in `inspect`).
    pub file_name: &'static str,
    /// Text formats get token-level mutations too.
    pub text: bool,
    /// Files the target needs beside its input (a project's trajectory, LiDAR scan, images folder):
    /// (relative path, content); a path ending in '/' is a folder.
    pub companions: &'static [(&'static str, &'static [u8])],
    /// Reads the file completely; Ok carries a short description of what was read.
    read: fn(&Path) -> georay::Result<String>,
}

/// A 3-pose TUM trajectory for project companions.
const COMPANION_TUM: &[u8] = b"0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n";
/// Two KITTI records (x y z reflectance f32): (1, 2, 3, 0.5) and (4, 5, 6, 0.25).
const COMPANION_BIN: &[u8] = &[
    0, 0, 128, 63, 0, 0, 0, 64, 0, 0, 64, 64, 0, 0, 0, 63, 0, 0, 128, 64, 0, 0, 160, 64, 0, 0, 192, 64, 0, 0, 128, 62,
];
const PROJECT_COMPANIONS: &[(&str, &[u8])] =
    &[("traj.tum", COMPANION_TUM), ("scan.bin", COMPANION_BIN), ("images/", b""), ("images_times.csv", b"a.png,0.5\n")];

/// Every fuzzed reader (the formats georay reads today).
pub const TARGETS: &[Target] = &[
    Target { name: "las", file_name: "fuzz.las", text: false, companions: &[], read: read_points },
    Target { name: "laz", file_name: "fuzz.laz", text: false, companions: &[], read: read_points },
    Target { name: "ply", file_name: "fuzz.ply", text: true, companions: &[], read: read_points },
    Target { name: "pcd", file_name: "fuzz.pcd", text: true, companions: &[], read: read_points },
    Target { name: "kitti_bin", file_name: "fuzz.bin", text: false, companions: &[], read: read_points },
    Target { name: "sbet", file_name: "fuzz.sbet", text: false, companions: &[], read: read_sbet },
    Target { name: "tum", file_name: "fuzz.tum", text: true, companions: &[], read: read_tum },
    Target { name: "kitti_poses", file_name: "fuzz_poses.txt", text: true, companions: &[], read: read_kitti_poses },
    Target { name: "euroc", file_name: "fuzz_euroc.csv", text: true, companions: &[], read: read_euroc },
    Target { name: "csv", file_name: "fuzz.csv", text: true, companions: &[], read: read_csv },
    Target { name: "kitti_calib", file_name: "calib.txt", text: true, companions: &[], read: read_calib },
    Target {
        name: "project",
        file_name: "project.toml",
        text: true,
        companions: PROJECT_COMPANIONS,
        read: read_project,
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// What reading one file gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Read; the description.
    Read(String),
    /// A clear error: it names the file and where the problem is (or the problem is the whole file).
    Rejected(String),
    /// A panic: a reader bug.
    Panicked(String),
    /// An error that does not name the file: a reader bug.
    Unnamed(String),
    /// An error that names neither a record, line, byte offset, header field nor key: a reader bug.
    Unlocated(String),
}

impl Verdict {
    /// True for the outcomes a reader must never have.
    pub fn is_bug(&self) -> bool {
        matches!(self, Self::Panicked(_) | Self::Unnamed(_) | Self::Unlocated(_))
    }

    /// A short class name (file name prefix of findings).
    pub fn class(&self) -> &'static str {
        match self {
            Self::Read(_) => "read",
            Self::Rejected(_) => "rejected",
            Self::Panicked(_) => "panic",
            Self::Unnamed(_) => "unnamed",
            Self::Unlocated(_) => "unlocated",
        }
    }

    /// The description, error or panic message.
    pub fn message(&self) -> &str {
        match self {
            Self::Read(m) | Self::Rejected(m) | Self::Panicked(m) | Self::Unnamed(m) | Self::Unlocated(m) => m,
        }
    }
}

/// Words that say where in a file a problem is. An error message holding none of them (and no
/// record number) leaves the user to search the file.
const LOCATION_WORDS: &[&str] = &[
    "line ",
    "record",
    "byte",
    "offset",
    "header",
    "chunk",
    "column",
    "vlr",
    "key",
    "field",
    "property",
    "element",
    "version",
    "signature",
    "point format",
    "point data",
    "magic",
];
/// Problems of the file as a whole, where no single place is wrong.
const WHOLE_FILE_WORDS: &[&str] = &["no poses", "empty", "no points", "size ", "is not a multiple"];

/// Reads `path` with `target` (panics caught) and judges the outcome.
pub fn judge(target: &Target, path: &Path) -> Verdict {
    let outcome = catch_unwind(AssertUnwindSafe(|| (target.read)(path)));
    match outcome {
        Err(payload) => Verdict::Panicked(panic_message(payload.as_ref())),
        Ok(Ok(description)) => Verdict::Read(description),
        Ok(Err(e)) => judge_error(&e, path),
    }
}

fn judge_error(e: &Error, path: &Path) -> Verdict {
    let message = e.to_string();
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    if !message.contains(&name) {
        return Verdict::Unnamed(message);
    }
    // Only the part after the path says what is wrong (the path may contain any word).
    let lower = message.replacen(&path.display().to_string(), "", 1).to_lowercase();
    let has_record = matches!(e, Error::Format { record: Some(_), .. });
    let located = has_record
        || matches!(e, Error::Config { .. })
        || LOCATION_WORDS.iter().chain(WHOLE_FILE_WORDS).any(|w| lower.contains(w));
    match located {
        true => Verdict::Rejected(message),
        false => Verdict::Unlocated(message),
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic with a non-string payload".into())
}

/// Creates `target`'s companion files in `dir`.
pub fn write_companions(target: &Target, dir: &Path) -> std::io::Result<()> {
    for (rel, content) in target.companions {
        let path = dir.join(rel);
        match rel.ends_with('/') {
            true => std::fs::create_dir_all(&path)?,
            false => std::fs::write(&path, content)?,
        }
    }
    Ok(())
}

/// The files of a corpus folder (sorted; companions and READMEs left out).
pub fn corpus_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if path.is_file() && name != "README.md" && name != "cases.txt" {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

fn read_points(path: &Path) -> georay::Result<String> {
    let mut reader = georay::io::open_point_cloud(path)?;
    let mut count = 0u64;
    while let Some(chunk) = reader.next_chunk(4096)? {
        count += chunk.len() as u64;
    }
    let summary = georay::inspect::inspect(path)?;
    Ok(format!("{} with {count} points", summary.format))
}

/// A trajectory reader, then `inspect`; describes the pose count.
fn poses(path: &Path, what: &str, read: impl Fn(&Path) -> georay::Result<Trajectory>) -> georay::Result<String> {
    let trajectory = read(path)?;
    georay::inspect::inspect(path)?;
    Ok(format!("{what} with {} poses", trajectory.len()))
}

fn read_sbet(path: &Path) -> georay::Result<String> {
    poses(path, "SBET", |p| georay::trajectory::sbet::read_sbet_trajectory(p, &Default::default()))
}

fn read_tum(path: &Path) -> georay::Result<String> {
    poses(path, "TUM", georay::trajectory::tum::read_tum)
}

fn read_kitti_poses(path: &Path) -> georay::Result<String> {
    poses(path, "KITTI poses", |p| georay::trajectory::kitti::read_kitti(p, None))
}

fn read_euroc(path: &Path) -> georay::Result<String> {
    poses(path, "EuRoC", georay::trajectory::euroc::read_euroc)
}

fn read_csv(path: &Path) -> georay::Result<String> {
    poses(path, "CSV", georay::trajectory::csv::read_csv)
}

fn read_calib(path: &Path) -> georay::Result<String> {
    let calib = georay::project::KittiCalib::read(path)?;
    georay::inspect::inspect(path)?;
    Ok(format!("KITTI calib {:?}", calib.kind))
}

fn read_project(path: &Path) -> georay::Result<String> {
    let project = georay::project::Project::load(path)?;
    georay::inspect::inspect(path)?;
    Ok(format!("project with {} lidars, {} cameras", project.lidars.len(), project.cameras.len()))
}
