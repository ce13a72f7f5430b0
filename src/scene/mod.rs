//! The renderable scene: world-space geometry, materials, lights, cameras and render settings,
//! independent of the file format it came from.

pub mod alpha;
pub mod builtin;
mod csg;
pub mod environment_map;
pub mod gltf;
mod hit;
mod instance;
mod normals;
mod numbering;
mod posed;
pub mod shapes;
pub mod toml;

use std::path::Path;

use glam::{Vec2, Vec3, Vec4};

use crate::camera::CameraSpec;
use crate::camera::view::FRAMING_DIRECTION;
use crate::error::{Error, Result};
use crate::geometry::bounds::{Bounds, box_corners};
use crate::geometry::curved::CurvedShape;
use crate::integrator::kind::IntegratorKind;
use crate::job::limits::DEFAULT_MAX_DEPTH;
use crate::light::environment::Environment;
use crate::light::{Attenuation, Light};
use crate::material::glossy::DEFAULT_GLOSSY_SAMPLES;
use crate::material::{AlphaMode, Material, Shading};
use crate::sampler::SamplePattern;
use crate::texture::{Texture, TextureFilter};

pub use csg::CsgObject;
pub use hit::{Hit, PrimRef};
pub use instance::{Instance, Prototype, mesh_in_world};
pub use normals::averaged_vertex_normals;
pub use numbering::PrimNumbering;
pub use posed::Posed;

/// A triangle mesh in world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Name, for messages.
    pub name: String,
    /// Vertex positions, world space.
    pub positions: Vec<Vec3>,
    /// Vertex indices, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Unit vertex normals, world space; filled by [`Scene::prepare`] where shading needs them.
    pub normals: Option<Vec<Vec3>>,
    /// Texture coordinates (only kept when the material has a texture).
    pub texcoords: Option<Vec<Vec2>>,
    /// The texture coordinates of a glTF material's emissive texture (only kept when it has one).
    pub emissive_texcoords: Option<Vec<Vec2>>,
    /// The texture coordinates of a glTF material's per-hit maps (normal, occlusion,
    /// metallic-roughness...), one array per distinct TEXCOORD set and transform they use, in
    /// the order their [`crate::material::Map::texcoords`] count.
    pub map_texcoords: Vec<Vec<Vec2>>,
    /// Unit tangents (xyz, world space) with the bitangent's handedness w (B = w·(N × T)) at
    /// each triangle's three corners, for a normal-mapped glTF material.
    pub tangents: Option<Vec<[Vec4; 3]>>,
    /// Linear vertex colours multiplying the material's colours.
    pub colors: Option<Vec<Vec3>>,
    /// Vertex alphas (glTF's COLOR_0 alpha), only kept when the material reads alpha.
    pub alphas: Option<Vec<f32>>,
    /// Index into `Scene::materials`.
    pub material: usize,
}

/// An analytic sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    /// Centre, world space.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f32,
    /// Index into `Scene::materials`.
    pub material: usize,
}

/// An analytic cylinder, cone, disk or torus.
#[derive(Clone, Debug, PartialEq)]
pub struct Curved {
    /// The shape, placed in world space.
    pub shape: CurvedShape,
    /// Index into `Scene::materials`.
    pub material: usize,
}

/// An infinite plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub point: Vec3,
    /// Unit normal (the lit side).
    pub normal: Vec3,
    /// Index into `Scene::materials`.
    pub material: usize,
}

