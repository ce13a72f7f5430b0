//! Analytic spheres and curved shapes as triangles for the rasterizer: a latitude/longitude
//! tessellation (a cylinder's or cone's rings and caps, a disk's fan or annulus, a torus's grid)
//! whose level of detail (the lecture's "nível de detalhamento") follows the shape's projected
//! size, and the geometric error that level leaves.
//!
//! Every vertex lies on the surface. A sphere's polyhedron is inscribed: its outline falls inside
//! the true silhouette by at most the error, and every ray that meets it also meets the sphere.
//! The curved shapes' errors are the chord heights of their circles (for the torus, of its two
//! circles added), an upper bound of the distance between the surface and its facets.

use glam::DVec3;
use serde::Serialize;

use crate::geometry::curved::{Cone, CurvedKind, CurvedShape};

/// Fewest segments around a tessellated sphere.
pub const MIN_SEGMENTS: u32 = 8;
/// Most segments around a tessellated sphere (512 × 256 rings ≈ 262 000 triangles).
pub const MAX_SEGMENTS: u32 = 512;

/// A level of detail: the tessellation's size and the error it leaves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Level {
    /// Slices around the axis (a sphere's polar axis).
    pub segments: u32,
    /// A sphere's bands from pole to pole (segments / 2, so the faces are roughly square); a
    /// torus's slices around its tube; a Bézier patch piece's cells along each side; a curve
    /// piece's spans between rings along it; 1 for the other shapes.
    pub rings: u32,
    /// Number of triangles.
    pub triangles: usize,
    /// Projected radius of the sphere, or of the shape's bounding sphere, at its centre, pixels
    /// (`None`: it reaches the eye plane, and the finest level is used).
    pub projected_radius_px: Option<f64>,
    /// Largest distance from the surface to the tessellation (a bound for the curved shapes),
    /// scene units.
    pub error: f64,
    /// The same in pixels at the centre (`None` with `projected_radius_px`).
    pub error_px: Option<f64>,
}

/// The level of detail chosen for one sphere.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SphereLod {
    /// Index into `Scene::spheres`.
    pub sphere: usize,
    /// Its level.
    #[serde(flatten)]
    pub level: Level,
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
    let (segments, error) = coarsest(
        |segments| geometric_error(radius, segments),
        px_per_unit,
        tolerance_px,
    );
    let rings = segments / 2;
    SphereLod {
        sphere,
        level: Level {
            segments,
            rings,
            triangles: (2 * segments * (rings - 1)) as usize,
            projected_radius_px,
            error,
            error_px: px_per_unit.map(|s| s * error),
        },
    }
}

/// The coarsest even number of segments (from [`MIN_SEGMENTS`] to [`MAX_SEGMENTS`]) whose
/// geometric error `error_at(segments)`, scene units, is at most `tolerance_px` pixels at
/// `px_per_unit`; the finest when the scale is unknown. Returns the segments and their error.
fn coarsest(
    error_at: impl Fn(u32) -> f64,
    px_per_unit: Option<f64>,
    tolerance_px: f64,
) -> (u32, f64) {
    let Some(scale) = px_per_unit else {
        return (MAX_SEGMENTS, error_at(MAX_SEGMENTS));
    };
    let mut segments = MIN_SEGMENTS;
    let mut error = error_at(segments);
    while segments < MAX_SEGMENTS && error * scale > tolerance_px {
        // Error falls as 1/segments²: jump close to the answer, then step.
        let ratio = (error * scale / tolerance_px).sqrt();
        let guess = (f64::from(segments) * ratio * 0.9).ceil() as u32;
        segments = guess
            .max(segments + 2)
            .next_multiple_of(2)
            .min(MAX_SEGMENTS);
        error = error_at(segments);
    }
    (segments, error)
}

/// Where the viewer is: the eye of a conical projection, or the direction of projection of a
/// parallel one (for back-face removal, and for the flat curves' strips, which face it).
#[derive(Clone, Copy, Debug)]
pub enum Viewer {
    Eye(DVec3),
    Direction(DVec3),
}

impl Viewer {
    /// The viewing direction at the world point `p` (not normalised).
    pub fn toward(&self, p: DVec3) -> DVec3 {
        match *self {
            Viewer::Eye(eye) => p - eye,
            Viewer::Direction(d) => d,
        }
    }
}

/// The level of detail chosen for one curved shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurvedLod {
    /// Index into `Scene::curved`.
    pub curved: usize,
    /// "cylinder", "cone", "disk", "torus", "bezier_patch" or "curve".
    pub kind: &'static str,
    /// Its level.
    #[serde(flatten)]
    pub level: Level,
}

