//! What a BVH leaf holds: up to four triangles with their vertices in SoA (one SIMD lane per
//! triangle), or a short run of analytic shapes (spheres, and curved shapes and instances kept
//! beside the leaves).

use glam::{Vec3, Vec4};

/// Up to four triangles: `v[vertex][axis]` holds that coordinate of each triangle, lane k for
/// triangle k. Unused lanes repeat lane 0 (so they hold no special values) and are masked off.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Tri4 {
    /// Vertex coordinates.
    pub v: [[Vec4; 3]; 3],
    /// Primitive ids (unused lanes repeat lane 0's).
    pub ids: [u32; 4],
}

impl Tri4 {
    /// Packs one to four triangles with their primitive ids; the lanes past them repeat the
    /// first.
    pub fn new(tris: &[([Vec3; 3], u32)]) -> Tri4 {
        assert!(
            (1..=4).contains(&tris.len()),
            "a block holds one to four triangles"
        );
        let lane = |k: usize| tris.get(k).unwrap_or(&tris[0]);
        let (a, b, c, d) = (lane(0), lane(1), lane(2), lane(3));
        Tri4 {
            v: std::array::from_fn(|vertex| {
                std::array::from_fn(|axis| {
                    Vec4::new(
                        a.0[vertex][axis],
                        b.0[vertex][axis],
                        c.0[vertex][axis],
                        d.0[vertex][axis],
                    )
                })
            }),
            ids: [a.1, b.1, c.1, d.1],
        }
    }

    /// Sets lane `lane` to the triangle `p` with id `id`.
    pub fn set(&mut self, lane: usize, p: &[Vec3; 3], id: u32) {
        for (vertex, point) in p.iter().enumerate() {
            for axis in 0..3 {
                self.v[vertex][axis][lane] = point[axis];
            }
        }
        self.ids[lane] = id;
    }

    /// The vertices and id of lane `lane`.
    pub fn get(&self, lane: usize) -> ([Vec3; 3], u32) {
        let vertex =
            |k: usize| Vec3::new(self.v[k][0][lane], self.v[k][1][lane], self.v[k][2][lane]);
        ([vertex(0), vertex(1), vertex(2)], self.ids[lane])
    }
}

/// An analytic shape in a leaf: a sphere inline (compact, as the hot path of sphere scenes
/// wants it), a curved shape by its index into `Bvh4::curved`.
#[derive(Clone, Copy, Debug)]
pub enum Analytic {
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// `Bvh4::curved[i]`.
    Curved(u32),
    /// `Bvh4::csg[i]`, whose hits add the leaf's number to the record's id.
    Csg(u32),
    /// `Bvh4::instances[i]` (top level only).
    Instance(u32),
}

/// An analytic shape with its primitive id.
#[derive(Clone, Copy, Debug)]
pub struct AnalyticRecord {
    /// The shape.
    pub shape: Analytic,
    /// Primitive id.
    pub id: u32,
}