/// Render settings a scene may state; the command line overrides them.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Image width in pixels, if the scene states one.
    pub width: Option<u32>,
    /// Image height in pixels, if the scene states one.
    pub height: Option<u32>,
    /// Samples per pixel, if the scene states a number.
    pub spp: Option<u32>,
    /// Maximum number of reflection bounces.
    pub max_depth: u32,
    /// Linear colour of rays that hit nothing.
    pub background: Vec3,
    /// I_a, the ambient intensity per channel.
    pub ambient: Vec3,
    /// Distance attenuation of lights.
    pub attenuation: Attenuation,
    /// Shading method of materials that do not choose one.
    pub shading: Shading,
    /// Whether shadow rays are traced at all.
    pub shadows: bool,
    /// Sample pattern, if the scene states one.
    pub pattern: Option<SamplePattern>,
    /// Glossy reflection rays per camera-ray hit on a rough reflective material (one per hit
    /// deeper in the tree).
    pub glossy_samples: u32,
    /// Light from all around: what rays leaving the scene see (instead of `background`) and
    /// light on diffuse surfaces.
    pub environment: Option<Environment>,
    /// Adaptive anti-aliasing threshold, if the scene states one.
    pub adaptive: Option<f32>,
    /// How textures are sampled, if the scene states it.
    pub texture_filter: Option<TextureFilter>,
    /// From the scene's centre towards the eye of the view framed when it has no camera.
    pub framing_direction: Vec3,
    /// The integrator the scene asks for (`[render] integrator`), if it names one.
    pub integrator: Option<IntegratorKind>,
    /// The path integrator's sampler the scene asks for (`[render] sampler`), if it names one.
    pub sampler: Option<crate::sampler::SamplerKind>,
    /// Whether `lights` holds only the default light a glTF file without lights is given
    /// (path mode lights such a file by what it emits, or a neutral environment, instead).
    pub default_light: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            width: None,
            height: None,
            spp: None,
            max_depth: DEFAULT_MAX_DEPTH,
            background: Vec3::ZERO,
            ambient: Vec3::ZERO,
            attenuation: Attenuation::default(),
            shading: Shading::Phong,
            shadows: true,
            pattern: None,
            glossy_samples: DEFAULT_GLOSSY_SAMPLES,
            environment: None,
            adaptive: None,
            texture_filter: None,
            framing_direction: FRAMING_DIRECTION,
            integrator: None,
            sampler: None,
            default_light: false,
        }
    }
}

/// Everything the renderer needs, in world space.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Triangle meshes, world space.
    pub meshes: Vec<Mesh>,
    /// Meshes stored once in their own space, drawn by `instances`.
    pub prototypes: Vec<Prototype>,
    /// Prototypes placed in the world.
    pub instances: Vec<Instance>,
    /// Analytic spheres.
    pub spheres: Vec<Sphere>,
    /// Analytic cylinders, cones, disks and tori.
    pub curved: Vec<Curved>,
    /// CSG solids.
    pub csg: Vec<CsgObject>,
    /// Infinite planes.
    pub planes: Vec<Plane>,
    /// Materials; every primitive's material index is valid.
    pub materials: Vec<Material>,
    /// Textures referenced by materials.
    pub textures: Vec<Texture>,
    /// Light sources.
    pub lights: Vec<Light>,
    /// Cameras in file order; the first is the default.
    pub cameras: Vec<CameraSpec>,
    /// Render settings.
    pub settings: Settings,
    /// Things the loader skipped or replaced (points, lines, missing light...), for the user.
    pub warnings: Vec<String>,
}

impl Scene {
    /// Loads a scene file, choosing the format by extension (.gltf, .glb or .toml).
    pub fn load(path: &Path) -> Result<Scene> {
        Scene::load_at(path, None)
    }

    /// Loads a scene file with its animations sampled at `time` seconds (glTF files; `None`
    /// is the rest pose). TOML scenes are static: their `[[gltf]]` placements keep their rest
    /// pose, with a warning when a time is asked for.
    pub fn load_at(path: &Path, time: Option<f32>) -> Result<Scene> {
        Scene::load_chosen(path, time, None, None)
    }

    /// [`Scene::load_at`] with only `animation` (a name or index; `None`: all) playing and the
    /// material variant `variant` (a name or index; `None`: the default materials) shown.
    pub fn load_chosen(
        path: &Path,
        time: Option<f32>,
        animation: Option<&str>,
        variant: Option<&str>,
    ) -> Result<Scene> {
        let mut file = Posed::open(path)?;
        file.choose(animation, variant)?;
        file.scene_at(time, None)
    }

