//! The scene's primitives by id, as the BVH indexes them: the triangles of every mesh in mesh
//! order, then the spheres (infinite planes come after both and stay outside the BVH).

use glam::Vec3;
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use crate::scene::Scene;

/// A primitive's geometry.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// A triangle's three vertices.
    Triangle([Vec3; 3]),
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
}

impl Shape {
    /// The primitive's bounding box.
    pub fn bounds(&self) -> Aabb {
        match *self {
            Shape::Triangle([a, b, c]) => Aabb::new(a.min(b).min(c).into(), a.max(b).max(c).into()),
            Shape::Sphere { center, radius } => {
                let r = Vec3::splat(radius);
                Aabb::new((center - r).into(), (center + r).into())
            }
        }
    }
}

/// The primitive ids of a scene.
#[derive(Clone, Debug)]
pub struct Primitives<'a> {
    scene: &'a Scene,
    /// The id of each mesh's first triangle.
    pub mesh_first_id: Vec<u32>,
    /// The id of the first sphere (the number of triangles).
    pub first_sphere: u32,
}

impl<'a> Primitives<'a> {
    /// Numbers the triangles and spheres of `scene`.
    pub fn new(scene: &'a Scene) -> Primitives<'a> {
        let mut mesh_first_id = Vec::with_capacity(scene.meshes.len());
        let mut next = 0u32;
        for mesh in &scene.meshes {
            mesh_first_id.push(next);
            next += mesh.triangles.len() as u32;
        }
        Primitives {
            scene,
            mesh_first_id,
            first_sphere: next,
        }
    }

    /// Triangles and spheres.
    pub fn len(&self) -> usize {
        self.first_sphere as usize + self.scene.spheres.len()
    }

    /// True when there is no triangle and no sphere.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when `id` is a sphere.
    #[inline(always)]
    pub fn is_sphere(&self, id: u32) -> bool {
        id >= self.first_sphere
    }

    /// The mesh of triangle `id` and the triangle's index in it.
    pub fn triangle(&self, id: u32) -> (usize, usize) {
        let mesh = self.mesh_first_id.partition_point(|&first| first <= id) - 1;
        (mesh, (id - self.mesh_first_id[mesh]) as usize)
    }

    /// The geometry of primitive `id`.
    pub fn shape(&self, id: u32) -> Shape {
        if self.is_sphere(id) {
            let s = &self.scene.spheres[(id - self.first_sphere) as usize];
            return Shape::Sphere {
                center: s.center,
                radius: s.radius,
            };
        }
        let (mesh, triangle) = self.triangle(id);
        let mesh = &self.scene.meshes[mesh];
        Shape::Triangle(mesh.triangles[triangle].map(|i| mesh.positions[i as usize]))
    }

    /// Every primitive's bounding box, by id, in parallel on the current rayon pool.
    pub fn bounds(&self) -> Vec<Aabb> {
        let mut out = Vec::with_capacity(self.len());
        for mesh in &self.scene.meshes {
            out.par_extend(
                mesh.triangles
                    .par_iter()
                    .map(|t| Shape::Triangle(t.map(|i| mesh.positions[i as usize])).bounds()),
            );
        }
        out.extend(self.scene.spheres.iter().map(|s| {
            Shape::Sphere {
                center: s.center,
                radius: s.radius,
            }
            .bounds()
        }));
        out
    }
}
