//! The nearest root of a ray in a piece, found by subdivision with a certificate.
//!
//! The piece's parameter box is searched depth first, nearest part first. Each box's net (the
//! patch restricted to it) is seen in the ray's frame: two coordinates across the ray, one along
//! it. A box whose control points lie all on one side of the ray in either cross coordinate
//! cannot meet the ray (the convex hull property); nor can one whose points all lie before the
//! range or beyond the nearest hit found so far. A box that survives is
//!
//! - a hit, when its net spans less than the tolerance (the surface there is within it of the
//!   ray): the patch at the box's centre;
//! - refined by Newton's method, when the net's derivative coefficients prove that the map from
//!   (u, v) to the plane across the ray is one to one on the box: the interval of the Jacobian's
//!   determinant over the box excludes 0, so the box holds at most one root, and a refinement
//!   that meets the patch inside the box has found it;
//! - otherwise (or when Newton's refinement is lost) halved across its longer side in space, at
//!   most [`MAX_DEPTH`] times: bounded work, no loop. Halving along the longer side keeps a pole
//!   (a row of the net collapsed to a point, where every box along the edge holds the same
//!   point) to one box per level.
//!
//! Every root is therefore within the tolerance of a reported point or is farther than the hit
//! reported: grazing rays with two roots close together and rays through the poles included.

use glam::DVec3;

use super::eval::{Net, local};
use super::newton::{Outcome, ParamBox, ray_model, refine};
use super::split::sub_net;

/// The most halvings of a piece's box on one path of the search.
pub const MAX_DEPTH: usize = 48;

/// The ray in its own orthonormal frame: origin, unit direction, two unit vectors across it, and
/// the length of the caller's direction (t = distance along the unit direction / length).
struct Frame {
    o: DVec3,
    unit: DVec3,
    across: (DVec3, DVec3),
    length: f64,
}

impl Frame {
    /// A point as (across₁, across₂, distance along the ray).
    fn see(&self, p: DVec3) -> DVec3 {
        let r = p - self.o;
        DVec3::new(self.across.0.dot(r), self.across.1.dot(r), self.unit.dot(r))
    }
}

/// What a search works to: the distances below which a net counts as a point (`span`), the ray
/// is taken to touch a hull (`pad`), and Newton's residual is met (`newton`).
struct Tolerances {
    span: f64,
    pad: f64,
    newton: f64,
}

/// The interval [lo, hi] of numbers `f(k)` for k in `ks`.
fn interval(ks: impl Iterator<Item = f64>) -> (f64, f64) {
    ks.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    })
}

/// The interval product.
fn times(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    interval([a.0 * b.0, a.0 * b.1, a.1 * b.0, a.1 * b.1].into_iter())
}

/// Whether the projected net `q` (the box's net in the ray's frame) maps its box one to one
/// onto the plane across the ray: the Bézier coefficients of ∂x/∂u, ∂x/∂v, ∂y/∂u, ∂y/∂v bound
/// them over the box, and the determinant's interval then excludes 0.
fn one_to_one(q: &[DVec3; 16]) -> bool {
    let along_u = |f: fn(DVec3) -> f64| {
        interval((0..4).flat_map(|i| (0..3).map(move |j| f(q[4 * i + j + 1]) - f(q[4 * i + j]))))
    };
    let along_v = |f: fn(DVec3) -> f64| {
        interval((0..3).flat_map(|i| (0..4).map(move |j| f(q[4 * i + j + 4]) - f(q[4 * i + j]))))
    };
    let (xu, xv) = (along_u(|p| p.x), along_v(|p| p.x));
    let (yu, yv) = (along_u(|p| p.y), along_v(|p| p.y));
    let (a, b) = (times(xu, yv), times(xv, yu));
    let det = (a.0 - b.1, a.1 - b.0);
    det.0 > 0.0 || det.1 < 0.0
}

/// The cubic `c` halved at its middle by de Casteljau's construction: the two halves' control
/// points.
fn halve(c: [DVec3; 4]) -> ([DVec3; 4], [DVec3; 4]) {
    let m = [
        c[0].midpoint(c[1]),
        c[1].midpoint(c[2]),
        c[2].midpoint(c[3]),
    ];
    let n = [m[0].midpoint(m[1]), m[1].midpoint(m[2])];
    let centre = n[0].midpoint(n[1]);
    ([c[0], m[0], n[0], centre], [centre, n[1], m[2], c[3]])
}

/// A box waiting to be searched: its parameter box, its depth, a bound below of its distances
/// along the ray, and its net in the ray's frame.
type Pending = (ParamBox, usize, f64, [DVec3; 16]);

