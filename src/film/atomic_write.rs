//! Writing a file so that it appears under its name only once it is complete: the bytes go to a
//! temporary sibling that no other raio process writes to, which is then renamed; on failure the
//! temporary file is removed, so a failed run leaves nothing behind. Temporary files being written
//! are registered, so that a process stopped by a signal can remove them
//! ([`remove_partial_files`]) before it exits.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

/// The temporary files being written, and whether the process is stopping (then no write may
/// complete any more).
static PARTIAL: Mutex<(Vec<PathBuf>, bool)> = Mutex::new((Vec::new(), false));

/// For a process about to exit on a signal: makes every write in progress fail instead of
/// appearing under its name, removes the temporary files, and waits (up to ten seconds) until the
/// writes still running have removed theirs.
pub fn remove_partial_files() {
    {
        let mut partial = PARTIAL.lock().unwrap_or_else(|e| e.into_inner());
        partial.1 = true;
        for temp in &partial.0 {
            let _ = std::fs::remove_file(temp);
        }
    }
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        if PARTIAL.lock().map_or(true, |p| p.0.is_empty()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Calls `write` with a temporary path beside `path` (same extension, so encoders that choose
/// the format by extension still do), then renames the result to `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> std::result::Result<(), String>,
) -> Result<()> {
    let temp = temporary_path(path);
    let registry = || PARTIAL.lock().unwrap_or_else(|e| e.into_inner());
    {
        let mut partial = registry();
        if partial.1 {
            return Err(stopping(path));
        }
        partial.0.push(temp.clone());
    }
    let written = write(&temp);
    // Renamed, or removed, under the registry's lock: a signal's clean-up sees either the
    // finished file or none, never the temporary one.
    let mut partial = registry();
    partial.0.retain(|p| p != &temp);
    if partial.1 {
        let _ = std::fs::remove_file(&temp);
        return Err(stopping(path));
    }
    let result = written.and_then(|()| std::fs::rename(&temp, path).map_err(|e| e.to_string()));
    result.map_err(|message| {
        let _ = std::fs::remove_file(&temp);
        Error::Output {
            path: path.to_path_buf(),
            message,
        }
    })
}

fn stopping(path: &Path) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: "the process is stopping".into(),
    }
}

/// A sibling of `path` that no other raio process writes to at the same time.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Keep the real extension last: the encoders pick the format from it.
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("tmp");
    path.with_file_name(format!(".{name}.{}.partial.{ext}", std::process::id()))
}
