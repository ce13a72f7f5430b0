//! The scene's primitives by id, as the BVH indexes them: the triangles of every mesh in mesh
//! order, then the spheres (infinite planes come after both and stay outside the BVH).

use glam::Vec3;
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use crate::scene::{PrimNumbering, Scene};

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
    /// The ids of the scene's primitives.
    pub numbering: PrimNumbering,
    /// The id of the first sphere (the number of triangles), kept at hand for the hot path.
    first_sphere: u32,
}

impl<'a> Primitives<'a> {
    /// Numbers the triangles and spheres of `scene`.
    pub fn new(scene: &'a Scene) -> Primitives<'a> {
        let numbering = PrimNumbering::new(scene);
        Primitives {
            scene,
            first_sphere: numbering.first_sphere(),
            numbering,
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
        self.numbering.triangle(id)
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