    /// Checks a loaded scene and prepares it for rendering; errors name `path`.
    fn finish(mut self, path: &Path) -> Result<Scene> {
        self.validate()
            .map_err(|message| Error::file(path, message))?;
        self.prepare();
        Ok(self)
    }

    /// The bounds of the finite geometry (meshes, instances, spheres and curved shapes; planes
    /// are unbounded).
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::EMPTY;
        for mesh in &self.meshes {
            for &p in &mesh.positions {
                b.grow(p);
            }
        }
        // Every instanced vertex moved as a flattened mesh's is, so the bounds (and the
        // camera framed from them) are those of the scene drawn without instancing.
        for instance in &self.instances {
            let prototype = &self.prototypes[instance.prototype];
            for mesh in &prototype.meshes {
                for &p in &mesh.positions {
                    b.grow(instance.point(p));
                }
            }
            if !prototype.curved.is_empty() || !prototype.csg.is_empty() {
                grow_by_placed_box(&mut b, instance, prototype.bounds());
            }
        }
        for s in &self.spheres {
            b.grow(s.center - Vec3::splat(s.radius));
            b.grow(s.center + Vec3::splat(s.radius));
        }
        for c in &self.curved {
            let (lo, hi) = c.shape.bounds();
            b.grow(lo);
            b.grow(hi);
        }
        self.grow_by_csg(&mut b);
        b
    }

    /// The shading method that applies to `material`.
    pub fn shading_of(&self, material: usize) -> Shading {
        self.materials[material]
            .shading
            .unwrap_or(self.settings.shading)
    }

    /// Checks every number and index the renderer relies on; the message says what is wrong.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let nmat = self.materials.len();
        self.validate_instances()?;
        let prototype_meshes = self.prototypes.iter().flat_map(|p| &p.meshes);
        for mesh in self.meshes.iter().chain(prototype_meshes) {
            validate_mesh(mesh, nmat)?;
        }
        self.validate_shapes()?;
        for m in &self.materials {
            validate_material(m, self.textures.len())?;
        }
        self.validate_lights_cameras_settings()
    }

    /// The instances' prototypes and transforms, and the primitive count, which must fit a u32.
    fn validate_instances(&self) -> std::result::Result<(), String> {
        for (i, instance) in self.instances.iter().enumerate() {
            if instance.prototype >= self.prototypes.len() {
                return Err(format!("instance {i} uses a missing prototype"));
            }
            instance.check().map_err(|e| {
                let name = &self.prototypes[instance.prototype].name;
                format!("instance {i} (of '{name}'): {e}")
            })?;
        }
        let primitives = self.primitive_count() + self.planes.len() as u64;
        if primitives >= u64::from(u32::MAX) {
            return Err(format!(
                "the scene has {primitives} primitives (instanced triangles counted per \
                 instance); at most {} are supported",
                u32::MAX - 1
            ));
        }
        Ok(())
    }

    /// The spheres, curved shapes, planes and CSG solids: finite, sized, with a material.
    fn validate_shapes(&self) -> std::result::Result<(), String> {
        let nmat = self.materials.len();
        for (i, s) in self.spheres.iter().enumerate() {
            let sized = s.center.is_finite() && s.radius.is_finite() && s.radius > 0.0;
            if s.material >= nmat || !sized {
                return Err(format!(
                    "sphere {i}: needs a finite centre, a radius > 0 and a material"
                ));
            }
        }
        let instanced = self.prototypes.iter().flat_map(|p| &p.curved);
        for (i, c) in self.curved.iter().chain(instanced).enumerate() {
            let name = c.shape.kind.name();
            if c.material >= nmat {
                return Err(format!("{name} (curved shape {i}) uses a missing material"));
            }
            c.shape
                .check()
                .map_err(|e| format!("{name} (curved shape {i}): {e}"))?;
        }
        for (i, p) in self.planes.iter().enumerate() {
            if p.material >= nmat
                || !p.point.is_finite()
                || !p.normal.is_finite()
                || p.normal.length() < 0.5
            {
                return Err(format!(
                    "plane {i}: needs a finite point, a unit normal and a material"
                ));
            }
        }
        self.validate_csg()
    }

    /// The lights, the cameras and the background and ambient colours: finite.
    fn validate_lights_cameras_settings(&self) -> std::result::Result<(), String> {
        for l in &self.lights {
            if !l.position.is_finite() || !l.direction.is_finite() || !l.intensity.is_finite() {
                return Err(format!("light '{}' has a non-finite value", l.name));
            }
        }
        for c in &self.cameras {
            if !(c.world_from_camera.is_finite() && c.znear.is_finite() && c.znear > 0.0) {
                return Err(format!(
                    "camera '{}' has a non-finite transform or near plane",
                    c.name
                ));
            }
        }
        let s = &self.settings;
        if !s.background.is_finite() || !s.ambient.is_finite() {
            return Err("the background or ambient colour is not finite".to_string());
        }
        Ok(())
    }

    /// Fills what shading needs and the file did not give: vertex normals averaged from the
    /// adjacent faces (the lecture's Gouraud step) for meshes of the lecture's model shaded
    /// smoothly (a glTF mesh without normals is flat, glTF 2.0 §3.7.2.1: its faces' own
    /// normals), and drops attributes nothing reads (texture coordinates of untextured meshes).
    pub fn prepare(&mut self) {
        let mut meshes = std::mem::take(&mut self.meshes);
        let mut prototypes = std::mem::take(&mut self.prototypes);
        let prototype_meshes = prototypes.iter_mut().flat_map(|p| &mut p.meshes);
        for mesh in meshes.iter_mut().chain(prototype_meshes) {
            self.prepare_mesh(mesh);
        }
        self.meshes = meshes;
        self.prototypes = prototypes;
    }

    /// [`Scene::prepare`] for one mesh (world or object space alike: normals are averaged
    /// where the mesh is, and moved with it).
    fn prepare_mesh(&self, mesh: &mut Mesh) {
        let material = &self.materials[mesh.material];
        let lecture = material.gltf().is_none();
        let smooth = lecture && self.shading_of(mesh.material) != Shading::Flat;
        let textured = material.base_color_texture.is_some();
        let emissive = material
            .gltf()
            .is_some_and(|m| m.emissive_texture.is_some());
        let reads_alpha = material
            .gltf()
            .is_some_and(|m| m.alpha_mode != AlphaMode::Opaque);
        if !textured {
            mesh.texcoords = None;
        }
        if !emissive {
            mesh.emissive_texcoords = None;
        }
        if !reads_alpha {
            mesh.alphas = None;
        }
        if smooth && mesh.normals.is_none() {
            mesh.normals = Some(averaged_vertex_normals(&mesh.positions, &mesh.triangles));
        }
    }

    /// Triangles (instanced ones once per instance), spheres, curved shapes and CSG leaves: what
    /// the BVH answers for.
    pub fn primitive_count(&self) -> u64 {
        let analytic = self.spheres.len() + self.curved.len() + self.csg_leaf_count();
        (self.triangle_count() + analytic) as u64 + self.instanced_primitive_count()
    }

    /// Number of triangles over the world-space meshes (instanced ones are counted by
    /// [`Scene::instanced_triangle_count`]).
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }
}

