//! The watertight ray/triangle test (Woop, Benthin & Wald 2013, in the form of pbrt-v4's
//! `IntersectTriangle`): no ray passes between two triangles that share an edge or a vertex.
//! Where f32 cannot give the hit's t (tiny, huge or near-zero), it is recomputed in f64.

use glam::{DVec3, Vec3};

use crate::geometry::robust::gamma;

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

/// The largest share of t's error that may feed back into its own bound (`A` below).
///
/// # The bound on t's rounding error
/// The test computes t = (Σ eᵢzᵢ)/(Σ eᵢ) from edge functions eᵢ and scaled depths zᵢ that are off
/// by at most δe and δz (pbrt-v4's bounds on them, from the sheared coordinates' errors). With
/// ê, ẑ the computed values and t the exact parameter, Σ êᵢẑᵢ − t·Σ êᵢ = Σ ηᵢ(zᵢ − t) + Σ êᵢζᵢ
/// exactly (η, ζ the errors of e and z), because Σ eᵢzᵢ = t·Σ eᵢ. So an error in the edge
/// functions moves t only by as much as the vertices' depths differ from t — small for a
/// triangle that does not stretch far along the ray — where pbrt-v4's bound charges it the
/// whole depth. Adding the roundings of the two sums (γ(3) and γ(2) of Σ|êᵢ|·max|ẑ| and of
/// Σ|êᵢ|) and of the division (γ(3)·t), with Δ = |t̂ − t|, |zᵢ − t| ≤ |ẑᵢ − t̂| + δz + Δ and
/// |t| ≤ t̂ + Δ:
///   Δ ≤ γ(3)·t̂ + B + A·Δ, B = [3δe·(max|ẑᵢ − t̂| + δz) + Σ|êᵢ|·(δz + γ(3)·max|ẑ| + γ(2)·t̂)] / |det|,
///   A = (3δe + γ(2)·Σ|êᵢ|) / |det|,
/// hence Δ ≤ (B + γ(3)·t̂)/(1 − A) ≤ 2·(B + γ(3)·t̂) while A ≤ 0.49 (the 2 % to spare covers the
/// rounding of the bound itself). Where A is larger the hit is refined.
pub(super) const FEEDBACK_MAX: f32 = 0.49;

/// The bound on |t̂ − t| derived at [`FEEDBACK_MAX`], from what the test computed: the sheared
/// vertices, the largest |vertex − origin| along the dominant axis, the scaled depths, the edge
/// functions (all of one sign), 1/det and t̂ = (Σ eᵢzᵢ)·(1/det). `None` where the error of t
/// feeds back too strongly to be bounded this way. `intersect_relative` computes the same, lane
/// by lane.
#[inline(always)]
fn t_error_bound(
    sheared: [[f32; 2]; 3],
    max_depth: f32,
    z: [f32; 3],
    [e0, e1, e2]: [f32; 3],
    inv_det: f32,
    t: f32,
) -> Option<f32> {
    let max_z = z[0].abs().max(z[1].abs()).max(z[2].abs());
    let max_x = sheared.iter().fold(0.0f32, |m, v| m.max(v[0].abs()));
    let max_y = sheared.iter().fold(0.0f32, |m, v| m.max(v[1].abs()));
    // pbrt-v4's bounds on the errors of the scaled depths and of the edge functions, except
    // that the shear's error is charged the unscaled depth (`max_depth`): pbrt-v4 charges the
    // scaled one, which is smaller where the direction is longer than 1, and then not a bound.
    let delta_z = gamma(3) * max_z;
    let delta_x = gamma(5) * (max_x + max_depth);
    let delta_y = gamma(5) * (max_y + max_depth);
    let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let spread = (z[0] - t).abs().max((z[1] - t).abs()).max((z[2] - t).abs());
    let sum_e = e0.abs() + e1.abs() + e2.abs();
    let inv_abs = inv_det.abs();
    let feedback = (3.0 * delta_e + gamma(2) * sum_e) * inv_abs;
    let first = (3.0 * delta_e * (spread + delta_z)
        + sum_e * (delta_z + gamma(3) * max_z + gamma(2) * t))
        * inv_abs;
    (feedback <= FEEDBACK_MAX).then_some(2.0 * (first + gamma(3) * t))
}

/// The vertices relative to the ray origin, their sheared (x, y), and the three edge functions
/// (unnormalized barycentrics of vertices 0, 1, 2), as the watertight test computes them.
#[inline(always)]
fn edge_functions(ray: &ShearedRay, p: &[Vec3; 3]) -> ([Vec3; 3], [[f32; 2]; 3], [f32; 3]) {
    let (kx, ky, kz) = (ray.kx, ray.ky, ray.kz);
    let rel = [p[0] - ray.origin, p[1] - ray.origin, p[2] - ray.origin];
    let sheared = rel.map(|v| [v[kx] + ray.sx * v[kz], v[ky] + ray.sy * v[kz]]);
    let [a, b, c] = sheared;
    let e = [
        b[0] * c[1] - b[1] * c[0],
        c[0] * a[1] - c[1] * a[0],
        a[0] * b[1] - a[1] * b[0],
    ];
    (rel, sheared, e)
}

