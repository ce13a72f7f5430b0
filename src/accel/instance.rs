//! An instance as the top level of the BVH holds it: which prototype BVH it draws, the
//! world-to-object transform rays take into it, its world box, and the id of its first triangle.
//! Rays are moved into object space as pbrt-v4 moves them: the origin's rounding error is
//! bounded, and the origin is advanced along the direction past that error box, so a ray spawned
//! off a surface of the instance cannot find that surface again behind its start.

use glam::{Mat3, Vec3};
use obvhs::aabb::Aabb;

use crate::geometry::bounds::box_corners;
use crate::geometry::robust::transform_point_with_error;
use crate::scene::Instance;

/// One instance of a prototype.
#[derive(Clone, Copy, Debug)]
pub struct InstanceRecord {
    /// The linear part of the world-to-object transform.
    linear: Mat3,
    /// Its translation.
    translation: Vec3,
    /// Index into `Bvh4::prototypes`.
    pub prototype: u32,
    /// The primitive id of the instance's first triangle (its prototype's triangle k is
    /// `first_id + k`).
    pub first_id: u32,
    /// The world box of the instance, widened by the rounding of the transform.
    pub bounds: Aabb,
}

/// A ray moved into an instance's object space: the same points as the world ray at parameters
/// `t + shift` for the object ray's `t`.
#[derive(Clone, Copy, Debug)]
pub struct ObjectRay {
    /// Origin, advanced past its rounding error.
    pub origin: Vec3,
    /// Direction (not renormalised: parameters stay the world ray's, less `shift`).
    pub dir: Vec3,
    /// Parameter interval of the object ray.
    pub t_min: f32,
    /// Upper end.
    pub t_max: f32,
    /// World parameter = object parameter + shift.
    pub shift: f32,
}

impl InstanceRecord {
    /// The record of `instance`, whose prototype spans `object_bounds` (min, max; empty when
    /// min > max) and whose first triangle has id `first_id`.
    pub fn new(instance: &Instance, object_bounds: (Vec3, Vec3), first_id: u32) -> InstanceRecord {
        let world = instance.world_from_object;
        let object_from_world = world.inverse();
        let linear = Mat3::from_mat4(world);
        let translation = world.w_axis.truncate();
        let (lo, hi) = object_bounds;
        let mut bounds = Aabb::empty();
        if lo.cmple(hi).all() {
            for corner in box_corners(lo, hi) {
                let (p, error) =
                    transform_point_with_error(&linear, translation, corner, Vec3::ZERO);
                bounds.extend((p - error).into());
                bounds.extend((p + error).into());
            }
        }
        InstanceRecord {
            linear: Mat3::from_mat4(object_from_world),
            translation: object_from_world.w_axis.truncate(),
            prototype: instance.prototype as u32,
            first_id,
            bounds,
        }
    }

    /// The world ray (origin, dir, t_min, t_max) in object space; `None` when it has no
    /// parameter interval left there, or its direction does not survive the transform.
    #[inline(always)]
    pub fn object_ray(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<ObjectRay> {
        let (o, error) =
            transform_point_with_error(&self.linear, self.translation, origin, Vec3::ZERO);
        let d = self.linear * dir;
        let length_squared = d.length_squared();
        if !(length_squared > 0.0 && length_squared.is_finite() && o.is_finite()) {
            return None;
        }
        let shift = d.abs().dot(error) / length_squared;
        let (t_min, t_max) = ((t_min - shift).max(0.0), t_max - shift);
        (t_min < t_max).then_some(ObjectRay {
            origin: o + d * shift,
            dir: d,
            t_min,
            t_max,
            shift,
        })
    }
}
