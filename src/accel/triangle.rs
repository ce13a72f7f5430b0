//! The watertight ray/triangle test (Woop, Benthin & Wald 2013, in the form of pbrt-v4's
//! `IntersectTriangle`): no ray passes between two triangles that share an edge or a vertex.

use glam::{DVec3, Vec3};

use crate::robust::gamma;

/// Per-ray constants of the watertight test: the axis permutation that makes the ray's largest
/// direction component z, and the shear that turns the ray into the +z axis.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    /// The ray origin every vertex is translated by.
    pub origin: Vec3,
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
        let abs = dir.abs();
        let kz = if abs.x > abs.y {
            if abs.x > abs.z { 0 } else { 2 }
        } else if abs.y > abs.z {
            1
        } else {
            2
        };
        let kx = (kz + 1) % 3;
        let ky = (kx + 1) % 3;
        ShearedRay {
            origin,
            kx,
            ky,
            kz,
            sx: -dir[kx] / dir[kz],
            sy: -dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        }
    }
}

/// A triangle hit: the ray parameter and the barycentric weights of the three vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Weights of vertices 0, 1, 2 (non-negative, summing to 1).
    pub bary: [f32; 3],
}

/// The edge functions of the sheared vertices, recomputed in f64 when f32 gives an exact zero
/// (the case where the sign is ambiguous and a ray could slip through an edge).
fn edge_functions(a: [f32; 2], b: [f32; 2], c: [f32; 2]) -> (f32, f32, f32) {
    let e0 = b[0] * c[1] - b[1] * c[0];
    let e1 = c[0] * a[1] - c[1] * a[0];
    let e2 = a[0] * b[1] - a[1] * b[0];
    if e0 != 0.0 && e1 != 0.0 && e2 != 0.0 {
        return (e0, e1, e2);
    }
    edge_functions_f64(a, b, c)
}

/// The edge functions computed in f64 and rounded to f32: exact signs where f32 gave a zero.
pub fn edge_functions_f64(a: [f32; 2], b: [f32; 2], c: [f32; 2]) -> (f32, f32, f32) {
    let d = |v: [f32; 2]| [f64::from(v[0]), f64::from(v[1])];
    let (a, b, c) = (d(a), d(b), d(c));
    (
        (b[0] * c[1] - b[1] * c[0]) as f32,
        (c[0] * a[1] - c[1] * a[0]) as f32,
        (a[0] * b[1] - a[1] * b[0]) as f32,
    )
}

/// Intersects the prepared ray with the triangle (p0, p1, p2) over the open interval
/// (t_min, t_max). Both windings hit; degenerate triangles never do.
#[inline]
pub fn intersect_triangle(
    ray: &ShearedRay,
    p: &[Vec3; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let (kx, ky, kz) = (ray.kx, ray.ky, ray.kz);
    let rel = [p[0] - ray.origin, p[1] - ray.origin, p[2] - ray.origin];
    let sheared = rel.map(|v| [v[kx] + ray.sx * v[kz], v[ky] + ray.sy * v[kz]]);
    let (e0, e1, e2) = edge_functions(sheared[0], sheared[1], sheared[2]);
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let z = rel.map(|v| v[kz] * ray.sz);
    let t_scaled = e0 * z[0] + e1 * z[1] + e2 * z[2];
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if !(t > t_min && t < t_max) {
        return None;
    }
    // The computed t may be off by its rounding error; reject hits that cannot be told from t ≤ 0.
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
    if t <= delta_t {
        return None;
    }
    Some(TriangleHit {
        t,
        bary: [e0 * inv_det, e1 * inv_det, e2 * inv_det],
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
    let abs = dir.abs();
    let kz = if abs.x > abs.y {
        if abs.x > abs.z { 0 } else { 2 }
    } else if abs.y > abs.z {
        1
    } else {
        2
    };
    let kx = (kz + 1) % 3;
    let ky = (kx + 1) % 3;
    let (sx, sy, sz) = (-dir[kx] / dir[kz], -dir[ky] / dir[kz], 1.0 / dir[kz]);
    let rel = [p[0] - origin, p[1] - origin, p[2] - origin];
    let s = rel.map(|v| [v[kx] + sx * v[kz], v[ky] + sy * v[kz]]);
    let e0 = s[1][0] * s[2][1] - s[1][1] * s[2][0];
    let e1 = s[2][0] * s[0][1] - s[2][1] * s[0][0];
    let e2 = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    let t = (e0 * rel[0][kz] + e1 * rel[1][kz] + e2 * rel[2][kz]) * sz / det;
    (t > t_min && t < t_max).then_some((t, [e0 / det, e1 / det, e2 / det]))
}
