//! The primitives one BVH indexes, by index: the triangles of every mesh in mesh order, then the
//! spheres, then the curved shapes, then the CSG solids, then the instances. The indices of
//! triangles, spheres and curved shapes are their primitive ids; a CSG solid stands for its
//! leaves' ids and an instance (top level only) for its triangles'. Infinite planes come after them all and stay outside the BVH.

use std::sync::Arc;

use glam::Vec3;
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use super::instance::InstanceRecord;
use crate::geometry::csg::Csg;
use crate::geometry::curved::CurvedShape;
use crate::scene::{CsgObject, Curved, Mesh, Prototype, Sphere};

/// A primitive's geometry.
#[derive(Clone, Copy, Debug)]
// `Curved` is large for a Bézier piece (its 16 control points); shapes are built one at a time.
#[allow(clippy::large_enum_variant)]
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
    /// A CSG solid: `Scene::csg[index]`, whose leaves' ids start at `first_id`.
    Csg {
        /// Index into `Scene::csg`.
        index: u32,
        /// The id of its first leaf.
        first_id: u32,
        /// Its world box.
        bounds: Aabb,
    },
    /// An instance: `Bvh4::instances[index]`.
    Instance {
        /// Index into the instance records.
        index: u32,
        /// Its world box.
        bounds: Aabb,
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
            Shape::Csg { bounds, .. } | Shape::Instance { bounds, .. } => bounds,
        }
    }
}

/// The primitives of one BVH.
#[derive(Clone, Debug)]
pub struct Primitives<'a> {
    meshes: &'a [Mesh],
    spheres: &'a [Sphere],
    curved: &'a [Curved],
    csg: &'a [CsgObject],
    instances: &'a [InstanceRecord],
    /// The id of each CSG solid's first leaf.
    csg_first_id: Vec<u32>,
    /// The index of each mesh's first triangle.
    mesh_first: Vec<u32>,
    /// The index of the first sphere (the number of triangles), kept at hand for the hot path.
    first_sphere: u32,
    /// The index of the first curved shape (triangles and spheres).
    first_curved: u32,
    /// The index of the first CSG solid (triangles, spheres and curved shapes).
    first_csg: u32,
    /// The index of the first instance.
    first_instance: u32,
}

impl<'a> Primitives<'a> {
    /// Indexes the given triangles, spheres, curved shapes and instances.
    pub fn new(
        meshes: &'a [Mesh],
        spheres: &'a [Sphere],
        curved: &'a [Curved],
        instances: &'a [InstanceRecord],
    ) -> Primitives<'a> {
        let mut mesh_first = Vec::with_capacity(meshes.len());
        let mut next = 0u32;
        for mesh in meshes {
            mesh_first.push(next);
            next += mesh.triangles.len() as u32;
        }
        let first_curved = next + spheres.len() as u32;
        Primitives {
            meshes,
            spheres,
            curved,
            csg: &[],
            instances,
            csg_first_id: Vec::new(),
            mesh_first,
            first_sphere: next,
            first_curved,
            first_csg: first_curved + curved.len() as u32,
            first_instance: first_curved + curved.len() as u32,
        }
    }

    /// The same primitives with the CSG solids `csg` after the curved shapes, their leaves
    /// numbered from the first id after the curved shapes'.
    pub fn with_csg(mut self, csg: &'a [CsgObject]) -> Primitives<'a> {
        let mut next = self.first_csg;
        self.csg_first_id = csg
            .iter()
            .map(|c| {
                let first = next;
                next += c.csg.solids.len() as u32;
                first
            })
            .collect();
        self.csg = csg;
        self.first_instance = self.first_csg + csg.len() as u32;
        self
    }

    /// A prototype's triangles, curved shapes and CSG solids, in object space, numbered as
    /// [`crate::scene::PrimNumbering`] numbers an instance's primitives from its first id.
    pub fn of_prototype(prototype: &'a Prototype) -> Primitives<'a> {
        Primitives::new(&prototype.meshes, &[], &prototype.curved, &[]).with_csg(&prototype.csg)
    }

    /// Triangles, spheres, curved shapes and instances.
    pub fn len(&self) -> usize {
        self.first_instance as usize + self.instances.len()
    }

    /// True when there is nothing to index.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when `index` is not a triangle (a sphere, curved shape or instance).
    #[inline(always)]
    pub fn is_analytic(&self, index: u32) -> bool {
        index >= self.first_sphere
    }

    /// The mesh of triangle `index` and the triangle's index in it.
    fn triangle(&self, index: u32) -> (usize, usize) {
        let mesh = self.mesh_first.partition_point(|&first| first <= index) - 1;
        (mesh, (index - self.mesh_first[mesh]) as usize)
    }

    /// The geometry of primitive `index`.
    pub fn shape(&self, index: u32) -> Shape {
        if index >= self.first_instance {
            let i = index - self.first_instance;
            return Shape::Instance {
                index: i,
                bounds: self.instances[i as usize].bounds,
            };
        }
        if index >= self.first_csg {
            let i = index - self.first_csg;
            let (lo, hi) = self.csg[i as usize].csg.bounds();
            return Shape::Csg {
                index: i,
                first_id: self.csg_first_id[i as usize],
                bounds: Aabb::new(lo.into(), hi.into()),
            };
        }
        if index >= self.first_curved {
            let i = index - self.first_curved;
            return Shape::Curved {
                index: i,
                shape: self.curved[i as usize].shape,
            };
        }
        if self.is_analytic(index) {
            let s = &self.spheres[(index - self.first_sphere) as usize];
            return Shape::Sphere {
                center: s.center,
                radius: s.radius,
            };
        }
        Shape::Triangle(self.triangle_points(index))
    }

    /// The vertices of triangle `index` (an index that is not analytic).
    #[inline]
    pub fn triangle_points(&self, index: u32) -> [Vec3; 3] {
        let (mesh, triangle) = self.triangle(index);
        let mesh = &self.meshes[mesh];
        mesh.triangles[triangle].map(|i| mesh.positions[i as usize])
    }

    /// The curved shapes, by `Scene::curved` index.
    pub fn curved(&self) -> Vec<CurvedShape> {
        self.curved.iter().map(|c| c.shape).collect()
    }

    /// The CSG trees, by `Scene::csg` index.
    pub fn csg(&self) -> Vec<Arc<Csg>> {
        self.csg.iter().map(|c| Arc::clone(&c.csg)).collect()
    }

    /// The instance records, by instance index.
    pub fn instances(&self) -> Vec<InstanceRecord> {
        self.instances.to_vec()
    }

    /// Every primitive's bounding box, by index, in parallel on the current rayon pool.
    pub fn bounds(&self) -> Vec<Aabb> {
        let mut out = Vec::with_capacity(self.len());
        for mesh in self.meshes {
            out.par_extend(
                mesh.triangles
                    .par_iter()
                    .map(|t| Shape::Triangle(t.map(|i| mesh.positions[i as usize])).bounds()),
            );
        }
        out.extend((self.first_sphere..self.first_instance).map(|i| self.shape(i).bounds()));
        out.extend(self.instances.iter().map(|r| r.bounds));
        out
    }
}
