//! The flat curve (Embree's and pbrt-v4's): a ribbon of half-width r(u) that turns to face each
//! ray. Seen along the ray, the curve's centre line is a plane curve; the ray meets the ribbon
//! where that curve passes within r(u) of it, at the point of the centre line closest to the ray,
//! and the hit's depth is that point's. On a leaf of the subdivision (a straight piece) the
//! closest point of the chord gives a first u, refined on the true segment by Newton's method on
//! the squared distance's derivative; the leaf reports the crossing when the chord's closest
//! point falls within half a leaf of it. The ribbon ends square across the curve.

use glam::{DVec3, DVec4};

use super::eval::{Ctrl, eval};

/// A ray's frame for the flat test: its origin, its direction, the unit direction and two unit
/// vectors across it.
pub struct RayFrame {
    pub o: DVec3,
    pub d: DVec3,
    unit: DVec3,
    across: [DVec3; 2],
}

impl RayFrame {
    pub fn new(o: DVec3, d: DVec3) -> RayFrame {
        let unit = d.normalize();
        let x = unit.any_orthonormal_vector();
        RayFrame {
            o,
            d,
            unit,
            across: [x, unit.cross(x)],
        }
    }

    /// A vector's components across the ray, in the two cross directions.
    fn project(&self, v: DVec3) -> (f64, f64) {
        (v.dot(self.across[0]), v.dot(self.across[1]))
    }

    /// The point's offset across the ray.
    fn across(&self, p: DVec3) -> (f64, f64) {
        self.project(p - self.o)
    }

    /// The ray parameter of the point's depth along the ray.
    fn depth(&self, p: DVec3) -> f64 {
        (p - self.o).dot(self.unit) / self.d.length()
    }
}

/// Where the ray meets the ribbon of the leaf from `a` to `b` (over [ua, ub] of `c`): its t and
/// the segment's u, or none.
pub fn ribbon(
    c: &Ctrl,
    (a, b): (DVec4, DVec4),
    [ua, ub]: [f64; 2],
    ray: &RayFrame,
) -> Option<(f64, f64)> {
    let (ax, ay) = ray.across(a.truncate());
    let (bx, by) = ray.across(b.truncate());
    let (ex, ey) = (bx - ax, by - ay);
    let len2 = ex * ex + ey * ey;
    // The foot may fall a little beyond the leaf on the outer side of a bend between two leaves
    // (in neither of them): half a leaf either way is accepted, and both neighbours then refine
    // to the same crossing.
    let foot = if len2 > 0.0 {
        -(ax * ex + ay * ey) / len2
    } else {
        0.5
    };
    if !(-0.5..=1.5).contains(&foot) {
        return None;
    }
    let s = foot.clamp(0.0, 1.0);
    let chord = a.lerp(b, s);
    let (cx, cy) = ray.across(chord.truncate());
    if cx * cx + cy * cy > chord.w * chord.w {
        return None;
    }
    let mut u = (ua + foot * (ub - ua)).clamp(0.0, 1.0);
    let first = u;
    // Newton on g(u) = P(u)·P'(u) (P the centre seen across the ray) for the closest u.
    for _ in 0..8 {
        let [p, dp, ddp] = eval(c, u);
        let (px, py) = ray.across(p.truncate());
        let (vx, vy) = ray.project(dp.truncate());
        let (sx, sy) = ray.project(ddp.truncate());
        let g = px * vx + py * vy;
        let dg = vx * vx + vy * vy + px * sx + py * sy;
        if dg <= 0.0 {
            u = first;
            break;
        }
        u = (u - g / dg).clamp(0.0, 1.0);
    }
    if (u - first).abs() > 2.0 * (ub - ua) {
        u = first;
    }
    let [p, ..] = eval(c, u);
    let (px, py) = ray.across(p.truncate());
    let point = if px * px + py * py <= p.w * p.w {
        p
    } else {
        chord
    };
    Some((ray.depth(point.truncate()), u))
}
