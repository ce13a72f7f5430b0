//! Analytic spheres as triangles for the rasterizer: a latitude/longitude tessellation whose level
//! of detail (the lecture's "nível de detalhamento") follows the sphere's projected size, and the
//! geometric error that level leaves.
//!
//! Every vertex lies on the sphere, so the polyhedron is inscribed: its outline falls inside the
//! true silhouette by at most the error, and every ray that meets it also meets the sphere.

use glam::DVec3;
use serde::Serialize;

/// Fewest segments around a tessellated sphere.
pub const MIN_SEGMENTS: u32 = 8;
/// Most segments around a tessellated sphere (512 × 256 rings ≈ 262 000 triangles).
pub const MAX_SEGMENTS: u32 = 512;

/// The level of detail chosen for one sphere and what it costs and leaves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SphereLod {
    /// Index into `Scene::spheres`.
    pub sphere: usize,
    /// Slices around the polar axis.
    pub segments: u32,
    /// Bands from pole to pole (segments / 2, so the faces are roughly square).
    pub rings: u32,
    /// Number of triangles.
    pub triangles: usize,
    /// Projected radius at the sphere's centre, pixels (`None`: the sphere reaches the eye plane,
    /// and the finest level is used).
    pub projected_radius_px: Option<f64>,
    /// Largest distance from the sphere to the tessellation, scene units.
    pub error: f64,
    /// The same in pixels at the sphere's centre (`None` with `projected_radius_px`).
    pub error_px: Option<f64>,
}

/// The coarsest level whose geometric error, seen at `projected_radius_px` pixels for a sphere
/// of `radius`, is at most `tolerance_px` pixels; the finest level when the size is unknown.
pub fn choose_lod(
    sphere: usize,
    radius: f64,
    projected_radius_px: Option<f64>,
    tolerance_px: f64,
) -> SphereLod {
    let px_per_unit = projected_radius_px.map(|r_px| r_px / radius);
    let mut segments = MIN_SEGMENTS;
    let mut error = geometric_error(radius, segments);
    if let Some(scale) = px_per_unit {
        while segments < MAX_SEGMENTS && error * scale > tolerance_px {
            // Error falls as 1/segments²: jump close to the answer, then step.
            let ratio = (error * scale / tolerance_px).sqrt();
            let guess = (f64::from(segments) * ratio * 0.9).ceil() as u32;
            segments = guess
                .max(segments + 2)
                .next_multiple_of(2)
                .min(MAX_SEGMENTS);
            error = geometric_error(radius, segments);
        }
    } else {
        segments = MAX_SEGMENTS;
        error = geometric_error(radius, segments);
    }
    let rings = segments / 2;
    SphereLod {
        sphere,
        segments,
        rings,
        triangles: (2 * segments * (rings - 1)) as usize,
        projected_radius_px,
        error,
        error_px: px_per_unit.map(|s| s * error),
    }
}

/// Vertex positions and counter-clockwise (seen from outside) triangles of the sphere at
/// `segments` slices and `segments / 2` rings.
pub fn tessellate(center: DVec3, radius: f64, segments: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let rings = segments / 2;
    let mut positions = Vec::with_capacity((segments * (rings - 1) + 2) as usize);
    positions.push(center + DVec3::Y * radius);
    for k in 1..rings {
        for j in 0..segments {
            positions.push(center + radius * unit_point(k, rings, j, segments));
        }
    }
    positions.push(center - DVec3::Y * radius);
    let south = positions.len() as u32 - 1;
    let ring = |k: u32, j: u32| 1 + (k - 1) * segments + j % segments;
    let mut triangles = Vec::with_capacity((2 * segments * (rings - 1)) as usize);
    for j in 0..segments {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        for k in 1..rings - 1 {
            let (a, b) = (ring(k, j), ring(k, j + 1));
            let (c, d) = (ring(k + 1, j), ring(k + 1, j + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
        triangles.push([ring(rings - 1, j), south, ring(rings - 1, j + 1)]);
    }
    (positions, triangles)
}

/// The point at ring k of `rings` (0 = north pole) and slice j of `segments` on the unit sphere,
/// +Y the polar axis, slices counted from +Z towards +X.
fn unit_point(k: u32, rings: u32, j: u32, segments: u32) -> DVec3 {
    let theta = std::f64::consts::PI * f64::from(k) / f64::from(rings);
    let phi = std::f64::consts::TAU * f64::from(j) / f64::from(segments);
    let (sin_t, cos_t) = theta.sin_cos();
    let (sin_p, cos_p) = phi.sin_cos();
    DVec3::new(sin_t * sin_p, cos_t, sin_t * cos_p)
}

/// The largest distance between the sphere and its tessellation at `segments` slices: the
/// radius minus the least distance from the centre to any triangle. Every slice is the same
/// triangles turned about the axis, so one slice is measured.
pub fn geometric_error(radius: f64, segments: u32) -> f64 {
    let rings = segments / 2;
    let p = |k: u32, j: u32| unit_point(k, rings, j, segments);
    let mut nearest = f64::INFINITY;
    for k in 0..rings {
        let triangles = [
            [p(k, 0), p(k + 1, 0), p(k + 1, 1)],
            [p(k, 0), p(k + 1, 1), p(k, 1)],
        ];
        for t in triangles {
            nearest = nearest.min(distance_to_triangle(DVec3::ZERO, t));
        }
    }
    radius * (1.0 - nearest)
}

/// Distance from `q` to the triangle `t` (closest point by Voronoi regions, Ericson §5.1.5).
fn distance_to_triangle(q: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, q - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = q - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (q - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = q - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (q - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (q - (b + (c - b) * w)).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (q - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangles_face_outwards_and_the_vertices_lie_on_the_sphere() {
        let center = DVec3::new(1.0, -2.0, 3.0);
        let (positions, triangles) = tessellate(center, 2.0, 12);
        assert_eq!(triangles.len(), 2 * 12 * 5);
        for p in &positions {
            assert!(((*p - center).length() - 2.0).abs() < 1e-12);
        }
        for t in &triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(
                n.dot((a + b + c) / 3.0 - center) > 0.0,
                "{t:?} faces inwards"
            );
        }
    }

    #[test]
    fn the_error_is_the_depth_of_the_deepest_face_and_falls_with_the_level() {
        // At 8 slices the equator quad's triangles are nearest the centre: measured against a
        // brute-force sampling of every triangle.
        let (positions, triangles) = tessellate(DVec3::ZERO, 1.0, 8);
        let mut nearest = f64::INFINITY;
        for t in &triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            for i in 0..=40 {
                for j in 0..=(40 - i) {
                    let (u, v) = (f64::from(i) / 40.0, f64::from(j) / 40.0);
                    nearest = nearest.min((a + (b - a) * u + (c - a) * v).length());
                }
            }
        }
        let error = geometric_error(1.0, 8);
        assert!(error >= 1.0 - nearest - 1e-12 && error < 1.0 - nearest + 2e-3);
        assert!(geometric_error(1.0, 32) < error / 10.0);
        let lod = choose_lod(0, 1.0, Some(100.0), 0.25);
        assert!(lod.error_px.unwrap() <= 0.25);
        let coarser = geometric_error(1.0, lod.segments - 2) * 100.0;
        assert!(
            coarser > 0.25,
            "{} segments is not the coarsest",
            lod.segments
        );
    }
}
