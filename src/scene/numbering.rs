//! The primitive ids every visibility query answers with: a scene's triangles first, mesh by
//! mesh, then its spheres, its curved shapes, the leaves of its CSG solids (one id per leaf,
//! solid by solid), the primitives of its instances (instance by instance, each numbered as its
//! prototype's BVH numbers them: triangles in mesh order, then curved shapes, then CSG leaves),
//! its planes. The BVH and the f64 reference number alike.

use super::{Mesh, PrimRef, Scene};

/// Where each kind of primitive starts in the id space of one scene.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrimNumbering {
    /// The id of each mesh's first triangle.
    mesh_first_id: Vec<u32>,
    /// The id of the first sphere (the number of triangles).
    first_sphere: u32,
    /// The id of the first curved shape (triangles plus spheres).
    first_curved: u32,
    /// The id of each CSG solid's first leaf (after the curved shapes).
    csg_first_id: Vec<u32>,
    /// The id of the first instanced triangle (triangles, spheres, curved shapes, CSG leaves).
    first_instanced: u32,
    /// The id of each instance's first triangle.
    instance_first_id: Vec<u32>,
    /// Each instance's prototype.
    instance_prototype: Vec<usize>,
    /// Per prototype, the offset of each mesh's first triangle in it.
    prototype_mesh_first: Vec<Vec<u32>>,
    /// Per prototype, the offset of its first curved shape (its triangle count).
    prototype_first_curved: Vec<u32>,
    /// Per prototype, the offset of each CSG solid's first leaf in it.
    prototype_csg_first: Vec<Vec<u32>>,
    /// The id of the first plane (everything else before it).
    first_plane: u32,
}

/// The offset of each mesh's first triangle, and the total.
fn first_ids(meshes: &[Mesh]) -> (Vec<u32>, u32) {
    let mut first = Vec::with_capacity(meshes.len());
    let mut next = 0u32;
    for mesh in meshes {
        first.push(next);
        next = next.saturating_add(mesh.triangles.len() as u32);
    }
    (first, next)
}

impl PrimNumbering {
    /// Numbers the primitives of `scene` (whose count `Scene::validate` bounds).
    pub fn new(scene: &Scene) -> PrimNumbering {
        let (mesh_first_id, triangles) = first_ids(&scene.meshes);
        let first_curved = triangles.saturating_add(scene.spheres.len() as u32);
        let mut next = first_curved.saturating_add(scene.curved.len() as u32);
        let csg_first_id = scene
            .csg
            .iter()
            .map(|c| {
                let first = next;
                next = next.saturating_add(c.csg.solids.len() as u32);
                first
            })
            .collect();
        let first_instanced = next;
        let (prototype_mesh_first, prototype_first_curved): (Vec<_>, Vec<_>) = scene
            .prototypes
            .iter()
            .map(|p| first_ids(&p.meshes))
            .unzip();
        let prototype_csg_first: Vec<Vec<u32>> = scene
            .prototypes
            .iter()
            .zip(&prototype_first_curved)
            .map(|(p, &triangles)| {
                let mut next = triangles.saturating_add(p.curved.len() as u32);
                p.csg
                    .iter()
                    .map(|c| {
                        let first = next;
                        next = next.saturating_add(c.csg.solids.len() as u32);
                        first
                    })
                    .collect()
            })
            .collect();
        let prototype_sizes: Vec<u32> = scene
            .prototypes
            .iter()
            .map(|p| u32::try_from(p.primitive_count()).unwrap_or(u32::MAX))
            .collect();
        let instance_first_id = scene
            .instances
            .iter()
            .map(|i| {
                let first = next;
                next = next.saturating_add(prototype_sizes.get(i.prototype).copied().unwrap_or(0));
                first
            })
            .collect();
        PrimNumbering {
            mesh_first_id,
            first_sphere: triangles,
            first_curved,
            csg_first_id,
            first_instanced,
            instance_first_id,
            instance_prototype: scene.instances.iter().map(|i| i.prototype).collect(),
            prototype_mesh_first,
            prototype_first_curved,
            prototype_csg_first,
            first_plane: next,
        }
    }

    /// The id of the first sphere (the number of triangles).
    pub fn first_sphere(&self) -> u32 {
        self.first_sphere
    }

