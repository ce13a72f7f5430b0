//! A piece of a flat curve as triangles for the rasterizer: a strip of quads whose edges lie at
//! c(u) ± r(u)·w(u), w the unit vector across both the curve's tangent and the viewing
//! direction at c(u) — the ribbon the tracer's rays see, which turns to face each of them. For
//! a parallel projection every ray shares one direction and the strip is the tracer's ribbon
//! to within the interpolation between its rungs; through a pinhole a ray that crosses the
//! strip at distance s from the centre line passes within s·(1 + O(r²/d²)) of c(u), d the
//! distance from the eye, so the outlines agree to that order. The strip ends square across
//! the curve, as the ribbon does.

use glam::DVec3;

use super::eval::{Ctrl, eval};

/// Vertex positions and triangles of the strip of `c` at `along` spans between rungs (≥ 1);
/// `toward(p)` is the viewing direction at the world point p (from the eye to p, or the
/// parallel projection's direction).
pub fn strip(c: &Ctrl, along: u32, toward: impl Fn(DVec3) -> DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::with_capacity(2 * (along as usize + 1));
    for k in 0..=along {
        let [p, dp, _] = eval(c, f64::from(k) / f64::from(along));
        let centre = p.truncate();
        let tangent = dp.truncate().normalize_or(DVec3::X);
        let across = tangent
            .cross(toward(centre))
            .normalize_or(tangent.any_orthonormal_vector());
        positions.push(centre - across * p.w);
        positions.push(centre + across * p.w);
    }
    let triangles = (0..along)
        .flat_map(|k| {
            let a = 2 * k;
            [[a, a + 1, a + 3], [a, a + 3, a + 2]]
        })
        .collect();
    (positions, triangles)
}
