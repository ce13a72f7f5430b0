//! A conservative ray test against the eight quantized child boxes of an obvhs CWBVH node.
//!
//! obvhs's own node test floors t at 1e-4 and uses a reciprocal direction clamped at ±1/ε, both of
//! which can cull a box that holds a hit. Here the ray's own t_min and the true reciprocal are
//! used, and every slab interval is widened by a bound on its rounding error.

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

/// Bound on the absolute rounding error of a slab distance q·(s·V⁻¹) + (p − o)·V⁻¹, relative to
/// the magnitudes of its two terms: one rounding for the reciprocal, one each for the difference,
/// the two products and the sum.
const SLAB_ERROR: f32 = gamma(5);

/// The obvhs hit mask of the children of `node` that the ray enters before `t_max`. Four
/// children are tested at a time (glam's `Vec4` maps onto SSE/NEON lanes).
///
/// The slab distances are computed in obvhs's fused form — each quantized plane is
/// q·(scale/V) + (p − o)/V — and every interval is widened by a bound on that form's absolute
/// rounding error, taken once per axis from the magnitudes of its two terms. A NaN anywhere
/// counts as a hit, never as a miss.
#[inline(always)]
pub fn intersect_node(node: &CwBvhNode, ray: &NodeRay, t_max: f32, oct_inv4: u32) -> u32 {
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let planes = [
        (&node.child_min_x, &node.child_max_x),
        (&node.child_min_y, &node.child_max_y),
        (&node.child_min_z, &node.child_max_z),
    ];
    // Per axis: the planes the ray meets first and last (by direction sign), the two terms of
    // the fused distance, and the error pad.
    let mut axes = [(planes[0].0, planes[0].1, 0.0f32, 0.0f32, 0.0f32); 3];
    for (axis, slot) in axes.iter_mut().enumerate() {
        let inv = ray.inv_dir[axis];
        let step = f32::from_bits(u32::from(node.e[axis]) << 23) * inv;
        let offset = (node.p[axis] - ray.origin[axis]) * inv;
        let pad = SLAB_ERROR * (255.0 * step.abs() + offset.abs());
        let (lo, hi) = planes[axis];
        *slot = if inv.is_sign_negative() {
            (hi, lo, step, offset, pad)
        } else {
            (lo, hi, step, offset, pad)
        };
    }
    let mut hit_mask = 0;
    for half in 0..2 {
        let base = half * 4;
        let mut t_near = Vec4::splat(ray.t_min);
        let mut t_far = Vec4::splat(t_max);
        for &(near_q, far_q, step, offset, pad) in &axes {
            let q = |qs: &[u8; 8]| {
                Vec4::new(
                    f32::from(qs[base]),
                    f32::from(qs[base + 1]),
                    f32::from(qs[base + 2]),
                    f32::from(qs[base + 3]),
                )
            };
            let step = Vec4::splat(step);
            let offset = Vec4::splat(offset);
            t_near = t_near.max(q(near_q) * step + offset - Vec4::splat(pad));
            t_far = t_far.min(q(far_q) * step + offset + Vec4::splat(pad));
        }
        let mut entered = !t_near.cmpgt(t_far).bitmask() & 0xf;
        while entered != 0 {
            let lane = entered.trailing_zeros() as usize;
            entered &= entered - 1;
            let child = base + lane;
            if node.child_meta[child] != 0 {
                hit_mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
            }
        }
    }
    hit_mask
}