/// The height of the chord of a circle of `radius` cut into `segments` equal arcs.
fn chord_height(radius: f64, segments: u32) -> f64 {
    radius * (1.0 - (std::f64::consts::PI / f64::from(segments)).cos())
}

/// Slices around a torus's tube for `segments` around its axis: its chord height matches that
/// of the (larger) outer circle, at least [`MIN_SEGMENTS`] / 2.
fn tube_segments(major: f64, minor: f64, segments: u32) -> u32 {
    let ratio = (minor / (major + minor)).sqrt();
    ((f64::from(segments) * ratio).ceil() as u32)
        .next_multiple_of(2)
        .max(MIN_SEGMENTS / 2)
}

/// The cells along each side of a Bézier patch's piece at `segments`: a quarter of them (a
/// piece is a part of its patch; [`MIN_SEGMENTS`] makes a 2 × 2 grid).
fn patch_grid(segments: u32) -> u32 {
    (segments / 4).max(1)
}

/// The (segments, rings, error) of a curved shape at `segments` slices around its axis.
fn curved_level(kind: &CurvedKind, segments: u32) -> (u32, u32, f64) {
    match *kind {
        CurvedKind::Cone(Cone {
            base_radius,
            cap_radius,
            ..
        }) => (
            segments,
            1,
            chord_height(f64::from(base_radius.max(cap_radius)), segments),
        ),
        CurvedKind::Disk { radius, .. } => (segments, 1, chord_height(f64::from(radius), segments)),
        CurvedKind::Torus { major, minor } => {
            let (major, minor) = (f64::from(major), f64::from(minor));
            let rings = tube_segments(major, minor, segments);
            let error = chord_height(major + minor, segments) + chord_height(minor, rings);
            (segments, rings, error)
        }
        CurvedKind::Patch(piece) => {
            let n = patch_grid(segments);
            (segments, n, piece.grid_error(n))
        }
        CurvedKind::Curve(piece) => {
            let n = patch_grid(segments);
            (segments, n, piece.triangles_error(segments, n))
        }
    }
}

/// The coarsest level whose error, seen at `projected_radius_px` pixels for the shape's
/// bounding sphere, is at most `tolerance_px` pixels: the sphere's rule (`viewer` for the
/// triangles of a flat curve, which face it).
pub fn choose_curved_lod(
    curved: usize,
    shape: &CurvedShape,
    (projected_radius_px, viewer): (Option<f64>, Viewer),
    tolerance_px: f64,
) -> CurvedLod {
    let (_, radius) = shape.bounding_sphere();
    let px_per_unit = projected_radius_px.map(|r_px| r_px / radius);
    let (segments, error) = coarsest(
        |segments| curved_level(&shape.kind, segments).2,
        px_per_unit,
        tolerance_px,
    );
    let rings = curved_level(&shape.kind, segments).1;
    CurvedLod {
        curved,
        kind: shape.kind.name(),
        level: Level {
            segments,
            rings,
            triangles: tessellate_curved(shape, segments, rings, viewer).1.len(),
            projected_radius_px,
            error,
            error_px: px_per_unit.map(|s| s * error),
        },
    }
}

/// The point at `radius` from the axis, height `y`, slice j of `segments` (counted from +z
/// towards +x), in the shape's local frame.
fn ring_point(radius: f64, y: f64, j: u32, segments: u32) -> DVec3 {
    let phi = std::f64::consts::TAU * f64::from(j % segments) / f64::from(segments);
    let (sin, cos) = phi.sin_cos();
    DVec3::new(radius * sin, y, radius * cos)
}

