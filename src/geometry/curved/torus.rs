//! The torus variant: a ring torus around the local y axis, met by the ray where a quartic in
//! the distance along the ray vanishes, its roots found by bracketing
//! ([`crate::geometry::quartic`]).

use glam::{DVec2, DVec3};

use crate::geometry::quartic::roots_in;

/// Calls `found(t)` for every t in `[t_min, t_max]` (and a little beyond) where the ray meets
/// the torus (x² + y² + z² + R² − r²)² = 4R²(x² + z²). The ray is cut to the chord of the
/// torus's bounding sphere (a little widened: the torus touches that sphere along its outer
/// equator), its origin moved to the chord's start and its direction made unit, so that the
/// quartic in the distance along the chord has coefficients of the torus's own size.
pub(super) fn torus_hits(
    major: f64,
    minor: f64,
    o: DVec3,
    d: DVec3,
    (t_min, t_max): (f64, f64),
    found: &mut impl FnMut(f64),
) {
    let len = d.length();
    if !(len > 0.0 && len.is_finite()) {
        return;
    }
    let u = d / len;
    let bound = major + minor;
    let b = o.dot(u);
    let closest = o - b * u;
    let discriminant = bound * bound - closest.length_squared();
    if discriminant.is_nan() || discriminant < 0.0 {
        return;
    }
    let half_chord = discriminant.sqrt();
    let pad = 1e-3 * bound;
    let start = (-b - half_chord - pad).max(t_min * len);
    let end = (-b + half_chord + pad).min(t_max * len);
    if start.is_nan() || end.is_nan() || start > end {
        return;
    }
    let p = o + start * u;
    let (r2, big) = (minor * minor, major * major);
    let beta = p.dot(u);
    let k = p.length_squared() + big - r2;
    let planar = u.x * u.x + u.z * u.z;
    let coeffs = [
        k * k - 4.0 * big * (p.x * p.x + p.z * p.z),
        4.0 * beta * k - 8.0 * big * (p.x * u.x + p.z * u.z),
        4.0 * beta * beta + 2.0 * k - 4.0 * big * planar,
        4.0 * beta,
        1.0,
    ];
    for &s in roots_in(&coeffs, 0.0, end - start).as_slice() {
        found((start + s) / len);
    }
}

/// The point of a torus of radii `major` and `minor` nearest the local point `q`, which lies in
/// direction `radial` from the axis at angle `around`: (point, outward normal, uv), u around
/// the axis and v around the tube.
pub(super) fn torus_point(
    major: f64,
    minor: f64,
    q: DVec3,
    radial: DVec3,
    around: f64,
) -> (DVec3, DVec3, DVec2) {
    let core = radial * major;
    let n = (q - core).normalize_or(radial);
    let tube = 0.5 + n.y.atan2(n.dot(radial)) / std::f64::consts::TAU;
    (core + n * minor, n, DVec2::new(around, tube))
}