    /// The id of CSG solid `i`'s first leaf.
    pub fn csg_first_id(&self, i: usize) -> u32 {
        self.csg_first_id[i]
    }

    /// The id of the first instanced triangle.
    pub fn first_instanced(&self) -> u32 {
        self.first_instanced
    }

    /// The id of instance `i`'s first triangle.
    pub fn instance_first_id(&self, i: usize) -> u32 {
        self.instance_first_id[i]
    }

    /// The id of the first plane (the number of triangles, spheres, curved shapes and
    /// instanced triangles).
    pub fn first_plane(&self) -> u32 {
        self.first_plane
    }

    /// The mesh of triangle `id` and the triangle's index in it.
    pub fn triangle(&self, id: u32) -> (usize, usize) {
        mesh_and_triangle(&self.mesh_first_id, id)
    }

    /// What primitive `id` refers to.
    pub fn prim_ref(&self, id: u32) -> PrimRef {
        if id < self.first_sphere {
            let (mesh, triangle) = self.triangle(id);
            PrimRef::Triangle { mesh, triangle }
        } else if id < self.first_curved {
            PrimRef::Sphere((id - self.first_sphere) as usize)
        } else if id < self.first_instanced {
            let first_csg = self
                .csg_first_id
                .first()
                .copied()
                .unwrap_or(self.first_instanced);
            if id < first_csg {
                return PrimRef::Curved((id - self.first_curved) as usize);
            }
            let (csg, leaf) = mesh_and_triangle(&self.csg_first_id, id);
            PrimRef::Csg { csg, leaf }
        } else if id < self.first_plane {
            let instance = self.instance_first_id.partition_point(|&first| first <= id) - 1;
            self.instanced_ref(instance, id - self.instance_first_id[instance])
        } else {
            PrimRef::Plane((id - self.first_plane) as usize)
        }
    }

    /// The id of primitive `prim` (the inverse of [`PrimNumbering::prim_ref`]).
    pub fn id(&self, prim: PrimRef) -> u32 {
        match prim {
            PrimRef::Triangle { mesh, triangle } => self.mesh_first_id[mesh] + triangle as u32,
            PrimRef::Sphere(i) => self.first_sphere + i as u32,
            PrimRef::Curved(i) => self.first_curved + i as u32,
            PrimRef::Csg { csg, leaf } => self.csg_first_id[csg] + leaf as u32,
            PrimRef::Instanced {
                instance,
                mesh,
                triangle,
            } => {
                let meshes = &self.prototype_mesh_first[self.instance_prototype[instance]];
                self.instance_first_id[instance] + meshes[mesh] + triangle as u32
            }
            PrimRef::InstancedCurved { instance, curved } => {
                let prototype = self.instance_prototype[instance];
                let first = self.prototype_first_curved[prototype];
                self.instance_first_id[instance] + first + curved as u32
            }
            PrimRef::InstancedCsg {
                instance,
                csg,
                leaf,
            } => {
                let solids = &self.prototype_csg_first[self.instance_prototype[instance]];
                self.instance_first_id[instance] + solids[csg] + leaf as u32
            }
            PrimRef::Plane(i) => self.first_plane + i as u32,
        }
    }

    /// What the id `local` of an instance's prototype (its BVH's numbering) names.
    fn instanced_ref(&self, instance: usize, local: u32) -> PrimRef {
        let prototype = self.instance_prototype[instance];
        let first_curved = self.prototype_first_curved[prototype];
        let solids = &self.prototype_csg_first[prototype];
        if local < first_curved {
            let meshes = &self.prototype_mesh_first[prototype];
            let (mesh, triangle) = mesh_and_triangle(meshes, local);
            PrimRef::Instanced {
                instance,
                mesh,
                triangle,
            }
        } else if solids.first().is_none_or(|&first| local < first) {
            PrimRef::InstancedCurved {
                instance,
                curved: (local - first_curved) as usize,
            }
        } else {
            let (csg, leaf) = mesh_and_triangle(solids, local);
            PrimRef::InstancedCsg {
                instance,
                csg,
                leaf,
            }
        }
    }
}

/// The mesh whose range of `first` ids holds `id`, and `id`'s index in it.
fn mesh_and_triangle(first: &[u32], id: u32) -> (usize, usize) {
    let mesh = first.partition_point(|&f| f <= id) - 1;
    (mesh, (id - first[mesh]) as usize)
}
