//! The eight-wide node, [`Node8`]: its children's boxes as six plane vectors of eight f32 (SoA,
//! 32-byte aligned, one 256-bit load each) and eight child references, 224 bytes in four cache
//! lines. Its ray test and the ordering of the children it enters are one kernel call,
//! `Kernels::enter8`, under the conservative rules of the four-wide test (`node`).

use obvhs::aabb::Aabb;

use super::wide::{Bvh, EMPTY, WideNode};
use crate::simd::{Kernels, Planes8};

/// An inner node: the boxes of its eight children, lane k for child k.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Node8 {
    /// `planes[2 * axis]` holds the children's minima along `axis`, `planes[2 * axis + 1]`
    /// their maxima.
    pub planes: Planes8,
    /// Child references (`EMPTY` for unused lanes).
    pub children: [u32; 8],
}

/// The eight-wide BVH.
pub type Bvh8 = Bvh<Node8>;

impl WideNode for Node8 {
    const WIDTH: usize = 8;
    const EMPTY: Node8 = Node8 {
        planes: [
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
        ],
        children: [EMPTY; 8],
    };

    fn set_child(&mut self, lane: usize, aabb: &Aabb, child: u32) {
        for axis in 0..3 {
            self.planes[2 * axis][lane] = aabb.min[axis];
            self.planes[2 * axis + 1][lane] = aabb.max[axis];
        }
        self.children[lane] = child;
    }

    #[inline(always)]
    fn children(&self) -> &[u32] {
        &self.children
    }

    #[inline(always)]
    fn children_mut(&mut self) -> &mut [u32] {
        &mut self.children
    }

    /// One word 0, 64, 128 and 192 bytes in: one in each of the four lines a node spans,
    /// wherever its 32-byte alignment puts it in them.
    #[inline(always)]
    fn touch(&self) -> u32 {
        self.planes[0][0].to_bits()
            ^ self.planes[2][0].to_bits()
            ^ self.planes[4][0].to_bits()
            ^ self.children[0]
    }

    #[inline(always)]
    fn prefetch(&self, kernels: Kernels) {
        kernels.prefetch(&self.planes[0][0]);
        kernels.prefetch(&self.planes[2][0]);
        kernels.prefetch(&self.planes[4][0]);
        kernels.prefetch(&self.children[0]);
    }
}
