//! The watertight ray/triangle test of [`super::triangle`] on a block of four triangles at once,
//! one per SIMD lane, with the ray's dominant axis a const parameter (so the axis permutation
//! costs nothing). Every lane computes exactly what the one-triangle test computes, operation
//! for operation, so the two agree bit for bit.

use glam::{Vec3, Vec4};

use super::leaf::Tri4;
use super::triangle::{FEEDBACK_MAX, REFINE_ABOVE, ShearedRay, TINY, intersect_triangle, refined};
use crate::geometry::ray::NO_PRIM;
use crate::geometry::robust::gamma;

/// The sheared ray of `super::triangle::ShearedRay` as the four-lane test needs it: its values
/// are splatted across the lanes where they are used.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay4 {
    /// Ray origin.
    pub origin: Vec3,
    /// Ray direction (for lanes the one-triangle test must settle).
    pub dir: Vec3,
    /// Shear of x by z, shear of y by z, scale of z.
    pub shear: Vec3,
    /// The id of the triangle the ray leaves ([`NO_PRIM`] for none), which it cannot meet
    /// again: a flat triangle lies wholly behind a ray spawned off it.
    pub leaving: u32,
}

impl ShearedRay4 {
    /// The lanes of the first `count` of `tri` that are not the triangle the ray leaves.
    #[inline(always)]
    fn lanes(&self, tri: &Tri4, count: usize) -> u32 {
        let mut valid = (1u32 << count) - 1;
        if self.leaving != NO_PRIM {
            for (lane, &id) in tri.ids.iter().enumerate() {
                valid &= !(u32::from(id == self.leaving) << lane);
            }
        }
        valid
    }
}

/// The lanes of a block that the ray hits, with what a hit needs.
#[derive(Clone, Copy, Debug)]
pub struct Tri4Hits {
    /// Bit k set when triangle k is hit.
    pub mask: u32,
    /// Ray parameters.
    pub t: Vec4,
    /// Edge functions (unnormalized barycentrics of vertices 0, 1, 2).
    pub e: [Vec4; 3],
    /// 1 / (e0 + e1 + e2).
    pub inv_det: Vec4,
}

impl Tri4Hits {
    /// Barycentric weights of lane `lane`.
    pub fn bary(&self, lane: usize) -> [f32; 3] {
        let w = self.e.map(|e| e * self.inv_det);
        [w[0][lane], w[1][lane], w[2][lane]]
    }
}

/// The vertices of a block relative to a ray origin (`v[vertex][axis]`).
pub type Relative = [[Vec4; 3]; 3];

/// The vertices of `tri` minus `origin`: shared by every ray from that origin.
#[inline(always)]
pub fn relative(tri: &Tri4, origin: &[Vec4; 3]) -> Relative {
    tri.v
        .map(|p| [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]])
}

/// Tests the first `count` triangles of `tri` (less the one the ray leaves) over
/// (t_min, t_max), keeping only hits with t ≤ t_best. `KZ` is the ray's dominant axis
/// (`ShearedRay::kz`).
#[inline(always)]
pub fn intersect_tri4<const KZ: usize>(
    ray: &ShearedRay4,
    tri: &Tri4,
    count: usize,
    t_min: f32,
    t_max: f32,
    t_best: f32,
) -> Option<Tri4Hits> {
    let rel = relative(tri, &ray.origin.to_array().map(Vec4::splat));
    let shear = ray.shear.to_array().map(Vec4::splat);
    intersect_relative::<KZ>(
        &rel,
        tri,
        (ray.origin, ray.dir),
        shear,
        ray.lanes(tri, count),
        [t_min, t_max, t_best],
    )
}

