//! glTF 2.0 loading (.gltf with external or embedded data, and .glb): the default scene in world
//! space, a mesh that several nodes use stored once and instanced.
//!
//! What is read: the default scene's node tree (TRS or matrix transforms), triangle primitives
//! (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) with POSITION, NORMAL, the base-colour and emissive
//! textures' TEXCOORD sets (through KHR_texture_transform) and COLOR_0, the spec's materials
//! (see `materials.rs`), cameras and KHR_lights_punctual lights, and node animations sampled at a
//! given time (the rest pose without one), morph targets and skins (see `deform/`). Points and
//! lines are skipped with a warning. Nothing here panics on a malformed file: every problem becomes an error that
//! names the file.

mod accessor;
mod animation;
mod buffers;
mod cameras;
mod deform;
mod diffuse_transmission;
mod dispersion;
mod document;
mod draco;
mod glb;
mod graph;
mod images;
mod ktx2;
mod layers;
mod lights;
pub(super) mod materials;
mod meshopt;
mod primitives;
mod tangents;
mod triangles;
mod uri;
mod variants;

pub use lights::add_default_light;

use std::path::{Path, PathBuf};

use glam::Vec3;
use gltf::json;

use super::{Scene, Settings};
use crate::camera::CameraSpec;
use crate::camera::view::GLTF_FRAMING_DIRECTION;
use crate::error::{Error, Result};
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
    Posable::open(path)?.scene_at(time, None)
}

/// A glTF file read and decoded once — its document, buffers (Draco decoded) and, after the
/// first scene, its materials and textures — to be posed at one time after another (`--frames`)
/// without reading it again. The scene of each time is the one [`load`] gives for it.
pub struct Posable {
    /// The file, for messages.
    path: PathBuf,
    /// The scene file's name, to prefix warnings.
    file_name: String,
    /// The folder relative URIs are resolved against.
    dir: PathBuf,
    /// The validated glTF document.
    root: json::Root,
    /// The buffers' bytes.
    buffers: buffers::Buffers,
    /// The glTF image of each glTF texture (`None`: none raio decodes).
    texture_images: Vec<Option<images::TextureImage>>,
    /// What reading the document found to warn about.
    warnings: Vec<String>,
    /// The materials and textures converted so far, with the caches that index them.
    converted: Converted,
    /// The animation channels, read when a time is first asked for.
    channels: Option<animation::Channels>,
    /// The one animation that plays (`None`: all of them together).
    animation: Option<usize>,
    /// The KHR_materials_variants variant shown (`None`: the file's default materials).
    variant: Option<usize>,
}

/// Materials and textures as a [`Loader`] converts them, kept from one scene to the next.
#[derive(Default)]
struct Converted {
    /// Scene material index by (glTF material index or `None` for the default, textured).
    material_cache: Vec<((Option<usize>, materials::Textured), usize)>,
    /// Scene texture index by (glTF texture index, decoded from sRGB).
    texture_cache: Vec<((usize, bool), usize)>,
    /// Scene texture index by (image, sRGB, wrap u, wrap v, filter): decoded texels are reused.
    image_cache: Vec<(images::ImageKey, usize)>,
}

impl Posable {
    /// Reads, parses and validates the file, and loads its buffers. Every failure is an
    /// [`Error::File`] naming `path`.
    pub fn open(path: &Path) -> Result<Posable> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
        open_bytes(path, &bytes).map_err(|message| Error::file(path, message))
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Plays animation `wanted` alone (its name, or its index in the file) instead of all of
    /// them together (`None`: all together again); an error names the file's animations when
    /// there is no such one.
    pub fn choose_animation(&mut self, wanted: Option<&str>) -> Result<()> {
        let names: Vec<Option<String>> = self
            .root
            .animations
            .iter()
            .map(|a| a.name.clone())
            .collect();
        self.animation = self.pick("animation", &names, wanted)?;
        self.channels = None;
        Ok(())
    }

    /// Shows the KHR_materials_variants variant `wanted` (its name, or its index in the file;
    /// `None`: the file's default materials); an error names the file's variants when there is
    /// no such one.
    pub fn choose_variant(&mut self, wanted: Option<&str>) -> Result<()> {
        let names = variants::names(&self.root).map_err(|m| Error::file(&self.path, m))?;
        // The converted materials stay: they are keyed by the file's material index.
        self.variant = self.pick("material variant", &names, wanted)?;
        Ok(())
    }