/// The box's two halves across its longer side in space (measured on the net's edges), with
/// their nets, the nearer along the ray (by the parent net's corners on its side) last.
fn halves(within: ParamBox, q: &[DVec3; 16], depth: usize) -> [Pending; 2] {
    let span_u = (0..4)
        .map(|i| q[4 * i + 3].distance(q[4 * i]))
        .fold(0.0, f64::max);
    let span_v = (0..4).map(|j| q[12 + j].distance(q[j])).fold(0.0, f64::max);
    let (um, vm) = within.center();
    let (mut a, mut b) = (within, within);
    let (mut qa, mut qb) = (*q, *q);
    let near = |i: usize, j: usize| q[i].z.min(q[j].z);
    let keys = if span_u >= span_v {
        (a.u[1], b.u[0]) = (um, um);
        for i in 0..4 {
            let (l, r) = halve([q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]]);
            qa[4 * i..4 * i + 4].copy_from_slice(&l);
            qb[4 * i..4 * i + 4].copy_from_slice(&r);
        }
        (near(0, 12), near(3, 15))
    } else {
        (a.v[1], b.v[0]) = (vm, vm);
        for j in 0..4 {
            let (l, r) = halve([q[j], q[4 + j], q[8 + j], q[12 + j]]);
            for k in 0..4 {
                (qa[4 * k + j], qb[4 * k + j]) = (l[k], r[k]);
            }
        }
        (near(0, 3), near(12, 15))
    };
    let bound = q.iter().fold(f64::INFINITY, |m, p| m.min(p.z));
    let (first, second) = ((a, depth + 1, bound, qa), (b, depth + 1, bound, qb));
    if keys.0 < keys.1 {
        [second, first]
    } else {
        [first, second]
    }
}

/// The nearest root in one search: the distance along the ray, or none yet.
struct Nearest {
    range: (f64, f64),
    found: Option<f64>,
}

impl Nearest {
    /// The far end of what is still worth looking at.
    fn far(&self) -> f64 {
        self.found.unwrap_or(self.range.1)
    }

    fn offer(&mut self, s: f64) {
        if s > self.range.0 && s < self.far() {
            self.found = Some(s);
        }
    }
}

/// The bounding box of the net `q` (in the ray's frame), if its hull may still hold a root
/// nearer than `nearest`.
fn survives(q: &[DVec3; 16], tol: &Tolerances, nearest: &Nearest) -> Option<(DVec3, DVec3)> {
    let (lo, hi) = q
        .iter()
        .fold((q[0], q[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let crosses = |k: usize| lo[k] <= tol.pad && hi[k] >= -tol.pad;
    let in_range = hi.z >= nearest.range.0 - tol.pad && lo.z < nearest.far() - tol.span;
    (crosses(0) && crosses(1) && in_range).then_some((lo, hi))
}

/// The distance along the ray of the nearest root of the patch `net` in the piece `piece` for
/// distances in `range`; `scale` is the piece's size.
pub fn nearest_root(
    net: &Net,
    piece: ParamBox,
    (o, d): (DVec3, DVec3),
    range: (f64, f64),
    scale: f64,
) -> Option<f64> {
    let length = d.length();
    let unit = d / length;
    let frame = Frame {
        o,
        unit,
        across: unit.any_orthonormal_pair(),
        length,
    };
    let tol = Tolerances {
        span: 1e-8 * scale,
        pad: 1e-12 * (scale + o.abs().max_element()),
        newton: 1e-13 * (scale + o.abs().max_element()),
    };
    let mut nearest = Nearest {
        range: (range.0 * length, range.1 * length),
        found: None,
    };
    let seen = sub_net(&net.map(|p| frame.see(p)), piece);
    let mut stack: Vec<Pending> = vec![(piece, 0, f64::NEG_INFINITY, seen)];
    while let Some((within, depth, near, q)) = stack.pop() {
        if near >= nearest.far() - tol.span {
            continue;
        }
        let Some((lo, hi)) = survives(&q, &tol, &nearest) else {
            continue;
        };
        if (hi - lo).length() <= tol.span || depth >= MAX_DEPTH {
            nearest.offer(local(&q, 0.5, 0.5).p.z);
            continue;
        }
        if one_to_one(&q)
            && let Outcome::Met((u, v, l, _)) = refine(net, within, tol.newton, ray_model(o, unit))
            && within.holds((u, v), 1e-9 * within.width())
        {
            nearest.offer(frame.see(l.p).z);
            continue;
        }
        stack.extend(halves(within, &q, depth));
    }
    nearest.found.map(|s| s / frame.length)
}
