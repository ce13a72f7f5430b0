//! The scene's primitives by id, as the BVH indexes them: the triangles of every mesh in mesh
//! order, then the spheres, then the curved shapes (infinite planes come after them all and stay
//! outside the BVH).

use glam::Vec3;
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use crate::curved::CurvedShape;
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
    /// A cylinder, cone, disk or torus: `Scene::curved[index]`.
    Curved {
        /// Index into `Scene::curved`.
        index: u32,
        /// Its geometry.
        shape: CurvedShape,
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
            Shape::Curved { shape, .. } => {
                let (lo, hi) = shape.bounds();
                Aabb::new(lo.into(), hi.into())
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
    /// The id of the first curved shape (triangles and spheres).
    first_curved: u32,
}

impl<'a> Primitives<'a> {
    /// Numbers the triangles, spheres and curved shapes of `scene`.
    pub fn new(scene: &'a Scene) -> Primitives<'a> {
        let numbering = PrimNumbering::new(scene);
        Primitives {
            scene,
            first_sphere: numbering.first_sphere(),
            first_curved: numbering.first_sphere() + scene.spheres.len() as u32,
            numbering,
        }
    }

    /// Triangles, spheres and curved shapes.
    pub fn len(&self) -> usize {
        self.first_curved as usize + self.scene.curved.len()
    }

    /// True when there is no triangle, sphere or curved shape.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when `id` is an analytic shape (a sphere or a curved shape), not a triangle.
    #[inline(always)]
    pub fn is_analytic(&self, id: u32) -> bool {
        id >= self.first_sphere
    }

    /// The mesh of triangle `id` and the triangle's index in it.
    pub fn triangle(&self, id: u32) -> (usize, usize) {
        self.numbering.triangle(id)
    }

    /// The geometry of primitive `id`.
    pub fn shape(&self, id: u32) -> Shape {
        if id >= self.first_curved {
            let index = id - self.first_curved;
            return Shape::Curved {
                index,
                shape: self.scene.curved[index as usize].shape,
            };
        }
        if self.is_analytic(id) {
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

    /// The scene's curved shapes, by `Scene::curved` index.
    pub fn curved(&self) -> Vec<CurvedShape> {
        self.scene.curved.iter().map(|c| c.shape).collect()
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
        out.extend(self.scene.curved.iter().enumerate().map(|(i, c)| {
            Shape::Curved {
                index: i as u32,
                shape: c.shape,
            }
            .bounds()
        }));
        out
    }
}
