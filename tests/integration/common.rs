//! Shared test helpers: the real-data folder and temporary directories.

use std::path::PathBuf;

/// The folder of real third-party data: `GEORAY_DATA` when set (then it must exist: a missing folder
/// fails the test), else `../shared/data` beside the checkout when present, else None (the test then
/// says so on stderr and checks only its synthetic part).
#[allow(dead_code)]
pub fn shared_data(subfolder: &str) -> Option<PathBuf> {
    if let Ok(root) = std::env::var("GEORAY_DATA") {
        let dir = PathBuf::from(root).join(subfolder);
        assert!(dir.is_dir(), "GEORAY_DATA is set but {} is missing", dir.display());
        return Some(dir);
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data").join(subfolder);
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("GEORAY_DATA unset and ../shared/data/{subfolder} absent: real-data checks not run");
        None
    }
}

/// Files checked into tests/data.
#[allow(dead_code)]
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// Deterministic splitmix64 stream in [0, 1) for test data (same seed, same points).
#[allow(dead_code)]
pub struct Rng(pub u64);

#[allow(dead_code)]
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `--obs=CAMERA/IMAGE:U,V` arguments for `georay intersect` from `georay backproject --json` hits.
#[allow(dead_code)]
pub fn obs_args_from_hits(hits: &[serde_json::Value]) -> Vec<String> {
    hits.iter()
        .map(|h| {
            let (camera, image) = (h["camera"].as_str().unwrap(), h["image"].as_str().unwrap());
            format!("--obs={camera}/{image}:{},{}", h["pixel"][0], h["pixel"][1])
        })
        .collect()
}

/// A 20 m corridor (16 x 16 px images, no KITTI sequence) written by the `georay` binary into
/// `dir/sim`; returns that folder.
#[allow(dead_code)]
pub fn tiny_sim(dir: &std::path::Path) -> PathBuf {
    let sim = dir.join("sim");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_georay"))
        .args(["sim", "--length-m", "20", "--image-size-px", "16", "16", "--no-kitti", "--out"])
        .arg(&sim)
        .output()
        .expect("the georay binary runs");
    assert!(out.status.success(), "sim: {}", String::from_utf8_lossy(&out.stderr));
    sim
}
