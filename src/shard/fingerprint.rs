//! SHA-256 of files and byte ranges: how a plan recognises its inputs and a merge its tiles.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use sha2::{Digest, Sha256};

use crate::{Error, Result};

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the whole file and its size in bytes.
pub fn file_sha256(path: &Path) -> Result<(String, u64)> {
    let len = std::fs::metadata(path).map_err(|e| Error::io(path, e))?.len();
    Ok((range_sha256(path, 0, len)?, len))
}

/// SHA-256 of bytes `start..end` of the file (an error when the file is shorter).
pub fn range_sha256(path: &Path, start: u64, end: u64) -> Result<String> {
    let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
    file.seek(SeekFrom::Start(start)).map_err(|e| Error::io(path, e))?;
    let mut hasher = Sha256::new();
    let mut left = end.saturating_sub(start);
    let mut buf = vec![0u8; 1 << 20];
    while left > 0 {
        let n = (buf.len() as u64).min(left) as usize;
        file.read_exact(&mut buf[..n]).map_err(|e| Error::io(path, e))?;
        hasher.update(&buf[..n]);
        left -= n as u64;
    }
    Ok(hex(&hasher.finalize()))
}
