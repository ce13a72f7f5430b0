//! The watertight ray/triangle test (Woop, Benthin & Wald 2013, in the form of pbrt-v4's
//! `IntersectTriangle`): no ray passes between two triangles that share an edge or a vertex.
//! Where f32 cannot give the hit's t (tiny, huge or near-zero), it is recomputed in f64.

use glam::{DVec3, Vec3};

use crate::robust::gamma;

/// Per-ray constants of the watertight test: the axis permutation that makes the ray's largest
/// direction component z, and the shear that turns the ray into the +z axis.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    /// The ray origin every vertex is translated by.
    pub origin: Vec3,
    /// The ray direction (for the f64 refinement).
    pub dir: Vec3,
    /// Permuted axis indices: kz is the dominant direction component.
    pub kx: usize,
    /// See `kx`.
    pub ky: usize,
    /// See `kx`.
    pub kz: usize,
    /// Shear of x by z: −d[kx] / d[kz].
    pub sx: f32,
    /// Shear of y by z: −d[ky] / d[kz].
    pub sy: f32,
    /// Scale of z: 1 / d[kz].
    pub sz: f32,
}

impl ShearedRay {
    /// Prepares a ray with a non-zero direction.
    pub fn new(origin: Vec3, dir: Vec3) -> ShearedRay {
        let [kx, ky, kz] = permutation(dir.abs().as_dvec3());
        ShearedRay {
            origin,
            dir,
            kx,
            ky,
            kz,
            sx: -dir[kx] / dir[kz],
            sy: -dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        }
    }
}

/// The axis order (kx, ky, kz) that makes kz the largest of the absolute direction components
/// `abs` and keeps the cyclic order of the other two.
fn permutation(abs: DVec3) -> [usize; 3] {
    let kz = if abs.x > abs.y {
        if abs.x > abs.z { 0 } else { 2 }
    } else if abs.y > abs.z {
        1
    } else {
        2
    };
    [(kz + 1) % 3, (kz + 2) % 3, kz]
}

/// A triangle hit: the ray parameter and the barycentric weights of the three vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Weights of vertices 0, 1, 2 (non-negative, summing to 1).
    pub bary: [f32; 3],
}

