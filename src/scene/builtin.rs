//! The built-in default scene: `scenes/default.toml`, compiled into the binary.

use std::path::Path;

use super::Scene;

/// The text of `scenes/default.toml`.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../scenes/default.toml");

/// The scene `raio render` shows without a scene file, parsed and prepared as
/// [`Scene::load`] would.
pub fn default_scene() -> Scene {
    // The file ships with the crate and refers to no other file; the test below proves it parses.
    let mut scene = super::toml::parse(DEFAULT_SCENE_TOML, Path::new("built-in default scene"))
        .expect("the shipped default scene parses");
    scene.prepare();
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scene_parses_and_has_content() {
        let scene = default_scene();
        assert_eq!(scene.settings.width, Some(960));
        assert_eq!(scene.settings.height, Some(540));
        assert!(scene.spheres.len() >= 3);
        assert_eq!(scene.planes.len(), 1);
        assert!(!scene.meshes.is_empty());
        assert_eq!(scene.lights.len(), 2);
        assert_eq!(scene.cameras.len(), 1);
        assert!(
            scene
                .materials
                .iter()
                .any(|m| m.reflectivity.min_element() >= 0.75)
        );
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    }
}
