//! The numerically stable ray/sphere test (Haines et al., *Ray Tracing Gems* ch. 7): the
//! discriminant from the ray's closest approach to the centre, and the smaller root from c/q so
//! that neither root suffers cancellation. Where c = |o − centre|² − r² cancels (the origin
//! near the surface: spawned rays, or a camera close to a large sphere), it is formed again in
//! f64 from the exact offset of the origin, where it is (nearly) exact.

use glam::Vec3;

/// The smallest t in (t_min, t_max) where the ray meets the sphere, if any.
#[inline]
pub fn intersect_sphere(
    origin: Vec3,
    dir: Vec3,
    center: Vec3,
    radius: f32,
    t_min: f32,
    t_max: f32,
) -> Option<f32> {
    let (t0, t1) = sphere_roots(origin, dir, center, radius)?;
    if t0 > t_min && t0 < t_max {
        Some(t0)
    } else if t1 > t_min && t1 < t_max {
        Some(t1)
    } else {
        None
    }
}

/// Both parameters where the whole line o + t·d meets the sphere, smaller first (equal for a
/// tangent line), if it does: the roots [`intersect_sphere`] picks from.
#[inline]
pub fn sphere_roots(origin: Vec3, dir: Vec3, center: Vec3, radius: f32) -> Option<(f32, f32)> {
    let f = origin - center;
    let a = dir.length_squared();
    let b_half = -f.dot(dir);
    // f minus its projection on the ray: the offset of the closest approach from the centre.
    let closest = f + (b_half / a) * dir;
    let r2 = radius * radius;
    let discriminant = a * (r2 - closest.length_squared());
    if discriminant < 0.0 || !discriminant.is_finite() {
        return None;
    }
    let mut c = f.length_squared() - r2;
    if c.abs() < 0.5 * r2 {
        let offset = origin.as_dvec3() - center.as_dvec3();
        c = (offset.length_squared() - f64::from(radius) * f64::from(radius)) as f32;
    }
    let q = b_half + b_half.signum() * discriminant.sqrt();
    Some(if q == 0.0 {
        // Ray through the centre with the origin on the sphere, or a tangent ray at t = 0.
        let t = b_half / a;
        (t, t)
    } else {
        let (x, y) = (c / q, q / a);
        if x <= y { (x, y) } else { (y, x) }
    })
}
