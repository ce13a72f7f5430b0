//! The TOML scene file as serde sees it: one struct per table, every field optional (defaults are
//! applied when the tables are turned into a [`Scene`](crate::scene::Scene)) and unknown fields
//! rejected, so a typo is an error with its line and column. The fields are the keys documented in
//! `scenes/README.md`.

use std::fmt;

use glam::Vec3;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

pub use super::one_or_many::OneOrMany;
use crate::material::Shading;
use crate::sampler::SamplePattern;

/// A finite number: TOML's `nan` and `inf` literals, and values beyond the range of `f32`, are
/// rejected where they are read, so the message points at them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f32);

fn finite<E: de::Error>(v: f64) -> Result<f32, E> {
    if !v.is_finite() {
        return Err(E::custom(format!(
            "expected a finite number, found {v} (nan and inf are not allowed in scene files)"
        )));
    }
    let single = v as f32;
    if !single.is_finite() {
        return Err(E::custom(format!("the number {v} is too large")));
    }
    Ok(single)
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Num, D::Error> {
        finite(f64::deserialize(d)?).map(Num)
    }
}

/// A triple of finite numbers; `[x, y, z]` in the file.
pub type Xyz = [Num; 3];

/// The `Vec3` of a triple.
pub fn vec3(v: Xyz) -> Vec3 {
    Vec3::new(v[0].0, v[1].0, v[2].0)
}

/// A colour or scale: either one number (grey, uniform) or an `[r, g, b]` / `[x, y, z]` array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triple(pub Vec3);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Triple, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Triple;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an array of three numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Triple, E> {
                finite(v).map(|x| Triple(Vec3::splat(x)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Triple, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Triple, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Triple, A::Error> {
                let mut out = [0.0; 3];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element::<Num>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?
                        .0;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Triple(Vec3::from_array(out)))
            }
        }
        d.deserialize_any(V)
    }
}

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Document {
    /// `[render]`.
    pub render: Option<RenderTable>,
    /// `[environment]`.
    pub environment: Option<EnvironmentTable>,
    /// `[camera]` or `[[camera]]`.
    pub camera: Option<OneOrMany<CameraTable>>,
    /// `[[material]]`.
    pub material: Vec<Spanned<MaterialTable>>,
    /// `[[sphere]]`.
    pub sphere: Vec<Spanned<SphereTable>>,
    /// `[[cylinder]]`.
    pub cylinder: Vec<Spanned<CylinderTable>>,
    /// `[[cone]]`.
    pub cone: Vec<Spanned<ConeTable>>,
    /// `[[disk]]`.
    pub disk: Vec<Spanned<DiskTable>>,
    /// `[[torus]]`.
    pub torus: Vec<Spanned<TorusTable>>,
    /// `[[bezier_patch]]`.
    pub bezier_patch: Vec<Spanned<BezierPatchTable>>,
    /// `[[curve]]`.
    pub curve: Vec<Spanned<CurveTable>>,
    /// `[[box]]`.
    #[serde(rename = "box")]
    pub boxes: Vec<Spanned<BoxTable>>,
    /// `[[csg]]`.
    pub csg: Vec<Spanned<CsgTable>>,
    /// `[[isosurface]]`.
    pub isosurface: Vec<Spanned<IsosurfaceTable>>,
    /// `[[blob]]`.
    pub blob: Vec<Spanned<BlobTable>>,
    /// `[[plane]]`.
    pub plane: Vec<Spanned<PlaneTable>>,
    /// `[[light]]`.
    pub light: Vec<Spanned<LightTable>>,
    /// `[[mesh]]`.
    pub mesh: Vec<Spanned<MeshTable>>,
    /// `[[gltf]]`.
    pub gltf: Vec<Spanned<GltfTable>>,
}

/// `array = { count = [nx, ny, nz], spacing = [dx, dy, dz] }` of a `[[gltf]]`, `[[bezier_patch]]`,
/// `[[curve]]`, `[[csg]]`, `[[isosurface]]` or `[[blob]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArrayTable {
    pub count: [u32; 3],
    pub spacing: Option<Xyz>,
}

/// The `attenuation` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AttenuationName {
    /// 1/(r + K), r the distance from the viewer.
    Lecture,
    /// 1/d², d the distance from the light.
    InverseSquare,
    /// No falloff.
    None,
}

/// `[environment]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvironmentTable {
    pub color: Option<Triple>,
    pub file: Option<String>,
    pub intensity: Option<Num>,
    pub rotate: Option<Num>,
    pub samples: Option<u32>,
}

/// `[render]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderTable {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub background: Option<Triple>,
    pub ambient: Option<Triple>,
    pub attenuation: Option<AttenuationName>,
    pub attenuation_k: Option<Num>,
    pub glossy_samples: Option<u32>,
    pub shading: Option<Shading>,
    pub shadows: Option<bool>,
    pub pattern: Option<SamplePattern>,
    pub adaptive: Option<Num>,
    pub texture_filter: Option<crate::texture::TextureFilter>,
    pub integrator: Option<crate::integrator::kind::IntegratorKind>,
    pub sampler: Option<crate::sampler::SamplerKind>,
}

