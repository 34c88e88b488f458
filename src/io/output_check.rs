//! Before any work: an output must be writable and must not be one of the inputs.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// Checks that `output` (a file to be written atomically) can be written and is none of `inputs`:
/// the same file after canonicalisation, or the same inode (a hard link, a bind mount), is refused;
/// so is an output that is a folder, whose folder is missing or not a folder, or where no file
/// can be created. Call it before the work starts; nothing is left behind.
pub fn check_output(output: &Path, inputs: &[&Path]) -> Result<()> {
    let refuse = |message: String| Err(Error::Output { path: output.to_path_buf(), message });
    if output.file_name().is_none() {
        return refuse("is not a file path".into());
    }
    if let Ok(meta) = std::fs::metadata(output) {
        if meta.is_dir() {
            return refuse("is a folder; a file path is expected".into());
        }
        let canonical = std::fs::canonicalize(output).ok();
        for input in inputs {
            let Ok(input_meta) = std::fs::metadata(input) else { continue };
            let same_inode = input_meta.dev() == meta.dev() && input_meta.ino() == meta.ino();
            if same_inode || (canonical.is_some() && std::fs::canonicalize(input).ok() == canonical) {
                return refuse(format!("is the input {}; inputs are never overwritten", input.display()));
            }
        }
    }
    // A temporary made and dropped here proves the folder takes new files (exists, is a folder,
    // writable, not read-only) before hours of work.
    super::AtomicFile::create(output).map(drop).map_err(|e| match e {
        Error::Io { cause, .. } => {
            Error::Output { path: output.to_path_buf(), message: format!("cannot be written: {cause}") }
        }
        other => other,
    })
}

/// Checks that `dir` (an output folder, created if missing) can hold new files and is not a file.
pub fn check_output_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Output {
            path: dir.to_path_buf(),
            message: "is a file; an output folder is expected".into(),
        });
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::Output { path: dir.to_path_buf(), message: format!("cannot be created: {e}") })?;
    let probe: PathBuf = dir.join("probe");
    check_output(&probe, &[]).map_err(|_| Error::Output {
        path: dir.to_path_buf(),
        message: "does not take new files (not writable)".into(),
    })
}
