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
