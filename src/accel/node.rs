//! A conservative ray test against the eight quantized child boxes of an obvhs CWBVH node.
//!
//! obvhs's own node test floors t at 1e-4 and uses a reciprocal direction clamped at ±1/ε, both of
//! which can cull a box that holds a hit. Here the children's boxes are decoded to world space
//! (decoding rounds outward, so the decoded box still holds the child), slab distances are
//! computed from the true reciprocal, and the far distance is widened by its rounding error bound.

use glam::Vec3A;
use obvhs::cwbvh::node::{CwBvhNode, extract_byte64};

use crate::robust::gamma;

/// The ray as the node test needs it.
#[derive(Clone, Copy, Debug)]
pub struct NodeRay {
    /// Ray origin.
    pub origin: Vec3A,
    /// Per-component reciprocal of the direction; zero components become ±1e30 (never ±∞, so
    /// that 0·∞ cannot make a NaN when the origin lies on a slab plane).
    pub inv_dir: Vec3A,
    /// Lower end of the parameter interval.
    pub t_min: f32,
}

impl NodeRay {
    /// Prepares a ray with a finite direction.
    pub fn new(origin: Vec3A, dir: Vec3A, t_min: f32) -> NodeRay {
        let safe = |d: f32| {
            if d.abs() < 1e-30 {
                1e30f32.copysign(d)
            } else {
                1.0 / d
            }
        };
        NodeRay {
            origin,
            inv_dir: Vec3A::new(safe(dir.x), safe(dir.y), safe(dir.z)),
            t_min,
        }
    }
}

/// Widening of the far slab distance: three rounded operations per distance, pbrt-v4's bound.
const FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);

/// The obvhs hit mask of the children of `node` that the ray enters before `t_max`.
#[inline(always)]
pub fn intersect_node(node: &CwBvhNode, ray: &NodeRay, t_max: f32, oct_inv4: u32) -> u32 {
    let scale = Vec3A::new(
        f32::from_bits(u32::from(node.e[0]) << 23),
        f32::from_bits(u32::from(node.e[1]) << 23),
        f32::from_bits(u32::from(node.e[2]) << 23),
    );
    let base = Vec3A::from(node.p);
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let t_far_limit = t_max * FAR_SCALE;
    let mut hit_mask = 0;
    for child in 0..8 {
        if node.child_meta[child] == 0 {
            continue;
        }
        let lo = base
            + Vec3A::new(
                f32::from(node.child_min_x[child]),
                f32::from(node.child_min_y[child]),
                f32::from(node.child_min_z[child]),
            ) * scale;
        let hi = base
            + Vec3A::new(
                f32::from(node.child_max_x[child]),
                f32::from(node.child_max_y[child]),
                f32::from(node.child_max_z[child]),
            ) * scale;
        let t0 = (lo - ray.origin) * ray.inv_dir;
        let t1 = (hi - ray.origin) * ray.inv_dir;
        let t_near = t0.min(t1).max_element().max(ray.t_min);
        let t_far = (t0.max(t1).min_element() * FAR_SCALE).min(t_far_limit);
        if t_near <= t_far {
            hit_mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
        }
    }
    hit_mask
}
