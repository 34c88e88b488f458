//! The process's in-flight temporary outputs: registered while written, removed on interruption, swept when stale.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The marker in every temporary output's name: `.<name>.georay-tmp.<pid>.<n>`.
pub const TEMP_MARKER: &str = ".georay-tmp.";

#[derive(Default)]
struct Registry {
    in_flight: HashSet<PathBuf>,
    swept_dirs: HashSet<PathBuf>,
    interrupted: bool,
}

static REGISTRY: Mutex<Option<Registry>> = Mutex::new(None);

/// The registry, locked; a poisoned lock (a panic while held) is still usable: its sets stay valid.
pub(super) fn lock() -> RegistryGuard {
    RegistryGuard(REGISTRY.lock().unwrap_or_else(std::sync::PoisonError::into_inner))
}

/// The locked registry; operations that must not interleave with an interruption hold it.
pub(super) struct RegistryGuard(MutexGuard<'static, Option<Registry>>);

impl RegistryGuard {
    fn get(&mut self) -> &mut Registry {
        self.0.get_or_insert_with(Registry::default)
    }

    /// True once [`remove_in_flight_temporaries`] ran: no output may be created or committed.
    pub(super) fn interrupted(&mut self) -> bool {
        self.get().interrupted
    }

    pub(super) fn insert(&mut self, temp: &Path) {
        self.get().in_flight.insert(temp.to_path_buf());
    }

    pub(super) fn remove(&mut self, temp: &Path) {
        self.get().in_flight.remove(temp);
    }

    /// True the first time `dir` is seen by this process (its stale temporaries are swept then).
    pub(super) fn first_visit(&mut self, dir: &Path) -> bool {
        self.get().swept_dirs.insert(dir.to_path_buf())
    }
}

/// A fresh temporary name beside `path`: `.<name>.georay-tmp.<pid>.<n>` (hidden, holding the pid).
pub(super) fn temp_name_for(path: &Path) -> Option<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name()?.to_string_lossy();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    Some(path.with_file_name(format!(".{name}{TEMP_MARKER}{}.{n}", std::process::id())))
}

/// The pid a temporary output name holds, if `file_name` is one.
pub fn temp_owner_pid(file_name: &str) -> Option<u32> {
    let rest = &file_name[file_name.rfind(TEMP_MARKER)? + TEMP_MARKER.len()..];
    let (pid, n) = rest.split_once('.')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (file_name.starts_with('.') && digits(pid) && digits(n)).then(|| pid.parse().ok()).flatten()
}

/// Removes the temporary outputs in `dir` left by processes that no longer run (a kill -9, a power
/// cut). Liveness is read from /proc; without /proc nothing is removed. Returns the paths removed.
pub fn remove_stale_temporaries(dir: &Path) -> Vec<PathBuf> {
    let proc_root = Path::new("/proc");
    if !proc_root.join("self").exists() {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let own = std::process::id();
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_owner_pid) else {
            continue;
        };
        // Our own pid's files are this process's (or a dead namesake's: kept, to be safe).
        if pid == own || proc_root.join(pid.to_string()).exists() {
            continue;
        }
        let path = entry.path();
        if std::fs::remove_file(&path).is_ok() {
            tracing::info!("{}: removed the temporary output of a process ({pid}) that no longer runs", path.display());
            removed.push(path);
        }
    }
    removed
}

/// Removes every temporary output this process is writing and refuses new ones: the interruption
/// handler calls it before exiting. Returns how many were removed.
pub fn remove_in_flight_temporaries() -> usize {
    let mut guard = lock();
    let registry = guard.get();
    registry.interrupted = true;
    let mut removed = 0;
    for temp in registry.in_flight.drain() {
        if std::fs::remove_file(&temp).is_ok() {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_hold_the_pid() {
        let temp = temp_name_for(Path::new("/x/out.laz")).unwrap();
        let name = temp.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".out.laz.georay-tmp."), "{name}");
        assert_eq!(temp_owner_pid(name), Some(std::process::id()));
        assert_eq!(temp_owner_pid("out.laz"), None);
        assert_eq!(temp_owner_pid(".a.georay-tmp.12x.3"), None);
        assert_eq!(temp_owner_pid("a.georay-tmp.12.3"), None);
        assert_eq!(temp_owner_pid(".a.b.georay-tmp.42.0"), Some(42));
    }
}
