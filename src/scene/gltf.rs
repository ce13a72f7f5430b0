//! glTF 2.0 loading (placeholder, being written).
use super::Scene;
use crate::error::{Error, Result};
use std::path::Path;
/// Loads a .gltf or .glb file.
pub fn load(path: &Path) -> Result<Scene> {
    Err(Error::file(path, "glTF loading is not written yet"))
}