/// Intersects the prepared ray with the triangle (p0, p1, p2) over the open interval
/// (t_min, t_max). Both windings hit; degenerate triangles never do.
///
/// The f32 edge test decides whether the ray passes through the triangle, so that neighbouring
/// triangles agree on their shared edges. Where f32 cannot deliver t — products that round to
/// zero, underflow (tiny triangles), overflow (huge ones), or a t whose error bound exceeds
/// 1e-4·t (triangles that stretch far along the ray: seen obliquely from close by) — t and the
/// barycentrics are recomputed in f64 instead of being dropped or kept inaccurate.
#[inline(always)]
pub fn intersect_triangle(
    ray: &ShearedRay,
    p: &[Vec3; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let kz = ray.kz;
    let (rel, sheared, [e0, e1, e2]) = edge_functions(ray, p);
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
    // Where the bound on t's rounding error is not small against t, f64 decides.
    let max_depth = rel[0][kz].abs().max(rel[1][kz].abs()).max(rel[2][kz].abs());
    let bound = t_error_bound(sheared, max_depth, z, [e0, e1, e2], inv_det, t);
    if !bound.is_some_and(|d| d <= REFINE_ABOVE * t) {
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

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::sampler::PixelRng;

    /// What the f32 fast path computes before the bound decides: t̂ and the bound, or `None`
    /// where it takes another path (a miss, an edge, an unrepresentable value).
    fn fast_path(ray: &ShearedRay, p: &[Vec3; 3]) -> Option<(f32, Option<f32>)> {
        let kz = ray.kz;
        let (rel, sheared, e) = edge_functions(ray, p);
        if e.iter().any(|&v| v <= 0.0) && e.iter().any(|&v| v >= 0.0) {
            return None;
        }
        let det = e[0] + e[1] + e[2];
        let z = rel.map(|v| v[kz] * ray.sz);
        let t_scaled = e[0] * z[0] + e[1] * z[1] + e[2] * z[2];
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        (t > 0.0 && det.abs() >= TINY && t_scaled.abs() >= TINY).then(|| {
            let depth = rel[0][kz].abs().max(rel[1][kz].abs()).max(rel[2][kz].abs());
            (t, t_error_bound(sheared, depth, z, e, inv_det, t))
        })
    }

    /// pbrt-v4's bound on t's error (the test's bound before this one), for comparison.
    fn pbrt_bound(ray: &ShearedRay, p: &[Vec3; 3]) -> f32 {
        let (rel, s, e) = edge_functions(ray, p);
        let z = rel.map(|v| (v[ray.kz] * ray.sz).abs());
        let max_z = z[0].max(z[1]).max(z[2]);
        let max_x = s.iter().fold(0.0f32, |m, v| m.max(v[0].abs()));
        let max_y = s.iter().fold(0.0f32, |m, v| m.max(v[1].abs()));
        let (dz, dx, dy) = (
            gamma(3) * max_z,
            gamma(5) * (max_x + max_z),
            gamma(5) * (max_y + max_z),
        );
        let de = 2.0 * (gamma(2) * max_x * max_y + dy * max_x + dx * max_y);
        let max_e = e[0].abs().max(e[1].abs()).max(e[2].abs());
        3.0 * (gamma(3) * max_e * max_z + de * max_z + dz * max_e) / (e[0] + e[1] + e[2]).abs()
    }

    /// Tallies of one family of triangles.
    #[derive(Default, Debug)]
    struct Tally {
        hits: usize,
        /// Hits the bound sends to f64, and those pbrt-v4's would.
        refined: usize,
        refined_by_pbrt: usize,
        /// Fast-path hits whose f32 t is off by more than 1e-4·t (without any refinement).
        naive_off: usize,
        /// The largest |t̂ − t| / bound over the hits the bound lets through.
        worst_ratio: f64,
    }

    /// Rays from random points at `distance` (times 1…10) towards interior points of random
    /// triangles of size `size` around a point `offset` from the origin, with directions of
    /// `length`; `tilt` flattens the triangles along the ray (0: random orientation, near 1:
    /// seen edge-on).
    fn family(seed: u32, distance: f32, size: f32, offset: f32, tilt: f32, length: f32) -> Tally {
        let mut rng = PixelRng::new(u64::from(seed), 3, 11);
        let mut unit = || rng.next_f32() * 2.0 - 1.0;
        let mut tally = Tally::default();
        for _ in 0..20_000 {
            let centre = Vec3::splat(offset) + Vec3::new(unit(), unit(), unit()) * size;
            let toward = Vec3::new(unit(), unit(), unit()).normalize_or(Vec3::Z);
            let origin = centre - toward * distance * (1.0 + 4.5 * (unit() + 1.0));
            // Vertices spread across the ray, and stretched along it by `tilt`.
            let corner = |k: &mut dyn FnMut() -> f32| {
                let across = Vec3::new(k(), k(), k()).reject_from(toward) * size;
                let along = toward * k() * size * tilt / (1.0 - tilt).max(1e-6);
                centre + across * (1.0 - tilt) + along
            };
            let p = [corner(&mut unit), corner(&mut unit), corner(&mut unit)];
            let w = [unit() + 1.1, unit() + 1.1, unit() + 1.1];
            let target = (p[0] * w[0] + p[1] * w[1] + p[2] * w[2]) / (w[0] + w[1] + w[2]);
            let to_target = target - origin;
            let ray = ShearedRay::new(origin, to_target / to_target.length() * length);
            let p64 = p.map(|v| v.as_dvec3());
            let exact = intersect_triangle_f64(
                origin.as_dvec3(),
                ray.dir.as_dvec3(),
                &p64,
                0.0,
                f64::INFINITY,
            );
            let (Some((t64, _)), Some((t_fast, bound))) = (exact, fast_path(&ray, &p)) else {
                continue;
            };
            let hit = intersect_triangle(&ray, &p, 0.0, f32::INFINITY)
                .expect("the f32 test hits where f64 and its fast path do");
            tally.hits += 1;
            // The answer is within the guarantee whichever path gave it.
            let rel = (f64::from(hit.t) - t64).abs() / t64;
            assert!(rel <= 1e-4, "|Δt|/t {rel:e} for {p:?} from {origin:?}");
            let err = (f64::from(t_fast) - t64).abs();
            tally.naive_off += usize::from(err > 1e-4 * t64);
            tally.refined_by_pbrt += usize::from(pbrt_bound(&ray, &p) > REFINE_ABOVE * t_fast);
            match bound {
                Some(b) if b <= REFINE_ABOVE * t_fast => {
                    assert_eq!(hit.t, t_fast, "the fast path's t is the answer");
                    // The f64 t carries its own rounding: 1e-12 relative spares it.
                    assert!(
                        err <= f64::from(b) + 1e-12 * t64,
                        "error {err:e} > bound {b:e}"
                    );
                    tally.worst_ratio = tally.worst_ratio.max(err / f64::from(b));
                }
                _ => tally.refined += 1,
            }
        }
        tally
    }

    /// The bound on t's error holds on every hit of seven families (small triangles far away,
    /// far from the origin, oblique, grazing, huge, random, and directions 100 long, where
    /// charging the shear's error the scaled depth, as pbrt-v4 does, gave a bound 0.7 of the
    /// error): |t̂ − t| ≤ bound against f64 (worst 0.15 of it), and every answer is within
    /// 1e-4·t. Unrefined f32 fails that on the oblique and grazing families (so the cases are
    /// hard), and the bound refines 9 % of the small triangles' hits where pbrt-v4's refines
    /// all of them.
    #[test]
    fn the_bound_on_t_holds_and_spares_small_triangles_the_f64_path() {
        let small = family(1, 50.0, 0.01, 0.0, 0.0, 1.0);
        let far_out = family(2, 50.0, 0.05, 1e4, 0.0, 1.0);
        let oblique = family(3, 5.0, 10.0, 0.0, 0.9, 1.0);
        let grazing = family(4, 1.0, 100.0, 0.0, 0.999, 1.0);
        let huge = family(5, 1.0, 1e4, 0.0, 0.5, 1.0);
        let random = family(6, 2.0, 1.0, 0.0, 0.0, 1.0);
        let long = family(7, 50.0, 0.05, 1e4, 0.0, 100.0);
        for (name, t) in [
            ("small", &small),
            ("far out", &far_out),
            ("oblique", &oblique),
            ("grazing", &grazing),
            ("huge", &huge),
            ("random", &random),
            ("long directions", &long),
        ] {
            println!("{name}: {t:?}");
            assert!(t.hits > 10_000, "{name}: {t:?}");
            assert!(t.worst_ratio <= 1.0, "{name}: {t:?}");
        }
        assert!(
            grazing.naive_off > 0 && oblique.naive_off > 0,
            "{oblique:?} {grazing:?}"
        );
        assert!(small.refined * 8 < small.hits, "{small:?}");
        assert!(small.refined_by_pbrt * 2 > small.hits, "{small:?}");
    }
}