    /// The index of `wanted` among `names` (a name, else an index), `None` for `None`; an error
    /// listing them (`kind` says what they are) where none matches.
    fn pick(
        &self,
        kind: &str,
        names: &[Option<String>],
        wanted: Option<&str>,
    ) -> Result<Option<usize>> {
        let Some(wanted) = wanted else {
            return Ok(None);
        };
        let by_name = names.iter().position(|n| n.as_deref() == Some(wanted));
        let by_index = wanted.parse::<usize>().ok().filter(|&i| i < names.len());
        if let Some(index) = by_name.or(by_index) {
            return Ok(Some(index));
        }
        let listed: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, name)| match name {
                Some(name) => format!("{i} '{name}'"),
                None => i.to_string(),
            })
            .collect();
        let listed = if listed.is_empty() {
            "it has none".to_string()
        } else {
            format!("it has {}", listed.join(", "))
        };
        Err(Error::file(
            &self.path,
            format!("no {kind} '{wanted}' ({listed})"),
        ))
    }

    /// The warning for a file whose several animations all play at `time` together.
    fn animations_warning(&self) -> Option<String> {
        let animations = &self.root.animations;
        if self.animation.is_some() || animations.len() < 2 {
            return None;
        }
        let names: Vec<String> = animations
            .iter()
            .enumerate()
            .map(|(i, a)| a.name.clone().unwrap_or_else(|| i.to_string()))
            .collect();
        Some(format!(
            "{} animations ({}) play together: --animation NAME plays one",
            animations.len(),
            names.join(", ")
        ))
    }

    /// The scene at `time` (`None`: the rest pose). `previous`, a scene this file gave before,
    /// lends its materials and textures, which do not change with time; without it they are
    /// converted again.
    pub fn scene_at(&mut self, time: Option<f32>, previous: Option<Scene>) -> Result<Scene> {
        let mut scene = Scene {
            settings: settings(),
            ..Scene::default()
        };
        let first = previous.is_none();
        let converted = match previous {
            Some(previous) => {
                scene.materials = previous.materials;
                scene.textures = previous.textures;
                std::mem::take(&mut self.converted)
            }
            None => Converted::default(),
        };
        let mut loader = Loader {
            file_name: self.file_name.clone(),
            dir: self.dir.clone(),
            root: &self.root,
            buffers: &self.buffers,
            scene,
            material_cache: converted.material_cache,
            texture_images: self.texture_images.clone(),
            texture_cache: converted.texture_cache,
            image_cache: converted.image_cache,
            predecoded: Vec::new(),
            variant: self.variant,
        };
        for w in &self.warnings {
            loader.warn(w);
        }
        if first {
            // The textures come from `previous` otherwise: nothing is decoded again.
            loader.predecode();
        }
        let built = match time {
            Some(t) => {
                if self.channels.is_none() {
                    let root = &self.root;
                    let targets = |node: usize| {
                        let mesh = root.nodes.get(node)?.mesh?;
                        root.meshes.get(mesh.value()).map(deform::target_count)
                    };
                    let read =
                        animation::Channels::read(root, &self.buffers, self.animation, targets)
                            .map_err(|message| Error::file(&self.path, message))?;
                    self.channels = Some(read);
                }
                if let Some(warning) = self.animations_warning() {
                    loader.warn(warning);
                }
                let channels = self.channels.as_ref().map(|c| (c, t));
                loader.build(channels)
            }
            None => loader.build(None),
        };
        self.converted = Converted {
            material_cache: loader.material_cache,
            texture_cache: loader.texture_cache,
            image_cache: loader.image_cache,
        };
        built.map_err(|message| Error::file(&self.path, message))?;
        Ok(loader.scene)
    }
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
    buffers: &'a buffers::Buffers,
    /// The scene being built.
    scene: Scene,
    /// Scene material index by (glTF material index or `None` for the default, textured).
    material_cache: Vec<((Option<usize>, materials::Textured), usize)>,
    /// The glTF image of each glTF texture (`None`: none raio decodes).
    texture_images: Vec<Option<images::TextureImage>>,
    /// Scene texture index by (glTF texture index, decoded from sRGB).
    texture_cache: Vec<((usize, bool), usize)>,
    /// Scene texture index by (image, sRGB, wrap u, wrap v, filter): decoded texels are reused.
    image_cache: Vec<(images::ImageKey, usize)>,
    /// Images decoded ahead of use, by (image, sRGB), until a texture takes them.
    predecoded: Vec<((usize, bool), Res<Texture>)>,
    /// The KHR_materials_variants variant shown (`None`: the default materials).
    variant: Option<usize>,
}

