//! Instancing: geometry stored once in its own space (a [`Prototype`]: meshes, curved shapes
//! such as Bézier pieces and curves, CSG solids such as isosurfaces and blobs) and drawn many
//! times, each [`Instance`] under its own object-to-world transform.

use glam::{DMat3, DVec3, Mat3, Mat4, Vec3};

use super::{CsgObject, Curved, Mesh, PrimRef, Scene};
use crate::geometry::curved::CurvedPoint;

/// Geometry stored once, in its own (object) space, and drawn by instances.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prototype {
    /// Name, for messages.
    pub name: String,
    /// The meshes, object space.
    pub meshes: Vec<Mesh>,
    /// Curved shapes (Bézier pieces, curve pieces, cylinders...), object space.
    pub curved: Vec<Curved>,
    /// CSG solids (isosurfaces and blobs among them), object space.
    pub csg: Vec<CsgObject>,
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

    /// The primitive ids one instance of it takes: its triangles, curved shapes and CSG
    /// leaves.
    pub fn primitive_count(&self) -> usize {
        let leaves: usize = self.csg.iter().map(|c| c.csg.solids.len()).sum();
        self.triangle_count() + self.curved.len() + leaves
    }

    /// The object-space bounds of the vertices, curved shapes and solids, as (min, max); empty
    /// (min > max) when there are none.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::INFINITY;
        let mut hi = Vec3::NEG_INFINITY;
        let corners = self
            .meshes
            .iter()
            .flat_map(|m| m.positions.iter().map(|&p| (p, p)));
        let curved = self.curved.iter().map(|c| c.shape.bounds());
        let solids = self.csg.iter().map(|c| c.csg.bounds());
        for (a, b) in corners.chain(curved).chain(solids) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        (lo, hi)
    }
}

/// The surface point `surface` gives for the world point `p` seen along `dir`: directly without
/// an instance; in the instance's object space, moved back to the world, with one.
fn seen_through(
    instance: Option<&Instance>,
    p: DVec3,
    dir: Option<DVec3>,
    surface: impl Fn(DVec3, Option<DVec3>) -> CurvedPoint,
) -> CurvedPoint {
    let Some(instance) = instance else {
        return surface(p, dir);
    };
    let world = instance.world_from_object.as_dmat4();
    let object = world.inverse();
    let dir = dir.map(|d| object.transform_vector3(d));
    let mut point = surface(object.transform_point3(p), dir);
    point.p = world.transform_point3(point.p);
    let normals = DMat3::from_mat4(object).transpose();
    point.normal = (normals * point.normal).normalize_or(point.normal);
    point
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
    /// `meshes` (instance by instance): what a renderer without instancing draws. Prototypes
    /// with curved shapes or CSG solids keep those, still instanced (an instance's transform
    /// may turn them into shapes of no kind of their own). Its primitive ids are this scene's
    /// when it has no spheres, curved shapes or solids (instanced triangles are numbered after
    /// them).
    pub fn flattened(&self) -> Scene {
        let mut flat = self.clone();
        flat.instances.clear();
        for instance in &self.instances {
            let prototype = &self.prototypes[instance.prototype];
            for mesh in &prototype.meshes {
                flat.meshes.push(mesh_in_world(mesh, instance));
            }
            if !prototype.curved.is_empty() || !prototype.csg.is_empty() {
                flat.instances.push(*instance);
            }
        }
        for prototype in &mut flat.prototypes {
            prototype.meshes.clear();
        }
        if flat.instances.is_empty() {
            flat.prototypes.clear();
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

    /// Primitives drawn through instances (each instance counts its prototype's).
    pub fn instanced_primitive_count(&self) -> u64 {
        self.instances
            .iter()
            .map(|i| self.prototypes[i.prototype].primitive_count() as u64)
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

    /// The curved shape of a curved primitive and the instance that places it (`None` for a
    /// world-space shape); `None` for other primitives.
    pub fn curved_of(&self, prim: PrimRef) -> Option<(&Curved, Option<&Instance>)> {
        match prim {
            PrimRef::Curved(i) => Some((&self.curved[i], None)),
            PrimRef::InstancedCurved { instance, curved } => {
                let instance = &self.instances[instance];
                let prototype = &self.prototypes[instance.prototype];
                Some((&prototype.curved[curved], Some(instance)))
            }
            _ => None,
        }
    }

    /// The CSG solid of a CSG leaf primitive, the leaf, and the instance that places it
    /// (`None` for a world-space solid); `None` for other primitives.
    pub fn csg_of(&self, prim: PrimRef) -> Option<(&CsgObject, usize, Option<&Instance>)> {
        match prim {
            PrimRef::Csg { csg, leaf } => Some((&self.csg[csg], leaf, None)),
            PrimRef::InstancedCsg {
                instance,
                csg,
                leaf,
            } => {
                let instance = &self.instances[instance];
                let prototype = &self.prototypes[instance.prototype];
                Some((&prototype.csg[csg], leaf, Some(instance)))
            }
            _ => None,
        }
    }

    /// The exact surface of a curved or CSG primitive at the world point `p` (on it up to
    /// rounding), seen along `dir` if given (a flat curve faces it), in world space, with the material
    /// there and the instance that places it; `None` for other primitives. An instance's shape is
    /// evaluated in its object space, in f64, and moved back: points by the transform, normals
    /// by its inverse transpose.
    pub fn analytic_surface(
        &self,
        prim: PrimRef,
        p: DVec3,
        dir: Option<DVec3>,
    ) -> Option<(CurvedPoint, usize, Option<&Instance>)> {
        if let Some((c, instance)) = self.curved_of(prim) {
            let point = seen_through(instance, p, dir, |p, d| match d {
                Some(d) => c.shape.surface_seen(p, d),
                None => c.shape.surface_at(p),
            });
            return Some((point, c.material, instance));
        }
        let (c, leaf, instance) = self.csg_of(prim)?;
        let point = seen_through(instance, p, dir, |p, _| c.csg.surface_at(leaf as u32, p));
        Some((point, c.materials[leaf], instance))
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