/// The three edge functions of the sheared vertices in f64. Products of two f32 values are exact
/// in f64, so each difference is correctly rounded and its sign is exact: this settles the edges
/// where f32 rounds a product to zero.
fn exact_edge_signs(a: [f32; 2], b: [f32; 2], c: [f32; 2]) -> [f64; 3] {
    let d = |v: [f32; 2]| [f64::from(v[0]), f64::from(v[1])];
    let (a, b, c) = (d(a), d(b), d(c));
    [
        b[0] * c[1] - b[1] * c[0],
        c[0] * a[1] - c[1] * a[0],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mixed_signs(e: [f64; 3]) -> bool {
    e.iter().any(|&v| v < 0.0) && e.iter().any(|&v| v > 0.0)
}

/// Magnitudes of t·det below this (or of det) lose bits to f32's subnormal range.
pub(super) const TINY: f32 = 1e-30;

/// A hit whose t has an f32 error bound above this fraction of t is recomputed in f64.
pub(super) const REFINE_ABOVE: f32 = 1e-4;

/// Intersects the prepared ray with the triangle (p0, p1, p2) over the open interval
/// (t_min, t_max). Both windings hit; degenerate triangles never do.
///
/// The f32 edge test decides whether the ray passes through the triangle, so that neighbouring
/// triangles agree on their shared edges. Where f32 cannot deliver t — products that round to
/// zero, underflow (tiny triangles), overflow (huge ones), or a t whose error bound exceeds
/// 1e-4·t (large triangles seen obliquely from close by) — t and the barycentrics are recomputed
/// in f64 instead of being dropped or kept inaccurate.
#[inline(always)]
pub fn intersect_triangle(
    ray: &ShearedRay,
    p: &[Vec3; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let (kx, ky, kz) = (ray.kx, ray.ky, ray.kz);
    let rel = [p[0] - ray.origin, p[1] - ray.origin, p[2] - ray.origin];
    let sheared = rel.map(|v| [v[kx] + ray.sx * v[kz], v[ky] + ray.sy * v[kz]]);
    let [a, b, c] = sheared;
    let e0 = b[0] * c[1] - b[1] * c[0];
    let e1 = c[0] * a[1] - c[1] * a[0];
    let e2 = a[0] * b[1] - a[1] * b[0];
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        return on_an_edge(ray, p, sheared, t_min, t_max);
    }
    let det = e0 + e1 + e2;
    let z = rel.map(|v| v[kz] * ray.sz);
    let t_scaled = e0 * z[0] + e1 * z[1] + e2 * z[2];
    if !(det.abs() >= TINY && t_scaled.abs() >= TINY && det.is_finite() && t_scaled.is_finite()) {
        return refined(ray, p, t_min, t_max);
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if !(t > t_min && t < t_max) {
        return None;
    }
    // pbrt-v4's bound on the rounding error of t; where it is not small against t, f64 decides.
    let max_z = z[0].abs().max(z[1].abs()).max(z[2].abs());
    let max_x = sheared.iter().fold(0.0f32, |m, v| m.max(v[0].abs()));
    let max_y = sheared.iter().fold(0.0f32, |m, v| m.max(v[1].abs()));
    let delta_z = gamma(3) * max_z;
    let delta_x = gamma(5) * (max_x + max_z);
    let delta_y = gamma(5) * (max_y + max_z);
    let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let max_e = e0.abs().max(e1.abs()).max(e2.abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_z + delta_e * max_z + delta_z * max_e) * inv_det.abs();
    if delta_t > REFINE_ABOVE * t {
        return refined(ray, p, t_min, t_max);
    }
    Some(TriangleHit {
        t,
        bary: [e0 * inv_det, e1 * inv_det, e2 * inv_det],
    })
}

/// The watertight test's edge functions in f64, and t from the plane equation
/// t = n·(p_i − o) / n·d with n = (p1 − p0) × (p2 − p0) and p_i the vertex nearest the origin:
/// for slivers the sheared form's t cancels far worse than the plane's.
fn solve_f64(origin: DVec3, dir: DVec3, p: &[DVec3; 3]) -> ([f64; 3], f64) {
    let [kx, ky, kz] = permutation(dir.abs());
    let (sx, sy) = (-dir[kx] / dir[kz], -dir[ky] / dir[kz]);
    let rel = [p[0] - origin, p[1] - origin, p[2] - origin];
    let s = rel.map(|v| [v[kx] + sx * v[kz], v[ky] + sy * v[kz]]);
    let e = [
        s[1][0] * s[2][1] - s[1][1] * s[2][0],
        s[2][0] * s[0][1] - s[2][1] * s[0][0],
        s[0][0] * s[1][1] - s[0][1] * s[1][0],
    ];
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let nearest = rel
        .into_iter()
        .min_by(|a, b| a.abs().element_sum().total_cmp(&b.abs().element_sum()))
        .unwrap_or(rel[0]);
    (e, n.dot(nearest) / n.dot(dir))
}

/// The ray meets an edge or a vertex as far as f32 can tell (an edge function rounded to zero):
/// the exact signs decide, then f64 gives t.
#[cold]
#[inline(never)]
fn on_an_edge(
    ray: &ShearedRay,
    p: &[Vec3; 3],
    [a, b, c]: [[f32; 2]; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let exact = exact_edge_signs(a, b, c);
    if mixed_signs(exact) || exact == [0.0; 3] {
        return None;
    }
    refined(ray, p, t_min, t_max)
}

/// t and barycentrics in f64 for a ray the f32 edge test let through. The edge decision stays
/// the f32 one (watertightness); barycentrics a hair outside [0, 1] are clamped. A triangle
/// whose vertices are exactly collinear (zero area) is never hit.
#[cold]
#[inline(never)]
pub(super) fn refined(
    ray: &ShearedRay,
    p: &[Vec3; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let p64 = p.map(|v| v.as_dvec3());
    if (p64[1] - p64[0]).cross(p64[2] - p64[0]) == DVec3::ZERO {
        return None;
    }
    let (e, t) = solve_f64(ray.origin.as_dvec3(), ray.dir.as_dvec3(), &p64);
    let t32 = t as f32;
    if !(t > 0.0 && t32 > t_min && t32 < t_max) {
        return None;
    }
    let det = e[0] + e[1] + e[2];
    let b = e.map(|v| (v / det).clamp(0.0, 1.0));
    let sum = b[0] + b[1] + b[2];
    if sum.is_nan() || sum <= 0.0 {
        return None;
    }
    Some(TriangleHit {
        t: t32,
        bary: b.map(|v| (v / sum) as f32),
    })
}

/// The f64 version of the same test, used as a reference for the f32 path's error.
pub fn intersect_triangle_f64(
    origin: DVec3,
    dir: DVec3,
    p: &[DVec3; 3],
    t_min: f64,
    t_max: f64,
) -> Option<(f64, [f64; 3])> {
    let (e, t) = solve_f64(origin, dir, p);
    let det = e[0] + e[1] + e[2];
    if mixed_signs(e) || det == 0.0 {
        return None;
    }
    (t > t_min && t < t_max).then_some((t, e.map(|v| v / det)))
}
