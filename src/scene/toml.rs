//! The TOML scene format (placeholder, being written).
use std::path::Path;
use crate::error::{Error, Result};
use super::Scene;
/// Loads a .toml scene.
pub fn load(path: &Path) -> Result<Scene> {
    Err(Error::file(path, "TOML loading is not written yet"))
}
