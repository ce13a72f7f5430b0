//! Mesh primitives: attributes and indices read, triangles assembled from the triangle modes, world space.
//!
//! Each primitive of each mesh instance becomes one scene [`Mesh`]: positions moved by the node's
//! world matrix, normals by its inverse transpose (renormalised), and, where the matrix mirrors
//! (negative determinant), two indices of every triangle swapped so the front stays
//! counter-clockwise. Missing normals are left to `Scene::prepare`. A node's morph targets and
//! skin deform the primitive first (`deform/`); a skinned primitive is then in world space and
//! the node's transform is not applied.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::json::{
    self,
    mesh::{Mode, Semantic},
    validation::Checked,
};

use super::deform::{self, Deform, Deformed, Vertices};
use super::materials::{Textured, UvTransform};
use super::triangles::{assemble, mode_name};
use super::{Loader, Res, accessor, tangents, variants};
use crate::material::MAP_KINDS;
use crate::scene::{Instance, Mesh, Prototype};

/// A primitive's COLOR_0 as linear RGB, and its alpha where the accessor has one.
type VertexColors = (Option<Vec<Vec3>>, Option<Vec<f32>>);

/// How a node's world matrix moves geometry.
struct Placement {
    world: Mat4,
    /// The inverse transpose for normals; `None` when the matrix is singular.
    normal: Option<Mat3>,
    /// True when the matrix mirrors, so winding must be reversed.
    mirrors: bool,
}

impl Placement {
    fn new(world: Mat4) -> Placement {
        let linear = Mat3::from_mat4(world);
        let det = linear.determinant();
        let normal = (det.is_finite() && det != 0.0)
            .then(|| linear.inverse().transpose())
            .filter(|m| m.is_finite());
        Placement {
            world,
            normal,
            mirrors: det < 0.0,
        }
    }
}

/// The first element that is not finite, for messages.
fn first_non_finite<T: Copy + std::fmt::Debug>(
    values: &[T],
    finite: impl Fn(&T) -> bool,
) -> Option<(usize, T)> {
    values
        .iter()
        .position(|v| !finite(v))
        .and_then(|i| values.get(i).map(|&v| (i, v)))
}

/// glTF mesh `mesh`, which node `node` uses.
fn mesh_of(root: &json::Root, node: usize, mesh: usize) -> Res<&json::Mesh> {
    root.meshes.get(mesh).ok_or_else(|| {
        format!(
            "{} uses mesh {mesh}, which does not exist",
            super::graph::node_label(root, node)
        )
    })
}

/// One primitive's attribute table and vertex count, to look attributes up and check their
/// lengths against POSITION's.
struct Attributes<'p> {
    primitive: &'p json::mesh::Primitive,
    /// The primitive's name in messages.
    label: &'p str,
    /// How many vertices POSITION has.
    vertex_count: usize,
}

impl Attributes<'_> {
    /// The accessor of attribute `s`, if the primitive has it.
    fn get(&self, s: Semantic) -> Option<usize> {
        attribute(self.primitive, s)
    }

    /// An error unless attribute `what` has as many elements (`len`) as POSITION.
    fn same_count(&self, what: &str, len: usize) -> Res<()> {
        let (label, vertex_count) = (self.label, self.vertex_count);
        if len == vertex_count {
            Ok(())
        } else {
            Err(format!(
                "{label}: {what} has {len} elements but POSITION has {vertex_count}"
            ))
        }
    }
}

/// The accessor of attribute `s` of `primitive`, if it has it.
fn attribute(primitive: &json::mesh::Primitive, s: Semantic) -> Option<usize> {
    primitive
        .attributes
        .get(&Checked::Valid(s))
        .map(|i| i.value())
}

/// The texture coordinates a primitive's material reads, each moved by its transform.
struct Texcoords {
    /// For the base-colour texture.
    base: Option<Vec<Vec2>>,
    /// For the emissive texture.
    emissive: Option<Vec<Vec2>>,
    /// The arrays of the per-hit maps, in the order of [`Mesh::map_texcoords`].
    maps: Vec<Vec<Vec2>>,
    /// Which of `maps` each kind of map reads (see [`Textured::maps`]).
    of_map: [Option<usize>; MAP_KINDS],
}

