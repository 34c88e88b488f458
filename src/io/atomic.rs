//! Atomic output: write to a temporary file in the target folder, rename when complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::{Error, Result};

/// An output file being written: a temporary file beside `path` that becomes `path` on
/// [`AtomicFile::commit`]; dropped without commit, it is deleted and `path` is untouched.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: NamedTempFile,
}

impl AtomicFile {
    /// Creates the temporary file in `path`'s folder.
    pub fn create(path: &Path) -> Result<Self> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let temp = tempfile::Builder::new()
            .prefix(".georay-")
            .suffix(".tmp")
            .tempfile_in(dir)
            .map_err(|e| Error::io(path, e))?;
        Ok(Self { path: path.to_path_buf(), temp })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file, for writing.
    pub fn file(&self) -> &File {
        self.temp.as_file()
    }

    /// An independent handle on the temporary file (for writers that must own their stream).
    pub fn try_clone_file(&self) -> Result<File> {
        self.temp.as_file().try_clone().map_err(|e| Error::io(&self.path, e))
    }

    /// Flushes to disk and renames onto the final path (replacing it).
    pub fn commit(self) -> Result<()> {
        self.temp.as_file().sync_all().map_err(|e| Error::io(&self.path, e))?;
        self.temp.persist(&self.path).map_err(|e| Error::io(&self.path, e.error))?;
        Ok(())
    }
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
