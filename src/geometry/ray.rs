//! The parametric ray R(t) = P0 + t·V that every visibility question in raio is asked with.

use glam::Vec3;

use crate::geometry::robust::offset_ray_origin;

/// A ray with the parameter interval (t_min, t_max) that counts as a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// P0, the origin.
    pub origin: Vec3,
    /// V, the direction (not necessarily unit length; t is measured in units of |V|).
    pub dir: Vec3,
    /// Hits at t ≤ t_min are ignored, and so is everything behind the origin (t ≤ 0).
    pub t_min: f32,
    /// Hits at t ≥ t_max are ignored.
    pub t_max: f32,
    /// The primitive id of the flat triangle the ray leaves ([`NO_PRIM`]: none), which it
    /// cannot meet again: spawned past the triangle's plane, the ray lies wholly on one side of
    /// it, so visibility skips that triangle instead of testing (and refining) a hit at t ≈ 0.
    pub leaving: u32,
}

/// No primitive: the [`Ray::leaving`] of a ray that starts on no triangle.
pub const NO_PRIM: u32 = u32::MAX;

impl Ray {
    /// A ray over (0, ∞).
    pub fn new(origin: Vec3, dir: Vec3) -> Ray {
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max: f32::INFINITY,
            leaving: NO_PRIM,
        }
    }

    /// The same ray, leaving the flat triangle `prim` ([`NO_PRIM`]: none).
    pub fn leaving(self, prim: u32) -> Ray {
        Ray {
            leaving: prim,
            ..self
        }
    }

    /// R(t) = P0 + t·V.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }

    /// True when the ray can be traced: finite origin, finite non-zero direction and an interval
    /// that is not NaN. Anything else is a miss, never a hang.
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite()
            && self.dir.is_finite()
            && self.dir != Vec3::ZERO
            && !self.t_min.is_nan()
            && !self.t_max.is_nan()
            && self.t_min < self.t_max
    }

    /// A ray leaving a surface point along `dir`, its origin offset past the point's error box.
    pub fn spawn(p: Vec3, p_error: Vec3, n: Vec3, dir: Vec3) -> Ray {
        Ray::new(offset_ray_origin(p, p_error, n, dir), dir)
    }

    /// A ray from a surface point towards `target` that stops just short of it (shadow rays to
    /// a point light). `target` must not lie on a surface: see [`Ray::spawn_between`].
    pub fn spawn_to(p: Vec3, p_error: Vec3, n: Vec3, target: Vec3) -> Ray {
        let origin = offset_ray_origin(p, p_error, n, target - p);
        Ray {
            origin,
            dir: target - origin,
            t_min: 0.0,
            t_max: 1.0 - SHADOW_EPSILON,
            leaving: NO_PRIM,
        }
    }

    /// A ray between two surface points (p, p_error, n) that hits neither surface: both ends
    /// are pushed past their error boxes and the ray stops just short of the far one
    /// (visibility between surfaces: a shadow ray to a point on an emitter, or to another point
    /// of the same surface). The far end is pushed towards the origin's side of its surface; when
    /// the origin lies within the error slab of that surface (the same or a touching surface),
    /// it is pushed the way the origin was, so that both ends stay on one side. The far end's
    /// push also covers the rounding of the direction.
    pub fn spawn_between(from: (Vec3, Vec3, Vec3), to: (Vec3, Vec3, Vec3)) -> Ray {
        let (p0, error0, n0) = from;
        let (p1, error1, n1) = to;
        let origin = offset_ray_origin(p0, error0, n0, p1 - p0);
        let towards_origin = origin - p1;
        let slab = n1.abs().dot(error1 + 2.0 * error0);
        let side = if towards_origin.dot(n1).abs() > slab {
            towards_origin
        } else {
            origin - p0
        };
        // The ray ends at origin + dir, and dir = target − origin is rounded: the far end's
        // error box grows by that rounding.
        let error1 = error1 + (p1 - origin).abs() * f32::EPSILON;
        let target = offset_ray_origin(p1, error1, n1, side);
        Ray {
            origin,
            dir: target - origin,
            t_min: 0.0,
            t_max: 1.0 - SHADOW_EPSILON,
            leaving: NO_PRIM,
        }
    }
}

/// Fraction of a shadow ray's length left out at the light's end.
pub const SHADOW_EPSILON: f32 = 1.0e-4;