/// [`intersect_tri4`] on vertices already relative to the ray origin (`rel`, made from `tri`),
/// with the ray's (origin, direction), its shear (sx, sy, sz), the lanes to test (bit k for
/// lane k) and its bounds [t_min, t_max, t_best].
///
/// Lanes the fast path cannot settle the way the one-triangle test does — an edge function that
/// rounds to zero, a tiny or non-finite determinant or t, a t whose rounding bound exceeds
/// [`REFINE_ABOVE`]·t — are handed to [`intersect_triangle`] itself, with the same dominant axis,
/// so every lane's answer is the one-triangle test's.
#[inline(always)]
pub fn intersect_relative<const KZ: usize>(
    rel: &Relative,
    tri: &Tri4,
    (origin, dir): (Vec3, Vec3),
    [sx, sy, sz]: [Vec4; 3],
    valid: u32,
    [t_min, t_max, t_best]: [f32; 3],
) -> Option<Tri4Hits> {
    let kx = (KZ + 1) % 3;
    let ky = (kx + 1) % 3;
    let sheared = rel.map(|v| [v[kx] + sx * v[KZ], v[ky] + sy * v[KZ]]);
    let [a, b, c] = sheared;
    let e0 = b[0] * c[1] - b[1] * c[0];
    let e1 = c[0] * a[1] - c[1] * a[0];
    let e2 = a[0] * b[1] - a[1] * b[0];
    let zero = Vec4::ZERO;
    let any_zero = (e0.cmpeq(zero) | e1.cmpeq(zero) | e2.cmpeq(zero)).bitmask() & valid;
    let negative = e0.cmplt(zero) | e1.cmplt(zero) | e2.cmplt(zero);
    let positive = e0.cmpgt(zero) | e1.cmpgt(zero) | e2.cmpgt(zero);
    // Lanes with mixed signs miss; lanes with an exact zero go to the one-triangle test.
    let mixed = (negative & positive).bitmask();
    let regular = valid & !mixed & !any_zero;
    let mut special = any_zero & !mixed;
    if regular | special == 0 {
        return None;
    }
    let det = e0 + e1 + e2;
    let z = rel.map(|v| v[KZ] * sz);
    let t_scaled = e0 * z[0] + e1 * z[1] + e2 * z[2];
    let tiny = Vec4::splat(TINY);
    let representable = det.abs().cmpge(tiny)
        & t_scaled.abs().cmpge(tiny)
        & det.is_finite_mask()
        & t_scaled.is_finite_mask();
    special |= regular & !representable.bitmask();
    let inv_det = Vec4::ONE / det;
    let t = t_scaled * inv_det;
    let in_range = t.cmpgt(Vec4::splat(t_min)) & t.cmplt(Vec4::splat(t_max));
    let mut mask = regular & representable.bitmask() & in_range.bitmask();
    let mut imprecise = 0;
    if mask != 0 {
        // The one-triangle test's bound on the rounding error of t (`FEEDBACK_MAX` derives
        // it); where it is not small against t, that test recomputes t in f64.
        let max_z = z[0].abs().max(z[1].abs()).max(z[2].abs());
        let max_x = zero.max(a[0].abs()).max(b[0].abs()).max(c[0].abs());
        let max_y = zero.max(a[1].abs()).max(b[1].abs()).max(c[1].abs());
        let max_depth = rel[0][KZ].abs().max(rel[1][KZ].abs()).max(rel[2][KZ].abs());
        let g = |n| Vec4::splat(gamma(n));
        let delta_z = g(3) * max_z;
        let delta_x = g(5) * (max_x + max_depth);
        let delta_y = g(5) * (max_y + max_depth);
        let delta_e = Vec4::splat(2.0) * (g(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
        let spread = (z[0] - t).abs().max((z[1] - t).abs()).max((z[2] - t).abs());
        let sum_e = e0.abs() + e1.abs() + e2.abs();
        let inv_abs = inv_det.abs();
        let three = Vec4::splat(3.0);
        let feedback = (three * delta_e + g(2) * sum_e) * inv_abs;
        let first = (three * delta_e * (spread + delta_z)
            + sum_e * (delta_z + g(3) * max_z + g(2) * t))
            * inv_abs;
        let delta_t = Vec4::splat(2.0) * (first + g(3) * t);
        let loose = !feedback.cmple(Vec4::splat(FEEDBACK_MAX));
        imprecise = (loose | !delta_t.cmple(Vec4::splat(REFINE_ABOVE) * t)).bitmask() & mask;
        mask &= !imprecise;
    }
    mask &= t.cmple(Vec4::splat(t_best)).bitmask();
    let mut hits = Tri4Hits {
        mask,
        t,
        e: [e0, e1, e2],
        inv_det,
    };
    if special | imprecise != 0 {
        settle_one_by_one::<KZ>(
            tri,
            (origin, dir),
            [special, imprecise],
            [t_min, t_max, t_best],
            &mut hits,
        );
    }
    (hits.mask != 0).then_some(hits)
}

/// Runs the one-triangle test on the lanes in `special`, and its f64 refinement (where the test
/// would end for them) on the lanes in `imprecise`, and writes their answers into `hits`
/// (barycentrics as edge functions with an inverse determinant of 1).
#[cold]
#[inline(never)]
fn settle_one_by_one<const KZ: usize>(
    tri: &Tri4,
    (origin, dir): (Vec3, Vec3),
    [special, imprecise]: [u32; 2],
    [t_min, t_max, t_best]: [f32; 3],
    hits: &mut Tri4Hits,
) {
    let kx = (KZ + 1) % 3;
    let ky = (kx + 1) % 3;
    let ray = ShearedRay {
        origin,
        dir,
        kx,
        ky,
        kz: KZ,
        sx: -dir[kx] / dir[KZ],
        sy: -dir[ky] / dir[KZ],
        sz: 1.0 / dir[KZ],
    };
    let mut t = hits.t.to_array();
    let mut e = hits.e.map(|v| v.to_array());
    let mut inv_det = hits.inv_det.to_array();
    let mut bits = special | imprecise;
    while bits != 0 {
        let lane = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let vertex = |k: usize| Vec3::new(tri.v[k][0][lane], tri.v[k][1][lane], tri.v[k][2][lane]);
        let p = [vertex(0), vertex(1), vertex(2)];
        let answer = if imprecise & (1 << lane) != 0 {
            refined(&ray, &p, t_min, t_max)
        } else {
            intersect_triangle(&ray, &p, t_min, t_max)
        };
        match answer {
            Some(h) if h.t <= t_best => {
                hits.mask |= 1 << lane;
                t[lane] = h.t;
                for (edge, weight) in e.iter_mut().zip(h.bary) {
                    edge[lane] = weight;
                }
                inv_det[lane] = 1.0;
            }
            _ => hits.mask &= !(1 << lane),
        }
    }
    hits.t = Vec4::from_array(t);
    hits.e = e.map(Vec4::from_array);
    hits.inv_det = Vec4::from_array(inv_det);
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::accel::triangle::{ShearedRay, intersect_triangle};
    use crate::sampler::PixelRng;

    fn lanes_of(ray: &ShearedRay) -> ShearedRay4 {
        ShearedRay4 {
            origin: ray.origin,
            dir: ray.dir,
            shear: Vec3::new(ray.sx, ray.sy, ray.sz),
            leaving: NO_PRIM,
        }
    }

    fn check<const KZ: usize>(ray: &ShearedRay, tris: &[[Vec3; 3]], t_min: f32) -> usize {
        let lanes: Vec<_> = tris
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, i as u32))
            .collect();
        let block = Tri4::new(&lanes);
        let hits = intersect_tri4::<KZ>(&lanes_of(ray), &block, tris.len(), t_min, 1e30, 1e30);
        let mut found = 0;
        for (lane, p) in tris.iter().enumerate() {
            let single = intersect_triangle(ray, p, t_min, 1e30);
            let four = hits
                .filter(|h| h.mask & (1 << lane) != 0)
                .map(|h| (h.t[lane].to_bits(), h.bary(lane).map(f32::to_bits)));
            let one = single.map(|h| (h.t.to_bits(), h.bary.map(f32::to_bits)));
            assert_eq!(four, one, "lane {lane} of {tris:?}, ray {ray:?}");
            found += usize::from(one.is_some());
        }
        found
    }

    #[test]
    fn four_lanes_agree_bit_for_bit_with_the_one_triangle_test() {
        let mut rng = PixelRng::new(5, 6, 7);
        let mut next = || rng.next_f32() * 2.0 - 1.0;
        let mut hits = 0;
        for i in 0..20_000 {
            let origin = Vec3::new(next(), next(), next()) * 3.0;
            let corner = Vec3::new(next(), next(), next());
            let mut tris: Vec<[Vec3; 3]> = (0..1 + i % 4)
                .map(|_| {
                    let mut e = |s: f32| Vec3::new(next(), next(), next()) * s;
                    [corner, corner + e(0.5), corner + e(0.5)]
                })
                .collect();
            if i % 7 == 0 {
                // Degenerate: a repeated vertex.
                tris[0][2] = tris[0][1];
            }
            // Aim at a vertex or an edge midpoint, where edge functions are zero or nearly so.
            let target = match i % 3 {
                0 => tris[0][0],
                1 => (tris[0][1] + tris[0][2]) * 0.5,
                _ => (tris[0][0] + tris[0][1] + tris[0][2]) / 3.0,
            };
            let ray = ShearedRay::new(origin, target - origin);
            let t_min = if i % 5 == 0 { 0.5 } else { 0.0 };
            hits += match ray.kz {
                0 => check::<0>(&ray, &tris, t_min),
                1 => check::<1>(&ray, &tris, t_min),
                _ => check::<2>(&ray, &tris, t_min),
            };
        }
        assert!(hits > 5000, "the rays hit: {hits}");
    }
}
