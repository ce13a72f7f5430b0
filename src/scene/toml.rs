//! The TOML scene format (placeholder, being written).
use super::Scene;
use crate::error::{Error, Result};
use std::path::Path;
/// Loads a .toml scene.
pub fn load(path: &Path) -> Result<Scene> {
    Err(Error::file(path, "TOML loading is not written yet"))
}