/// The `projection` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProjectionName {
    /// Conical.
    Perspective,
    /// Parallel, along the view direction.
    Orthographic,
    /// Parallel, oblique with the given l and α.
    Oblique,
    /// Oblique, l = 1, α = 45°.
    Cavalier,
    /// Oblique, l = 1/2, α = 45°.
    Cabinet,
    /// Axonometric, equal angles with the three axes.
    Isometric,
    /// Axonometric, two equal angles.
    Dimetric,
    /// Axonometric, three different angles.
    Trimetric,
}

/// The orthographic `view` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ViewName {
    /// From above.
    Top,
    /// From the front (+Z).
    Front,
    /// From the right (+X).
    Side,
}

/// `[camera]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraTable {
    pub name: Option<String>,
    pub projection: Option<ProjectionName>,
    pub eye: Option<Xyz>,
    pub target: Option<Xyz>,
    pub up: Option<Xyz>,
    pub fov: Option<Num>,
    pub plane_distance: Option<Num>,
    pub window_height: Option<Num>,
    pub height: Option<Num>,
    pub near: Option<Num>,
    pub far: Option<Num>,
    pub view: Option<ViewName>,
    pub vanishing_points: Option<u8>,
    pub distance: Option<Num>,
    pub azimuth: Option<Num>,
    pub elevation: Option<Num>,
    pub oblique_length: Option<Num>,
    pub oblique_angle: Option<Num>,
    pub aperture: Option<Num>,
    pub focus_distance: Option<Num>,
    pub focal_point: Option<Xyz>,
}

/// `[[material]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialTable {
    pub name: Option<String>,
    pub ambient: Option<Triple>,
    pub diffuse: Option<Triple>,
    pub specular: Option<Triple>,
    pub shininess: Option<Num>,
    pub reflectivity: Option<Triple>,
    pub shading: Option<Shading>,
    pub texture: Option<String>,
    pub ior: Option<Num>,
    pub transmission: Option<Triple>,
    pub absorption: Option<Triple>,
    pub absorption_distance: Option<Num>,
    pub roughness: Option<Num>,
    pub thin_walled: Option<bool>,
    pub dispersion: Option<Num>,
    pub emission: Option<Triple>,
}

/// `[[sphere]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphereTable {
    pub center: Option<Xyz>,
    pub radius: Option<Num>,
    pub material: Option<String>,
}

/// `[[cylinder]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylinderTable {
    pub base: Option<Xyz>,
    pub cap: Option<Xyz>,
    pub radius: Option<Num>,
    pub open: Option<bool>,
    pub material: Option<String>,
}

/// `[[cone]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConeTable {
    pub base: Option<Xyz>,
    pub base_radius: Option<Num>,
    pub cap: Option<Xyz>,
    pub cap_radius: Option<Num>,
    pub open: Option<bool>,
    pub material: Option<String>,
}

/// `[[disk]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiskTable {
    pub center: Option<Xyz>,
    pub normal: Option<Xyz>,
    pub radius: Option<Num>,
    pub hole_radius: Option<Num>,
    pub material: Option<String>,
}

/// `[[torus]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TorusTable {
    pub center: Option<Xyz>,
    pub major_radius: Option<Num>,
    pub minor_radius: Option<Num>,
    pub rotate: Option<Xyz>,
    pub material: Option<String>,
}

/// `[[bezier_patch]]`: a bicubic patch's 16 control points (four rows of four) or a built-in
/// set of patches, then moved.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BezierPatchTable {
    pub points: Option<Vec<Xyz>>,
    pub shape: Option<PatchSetName>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub array: Option<ArrayTable>,
    pub material: Option<String>,
}

/// `[[curve]]`: one curve's control points and radii, or a file of many curves, with a basis, a
/// kind (round or flat), a material and a transform.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurveTable {
    pub points: Option<Vec<Xyz>>,
    pub radii: Option<Vec<Num>>,
    pub radius: Option<Num>,
    pub file: Option<String>,
    pub basis: Option<CurveBasisName>,
    pub kind: Option<CurveKindName>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub array: Option<ArrayTable>,
    pub material: Option<String>,
}

/// A `[[curve]]`'s `basis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveBasisName {
    Bezier,
    Bspline,
    CatmullRom,
}

/// A `[[curve]]`'s `kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveKindName {
    Round,
    Flat,
}

/// The built-in patch sets a `[[bezier_patch]]` may name as its `shape`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchSetName {
    /// Newell's teapot: 32 patches, y up, 3.15 tall.
    Teapot,
}

