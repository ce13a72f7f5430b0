//! The built-in default scene (placeholder, being written).
use super::Scene;
/// The scene `raio render` shows without a scene file.
pub fn default_scene() -> Scene {
    Scene::default()
}
