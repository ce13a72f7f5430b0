//! The disk variant: a flat disk in the local xz plane, its front facing +y, with an optional
//! hole in the middle (an annulus); the plane crossing here also closes a cone's ends.

use glam::{DVec2, DVec3};

/// Calls `found(t)` where the ray crosses the plane y = `y` between radii `inner` and `outer`.
pub(super) fn disk_hit(
    y: f64,
    inner: f64,
    outer: f64,
    o: DVec3,
    d: DVec3,
    found: &mut impl FnMut(f64),
) {
    if outer <= 0.0 || d.y == 0.0 {
        return;
    }
    let t = (y - o.y) / d.y;
    let (x, z) = (o.x + t * d.x, o.z + t * d.z);
    let r2 = x * x + z * z;
    if r2 <= outer * outer && r2 >= inner * inner {
        found(t);
    }
}

/// The point of a disk of outer radius `r` nearest the local point `q`: (point, normal, uv),
/// the radius mapped to [0, 1] across the disk's plane.
pub(super) fn disk_point(r: f64, q: DVec3) -> (DVec3, DVec3, DVec2) {
    (
        DVec3::new(q.x, 0.0, q.z),
        DVec3::Y,
        DVec2::new(0.5 + 0.5 * q.x / r, 0.5 + 0.5 * q.z / r),
    )
}
