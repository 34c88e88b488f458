//! Atomic output: write to a temporary file in the target folder, rename when complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::temp_registry::{self, remove_stale_temporaries};
use crate::{Error, Result};

/// An output file being written: a temporary file beside `path` (`.<name>.georay-tmp.<pid>.<n>`)
/// that becomes `path` on [`AtomicFile::commit`]; dropped without commit, or interrupted by SIGINT /
/// SIGTERM, it is deleted and `path` is untouched. The output gets the permissions the umask gives
/// (0666 less the umask), like any file the user creates.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    file: File,
    done: bool,
}

impl AtomicFile {
    /// Creates the temporary file in `path`'s folder (first sweeping that folder's temporaries
    /// left by processes that no longer run).
    pub fn create(path: &Path) -> Result<Self> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let temp = temp_registry::temp_name_for(path)
            .ok_or_else(|| Error::InvalidInput(format!("{}: not a file path", path.display())))?;
        let mut registry = temp_registry::lock();
        if registry.interrupted() {
            return Err(interrupted(path));
        }
        if registry.first_visit(dir) {
            remove_stale_temporaries(dir);
        }
        // Registered before it exists, under the lock: an interruption either sees it or comes
        // before it is made.
        registry.insert(&temp);
        let file = match std::fs::OpenOptions::new().write(true).read(true).create_new(true).open(&temp) {
            Ok(f) => f,
            Err(e) => {
                registry.remove(&temp);
                return Err(Error::io(path, e));
            }
        };
        Ok(Self { path: path.to_path_buf(), temp, file, done: false })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file, for writing.
    pub fn file(&self) -> &File {
        &self.file
    }

    /// An independent handle on the temporary file (for writers that must own their stream).
    pub fn try_clone_file(&self) -> Result<File> {
        self.file.try_clone().map_err(|e| Error::io(&self.path, e))
    }

    /// Flushes to disk and renames onto the final path (replacing it).
    pub fn commit(mut self) -> Result<()> {
        self.file.sync_all().map_err(|e| Error::io(&self.path, e))?;
        let mut registry = temp_registry::lock();
        if registry.interrupted() {
            return Err(interrupted(&self.path));
        }
        std::fs::rename(&self.temp, &self.path).map_err(|e| Error::io(&self.path, e))?;
        registry.remove(&self.temp);
        self.done = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.done {
            let mut registry = temp_registry::lock();
            // Already gone when an interruption removed it; nothing else to report from a drop.
            let _ = std::fs::remove_file(&self.temp);
            registry.remove(&self.temp);
        }
    }
}

fn interrupted(path: &Path) -> Error {
    Error::io(path, std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted: output abandoned"))
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically(path, |out| out.write_all(bytes).map_err(|e| Error::io(path, e)))
}

/// Writes `path` atomically: `write` gets a buffered writer on a temporary file in the same folder,
/// which is renamed onto `path` when `write` succeeds and deleted when it fails.
pub fn write_atomically<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<&File>) -> Result<()>,
{
    let out = AtomicFile::create(path)?;
    {
        let mut buffered = BufWriter::new(out.file());
        write(&mut buffered)?;
        buffered.flush().map_err(|e| Error::io(path, e))?;
    }
    out.commit()
}