impl Loader<'_> {
    /// Records a warning, prefixed with the file's name.
    fn warn(&mut self, message: impl std::fmt::Display) {
        self.scene
            .warnings
            .push(format!("{}: {message}", self.file_name));
    }
}

fn open_bytes(path: &Path, bytes: &[u8]) -> Res<Posable> {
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
    let (mut root, mut warnings) = document::parse(json_bytes)?;
    uri::check_all(&root)?;
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut buffers = buffers::load(&root, &dir, bin)?;
    draco::decode_primitives(&mut root, &mut buffers)?;
    let (texture_images, texture_warnings) = images::texture_images(&root);
    warnings.extend(texture_warnings);
    Ok(Posable {
        path: path.to_path_buf(),
        file_name: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string()),
        dir,
        root,
        buffers,
        texture_images,
        warnings,
        converted: Converted::default(),
        channels: None,
        animation: None,
        variant: None,
    })
}

impl Loader<'_> {
    /// Walks the default scene — posed by `animation`'s channels at its time when given — and
    /// converts every mesh, camera and light on its nodes, in node order, then adds what the
    /// file lacks (a light).
    fn build(&mut self, animation: Option<(&animation::Channels, f32)>) -> Res<()> {
        let root = self.root;
        let (poses, animated_weights) = match animation {
            Some((channels, t)) => {
                for w in &channels.warnings {
                    self.warn(w);
                }
                let count = root.nodes.len();
                (
                    animation::pose(&channels.moves, count, t),
                    animation::weights(&channels.weights, count, t),
                )
            }
            None => (Vec::new(), Vec::new()),
        };
        let (world, warnings) = graph::world_transforms(root, &poses)?;
        for w in warnings {
            self.warn(w);
        }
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
            let Some(node_world) = world.get(index).copied().flatten() else {
                continue;
            };
            if let Some(mesh) = node.mesh {
                let mesh = mesh.value();
                let animated = animated_weights.get(index).and_then(|w| w.as_deref());
                match self.deformation(index, mesh, animated, &world)? {
                    Some(deform) => self.add_mesh(index, mesh, node_world, Some(&deform))?,
                    None if uses.get(mesh).is_some_and(|&n| n > 1) => {
                        self.add_instance(index, mesh, node_world, &mut prototypes)?
                    }
                    None => self.add_mesh(index, mesh, node_world, None)?,
                }
            }
            if let Some(camera) = node.camera {
                let spec = cameras::camera_spec(root, index, camera.value(), node_world)?;
                self.add_camera(spec);
            }
            let light = node
                .extensions
                .as_ref()
                .and_then(|e| e.khr_lights_punctual.as_ref());
            if let Some(light) = light {
                let l = light.light.value();
                match lights::light(root, index, l, node_world)? {
                    Some(light) => self.scene.lights.push(light),
                    None => self.warn(format!(
                        "{} uses light {l}, whose type raio does not know: skipped",
                        graph::node_label(root, index)
                    )),
                }
            }
        }
        if self.scene.lights.is_empty() {
            add_default_light(&mut self.scene);
            self.warn(NO_LIGHTS_WARNING);
        }
        if self.scene.meshes.is_empty() && self.scene.instances.is_empty() {
            self.warn("the default scene has no triangles to render");
        }
        Ok(())
    }

    /// How node `node` deforms glTF mesh `mesh` (`animated`: its weights at this frame, if
    /// animated; `world`: every node's world transform): `None` when it does not (no skin, and
    /// every morph weight zero), so the mesh may be instanced.
    fn deformation(
        &self,
        node: usize,
        mesh: usize,
        animated: Option<&[f32]>,
        world: &[Option<glam::Mat4>],
    ) -> Res<Option<deform::Deform>> {
        let root = self.root;
        let Some(json) = root.meshes.get(mesh) else {
            // add_mesh names the missing mesh.
            return Ok(None);
        };
        let weights = deform::node_weights(root, node, json, animated)?;
        let skin = root.nodes.get(node).and_then(|n| n.skin);
        let joints = match skin {
            Some(skin) => Some(deform::joint_matrices(
                root,
                self.buffers,
                skin.value(),
                world,
            )?),
            None => None,
        };
        if joints.is_none() && weights.iter().all(|&w| w == 0.0) {
            return Ok(None);
        }
        let node_world = world.get(node).copied().flatten().unwrap_or_default();
        Ok(Some(deform::Deform {
            weights,
            joints,
            node_world,
        }))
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
