//! A cubic Bézier segment with a radius: four control points whose x, y, z are the centre's and
//! whose w is the radius, so that one de Casteljau step moves both. Evaluation with the first
//! and second derivatives, halving and restriction to a dyadic parameter range, the hull box of the
//! swept spheres, and how far the segment strays from the straight, linearly thickening piece
//! between its ends.

use glam::{DVec3, DVec4};

/// A segment's control points: (centre, radius) in x, y, z and w.
pub type Ctrl = [DVec4; 4];

/// The position (and radius) of `c` at `u` with its first and second derivatives.
pub fn eval(c: &Ctrl, u: f64) -> [DVec4; 3] {
    let s = 1.0 - u;
    let d1 = [c[1] - c[0], c[2] - c[1], c[3] - c[2]];
    let d2 = [d1[1] - d1[0], d1[2] - d1[1]];
    let p = c[0] * (s * s * s)
        + c[1] * (3.0 * s * s * u)
        + c[2] * (3.0 * s * u * u)
        + c[3] * (u * u * u);
    let dp = 3.0 * (d1[0] * (s * s) + d1[1] * (2.0 * s * u) + d1[2] * (u * u));
    let ddp = 6.0 * (d2[0] * s + d2[1] * u);
    [p, dp, ddp]
}

/// The two halves of `c`, over [0, ½] and [½, 1], each reparametrised to [0, 1].
pub fn halves(c: &Ctrl) -> (Ctrl, Ctrl) {
    let m = |a: DVec4, b: DVec4| 0.5 * (a + b);
    let (a, b, e) = (m(c[0], c[1]), m(c[1], c[2]), m(c[2], c[3]));
    let (f, g) = (m(a, b), m(b, e));
    let h = m(f, g);
    ([c[0], a, f, h], [h, g, e, c[3]])
}

/// `c` over the dyadic range [a, b] ⊂ [0, 1] (a range reached by halvings, as every piece's
/// is), reparametrised to [0, 1]: found by halving towards it.
pub fn restrict(c: &Ctrl, [a, b]: [f64; 2]) -> Ctrl {
    let (mut c, mut lo, mut hi) = (*c, 0.0, 1.0);
    while hi - lo > b - a && hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        let (left, right) = halves(&c);
        if a < mid {
            (c, hi) = (left, mid);
        } else {
            (c, lo) = (right, mid);
        }
    }
    c
}

/// The box of the control points' spheres: it holds every sphere of the sweep (the convex hull
/// property, with the largest control radius, bounds both the centres and the radii).
pub fn hull_box(c: &Ctrl) -> (DVec3, DVec3) {
    let r = c.iter().fold(0.0f64, |m, p| m.max(p.w));
    let (lo, hi) = c
        .iter()
        .fold((c[0].truncate(), c[0].truncate()), |(lo, hi), p| {
            (lo.min(p.truncate()), hi.max(p.truncate()))
        });
    (lo - DVec3::splat(r), hi + DVec3::splat(r))
}

/// How far the segment strays from the line between its ends travelled at constant speed, and
/// its radius from the linear blend of its end radii: the largest distance of control point i
/// from the blend at i/3 (the line's own cubic control points), in the centre and in the radius.
/// For every u the centre and radius differ from the straight piece's by at most these.
pub fn deviation(c: &Ctrl) -> (f64, f64) {
    let mut dc: f64 = 0.0;
    let mut dr: f64 = 0.0;
    for (i, p) in c.iter().enumerate().take(3).skip(1) {
        let line = c[0].lerp(c[3], i as f64 / 3.0);
        dc = dc.max(p.truncate().distance(line.truncate()));
        dr = dr.max((p.w - line.w).abs());
    }
    (dc, dr)
}

/// The largest control radius.
pub fn max_radius(c: &Ctrl) -> f64 {
    c.iter().fold(0.0f64, |m, p| m.max(p.w))
}

/// An estimate of the largest distance between `c` and its linear interpolation between
/// `along` equally spaced samples of u: a bound of the centre's and radius's second
/// derivatives' effect over a spacing, from the control points' deviation.
pub fn span_error(c: &Ctrl, along: u32) -> f64 {
    let (dc, dr) = deviation(c);
    let h = 1.0 / f64::from(along);
    2.25 * h * h * (dc + dr)
}
