//! glTF 2.0 loading (placeholder, being written).
use std::path::Path;
use crate::error::{Error, Result};
use super::Scene;
/// Loads a .gltf or .glb file.
pub fn load(path: &Path) -> Result<Scene> {
    Err(Error::file(path, "glTF loading is not written yet"))
}
