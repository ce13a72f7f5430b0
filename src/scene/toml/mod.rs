//! The TOML scene format (documented field by field in `scenes/README.md`): render settings, a
//! camera, materials of the lecture's model, spheres, cylinders, cones, disks, tori, Bézier
//! patches, curves, boxes, CSG solids, isosurfaces, blobs, planes, lights, inline and procedural meshes,
//! and glTF files placed with a transform.
//!
//! Every field has a default, so an empty file is an empty scene; unknown fields, non-finite
//! numbers and fields that have no effect where they are written are errors naming the file and
//! the table (with its line).

mod area_light;
mod bezier;
mod camera;
mod csg;
mod curve;
mod curved;
mod environment;
mod implicit;
mod instanced;
mod mesh;
mod objects;
mod one_or_many;
mod paths;
mod place;
mod schema;
mod settings;
mod transform;

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::error::{Error, Result};
use crate::material::Material;
use crate::scene::Scene;
use schema::Document;

pub use settings::{DEFAULT_AMBIENT, DEFAULT_ATTENUATION_K};

/// Reads and parses a `.toml` scene file; see [`parse`].
pub fn load(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("cannot read the scene file: {e}")))?;
    parse(&text, path)
}

/// Parses the text of a TOML scene. `source` names it in messages, and files it refers to are
/// resolved against `source`'s folder. The scene is validated but not prepared (that is
/// [`Scene::load`]'s last step: [`Scene::prepare`]).
pub fn parse(text: &str, source: &Path) -> Result<Scene> {
    let document: Document = ::toml::from_str(text)
        .map_err(|e| Error::file(source, e.to_string().trim_end().to_string()))?;
    let mut builder = Builder {
        source,
        text,
        scene: Scene::default(),
        materials: HashMap::new(),
        default_material: None,
        textures: HashMap::new(),
    };
    builder
        .build(document)
        .map_err(|message| Error::file(source, message))?;
    let scene = builder.scene;
    scene
        .validate()
        .map_err(|message| Error::file(source, message))?;
    Ok(scene)
}

/// The scene being assembled from a parsed file.
struct Builder<'a> {
    source: &'a Path,
    text: &'a str,
    scene: Scene,
    /// Material names → indices.
    materials: HashMap<String, usize>,
    /// The implicit material of primitives that name none, once one needs it.
    default_material: Option<usize>,
    /// Resolved texture paths → indices, so a file is decoded once.
    textures: HashMap<PathBuf, usize>,
}

impl Builder<'_> {
    fn build(&mut self, d: Document) -> std::result::Result<(), String> {
        self.scene.settings = settings::settings(d.render)?;
        if let Some(t) = d.environment {
            self.scene.settings.environment = Some(self.environment(t)?);
        }
        for (i, t) in d.material.into_iter().enumerate() {
            self.material_table(i + 1, t)?;
        }
        let cameras = d.camera.map(|c| c.0).unwrap_or_default();
        let single = cameras.len() == 1;
        for (i, t) in cameras.into_iter().enumerate() {
            let (what, name) = if single {
                ("[camera]".to_string(), "camera".to_string())
            } else {
                (
                    format!("[[camera]] #{}", i + 1),
                    format!("camera {}", i + 1),
                )
            };
            let spec = camera::camera(t, &what, name)?;
            self.scene.cameras.push(spec);
        }
        for (i, t) in d.sphere.into_iter().enumerate() {
            self.sphere(i + 1, t)?;
        }
        for (i, t) in d.cylinder.into_iter().enumerate() {
            self.cylinder(i + 1, t)?;
        }
        for (i, t) in d.cone.into_iter().enumerate() {
            self.cone(i + 1, t)?;
        }
        for (i, t) in d.disk.into_iter().enumerate() {
            self.disk(i + 1, t)?;
        }
        for (i, t) in d.torus.into_iter().enumerate() {
            self.torus(i + 1, t)?;
        }
        for (i, t) in d.bezier_patch.into_iter().enumerate() {
            self.maybe_arrayed("bezier_patch", i + 1, t, Builder::bezier_patch)?;
        }
        for (i, t) in d.curve.into_iter().enumerate() {
            self.maybe_arrayed("curve", i + 1, t, Builder::curve)?;
        }
        for (i, t) in d.boxes.into_iter().enumerate() {
            self.cuboid(i + 1, t)?;
        }
        for (i, t) in d.csg.into_iter().enumerate() {
            self.maybe_arrayed("csg", i + 1, t, Builder::csg)?;
        }
        for (i, t) in d.isosurface.into_iter().enumerate() {
            self.maybe_arrayed("isosurface", i + 1, t, |b, i, t| {
                b.lone_solid("isosurface", i, t)
            })?;
        }
        for (i, t) in d.blob.into_iter().enumerate() {
            self.maybe_arrayed("blob", i + 1, t, |b, i, t| b.lone_solid("blob", i, t))?;
        }
        for (i, t) in d.plane.into_iter().enumerate() {
            self.plane(i + 1, t)?;
        }
        for (i, t) in d.light.into_iter().enumerate() {
            self.light(i + 1, t)?;
        }
        for (i, t) in d.mesh.into_iter().enumerate() {
            self.mesh(i + 1, t)?;
        }
        for (i, t) in d.gltf.into_iter().enumerate() {
            self.place_gltf(i + 1, t)?;
        }
        Ok(())
    }

    /// "[[table]] #index 'name' (line N)" for messages.
    fn label(&self, table: &str, index: usize, name: Option<&str>, span: Range<usize>) -> String {
        let line = self.text[..span.start.min(self.text.len())]
            .matches('\n')
            .count()
            + 1;
        match name {
            Some(name) => format!("[[{table}]] #{index} '{name}' (line {line})"),
            None => format!("[[{table}]] #{index} (line {line})"),
        }
    }

    /// The index of the material `name`, or of the implicit default material for `None`.
    fn material_index(
        &mut self,
        what: &str,
        name: Option<&str>,
    ) -> std::result::Result<usize, String> {
        match name {
            Some(name) => self.materials.get(name).copied().ok_or_else(|| {
                let mut known: Vec<&str> = self.materials.keys().map(String::as_str).collect();
                known.sort_unstable();
                let known = if known.is_empty() {
                    "none is defined".to_string()
                } else {
                    format!("defined: {}", known.join(", "))
                };
                format!("{what}: unknown material '{name}' ({known})")
            }),
            None => Ok(*self.default_material.get_or_insert_with(|| {
                self.scene.materials.push(Material::default());
                self.scene.materials.len() - 1
            })),
        }
    }
}

/// An error when `present`: the field has no effect here, and `why` says where it does.
fn reject(what: &str, field: &str, present: bool, why: &str) -> std::result::Result<(), String> {
    if present {
        Err(format!("{what}: `{field}` has no effect here: {why}"))
    } else {
        Ok(())
    }
}

/// `v` when every component is ≥ 0.
fn non_negative(what: &str, field: &str, v: Vec3) -> std::result::Result<Vec3, String> {
    if v.min_element() < 0.0 {
        Err(format!(
            "{what}: `{field}` must not be negative, found {:?}",
            v.to_array()
        ))
    } else {
        Ok(v)
    }
}

/// `x` when it is > 0.
fn positive(what: &str, field: &str, x: f32) -> std::result::Result<f32, String> {
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{what}: `{field}` must be > 0, found {x}"))
    }
}

/// `v` normalised; a zero vector is an error.
fn unit(what: &str, field: &str, v: Vec3) -> std::result::Result<Vec3, String> {
    v.try_normalize()
        .ok_or_else(|| format!("{what}: `{field}` must not be the zero vector"))
}
