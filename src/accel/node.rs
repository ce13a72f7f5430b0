//! The four-wide node, [`Node4`], and a conservative ray test against its four child boxes, one
//! SIMD lane per child.
//!
//! Slab distances are (plane − origin) · (1/d): three roundings (the difference, the reciprocal,
//! the product), so each is within γ(3) of its exact value, relative, and keeps its sign. Scaling
//! the far end of every interval by [`T_FAR_SCALE`] then covers the error of both ends, so a box
//! that the exact ray enters is never culled (pbrt-v4's `Bounds3::IntersectP` argument). The
//! ray's own t_min is used (no fixed floor), and a NaN anywhere counts as a hit, never a miss.

use glam::{Vec3, Vec4};
use obvhs::aabb::Aabb;

use super::wide::{Bvh, EMPTY, WideNode};
use crate::geometry::robust::gamma;
use crate::simd::Kernels;

/// An inner node: the boxes of its four children, lane k for child k.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node4 {
    /// `bounds[axis][0]` holds the children's minima along `axis`, `bounds[axis][1]` their maxima.
    pub bounds: [[Vec4; 2]; 3],
    /// Child references (`EMPTY` for unused lanes).
    pub children: [u32; 4],
}

/// The four-wide BVH.
pub type Bvh4 = Bvh<Node4>;

impl WideNode for Node4 {
    const WIDTH: usize = 4;
    const EMPTY: Node4 = Node4 {
        bounds: [[Vec4::INFINITY, Vec4::NEG_INFINITY]; 3],
        children: [EMPTY; 4],
    };

    fn set_child(&mut self, lane: usize, aabb: &Aabb, child: u32) {
        for axis in 0..3 {
            self.bounds[axis][0][lane] = aabb.min[axis];
            self.bounds[axis][1][lane] = aabb.max[axis];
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

    #[inline(always)]
    fn touch(&self) -> u32 {
        self.bounds[0][0].x.to_bits() ^ self.children[0]
    }

    #[inline(always)]
    fn prefetch(&self, kernels: Kernels) {
        kernels.prefetch(&self.bounds[0][0]);
        kernels.prefetch(&self.children);
    }
}

/// 1 + 4γ(3): enough to cover (1 + γ(3)) / (1 − γ(3)) after its own rounding.
pub const T_FAR_SCALE: f32 = 1.0 + 4.0 * gamma(3);

/// The ray as the node test needs it (splatted across the lanes where it is used).
#[derive(Clone, Copy, Debug)]
pub struct NodeRay {
    /// Ray origin.
    pub origin: Vec3,
    /// Per-component reciprocal of the direction; zero components become ±1e30 (never ±∞, so
    /// that 0·∞ cannot make a NaN when the origin lies on a slab plane).
    pub inv_dir: Vec3,
    /// Per axis: the direction is negative, so the ray meets the maximum plane first.
    pub negative: [bool; 3],
    /// Lower end of the parameter interval.
    pub t_min: f32,
}

/// The children of `node` that the ray may enter at some t in [t_min, t_max], as a bit mask
/// (bit k for child k), and the (rounded) entry distance of each.
#[inline(always)]
pub fn intersect_node4(node: &Node4, ray: &NodeRay, t_max: f32) -> (u32, Vec4) {
    let mut t_near = Vec4::splat(ray.t_min);
    let mut t_far = Vec4::splat(t_max);
    for axis in 0..3 {
        let near = usize::from(ray.negative[axis]);
        let far = usize::from(!ray.negative[axis]);
        let planes = &node.bounds[axis];
        let origin = Vec4::splat(ray.origin[axis]);
        let inv_dir = Vec4::splat(ray.inv_dir[axis]);
        t_near = t_near.max((planes[near] - origin) * inv_dir);
        t_far = t_far.min((planes[far] - origin) * inv_dir);
    }
    let entered = !t_near.cmpgt(t_far * Vec4::splat(T_FAR_SCALE));
    (entered.bitmask(), t_near)
}
