//! Writing a file so that it appears under its name only once it is complete: the bytes go to a
//! temporary sibling that no other raio process writes to, which is then renamed; on failure the
//! temporary file is removed, so a failed run leaves nothing behind.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Calls `write` with a temporary path beside `path` (same extension, so encoders that choose
/// the format by extension still do), then renames the result to `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> std::result::Result<(), String>,
) -> Result<()> {
    let temp = temporary_path(path);
    let result =
        write(&temp).and_then(|()| std::fs::rename(&temp, path).map_err(|e| e.to_string()));
    result.map_err(|message| {
        let _ = std::fs::remove_file(&temp);
        Error::Output {
            path: path.to_path_buf(),
            message,
        }
    })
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
