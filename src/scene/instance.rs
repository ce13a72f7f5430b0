//! Instancing: meshes stored once in their own space (a [`Prototype`]) and drawn many times,
//! each [`Instance`] under its own object-to-world transform.

use glam::{DVec3, Mat3, Mat4, Vec3};

use super::{Mesh, PrimRef, Scene};

/// Meshes stored once, in their own (object) space, and drawn by instances.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prototype {
    /// Name, for messages.
    pub name: String,
    /// The meshes, object space.
    pub meshes: Vec<Mesh>,
}

/// A prototype placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index into `Scene::prototypes`.
    pub prototype: usize,
    /// The affine object-to-world transform (its last row is 0, 0, 0, 1).
    pub world_from_object: Mat4,
}

impl Instance {
    /// The inverse transpose of the linear part, for normals.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.world_from_object)
            .inverse()
            .transpose()
    }

    /// True when the transform mirrors (negative determinant), which turns the winding around.
    pub fn mirrors(&self) -> bool {
        Mat3::from_mat4(self.world_from_object).determinant() < 0.0
    }

    /// `p` moved to world space in f32.
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.world_from_object.transform_point3(p)
    }

    /// `p` moved to world space in f64 (for references).
    pub fn point_f64(&self, p: Vec3) -> DVec3 {
        self.world_from_object
            .as_dmat4()
            .transform_point3(p.as_dvec3())
    }

    /// Checks the transform: finite, affine and invertible.
    pub fn check(&self) -> Result<(), String> {
        let m = self.world_from_object;
        let det = Mat3::from_mat4(m).determinant();
        let affine = m.row(3) == glam::Vec4::W;
        if !m.is_finite() || !affine || !det.is_finite() || det == 0.0 {
            return Err(
                "needs a finite, affine and invertible object-to-world transform".to_string(),
            );
        }
        let inverse = m.inverse();
        if !inverse.is_finite() {
            return Err("its transform cannot be inverted in f32".to_string());
        }
        Ok(())
    }
}

impl Prototype {
    /// Triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// The object-space bounds of the vertices, as (min, max); empty (min > max) when there
    /// are none.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::INFINITY;
        let mut hi = Vec3::NEG_INFINITY;
        for p in self.meshes.iter().flat_map(|m| &m.positions) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }
}

/// `mesh` moved to world space by `instance` in f32: positions by the transform, normals by its
/// inverse transpose (renormalised), and the winding reversed when it mirrors.
pub fn mesh_in_world(mesh: &Mesh, instance: &Instance) -> Mesh {
    let mut out = mesh.clone();
    for p in &mut out.positions {
        *p = instance.point(*p);
    }
    if let Some(normals) = &mut out.normals {
        let n = instance.normal_matrix();
        for v in normals {
            *v = (n * *v).normalize_or_zero();
        }
    }
    if let Some(tangents) = &mut out.tangents {
        // Tangents move with the surface; a mirroring instance turns the bitangent's side.
        let linear = glam::Mat3::from_mat4(instance.world_from_object);
        let handedness = if instance.mirrors() { -1.0 } else { 1.0 };
        for corners in tangents {
            *corners = corners.map(|c| (linear * c.truncate()).extend(c.w * handedness));
        }
    }
    if instance.mirrors() {
        for t in &mut out.triangles {
            t.swap(1, 2);
        }
        for corners in out.tangents.iter_mut().flatten() {
            corners.swap(1, 2);
        }
    }
    out
}

impl Scene {
    /// The same scene with every instance's meshes moved into world space and appended to
    /// `meshes` (instance by instance), and no prototypes: what a renderer without instancing
    /// draws. Its primitive ids are this scene's when it has no spheres or curved shapes
    /// (instanced triangles are numbered after them).
    pub fn flattened(&self) -> Scene {
        let mut flat = self.clone();
        flat.prototypes.clear();
        flat.instances.clear();
        for instance in &self.instances {
            for mesh in &self.prototypes[instance.prototype].meshes {
                flat.meshes.push(mesh_in_world(mesh, instance));
            }
        }
        flat
    }

    /// Triangles drawn through instances (each instance counts its prototype's).
    pub fn instanced_triangle_count(&self) -> u64 {
        self.instances
            .iter()
            .map(|i| self.prototypes[i.prototype].triangle_count() as u64)
            .sum()
    }
}

impl Scene {
    /// The mesh of a triangle primitive, its triangle's vertex indices, and the instance that
    /// places it (`None` for a world-space mesh); `None` for other primitives.
    pub fn triangle_of(&self, prim: PrimRef) -> Option<(&Mesh, [u32; 3], Option<&Instance>)> {
        match prim {
            PrimRef::Triangle { mesh, triangle } => {
                let mesh = &self.meshes[mesh];
                Some((mesh, mesh.triangles[triangle], None))
            }
            PrimRef::Instanced {
                instance,
                mesh,
                triangle,
            } => {
                let instance = &self.instances[instance];
                let mesh = &self.prototypes[instance.prototype].meshes[mesh];
                Some((mesh, mesh.triangles[triangle], Some(instance)))
            }
            _ => None,
        }
    }

    /// A triangle primitive's world-space corners in f32 (instanced ones moved in f32, as
    /// [`mesh_in_world`] moves them); `None` for other primitives.
    pub fn triangle_corners(&self, prim: PrimRef) -> Option<[Vec3; 3]> {
        let (mesh, tri, instance) = self.triangle_of(prim)?;
        let corners = tri.map(|i| mesh.positions[i as usize]);
        Some(instance.map_or(corners, |inst| corners.map(|p| inst.point(p))))
    }

    /// A triangle primitive's world-space corners in f64 (instanced ones moved in f64);
    /// `None` for other primitives.
    pub fn triangle_corners_f64(&self, prim: PrimRef) -> Option<[DVec3; 3]> {
        let (mesh, tri, instance) = self.triangle_of(prim)?;
        let corners = tri.map(|i| mesh.positions[i as usize]);
        Some(match instance {
            Some(inst) => corners.map(|p| inst.point_f64(p)),
            None => corners.map(Vec3::as_dvec3),
        })
    }
}
