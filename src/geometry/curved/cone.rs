//! The cone variant: a truncated cone around the local y axis, a cylinder when both radii are
//! equal, a pointed cone when one is zero, closed by flat caps unless open. Its side is a
//! quadratic in t (the stable root pair); its caps are disks (`disk.rs`).

use glam::{DVec2, DVec3};

use super::disk::disk_hit;

/// A truncated cone around local +y, from the base circle at y = 0 to the cap circle at
/// y = `height`: a cylinder when both radii are equal, a pointed cone when one is zero. Closed by
/// flat end caps unless `open`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Radius at y = 0 (≥ 0).
    pub base_radius: f32,
    /// Radius at y = height (≥ 0; not both zero).
    pub cap_radius: f32,
    /// Length of the axis (> 0).
    pub height: f32,
    /// No end caps: the side alone, seen from inside through the ends.
    pub open: bool,
}

impl Cone {
    /// The base radius, cap radius and height in f64.
    pub fn dimensions(&self) -> (f64, f64, f64) {
        (
            f64::from(self.base_radius),
            f64::from(self.cap_radius),
            f64::from(self.height),
        )
    }
}

/// The nearest point of a cone's side or (closed) caps to the local point `q` at distance `rho`
/// from the axis in direction `radial`: (point, outward normal, uv).
pub(super) fn cone_point(
    (r0, r1, h): (f64, f64, f64),
    open: bool,
    q: DVec3,
    rho: f64,
    radial: DVec3,
    around: f64,
) -> (DVec3, DVec3, DVec2) {
    // The side's generator from (r0, 0) to (r1, h) in the (distance from axis, height) plane.
    let (gr, gy) = (r1 - r0, h);
    let s = (((rho - r0) * gr + q.y * gy) / (gr * gr + gy * gy)).clamp(0.0, 1.0);
    let (sr, sy) = (r0 + s * gr, s * gy);
    let side_distance = (rho - sr).hypot(q.y - sy);
    let slant = DVec3::new(gy, -gr, 0.0).normalize();
    let mut best = (
        side_distance,
        radial * sr + DVec3::Y * sy,
        radial * slant.x + DVec3::Y * slant.y,
        DVec2::new(around, sy / h),
    );
    if !open {
        for (y, r, normal) in [(0.0, r0, DVec3::NEG_Y), (h, r1, DVec3::Y)] {
            if r <= 0.0 {
                continue;
            }
            let reach = rho.min(r);
            let distance = (rho - reach).hypot(q.y - y);
            if distance < best.0 {
                let uv = DVec2::new(
                    0.5 + 0.5 * radial.x * reach / r,
                    0.5 + 0.5 * radial.z * reach / r,
                );
                best = (distance, radial * reach + DVec3::Y * y, normal, uv);
            }
        }
    }
    (best.1, best.2, best.3)
}

/// Calls `found(t)` for every t where the ray o + t·d (local coordinates) meets `cone`: its
/// side and, unless it is open, its end caps.
pub(super) fn cone_hits(cone: Cone, o: DVec3, d: DVec3, found: &mut impl FnMut(f64)) {
    let (r0, r1, h) = cone.dimensions();
    cone_side_hits(r0, r1, h, o, d, found);
    if !cone.open {
        disk_hit(0.0, 0.0, r0, o, d, found);
        disk_hit(h, 0.0, r1, o, d, found);
    }
}

/// Calls `found(t)` for the (up to two) t where the ray o + t·d meets the side of the cone
/// x² + z² = (r0 + k·y)², k = (r1 − r0)/h, between y = 0 and y = h.
fn cone_side_hits(r0: f64, r1: f64, h: f64, o: DVec3, d: DVec3, found: &mut impl FnMut(f64)) {
    let k = (r1 - r0) / h;
    let rho = r0 + k * o.y;
    let a = d.x * d.x + d.z * d.z - k * k * d.y * d.y;
    let b_half = o.x * d.x + o.z * d.z - k * rho * d.y;
    let c = o.x * o.x + o.z * o.z - rho * rho;
    let mut side = |t: f64| {
        let y = o.y + t * d.y;
        if (0.0..=h).contains(&y) {
            found(t);
        }
    };
    if a == 0.0 {
        // Parallel to a generator (or to a cylinder's axis): at most one crossing.
        if b_half != 0.0 {
            side(-0.5 * c / b_half);
        }
        return;
    }
    let discriminant = b_half * b_half - a * c;
    if discriminant.is_nan() || discriminant < 0.0 {
        return;
    }
    let q = -(b_half + b_half.signum() * discriminant.sqrt());
    if q != 0.0 {
        side(q / a);
        side(c / q);
    }
}
