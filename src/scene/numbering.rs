//! The primitive ids every visibility query answers with: a scene's triangles first, mesh by
//! mesh, then its spheres, its curved shapes, its planes. The BVH and the f64 reference number
//! alike.

use super::{PrimRef, Scene};

/// Where each kind of primitive starts in the id space of one scene.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrimNumbering {
    /// The id of each mesh's first triangle.
    mesh_first_id: Vec<u32>,
    /// The id of the first sphere (the number of triangles).
    first_sphere: u32,
    /// The id of the first curved shape (triangles plus spheres).
    first_curved: u32,
    /// The id of the first plane (triangles, spheres and curved shapes).
    first_plane: u32,
}

impl PrimNumbering {
    /// Numbers the primitives of `scene`.
    pub fn new(scene: &Scene) -> PrimNumbering {
        let mut mesh_first_id = Vec::with_capacity(scene.meshes.len());
        let mut next = 0u32;
        for mesh in &scene.meshes {
            mesh_first_id.push(next);
            next += mesh.triangles.len() as u32;
        }
        let first_curved = next + scene.spheres.len() as u32;
        PrimNumbering {
            mesh_first_id,
            first_sphere: next,
            first_curved,
            first_plane: first_curved + scene.curved.len() as u32,
        }
    }

    /// The id of the first sphere (the number of triangles).
    pub fn first_sphere(&self) -> u32 {
        self.first_sphere
    }

    /// The id of the first plane (the number of triangles, spheres and curved shapes).
    pub fn first_plane(&self) -> u32 {
        self.first_plane
    }

    /// The mesh of triangle `id` and the triangle's index in it.
    pub fn triangle(&self, id: u32) -> (usize, usize) {
        let mesh = self.mesh_first_id.partition_point(|&first| first <= id) - 1;
        (mesh, (id - self.mesh_first_id[mesh]) as usize)
    }

    /// What primitive `id` refers to.
    pub fn prim_ref(&self, id: u32) -> PrimRef {
        if id < self.first_sphere {
            let (mesh, triangle) = self.triangle(id);
            PrimRef::Triangle { mesh, triangle }
        } else if id < self.first_curved {
            PrimRef::Sphere((id - self.first_sphere) as usize)
        } else if id < self.first_plane {
            PrimRef::Curved((id - self.first_curved) as usize)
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
            PrimRef::Plane(i) => self.first_plane + i as u32,
        }
    }
}
