//! Subdivision of a patch: the control net of any parameter box (the blossom of the patch
//! restricted to it), that net's bounding box (the convex hull property makes it a bound of the
//! surface over the box), and the flatness test that decides how far a patch is cut before it
//! goes into the BVH.

use glam::DVec3;

use super::eval::Net;
use super::newton::ParamBox;

/// A piece is flat enough when no control point of its net lies further than this fraction of
/// the net's diagonal from the bilinear patch through its corners.
const FLATNESS: f64 = 0.1;
/// Fewest and most halvings (in each of u and v) of a patch before it goes into the BVH.
const MIN_DEPTH: u32 = 1;
const MAX_DEPTH: u32 = 6;

/// The cubic through `c` restricted to [a, b], as a cubic over [0, 1]: its control points are
/// the blossom at (a, a, a), (a, a, b), (a, b, b) and (b, b, b).
fn restrict(c: [DVec3; 4], a: f64, b: f64) -> [DVec3; 4] {
    let blossom = |t: [f64; 3]| {
        let mut p = c;
        for (level, &s) in t.iter().enumerate() {
            for k in 0..3 - level {
                p[k] = p[k].lerp(p[k + 1], s);
            }
        }
        p[0]
    };
    [
        blossom([a, a, a]),
        blossom([a, a, b]),
        blossom([a, b, b]),
        blossom([b, b, b]),
    ]
}

/// The net of the patch over `within`, reparametrised to [0, 1]².
pub fn sub_net(net: &Net, within: ParamBox) -> Net {
    let mut out = *net;
    for i in 0..4 {
        let row = restrict(
            [out[4 * i], out[4 * i + 1], out[4 * i + 2], out[4 * i + 3]],
            within.u[0],
            within.u[1],
        );
        out[4 * i..4 * i + 4].copy_from_slice(&row);
    }
    for j in 0..4 {
        let column = restrict(
            [out[j], out[4 + j], out[8 + j], out[12 + j]],
            within.v[0],
            within.v[1],
        );
        for (i, p) in column.into_iter().enumerate() {
            out[4 * i + j] = p;
        }
    }
    out
}

/// The box of the net's control points: it holds the surface they span.
pub fn hull(net: &Net) -> (DVec3, DVec3) {
    net.iter()
        .fold((net[0], net[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)))
}

/// The largest distance of a control point from the bilinear patch through the net's corners
/// (whose own bicubic net is the corners' bilinear blend at the thirds).
fn bend(net: &Net) -> f64 {
    let [c00, c01, c10, c11] = [net[0], net[3], net[12], net[15]];
    let mut most: f64 = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            let (s, t) = (j as f64 / 3.0, i as f64 / 3.0);
            let flat = c00.lerp(c01, s).lerp(c10.lerp(c11, s), t);
            most = most.max(net[4 * i + j].distance(flat));
        }
    }
    most
}

/// Whether the net over `within` is flat enough to be a BVH primitive.
fn flat(net: &Net, within: ParamBox) -> bool {
    let sub = sub_net(net, within);
    let (lo, hi) = hull(&sub);
    bend(&sub) <= FLATNESS * (hi - lo).length()
}

/// The parameter boxes the patch is cut into for the BVH: halved in u and v until flat, at least
/// [`MIN_DEPTH`] and at most [`MAX_DEPTH`] times.
pub fn flat_pieces(net: &Net) -> Vec<ParamBox> {
    let mut out = Vec::new();
    let mut pending = vec![(ParamBox::WHOLE, 0u32)];
    while let Some((b, depth)) = pending.pop() {
        if depth >= MAX_DEPTH || (depth >= MIN_DEPTH && flat(net, b)) {
            out.push(b);
        } else {
            pending.extend(b.quarters().map(|q| (q, depth + 1)));
        }
    }
    out
}
