//! `[[mesh]]`: inline vertex data or a procedural shape, placed with translate/rotate/scale.

use glam::{DAffine3, Vec2, Vec3};
use toml::Spanned;

use super::schema::{MeshTable, NormalsName, ShapeName, Triple, Xyz, vec3};
use super::transform::Transform;
use super::{Builder, reject};
use crate::scene::Mesh;
use crate::scene::shapes::{self, Geometry, MAX_SEGMENTS, MAX_SUBDIVISIONS};

/// Default icosphere subdivisions.
pub const DEFAULT_SUBDIVISIONS: u32 = 2;
/// Default uv_sphere segments around.
pub const DEFAULT_SEGMENTS: u32 = 32;
/// Default uv_sphere rings from pole to pole.
pub const DEFAULT_RINGS: u32 = 16;

/// The transform of `translate`, `rotate` (degrees) and `scale`; a zero scale is an error.
pub(super) fn transform(
    what: &str,
    translate: Option<Xyz>,
    rotate: Option<Xyz>,
    scale: Option<Triple>,
) -> Result<Transform, String> {
    let scale = scale.map_or(Vec3::ONE, |s| s.0);
    if scale.cmpeq(Vec3::ZERO).any() {
        return Err(format!(
            "{what}: `scale` must not have a zero component, found {:?}",
            scale.to_array()
        ));
    }
    Ok(Transform::new(
        translate.map_or(Vec3::ZERO, vec3),
        rotate.map_or(Vec3::ZERO, vec3),
        scale,
    ))
}

/// The affine map of a table's `translate`, `rotate` and `scale`, in f64.
pub(super) fn placement(
    what: &str,
    (translate, rotate, scale): (Option<Xyz>, Option<Xyz>, Option<Triple>),
) -> Result<DAffine3, String> {
    let t = transform(what, translate, rotate, scale)?;
    Ok(DAffine3::from_mat4(t.matrix.as_dmat4()))
}

/// The inline `positions`/`triangles`/`normals`/`uvs`, checked against each other.
fn inline(what: &str, t: &mut MeshTable) -> Result<Geometry, String> {
    let (Some(positions), Some(triangles)) = (t.positions.take(), t.triangles.take()) else {
        return Err(format!(
            "{what}: a mesh needs either `positions` and `triangles`, or a `shape`"
        ));
    };
    let positions: Vec<Vec3> = positions.into_iter().map(vec3).collect();
    let n = positions.len();
    for (i, tri) in triangles.iter().enumerate() {
        if let Some(v) = tri.iter().find(|&&v| v as usize >= n) {
            return Err(format!(
                "{what}: triangle {i} uses vertex {v}, but the mesh has only {n} positions \
                 (indices start at 0)"
            ));
        }
    }
    let normals = match t.normals.take() {
        None => None,
        Some(normals) if normals.len() != n => {
            return Err(format!(
                "{what}: {} normals for {n} positions",
                normals.len()
            ));
        }
        Some(normals) => Some(
            normals
                .into_iter()
                .enumerate()
                .map(|(i, v)| {
                    vec3(v)
                        .try_normalize()
                        .ok_or_else(|| format!("{what}: normal {i} is the zero vector"))
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
    };
    let uvs = match t.uvs.take() {
        None => None,
        Some(uvs) if uvs.len() != n => {
            return Err(format!("{what}: {} uvs for {n} positions", uvs.len()));
        }
        Some(uvs) => Some(uvs.into_iter().map(|[u, v]| Vec2::new(u.0, v.0)).collect()),
    };
    Ok(Geometry {
        positions,
        triangles,
        normals,
        uvs,
    })
}

/// The procedural shape, its parameters checked.
fn procedural(what: &str, shape: ShapeName, t: &MeshTable) -> Result<Geometry, String> {
    for (field, present) in [
        ("positions", t.positions.is_some()),
        ("triangles", t.triangles.is_some()),
        ("normals", t.normals.is_some()),
        ("uvs", t.uvs.is_some()),
    ] {
        reject(
            what,
            field,
            present,
            "a mesh with a `shape` makes its own vertices",
        )?;
    }
    let sphere = matches!(shape, ShapeName::Icosphere | ShapeName::UvSphere);
    if shape != ShapeName::Icosphere {
        reject(
            what,
            "subdivisions",
            t.subdivisions.is_some(),
            "it only applies to shape = \"icosphere\"",
        )?;
    }
    if shape != ShapeName::UvSphere {
        let why = "it only applies to shape = \"uv_sphere\"";
        reject(what, "segments", t.segments.is_some(), why)?;
        reject(what, "rings", t.rings.is_some(), why)?;
    }
    if !sphere {
        reject(
            what,
            "smooth_normals",
            t.smooth_normals.is_some(),
            "it only applies to the icosphere and uv_sphere shapes",
        )?;
    }
    let mut g = match shape {
        ShapeName::Icosphere => {
            let n = t.subdivisions.unwrap_or(DEFAULT_SUBDIVISIONS);
            if n > MAX_SUBDIVISIONS {
                return Err(format!(
                    "{what}: `subdivisions` must be at most {MAX_SUBDIVISIONS}, found {n}"
                ));
            }
            shapes::icosphere(n)
        }
        ShapeName::UvSphere => {
            let segments = t.segments.unwrap_or(DEFAULT_SEGMENTS);
            let rings = t.rings.unwrap_or(DEFAULT_RINGS);
            if !(3..=MAX_SEGMENTS).contains(&segments) || !(2..=MAX_SEGMENTS).contains(&rings) {
                return Err(format!(
                    "{what}: `segments` must be 3 to {MAX_SEGMENTS} and `rings` 2 to \
                     {MAX_SEGMENTS}, found {segments} and {rings}"
                ));
            }
            shapes::uv_sphere(segments, rings)
        }
        ShapeName::Cube => shapes::cube(),
        ShapeName::Quad => shapes::quad(),
    };
    if t.smooth_normals == Some(NormalsName::Analytic) {
        // Unit-sphere positions are their own normals.
        g.normals = Some(g.positions.clone());
    }
    Ok(g)
}

/// The mesh's vertices and triangles, procedural or inline, before its transform.
pub(super) fn geometry(what: &str, t: &mut MeshTable) -> Result<Geometry, String> {
    match t.shape {
        Some(shape) => procedural(what, shape, t),
        None => inline(what, t),
    }
}

impl Builder<'_> {
    pub(super) fn mesh(&mut self, index: usize, t: Spanned<MeshTable>) -> Result<(), String> {
        let span = t.span();
        let mut t = t.into_inner();
        let what = self.label("mesh", index, t.name.as_deref(), span);
        let geometry = geometry(&what, &mut t)?;
        let transform = transform(&what, t.translate, t.rotate, t.scale)?;
        let material = self.material_index(&what, t.material.as_deref())?;
        if self.scene.materials[material].base_color_texture.is_some() && geometry.uvs.is_none() {
            self.scene.warnings.push(format!(
                "{}: {what} has a textured material but no texture coordinates",
                self.source.display()
            ));
        }
        let mut mesh = Mesh {
            name: t.name.unwrap_or_else(|| format!("mesh {index}")),
            positions: geometry.positions,
            triangles: geometry.triangles,
            normals: geometry.normals,
            texcoords: geometry.uvs,
            emissive_texcoords: None,
            map_texcoords: Vec::new(),
            tangents: None,
            colors: None,
            alphas: None,
            material,
        };
        transform.apply_mesh(&mut mesh);
        self.scene.meshes.push(mesh);
        Ok(())
    }
}
