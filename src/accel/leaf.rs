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
    /// Packs one to four triangles with their primitive ids.
    pub fn new(tris: impl IntoIterator<Item = ([Vec3; 3], u32)>) -> Tri4 {
        let mut block = Tri4 {
            v: [[Vec4::ZERO; 3]; 3],
            ids: [0; 4],
        };
        let mut n = 0;
        for (lane, (p, id)) in tris.into_iter().enumerate() {
            block.set(lane, &p, id);
            n = lane + 1;
        }
        assert!((1..=4).contains(&n), "a block holds one to four triangles");
        let (p, id) = block.get(0);
        for lane in n..4 {
            block.set(lane, &p, id);
        }
        block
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
