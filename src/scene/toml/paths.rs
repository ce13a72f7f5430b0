//! The rule for files a scene refers to: a relative path, inside the scene file's folder (no
//! absolute paths, no `..`), naming a file that exists.

use std::path::{Component, Path, PathBuf};

/// Resolves `relative` (the value of `what`, e.g. "[[gltf]] #1 `file`") against the folder of
/// the scene file `scene`; the message says which rule the path breaks.
pub fn resolve(scene: &Path, what: &str, relative: &str) -> Result<PathBuf, String> {
    if relative.is_empty() {
        return Err(format!("{what} is empty"));
    }
    let path = Path::new(relative);
    for component in path.components() {
        match component {
            Component::Prefix(_) | Component::RootDir => {
                return Err(format!(
                    "{what} '{relative}' is an absolute path; files must be given relative to \
                     the scene file's folder"
                ));
            }
            Component::ParentDir => {
                return Err(format!(
                    "{what} '{relative}' contains '..'; files must lie inside the scene file's \
                     folder"
                ));
            }
            Component::CurDir | Component::Normal(_) => {}
        }
    }
    let folder = scene.parent().unwrap_or(Path::new(""));
    let resolved = folder.join(path);
    if !resolved.is_file() {
        return Err(format!(
            "{what} '{relative}' does not exist (looked for {})",
            resolved.display()
        ));
    }
    Ok(resolved)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_absolute_parent_and_empty_paths() {
        let scene = Path::new("scenes/a.toml");
        assert!(
            resolve(scene, "f", "/etc/passwd")
                .unwrap_err()
                .contains("absolute")
        );
        assert!(resolve(scene, "f", "../x.glb").unwrap_err().contains(".."));
        assert!(
            resolve(scene, "f", "a/../../x.glb")
                .unwrap_err()
                .contains("..")
        );
        assert!(resolve(scene, "f", "").unwrap_err().contains("empty"));
        assert!(
            resolve(scene, "f", "missing.glb")
                .unwrap_err()
                .contains("does not exist")
        );
    }

    #[test]
    fn resolves_against_the_scene_folder() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::fs::write(dir.path().join("sub/t.png"), b"x").unwrap();
        let scene = dir.path().join("s.toml");
        assert_eq!(
            resolve(&scene, "f", "sub/t.png").unwrap(),
            dir.path().join("sub/t.png")
        );
        assert_eq!(
            resolve(&scene, "f", "./sub/t.png").unwrap(),
            dir.path().join("./sub/t.png")
        );
    }
}
