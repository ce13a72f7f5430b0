//! A scene file opened once to be posed at one time after another: [`Posed`], the glTF file's
//! document kept decoded, or a TOML scene's path (static, loaded again).

use std::path::Path;

use super::{Scene, gltf, toml};
use crate::error::{Error, Result};

/// A scene file opened once to be loaded at one time after another (`--frames`): a glTF file is
/// read and decoded once and posed again for each time ([`gltf::Posable`]); a TOML scene is
/// loaded again (it is static, and cheap).
pub enum Posed {
    /// A .gltf or .glb file (boxed: it holds the whole document).
    Gltf(Box<gltf::Posable>),
    /// A .toml scene.
    Toml(std::path::PathBuf),
}

impl Posed {
    /// Opens a scene file, choosing the format by extension (.gltf, .glb or .toml).
    pub fn open(path: &Path) -> Result<Posed> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match ext.as_str() {
            "gltf" | "glb" => Ok(Posed::Gltf(Box::new(gltf::Posable::open(path)?))),
            "toml" => Ok(Posed::Toml(path.to_path_buf())),
            _ => Err(Error::file(
                path,
                "unknown scene format: expected a .gltf, .glb or .toml file",
            )),
        }
    }

    /// Plays glTF animation `animation` (a name, or an index in the file) alone instead of all
    /// of a file's animations together (`None`: all of them), and shows its KHR_materials_variants
    /// variant `variant` (a name or an index; `None`: the file's default materials). A TOML
    /// scene has neither to choose from: an error names what was asked for.
    pub fn choose(&mut self, animation: Option<&str>, variant: Option<&str>) -> Result<()> {
        match self {
            Posed::Gltf(file) => {
                file.choose_animation(animation)?;
                file.choose_variant(variant)
            }
            Posed::Toml(path) => match (animation, variant) {
                (None, None) => Ok(()),
                (Some(wanted), _) => Err(Error::file(
                    path,
                    format!("a TOML scene is static: it has no animation '{wanted}' to play"),
                )),
                (None, Some(wanted)) => Err(Error::file(
                    path,
                    format!(
                        "a TOML scene has no material variants: it has no variant '{wanted}' \
                         to show (KHR_materials_variants is a glTF extension)"
                    ),
                )),
            },
        }
    }

    /// The scene at `time` (`None`: the rest pose), checked and prepared for rendering;
    /// `previous`, a scene this file gave before, lends what does not change with time (a glTF
    /// file's materials and textures).
    pub fn scene_at(&mut self, time: Option<f32>, previous: Option<Scene>) -> Result<Scene> {
        match self {
            Posed::Gltf(file) => file.scene_at(time, previous)?.finish(file.path()),
            Posed::Toml(path) => {
                let mut scene = toml::load(path)?;
                if time.is_some() {
                    scene.warnings.push(format!(
                        "{}: a TOML scene is static: --time does not animate its [[gltf]] placements",
                        path.display()
                    ));
                }
                scene.finish(path)
            }
        }
    }
}
