//! A conservative ray test against the eight quantized child boxes of an obvhs CWBVH node.
//!
//! obvhs's own node test floors t at 1e-4 and uses a reciprocal direction clamped at ±1/ε, both of
//! which can cull a box that holds a hit. Here the children's boxes are decoded to world space
//! (decoding rounds outward, so the decoded box still holds the child), slab distances are
//! computed from the true reciprocal, and the far distance is widened by its rounding error bound.

use glam::{Vec3A, Vec4};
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

/// The obvhs hit mask of the children of `node` that the ray enters before `t_max`. Four
/// children are tested at a time (glam's `Vec4` maps onto SSE/NEON lanes).
#[inline(always)]
pub fn intersect_node(node: &CwBvhNode, ray: &NodeRay, t_max: f32, oct_inv4: u32) -> u32 {
    let scale = [0, 1, 2].map(|k| f32::from_bits(u32::from(node.e[k]) << 23));
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let t_far_limit = Vec4::splat(t_max * FAR_SCALE);
    let t_min = Vec4::splat(ray.t_min);
    // Per axis, the quantized planes the ray meets first and last, chosen by its direction sign.
    let planes = [
        (&node.child_min_x, &node.child_max_x),
        (&node.child_min_y, &node.child_max_y),
        (&node.child_min_z, &node.child_max_z),
    ];
    let mut hit_mask = 0;
    for half in 0..2 {
        let lanes = half * 4..half * 4 + 4;
        let mut t_near = t_min;
        let mut t_far = t_far_limit;
        for axis in 0..3 {
            let (lo, hi) = planes[axis];
            let (near_q, far_q) = if ray.inv_dir[axis].is_sign_negative() {
                (hi, lo)
            } else {
                (lo, hi)
            };
            let q = |qs: &[u8; 8]| {
                let s = &qs[lanes.clone()];
                Vec4::new(
                    f32::from(s[0]),
                    f32::from(s[1]),
                    f32::from(s[2]),
                    f32::from(s[3]),
                )
            };
            let base = Vec4::splat(node.p[axis]);
            let scale = Vec4::splat(scale[axis]);
            let origin = Vec4::splat(ray.origin[axis]);
            let inv = Vec4::splat(ray.inv_dir[axis]);
            let near = ((base + q(near_q) * scale) - origin) * inv;
            let far = ((base + q(far_q) * scale) - origin) * inv;
            t_near = t_near.max(near);
            t_far = t_far.min(far * FAR_SCALE);
        }
        let mut entered = t_near.cmple(t_far).bitmask();
        while entered != 0 {
            let lane = entered.trailing_zeros() as usize;
            entered &= entered - 1;
            let child = half * 4 + lane;
            if node.child_meta[child] != 0 {
                hit_mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
            }
        }
    }
    hit_mask
}
