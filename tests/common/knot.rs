//! The peers' benchmark knot, generated for a test with `../shared/peers/gen_mesh.py` (Python 3
//! and numpy; CI installs numpy, so there a missing generator fails instead of skipping).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Writes `knot_{preset}.glb` into `dir`; `None` (with a note) outside CI when it cannot run.
pub fn generate_knot(dir: &Path, preset: &str) -> Option<PathBuf> {
    let shared = super::shared_scenes()?;
    let script = shared.join("../peers/gen_mesh.py");
    let out = dir.join(format!("knot_{preset}.glb"));
    let result = Command::new("python3")
        .arg(&script)
        .args(["--preset", preset, "-o"])
        .arg(&out)
        .output();
    match result {
        Ok(o) if o.status.success() => Some(out),
        other => {
            let why = format!("{} did not run: {other:?}", script.display());
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!("{why}");
            }
            eprintln!("note: {why}; skipping");
            None
        }
    }
}

/// A copy of `scene` in `dir` beside the 100k-triangle knot it places (`knot_100k.glb`).
pub fn with_generated_knot(scene: &Path, dir: &Path) -> Option<PathBuf> {
    generate_knot(dir, "100k")?;
    let copy = dir.join(scene.file_name()?);
    std::fs::copy(scene, &copy).ok()?;
    Some(copy)
}
