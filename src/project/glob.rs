//! Minimal file globbing for project paths: `*` and `?` in the last path component only.

use std::path::{Path, PathBuf};

/// True when `name` matches `pattern` (`*` any run, `?` one character).
pub fn matches(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

/// Files matching `path` (sorted); a path without wildcards gives itself when it is a file.
pub fn expand(path: &Path) -> Result<Vec<PathBuf>, String> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let parent = path.parent().unwrap_or(Path::new(""));
    if parent.to_string_lossy().contains(['*', '?']) {
        return Err(format!("{}: wildcards are only supported in the file name", path.display()));
    }
    if !name.contains(['*', '?']) {
        return Ok(if path.is_file() { vec![path.to_path_buf()] } else { Vec::new() });
    }
    let dir = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: unreadable directory entry: {e}", dir.display()))?;
        // A name that is not UTF-8 cannot be spelled in the TOML pattern's terms; it matches nothing.
        if !entry.file_name().to_str().is_some_and(|n| matches(name, n)) {
            continue;
        }
        let path = parent.join(entry.file_name());
        // Follows links: a matching entry whose target cannot be read is an error, not a skip.
        let metadata = std::fs::metadata(entry.path()).map_err(|e| format!("{}: {e}", path.display()))?;
        if metadata.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::{expand, matches};

    #[test]
    fn wildcards() {
        assert!(matches("*.laz", "a.laz"));
        assert!(matches("scan_??.bin", "scan_01.bin"));
        assert!(!matches("scan_??.bin", "scan_1.bin"));
        assert!(!matches("*.laz", "a.las"));
        assert!(matches("*", ""));
    }

    #[cfg(unix)]
    #[test]
    fn a_matching_entry_that_cannot_be_read_is_reported() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.laz"), b"").unwrap();
        std::os::unix::fs::symlink(dir.path().join("gone.laz"), dir.path().join("b.laz")).unwrap();
        let e = expand(&dir.path().join("*.laz")).unwrap_err();
        assert!(e.contains("b.laz"), "{e}");
        assert_eq!(expand(&dir.path().join("a*.laz")).unwrap(), vec![dir.path().join("a.laz")]);
    }
}