/// Grows `b` by the corners of the object-space box (lo, hi) placed by `instance`.
fn grow_by_placed_box(b: &mut Bounds, instance: &Instance, (lo, hi): (Vec3, Vec3)) {
    for corner in box_corners(lo, hi) {
        b.grow(instance.point(corner));
    }
}

/// One mesh (of the scene or of a prototype): its material among `nmat`, finite positions,
/// triangles over existing vertices, and every attribute one value a vertex (tangents one a
/// triangle), finite.
fn validate_mesh(mesh: &Mesh, nmat: usize) -> std::result::Result<(), String> {
    if mesh.material >= nmat {
        return Err(format!("mesh '{}' uses a missing material", mesh.name));
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(format!(
            "mesh '{}': vertex {i} has a non-finite position {:?}",
            mesh.name, mesh.positions[i]
        ));
    }
    let nv = mesh.positions.len();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&i) = tri.iter().find(|&&i| i as usize >= nv) {
            return Err(format!(
                "mesh '{}': triangle {t} uses vertex {i}, but there are only {nv} vertices",
                mesh.name
            ));
        }
    }
    let attribute_ok = |len: usize| len == nv;
    if let Some(n) = &mesh.normals
        && (!attribute_ok(n.len()) || n.iter().any(|v| !v.is_finite()))
    {
        return Err(format!(
            "mesh '{}': normals are missing or not finite",
            mesh.name
        ));
    }
    let bad_uvs = |uv: &[Vec2]| !attribute_ok(uv.len()) || uv.iter().any(|v| !v.is_finite());
    let bad_uv = |uv: &Option<Vec<Vec2>>| uv.as_deref().is_some_and(bad_uvs);
    if bad_uv(&mesh.texcoords)
        || bad_uv(&mesh.emissive_texcoords)
        || mesh.map_texcoords.iter().any(|uv| bad_uvs(uv))
    {
        return Err(format!(
            "mesh '{}': texture coordinates are missing or not finite",
            mesh.name
        ));
    }
    if let Some(t) = &mesh.tangents
        && (t.len() != mesh.triangles.len() || t.iter().flatten().any(|v| !v.is_finite()))
    {
        return Err(format!(
            "mesh '{}': tangents are missing or not finite",
            mesh.name
        ));
    }
    if let Some(c) = &mesh.colors
        && (!attribute_ok(c.len()) || c.iter().any(|v| !v.is_finite()))
    {
        return Err(format!(
            "mesh '{}': vertex colours are missing or not finite",
            mesh.name
        ));
    }
    if let Some(a) = &mesh.alphas
        && (!attribute_ok(a.len()) || a.iter().any(|v| !v.is_finite()))
    {
        return Err(format!(
            "mesh '{}': vertex alphas are missing or not finite",
            mesh.name
        ));
    }
    Ok(())
}