/// Vertex positions (world space) and counter-clockwise (seen from outside, or from a disk's
/// front) triangles of a curved shape at `segments` slices around its axis and `rings` around
/// a torus's tube (a Bézier patch's piece: `rings` × `rings` cells; a curve piece: `rings`
/// spans along it, a flat one's strip facing `viewer`).
pub fn tessellate_curved(
    shape: &CurvedShape,
    segments: u32,
    rings: u32,
    viewer: Viewer,
) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let n = segments;
    let mut local: Vec<DVec3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    // Appends a ring of n points (one point when the radius is 0) and returns the index of its
    // point j.
    let ring = |local: &mut Vec<DVec3>, radius: f64, y: f64| {
        let first = local.len() as u32;
        let count = if radius > 0.0 { n } else { 1 };
        local.extend((0..count).map(|j| ring_point(radius, y, j, n)));
        move |j: u32| first + j % count
    };
    match shape.kind {
        CurvedKind::Cone(cone) => {
            let (r0, r1, h) = cone.dimensions();
            let a = ring(&mut local, r0, 0.0);
            let b = ring(&mut local, r1, h);
            for j in 0..n {
                if r0 > 0.0 {
                    triangles.push([a(j), a(j + 1), b(j + 1)]);
                }
                if r1 > 0.0 {
                    triangles.push([a(j), b(j + 1), b(j)]);
                }
            }
            if !cone.open {
                let c0 = ring(&mut local, 0.0, 0.0)(0);
                let c1 = ring(&mut local, 0.0, h)(0);
                for j in 0..n {
                    if r0 > 0.0 {
                        triangles.push([c0, a(j + 1), a(j)]);
                    }
                    if r1 > 0.0 {
                        triangles.push([c1, b(j), b(j + 1)]);
                    }
                }
            }
        }
        CurvedKind::Disk {
            radius,
            hole_radius,
        } => {
            let inner = ring(&mut local, f64::from(hole_radius), 0.0);
            let outer = ring(&mut local, f64::from(radius), 0.0);
            for j in 0..n {
                triangles.push([inner(j), outer(j), outer(j + 1)]);
                if hole_radius > 0.0 {
                    triangles.push([inner(j), outer(j + 1), inner(j + 1)]);
                }
            }
        }
        CurvedKind::Patch(piece) => return piece.grid(rings),
        CurvedKind::Curve(piece) => {
            return piece.triangles(segments, rings, |p| viewer.toward(p));
        }
        CurvedKind::Torus { major, minor } => {
            let (major, minor) = (f64::from(major), f64::from(minor));
            let m = rings;
            for j in 0..n {
                for k in 0..m {
                    let theta = std::f64::consts::TAU * f64::from(k) / f64::from(m);
                    let (sin, cos) = theta.sin_cos();
                    local.push(ring_point(major + minor * cos, minor * sin, j, n));
                }
            }
            let v = |j: u32, k: u32| (j % n) * m + k % m;
            for j in 0..n {
                for k in 0..m {
                    triangles.push([v(j, k), v(j + 1, k), v(j + 1, k + 1)]);
                    triangles.push([v(j, k), v(j + 1, k + 1), v(j, k + 1)]);
                }
            }
        }
    }
    let positions = local.into_iter().map(|q| shape.to_world(q)).collect();
    (positions, triangles)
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
    use glam::Vec3;

    #[test]
    fn curved_tessellations_face_outwards_with_their_vertices_on_the_surface() {
        let cone = |r0: f32, r1: f32, open: bool| {
            CurvedKind::Cone(Cone {
                base_radius: r0,
                cap_radius: r1,
                height: 2.0,
                open,
            })
        };
        let kinds = [
            cone(1.0, 1.0, false),
            cone(1.0, 0.0, false),
            cone(0.0, 0.5, false),
            cone(1.0, 0.5, true),
            CurvedKind::Torus {
                major: 2.0,
                minor: 0.5,
            },
            CurvedKind::Disk {
                radius: 1.0,
                hole_radius: 0.4,
            },
        ];
        for kind in kinds {
            let shape = CurvedShape::new(kind, Vec3::new(1.0, 2.0, -1.0), Vec3::new(0.3, 1.0, 0.2));
            let viewer = Viewer::Direction(DVec3::Z);
            let lod = choose_curved_lod(0, &shape, (Some(50.0), viewer), 0.25).level;
            assert!(lod.error_px.unwrap() <= 0.25, "{kind:?}");
            let (positions, triangles) = tessellate_curved(&shape, lod.segments, lod.rings, viewer);
            assert_eq!(triangles.len(), lod.triangles);
            for p in &positions {
                let on = shape.surface_at(*p).p;
                assert!(
                    (on - *p).length() < 1e-9,
                    "{kind:?}: {p} is off the surface"
                );
            }
            for t in &triangles {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                let n = (b - a).cross(c - a);
                assert!(n.length() > 0.0, "{kind:?}: degenerate {t:?}");
                let outward = shape.surface_at((a + b + c) / 3.0).normal;
                assert!(n.dot(outward) > 0.0, "{kind:?}: {t:?} faces inwards");
            }
        }
    }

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
        let lod = choose_lod(0, 1.0, Some(100.0), 0.25).level;
        assert!(lod.error_px.unwrap() <= 0.25);
        let coarser = geometric_error(1.0, lod.segments - 2) * 100.0;
        assert!(
            coarser > 0.25,
            "{} segments is not the coarsest",
            lod.segments
        );
    }
}
