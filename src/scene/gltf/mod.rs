//! glTF 2.0 loading (.gltf with external or embedded data, and .glb): the default scene in world
//! space, a mesh that several nodes use stored once and instanced.
//!
//! What is read: the default scene's node tree (TRS or matrix transforms), triangle primitives
//! (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) with POSITION, NORMAL, the base-colour and emissive
//! textures' TEXCOORD sets (through KHR_texture_transform) and COLOR_0, the spec's materials
//! (see `materials.rs`), cameras and KHR_lights_punctual lights, and node animations sampled at a
//! given time (the rest pose without one). What is not used yet: skins and morph targets, normal
//! and occlusion maps, alpha. Points and lines are skipped with a warning. Nothing here panics on a malformed file: every problem becomes an error that
//! names the file.

mod accessor;
mod animation;
mod buffers;
mod cameras;
mod document;
mod draco;
mod glb;
mod graph;
mod images;
mod lights;
pub(super) mod materials;
mod meshopt;
mod primitives;
mod tangents;
mod uri;

use std::path::{Path, PathBuf};

use glam::Vec3;
use gltf::json;

use super::{Scene, Settings};
use crate::camera::CameraSpec;
use crate::camera::view::{GLTF_FRAMING_DIRECTION, framing_camera_along};
use crate::error::{Error, Result};
use crate::job::limits::DEFAULT_ASPECT;
use crate::light::Attenuation;
use crate::material::Shading;
use crate::texture::Texture;

/// The result type inside the loader: the message is later prefixed with the file's path.
type Res<T> = std::result::Result<T, String>;

/// The warning of a file that has no lights (the loader then adds the default light).
pub const NO_LIGHTS_WARNING: &str = "no lights in file: added the default light (a key light over \
                                     the viewer's shoulder and a uniform ambient radiance)";

/// Loads a .gltf or .glb file: the default scene (or scene 0) in world space, with a default
/// light when the file has none; in its rest pose, or with its animations sampled at `time`
/// seconds. Every failure is an [`Error::File`] naming `path`.
pub fn load(path: &Path, time: Option<f32>) -> Result<Scene> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    load_bytes(path, &bytes, time).map_err(|message| Error::file(path, message))
}

/// Everything the conversion steps share: the document, its buffers and the scene being built.
struct Loader<'a> {
    /// The scene file's name, to prefix warnings.
    file_name: String,
    /// The folder relative URIs are resolved against.
    dir: PathBuf,
    /// The validated glTF document.
    root: &'a json::Root,
    /// The buffers' bytes.
    buffers: buffers::Buffers,
    /// The scene being built.
    scene: Scene,
    /// Scene material index by (glTF material index or `None` for the default, textured).
    material_cache: Vec<((Option<usize>, materials::Textured), usize)>,
    /// The glTF image of each glTF texture (`None`: none raio decodes).
    texture_images: Vec<Option<usize>>,
    /// Scene texture index by (glTF texture index, decoded from sRGB).
    texture_cache: Vec<((usize, bool), usize)>,
    /// Scene texture index by (image, sRGB, wrap u, wrap v, filter): decoded texels are reused.
    image_cache: Vec<(images::ImageKey, usize)>,
    /// Images decoded ahead of use, by (image, sRGB), until a texture takes them.
    predecoded: Vec<((usize, bool), Res<Texture>)>,
}

impl Loader<'_> {
    /// Records a warning, prefixed with the file's name.
    fn warn(&mut self, message: impl std::fmt::Display) {
        self.scene
            .warnings
            .push(format!("{}: {message}", self.file_name));
    }
}

fn load_bytes(path: &Path, bytes: &[u8], time: Option<f32>) -> Res<Scene> {
    if bytes.is_empty() {
        return Err("the file is empty".to_string());
    }
    let is_glb_name = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") || is_glb_name {
        let container = glb::parse(bytes)?;
        (container.json, container.bin)
    } else {
        (bytes, None)
    };
    let (mut root, warnings) = document::parse(json_bytes)?;
    uri::check_all(&root)?;
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut buffers = buffers::load(&root, &dir, bin)?;
    draco::decode_primitives(&mut root, &mut buffers)?;
    let (texture_images, texture_warnings) = images::texture_images(&root);

    let mut loader = Loader {
        file_name: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string()),
        dir,
        root: &root,
        buffers,
        scene: Scene::default(),
        material_cache: Vec::new(),
        texture_images,
        texture_cache: Vec::new(),
        image_cache: Vec::new(),
        predecoded: Vec::new(),
    };
    loader.scene.settings = settings();
    for w in warnings.into_iter().chain(texture_warnings) {
        loader.warn(w);
    }
    loader.predecode();
    loader.build(time)?;
    Ok(loader.scene)
}