impl Loader<'_> {
    /// Adds every triangle primitive of glTF mesh `mesh` as instanced by node `node`, deformed
    /// by `deform` if given.
    pub(super) fn add_mesh(
        &mut self,
        node: usize,
        mesh: usize,
        world: Mat4,
        deform: Option<&Deform>,
    ) -> Res<()> {
        let root = self.root;
        let json = mesh_of(root, node, mesh)?;
        let name = super::graph::object_name(root, node, json.name.as_ref(), "mesh", mesh);
        let meshes = self.mesh_primitives(json, &name, &Placement::new(world), deform)?;
        self.scene.meshes.extend(meshes);
        Ok(())
    }

    /// Every triangle primitive of `json` (named `name`) as a mesh deformed by `deform` and
    /// placed by `placement`.
    fn mesh_primitives(
        &mut self,
        json: &json::Mesh,
        name: &str,
        placement: &Placement,
        deform: Option<&Deform>,
    ) -> Res<Vec<Mesh>> {
        let mut meshes = Vec::new();
        for (p, primitive) in json.primitives.iter().enumerate() {
            let label = format!("mesh '{name}' primitive {p}");
            let mesh_name = if json.primitives.len() > 1 {
                format!("{name} primitive {p}")
            } else {
                name.to_string()
            };
            let place = (placement, deform);
            if let Some(converted) = self.primitive(primitive, &label, mesh_name, place)? {
                meshes.push(converted);
            }
        }
        Ok(meshes)
    }

    /// Adds glTF mesh `mesh` as used by node `node`, one of several nodes that use it: its
    /// primitives are converted once, in the mesh's own space, into a prototype (`prototypes`
    /// keeps the prototype of each glTF mesh), and the node draws an instance of it. A node
    /// whose transform cannot be inverted (a zero scale) gets its own flattened copy instead.
    pub(super) fn add_instance(
        &mut self,
        node: usize,
        mesh: usize,
        world: Mat4,
        prototypes: &mut [Option<usize>],
    ) -> Res<()> {
        let instance = |prototype| Instance {
            prototype,
            world_from_object: world,
        };
        if instance(0).check().is_err() {
            return self.add_mesh(node, mesh, world, None);
        }
        let prototype = match prototypes.get(mesh).copied().flatten() {
            Some(p) => p,
            None => {
                let json = mesh_of(self.root, node, mesh)?;
                let name = json.name.clone().unwrap_or_else(|| format!("mesh {mesh}"));
                let identity = Placement::new(Mat4::IDENTITY);
                let meshes = self.mesh_primitives(json, &name, &identity, None)?;
                self.scene.prototypes.push(Prototype {
                    name,
                    meshes,
                    ..Prototype::default()
                });
                let p = self.scene.prototypes.len() - 1;
                if let Some(slot) = prototypes.get_mut(mesh) {
                    *slot = Some(p);
                }
                p
            }
        };
        if !self.scene.prototypes[prototype].meshes.is_empty() {
            self.scene.instances.push(instance(prototype));
        }
        Ok(())
    }

    /// One primitive, deformed and placed as `(placement, deform)` say, as a world-space mesh;
    /// `None` (with a warning) when it has no triangles.
    fn primitive(
        &mut self,
        primitive: &json::mesh::Primitive,
        label: &str,
        name: String,
        (placement, deform): (&Placement, Option<&Deform>),
    ) -> Res<Option<Mesh>> {
        let Some(mode) = self.triangle_mode(primitive, label)? else {
            return Ok(None);
        };
        let Some(position_accessor) = attribute(primitive, Semantic::Positions) else {
            self.warn(format!("{label}: no POSITION attribute, skipped"));
            return Ok(None);
        };
        let mut positions = self.read_positions(position_accessor, label)?;
        let attributes = Attributes {
            primitive,
            label,
            vertex_count: positions.len(),
        };
        let mut normals = self.read_normals(&attributes)?;
        let material = variants::material_of(self.root, primitive, label, self.variant)?;
        let texcoords = self.read_texcoords(&attributes, material)?;
        // The tangent frame of the normal map, else of the clear coat's or the anisotropy's
        // (all share it); an anisotropic material needs one even without a map.
        let tangent_array = texcoords.of_map[0]
            .or(texcoords.of_map[8])
            .or(texcoords.of_map[11]);
        let anisotropic = material
            .and_then(|m| self.root.materials.get(m))
            .is_some_and(super::layers::is_anisotropic);
        let wants_frame = tangent_array.is_some() || anisotropic;
        let mut file_tangents = self.read_tangents(&attributes, wants_frame, normals.is_some())?;
        let (colors, alphas) = self.read_colors(&attributes)?;
        let Some(mut triangles) = self.read_triangles(&attributes, mode)? else {
            return Ok(None);
        };
        let textured = Textured {
            base: texcoords.base.is_some(),
            emissive: texcoords.emissive.is_some(),
            maps: texcoords.of_map,
        };
        let material = self.material(material, textured)?;

        let deformed = match deform {
            Some(deform) => {
                let vertices = Vertices {
                    positions: &mut positions,
                    normals: normals.as_deref_mut(),
                    tangents: file_tangents.as_deref_mut(),
                };
                deform::apply(self.root, self.buffers, primitive, label, deform, vertices)?
            }
            None => Deformed::default(),
        };
        if let Some(warning) = &deformed.warning {
            self.warn(warning);
        }
        let world_space = Placement::new(Mat4::IDENTITY);
        let placement = if deformed.skinned {
            &world_space
        } else {
            placement
        };
        let positions: Vec<Vec3> = positions
            .into_iter()
            .map(|p| placement.world.transform_point3(p))
            .collect();
        let normals = self.place_normals(normals, placement, label);
        for t in &mut triangles {
            let skin_mirrors = deformed.mirrored.get(t[0] as usize) == Some(&true);
            if placement.mirrors != skin_mirrors {
                t.swap(1, 2);
            }
        }
        let tangents = match (&file_tangents, &normals, tangent_array) {
            (Some(file), Some(normals), _) => Some(tangents::from_attribute(
                file,
                normals,
                &triangles,
                Mat3::from_mat4(placement.world),
                placement.mirrors,
            )),
            (_, _, Some(array)) => Some(tangents::generate(
                &positions,
                normals.as_deref(),
                &texcoords.maps[array],
                &triangles,
            )),
            _ => None,
        };
        if anisotropic && tangents.is_none() {
            self.warn(format!(
                "{label}: its material is anisotropic (KHR_materials_anisotropy) but it has no \
                 TANGENT and no texture to derive tangents from: the anisotropy follows an \
                 arbitrary direction"
            ));
        }
        Ok(Some(Mesh {
            name,
            positions,
            triangles,
            normals,
            texcoords: texcoords.base,
            emissive_texcoords: texcoords.emissive,
            map_texcoords: texcoords.maps,
            tangents,
            colors,
            alphas,
            material,
        }))
    }

    /// The primitive's mode when it makes triangles; `None` (with a warning) for the point and
    /// line modes.
    fn triangle_mode(
        &mut self,
        primitive: &json::mesh::Primitive,
        label: &str,
    ) -> Res<Option<Mode>> {
        let Checked::Valid(mode) = primitive.mode else {
            return Err(format!("{label}: invalid primitive mode"));
        };
        if matches!(
            mode,
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
        ) {
            self.warn(format!(
                "{label}: {} skipped (only triangles render)",
                mode_name(mode)
            ));
            return Ok(None);
        }
        Ok(Some(mode))
    }

    /// POSITION, from accessor `a`, every vertex finite.
    fn read_positions(&self, a: usize, label: &str) -> Res<Vec<Vec3>> {
        let positions = accessor::read_positions(self.root, self.buffers, a)
            .map_err(|e| format!("{label}: POSITION: {e}"))?;
        if let Some((i, p)) = first_non_finite(&positions, |p| p.is_finite()) {
            return Err(format!(
                "{label}: the POSITION of vertex {i} is not finite ({}, {}, {})",
                p.x, p.y, p.z
            ));
        }
        Ok(positions)
    }

    /// NORMAL, if the primitive has it: one finite normal a vertex.
    fn read_normals(&self, attributes: &Attributes) -> Res<Option<Vec<Vec3>>> {
        let label = attributes.label;
        let Some(a) = attributes.get(Semantic::Normals) else {
            return Ok(None);
        };
        let normals = accessor::read_normals(self.root, self.buffers, a)
            .map_err(|e| format!("{label}: NORMAL: {e}"))?;
        attributes.same_count("NORMAL", normals.len())?;
        if let Some((i, n)) = first_non_finite(&normals, |n| n.is_finite()) {
            return Err(format!(
                "{label}: the NORMAL of vertex {i} is not finite ({}, {}, {})",
                n.x, n.y, n.z
            ));
        }
        Ok(Some(normals))
    }

    /// The TEXCOORD sets glTF material `material` reads: for its base-colour and emissive
    /// textures and its per-hit maps.
    fn read_texcoords(
        &mut self,
        attributes: &Attributes,
        material: Option<usize>,
    ) -> Res<Texcoords> {
        let label = attributes.label;
        let sets = (
            self.base_color_texcoord(material)
                .map_err(|e| format!("{label}: base-colour texture: {e}"))?,
            self.emissive_texcoord(material)
                .map_err(|e| format!("{label}: emissive texture: {e}"))?,
        );
        let map_sets = self.map_texcoords(
            material,
            |set| attributes.get(Semantic::TexCoords(set)).is_some(),
            label,
        )?;
        let base = self.read_texcoord_set(attributes, sets.0, "base-colour")?;
        let emissive = self.read_texcoord_set(attributes, sets.1, "emissive")?;
        let mut maps = Vec::with_capacity(map_sets.arrays.len());
        for &array in &map_sets.arrays {
            // The primitive has every set in `arrays`.
            maps.push(
                self.read_texcoord_set(attributes, Some(array), "map")?
                    .unwrap_or_default(),
            );
        }
        Ok(Texcoords {
            base,
            emissive,
            maps,
            of_map: map_sets.of_map,
        })
    }

    /// TEXCOORD set `set` moved by its transform, for the `what` texture; `None` (with a
    /// warning) when the primitive lacks the set.
    fn read_texcoord_set(
        &mut self,
        attributes: &Attributes,
        set: Option<(u32, UvTransform)>,
        what: &str,
    ) -> Res<Option<Vec<Vec2>>> {
        let label = attributes.label;
        let Some((set, transform)) = set else {
            return Ok(None);
        };
        let Some(a) = attributes.get(Semantic::TexCoords(set)) else {
            self.warn(format!(
                "{label}: its {what} texture uses TEXCOORD_{set}, which the primitive \
                 lacks: the texture is not applied"
            ));
            return Ok(None);
        };
        let uv = accessor::read_texcoords(self.root, self.buffers, a)
            .map_err(|e| format!("{label}: TEXCOORD_{set}: {e}"))?;
        attributes.same_count(&format!("TEXCOORD_{set}"), uv.len())?;
        if let Some((i, _)) = first_non_finite(&uv, |v| v.is_finite()) {
            return Err(format!(
                "{label}: TEXCOORD_{set} of vertex {i} is not finite"
            ));
        }
        if transform == UvTransform::IDENTITY {
            return Ok(Some(uv));
        }
        Ok(Some(uv.into_iter().map(|t| transform.apply(t)).collect()))
    }

    /// TANGENT, when the material `wanted` a tangent frame (a normal map, anisotropy) and the
    /// primitive has NORMAL (`has_normals`) and TANGENT.
    fn read_tangents(
        &self,
        attributes: &Attributes,
        wanted: bool,
        has_normals: bool,
    ) -> Res<Option<Vec<Vec4>>> {
        let label = attributes.label;
        match (wanted, attributes.get(Semantic::Tangents)) {
            // glTF 2.0 §3.7.2.1: without NORMAL the faces are flat and TANGENT is ignored.
            (true, Some(a)) if has_normals => {
                let tangents = accessor::read_tangents(self.root, self.buffers, a)
                    .map_err(|e| format!("{label}: TANGENT: {e}"))?;
                attributes.same_count("TANGENT", tangents.len())?;
                if let Some((i, _)) = first_non_finite(&tangents, |t| t.is_finite()) {
                    return Err(format!("{label}: the TANGENT of vertex {i} is not finite"));
                }
                Ok(Some(tangents))
            }
            _ => Ok(None),
        }
    }

    /// COLOR_0 and, for a VEC4 accessor, its alpha, if the primitive has it; every value finite.
    fn read_colors(&self, attributes: &Attributes) -> Res<VertexColors> {
        let label = attributes.label;
        let Some(a) = attributes.get(Semantic::Colors(0)) else {
            return Ok((None, None));
        };
        let (colors, alphas) = accessor::read_colors(self.root, self.buffers, a)
            .map_err(|e| format!("{label}: COLOR_0: {e}"))?;
        attributes.same_count("COLOR_0", colors.len())?;
        if let Some((i, _)) = first_non_finite(&colors, |c| c.is_finite()) {
            return Err(format!("{label}: COLOR_0 of vertex {i} is not finite"));
        }
        if let Some((i, _)) = first_non_finite(alphas.as_deref().unwrap_or(&[]), |a| a.is_finite())
        {
            return Err(format!(
                "{label}: the alpha of COLOR_0 of vertex {i} is not finite"
            ));
        }
        Ok((Some(colors), alphas))
    }

    /// The triangles of the primitive's indices (or of its vertices in order, without indices)
    /// in mode `mode`, each vertex checked to exist; `None` (with a warning) when there are none.
    fn read_triangles(
        &mut self,
        attributes: &Attributes,
        mode: Mode,
    ) -> Res<Option<Vec<[u32; 3]>>> {
        let (label, vertex_count) = (attributes.label, attributes.vertex_count);
        let indices = match attributes.primitive.indices {
            Some(a) => accessor::read_indices(self.root, self.buffers, a.value())
                .map_err(|e| format!("{label}: indices: {e}"))?,
            None => {
                let n = u32::try_from(vertex_count)
                    .map_err(|_| format!("{label}: too many vertices ({vertex_count})"))?;
                (0..n).collect()
            }
        };
        let Some(triangles) = assemble(mode, &indices) else {
            return Ok(None);
        };
        for (t, triangle) in triangles.iter().enumerate() {
            if let Some(&v) = triangle.iter().find(|&&v| v as usize >= vertex_count) {
                return Err(format!(
                    "{label}: triangle {t} uses vertex {v} but the POSITION accessor has \
                     {vertex_count} vertices"
                ));
            }
        }
        if triangles.is_empty() {
            self.warn(format!("{label}: no triangles, skipped"));
            return Ok(None);
        }
        Ok(Some(triangles))
    }

    /// `normals` moved by `placement`'s inverse transpose and renormalised; `None` (shaded
    /// flat, with a warning when some normal has zero length) when that fails.
    fn place_normals(
        &mut self,
        normals: Option<Vec<Vec3>>,
        placement: &Placement,
        label: &str,
    ) -> Option<Vec<Vec3>> {
        match (normals, placement.normal) {
            (Some(normals), Some(m)) => {
                let moved: Option<Vec<Vec3>> = normals
                    .into_iter()
                    .map(|n| (m * n).try_normalize())
                    .collect();
                if moved.is_none() {
                    self.warn(format!(
                        "{label}: some normals have zero length: the primitive is shaded flat"
                    ));
                }
                moved
            }
            // A singular matrix flattens the geometry; the primitive is shaded flat.
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirroring_is_detected() {
        assert!(Placement::new(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))).mirrors);
        assert!(!Placement::new(Mat4::from_scale(Vec3::new(-1.0, -1.0, 1.0))).mirrors);
        assert!(Placement::new(Mat4::ZERO).normal.is_none());
    }
}
