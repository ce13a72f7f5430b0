//! A bicubic Bézier patch evaluated in f64: its point, first derivatives and twist at (u, v), and
//! its unit normal, degenerate edges included.
//!
//! The net is four rows of four control points, `net[4·i + j]`: j runs along u, i along v, so
//! P(u, v) = Σᵢ Σⱼ Bᵢ(v)·Bⱼ(u)·net[4·i + j] with the cubic Bernstein polynomials B.

use glam::DVec3;

/// A control net in f64.
pub type Net = [DVec3; 16];

/// The patch and its derivatives at one (u, v).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Local {
    /// P(u, v).
    pub p: DVec3,
    /// ∂P/∂u.
    pub pu: DVec3,
    /// ∂P/∂v.
    pub pv: DVec3,
    /// ∂²P/∂u∂v.
    pub puv: DVec3,
}

/// The cubic Bernstein weights at `t` and their derivatives.
fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    let b = [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t];
    let db = [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ];
    (b, db)
}

/// The patch of `net` and its derivatives at (u, v).
pub fn local(net: &Net, u: f64, v: f64) -> Local {
    let (bu, du) = bernstein(u);
    let (bv, dv) = bernstein(v);
    let mut out = Local {
        p: DVec3::ZERO,
        pu: DVec3::ZERO,
        pv: DVec3::ZERO,
        puv: DVec3::ZERO,
    };
    for i in 0..4 {
        // The row's curve at u, and its u derivative.
        let mut row = DVec3::ZERO;
        let mut row_u = DVec3::ZERO;
        for j in 0..4 {
            row += bu[j] * net[4 * i + j];
            row_u += du[j] * net[4 * i + j];
        }
        out.p += bv[i] * row;
        out.pu += bv[i] * row_u;
        out.pv += dv[i] * row;
        out.puv += dv[i] * row_u;
    }
    out
}

/// Whether `n` is too short to give a direction, for a patch of size `scale`.
fn vanishes(n: DVec3, scale: f64) -> bool {
    n.length_squared()
        .partial_cmp(&(1e-14 * scale * scale).powi(2))
        != Some(std::cmp::Ordering::Greater)
}

/// The unit normal Pu × Pv at (u, v) in [0, 1]². On a degenerate edge (a pole: a row or column
/// of the net collapsed to one point) one derivative vanishes along the edge and grows linearly
/// away from it — Pu ≈ (v − v_edge)·Puv — so the normal is the limit Puv × Pv (or Pu × Puv),
/// signed by the side the edge is on; where that vanishes too (a corner of two such edges), the
/// normal a step inside the patch. `scale` is the patch's size.
pub fn normal(net: &Net, u: f64, v: f64, scale: f64) -> DVec3 {
    let l = local(net, u, v);
    let n = l.pu.cross(l.pv);
    if !vanishes(n, scale) {
        return n.normalize();
    }
    let side = |t: f64| if t < 0.5 { 1.0 } else { -1.0 };
    let limit = if l.pu.length_squared() <= l.pv.length_squared() {
        side(v) * l.puv.cross(l.pv)
    } else {
        side(u) * l.pu.cross(l.puv)
    };
    if !vanishes(limit, scale) {
        return limit.normalize();
    }
    let inside = local(net, u + (0.5 - u) * 1e-4, v + (0.5 - v) * 1e-4);
    inside.pu.cross(inside.pv).normalize_or(DVec3::Y)
}
