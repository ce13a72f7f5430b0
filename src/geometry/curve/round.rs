//! The round curve (POV-Ray's `sphere_sweep`): the union of the spheres of centre c(u) and
//! radius r(u). A point p lies on it where f(p) = min over u of (|p − c(u)| − r(u)) is 0.
//!
//! A straight piece whose radius changes linearly (the leaf of the subdivision) sweeps a *round
//! cone*: the convex hull of its two end spheres, bounded by the two spheres and the cone
//! tangent to both. The ray meets a convex set in one interval, whose ends are the least and the
//! greatest of the ray's crossings of the spheres and of the cone inside its band. The hit is
//! then refined on the true segment by Newton's method on (t, u) — |R(t) − c(u)| − r(u) = 0 and
//! its u-derivative = 0 (u the closest parameter) — and kept only where it settles near the
//! round cone's crossing, else the crossing stands (it lies within the leaf's deviation of the
//! surface already).

use glam::{DVec3, DVec4};

use super::eval::{Ctrl, eval};

/// The roots of a t² + 2 b t + c = 0 (real ones, the stable pair), or none.
fn roots(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        return (b != 0.0).then(|| (-c / (2.0 * b), -c / (2.0 * b)));
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -(b + disc.sqrt().copysign(b));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some((t0.min(t1), t0.max(t1)))
}

/// Where the ray q + t·d (q relative to the sphere's centre) crosses a sphere of radius r.
fn sphere(q: DVec3, d: DVec3, r: f64) -> Option<(f64, f64)> {
    roots(d.dot(d), q.dot(d), q.dot(q) - r * r)
}

/// The interval of t where the ray o + t·d is inside the round cone from (a, ra) to (b, rb),
/// with the axis parameter s ∈ [0, 1] nearest each end.
pub fn round_cone(a: DVec4, b: DVec4, o: DVec3, d: DVec3) -> Option<[(f64, f64); 2]> {
    // Work from the point of the ray nearest a, so that a far origin does not cancel.
    let (pa, pb) = (a.truncate(), b.truncate());
    let shift = -(o - pa).dot(d) / d.dot(d);
    let q = o + shift * d - pa;
    let w = pb - pa;
    let length = w.length();
    let (ra, rb) = (a.w, b.w);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut take = |t: f64| {
        lo = lo.min(t);
        hi = hi.max(t);
    };
    if length <= (ra - rb).abs() {
        // One sphere holds the other.
        let (c, r) = if ra >= rb { (DVec3::ZERO, ra) } else { (w, rb) };
        let (t0, t1) = sphere(q - c, d, r)?;
        take(t0);
        take(t1);
    } else {
        for (c, r) in [(DVec3::ZERO, ra), (w, rb)] {
            if let Some((t0, t1)) = sphere(q - c, d, r) {
                take(t0);
                take(t1);
            }
        }
        let e = w / length;
        let sin = (ra - rb) / length;
        let cos2 = 1.0 - sin * sin;
        let band = (ra * sin, length + rb * sin);
        // (|q|² − y²)·cos² = (ra − y·sin)², y = q·e: a quadratic in t.
        let (y0, dy) = (q.dot(e), d.dot(e));
        let qa = (d.dot(d) - dy * dy) * cos2 - dy * dy * sin * sin;
        let qb = (q.dot(d) - y0 * dy) * cos2 + (ra - y0 * sin) * dy * sin;
        let qc = (q.dot(q) - y0 * y0) * cos2 - (ra - y0 * sin).powi(2);
        if let Some((t0, t1)) = roots(qa, qb, qc) {
            for t in [t0, t1] {
                let y = y0 + t * dy;
                if y >= band.0 && y <= band.1 && ra - y * sin >= 0.0 {
                    take(t);
                }
            }
        }
    }
    if lo > hi {
        return None;
    }
    let s_at = |t: f64| ((q + t * d).dot(w) / length.max(1e-300).powi(2)).clamp(0.0, 1.0);
    Some([(lo + shift, s_at(lo)), (hi + shift, s_at(hi))])
}

/// Newton's method on (t, u) for the ray o + t·d against the sweep of `c` from (t, u): the
/// point where the ray crosses the sphere of the closest parameter u. At an end of the segment
/// (u leaves [0, 1]) the end sphere's crossing nearest t. `None` when it does not settle.
pub fn refine(c: &Ctrl, o: DVec3, d: DVec3, (mut t, mut u): (f64, f64)) -> Option<(f64, f64)> {
    let scale = c
        .iter()
        .fold(0.0f64, |m, p| m.max(p.truncate().abs().max_element() + p.w));
    for _ in 0..16 {
        let [p, dp, ddp] = eval(c, u);
        let w = o + t * d - p.truncate();
        let rho = w.length();
        if rho == 0.0 {
            return None;
        }
        let n = w / rho;
        let (c1, c2) = (dp.truncate(), ddp.truncate());
        let f1 = rho - p.w;
        let f2 = -n.dot(c1) - dp.w;
        let j11 = n.dot(d);
        let j12 = f2;
        let j21 = -(d.dot(c1) - n.dot(c1) * n.dot(d)) / rho;
        let j22 = (c1.dot(c1) - w.dot(c2) - n.dot(c1).powi(2)) / rho - ddp.w;
        let det = j11 * j22 - j12 * j21;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dt = (f1 * j22 - f2 * j12) / det;
        let du = (j11 * f2 - j21 * f1) / det;
        t -= dt;
        u -= du;
        if !(0.0..=1.0).contains(&u) {
            return end_sphere(c, o, d, t, u.clamp(0.0, 1.0));
        }
        if (dt * d).length() <= 1e-14 * scale && du.abs() <= 1e-13 {
            return Some((t, u));
        }
    }
    None
}

/// The crossing nearest `t` of the ray with the sphere at the end `u` (0 or 1) of `c`, when the
/// end is the closest parameter there (the sweep's radius-corrected distance grows into the
/// segment).
fn end_sphere(c: &Ctrl, o: DVec3, d: DVec3, t: f64, u: f64) -> Option<(f64, f64)> {
    let [p, dp, _] = eval(c, u);
    let centre = p.truncate();
    let shift = -(o - centre).dot(d) / d.dot(d);
    let q = o + shift * d - centre;
    let (t0, t1) = sphere(q, d, p.w)?;
    let near = if (t0 + shift - t).abs() <= (t1 + shift - t).abs() {
        t0
    } else {
        t1
    };
    let hit = q + near * d;
    // The slope of |p − c(u)| − r(u) into the segment must not be negative.
    let slope = -hit.normalize_or_zero().dot(dp.truncate()) - dp.w;
    let inward = if u == 0.0 { slope } else { -slope };
    (inward >= 0.0).then_some((near + shift, u))
}