/// One material: finite coefficients, the glTF and transparent parameters in range, and
/// textures among the scene's `ntex`.
fn validate_material(m: &Material, ntex: usize) -> std::result::Result<(), String> {
    let values = [m.ambient, m.diffuse, m.specular, m.reflectivity];
    if values.iter().any(|v| !v.is_finite()) || !m.shininess.is_finite() {
        return Err(format!(
            "material '{}' has a non-finite coefficient",
            m.name
        ));
    }
    if let Some(g) = m.gltf() {
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        let valid = [g.base_color, g.specular_color, g.emission]
            .iter()
            .all(|v| v.is_finite() && v.min_element() >= 0.0)
            && [g.metallic, g.roughness, g.specular, g.transmission]
                .into_iter()
                .all(unit)
            && g.ior.is_finite()
            && g.ior >= 1.0
            && g.emissive_texture.is_none_or(|t| t < ntex)
            && g.maps.all().all(|map| map.texture < ntex)
            && [g.maps.normal, g.maps.occlusion]
                .iter()
                .flatten()
                .all(|(_, factor)| factor.is_finite());
        if !valid {
            return Err(format!(
                "material '{}': a glTF material needs finite colours ≥ 0, metallic, \
                 roughness, specular and transmission in [0, 1], ior ≥ 1, finite map \
                 scales and existing textures",
                m.name
            ));
        }
    }
    if let Some(glass) = &m.dielectric {
        let unit = |v: Vec3| v.is_finite() && v.cmpge(Vec3::ZERO).all();
        let valid = glass.ior.is_finite()
            && glass.ior > 0.0
            && unit(glass.transmission)
            && glass.transmission.max_element() <= 1.0
            && unit(glass.absorption);
        if !valid {
            return Err(format!(
                "material '{}': a transparent material needs ior > 0, transmission in [0, 1] and absorption ≥ 0",
                m.name
            ));
        }
    }
    if m.base_color_texture.is_some_and(|t| t >= ntex) {
        return Err(format!("material '{}' uses a missing texture", m.name));
    }
    Ok(())
}