impl Loader<'_> {
    /// Walks the default scene — posed at `time` when given — and converts every mesh, camera
    /// and light on its nodes, in node order, then adds what the file lacks (a light).
    fn build(&mut self, time: Option<f32>) -> Res<()> {
        let poses = match time {
            Some(t) => {
                let mut warnings = Vec::new();
                let channels = animation::channels(self.root, &self.buffers, &mut warnings)?;
                if !self.root.skins.is_empty() {
                    warnings.push(format!(
                        "{} skin(s) are not applied: skinned meshes keep their bind pose",
                        self.root.skins.len()
                    ));
                }
                for w in warnings {
                    self.warn(w);
                }
                animation::pose(&channels, self.root.nodes.len(), t)
            }
            None => Vec::new(),
        };
        let (world, warnings) = graph::world_transforms(self.root, &poses)?;
        for w in warnings {
            self.warn(w);
        }
        let root = self.root;
        // Meshes that several rendered nodes use are stored once and instanced.
        let mut uses = vec![0usize; root.meshes.len()];
        for (index, node) in root.nodes.iter().enumerate() {
            if let (Some(Some(_)), Some(mesh)) = (world.get(index), node.mesh)
                && let Some(count) = uses.get_mut(mesh.value())
            {
                *count += 1;
            }
        }
        let mut prototypes = vec![None; root.meshes.len()];
        for (index, node) in root.nodes.iter().enumerate() {
            let Some(world) = world.get(index).copied().flatten() else {
                continue;
            };
            if let Some(mesh) = node.mesh {
                let mesh = mesh.value();
                if uses.get(mesh).is_some_and(|&n| n > 1) {
                    self.add_instance(index, mesh, world, &mut prototypes)?;
                } else {
                    self.add_mesh(index, mesh, world)?;
                }
            }
            if let Some(camera) = node.camera {
                let spec = cameras::camera_spec(root, index, camera.value(), world)?;
                self.add_camera(spec);
            }
            let light = node
                .extensions
                .as_ref()
                .and_then(|e| e.khr_lights_punctual.as_ref());
            if let Some(light) = light {
                let light = lights::light(root, index, light.light.value(), world)?;
                self.scene.lights.push(light);
            }
        }
        if self.scene.lights.is_empty() {
            let view = match self.scene.cameras.first() {
                Some(camera) => camera.world_from_camera,
                None => {
                    let bounds = self.scene.bounds();
                    framing_camera_along(&bounds, DEFAULT_ASPECT, GLTF_FRAMING_DIRECTION)
                        .world_from_camera
                }
            };
            self.scene.lights.push(lights::default_light(&view));
            self.scene.settings.default_light = true;
            self.scene.settings.ambient = Vec3::splat(lights::DEFAULT_AMBIENT);
            self.warn(NO_LIGHTS_WARNING);
        }
        if self.scene.meshes.is_empty() && self.scene.instances.is_empty() {
            self.warn("the default scene has no triangles to render");
        }
        Ok(())
    }

    /// Adds a camera, making its name unique so that `--camera NAME` can choose it.
    fn add_camera(&mut self, mut spec: CameraSpec) {
        let taken = |name: &str, cameras: &[CameraSpec]| cameras.iter().any(|c| c.name == name);
        if taken(&spec.name, &self.scene.cameras) {
            let base = spec.name.clone();
            let mut k = 2;
            while taken(&format!("{base} #{k}"), &self.scene.cameras) {
                k += 1;
            }
            spec.name = format!("{base} #{k}");
        }
        self.scene.cameras.push(spec);
    }
}

/// Render settings for glTF scenes: physical units (lights in candela and lux, 1/d² falloff), no
/// ambient term, a dark grey background so that silhouettes show.
fn settings() -> Settings {
    Settings {
        background: Vec3::splat(0.05),
        ambient: Vec3::ZERO,
        attenuation: Attenuation::InverseSquare,
        shading: Shading::Phong,
        framing_direction: GLTF_FRAMING_DIRECTION,
        ..Settings::default()
    }
}