/// `[[box]]`, and a CSG operand's `box`: the axis-aligned box from `min` to `max`, then moved.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BoxTable {
    pub min: Option<Xyz>,
    pub max: Option<Xyz>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub material: Option<String>,
}

/// `[[csg]]`, and a CSG operand's `csg`: an operation over two or more operands.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CsgTable {
    pub name: Option<String>,
    pub operation: Option<String>,
    pub operand: Vec<OperandTable>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub array: Option<ArrayTable>,
    pub material: Option<String>,
}

/// One `[[csg.operand]]`: exactly one solid, with an optional material and transform.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperandTable {
    pub sphere: Option<SphereTable>,
    #[serde(rename = "box")]
    pub cuboid: Option<BoxTable>,
    pub cylinder: Option<CylinderTable>,
    pub cone: Option<ConeTable>,
    pub torus: Option<TorusTable>,
    pub mesh: Option<MeshTable>,
    pub csg: Option<Box<CsgTable>>,
    pub disk: Option<DiskTable>,
    pub isosurface: Option<IsosurfaceTable>,
    pub blob: Option<BlobTable>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub material: Option<String>,
}

/// `[[isosurface]]`, and a CSG operand's `isosurface`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsosurfaceTable {
    pub name: Option<String>,
    pub function: Option<String>,
    pub threshold: Option<Num>,
    pub max_gradient: Option<Num>,
    pub contained_by: Option<ContainerTable>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub array: Option<ArrayTable>,
    pub material: Option<String>,
}

/// An isosurface's `contained_by`: a box (`min`, `max`) or a sphere (`center`, `radius`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContainerTable {
    pub min: Option<Xyz>,
    pub max: Option<Xyz>,
    pub center: Option<Xyz>,
    pub radius: Option<Num>,
}

/// `[[blob]]`, and a CSG operand's `blob`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BlobTable {
    pub name: Option<String>,
    pub threshold: Option<Num>,
    pub component: Vec<ComponentTable>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub array: Option<ArrayTable>,
    pub material: Option<String>,
}

/// One `[[blob.component]]`: a sphere of influence.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComponentTable {
    pub center: Option<Xyz>,
    pub radius: Option<Num>,
    pub strength: Option<Num>,
}

/// `[[plane]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlaneTable {
    pub point: Option<Xyz>,
    pub normal: Option<Xyz>,
    pub material: Option<String>,
}

/// The light `type` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightType {
    /// Emits in every direction.
    #[default]
    Point,
    /// A cone.
    Spot,
    /// Parallel light from infinitely far.
    Directional,
    /// A rectangular area light.
    Rect,
    /// A disk area light.
    Disk,
    /// A spherical area light.
    Sphere,
}

impl LightType {
    /// True for the area lights.
    pub fn is_area(self) -> bool {
        matches!(self, LightType::Rect | LightType::Disk | LightType::Sphere)
    }
}

/// `[[light]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LightTable {
    pub name: Option<String>,
    #[serde(rename = "type")]
    pub kind: Option<LightType>,
    pub position: Option<Xyz>,
    pub direction: Option<Xyz>,
    pub color: Option<Triple>,
    pub intensity: Option<Num>,
    pub inner_angle: Option<Num>,
    pub outer_angle: Option<Num>,
    pub shadows: Option<bool>,
    pub axis1: Option<Xyz>,
    pub axis2: Option<Xyz>,
    pub radius: Option<Num>,
    pub radiance: Option<Num>,
    pub power: Option<Num>,
    pub samples: Option<u32>,
    pub grid: Option<[u32; 2]>,
}

/// The procedural `shape` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeName {
    /// A subdivided icosahedron on the unit sphere.
    Icosphere,
    /// A latitude/longitude sphere of radius 1.
    UvSphere,
    /// The cube [−0.5, 0.5]³.
    Cube,
    /// The square [−0.5, 0.5]² in the XY plane, facing +Z.
    Quad,
}

/// The `smooth_normals` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalsName {
    /// No normals in the mesh: the renderer averages the faces' normals.
    Averaged,
    /// The exact normals of the sphere.
    Analytic,
}

/// `[[mesh]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshTable {
    pub name: Option<String>,
    pub positions: Option<Vec<Xyz>>,
    pub triangles: Option<Vec<[u32; 3]>>,
    pub normals: Option<Vec<Xyz>>,
    pub uvs: Option<Vec<[Num; 2]>>,
    pub shape: Option<ShapeName>,
    pub subdivisions: Option<u32>,
    pub segments: Option<u32>,
    pub rings: Option<u32>,
    pub smooth_normals: Option<NormalsName>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub material: Option<String>,
}

/// `[[gltf]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GltfTable {
    pub file: Option<String>,
    pub array: Option<ArrayTable>,
    pub translate: Option<Xyz>,
    pub rotate: Option<Xyz>,
    pub scale: Option<Triple>,
    pub lights: Option<bool>,
    pub cameras: Option<bool>,
    pub material: Option<String>,
}
