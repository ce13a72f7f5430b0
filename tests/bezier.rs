//! Bicubic Bézier patches traced exactly: 10⁵ random rays at Newell's teapot (a third of them
//! grazing, a sixth aimed at the lid's and bottom's poles) meet the surface where an independent
//! f64 evaluation of the patch puts it, |P(u, v) − R(t)| ≤ 1e-6 × the teapot's size, and none
//! aimed at a point of the surface misses it or finds only a farther root (a plain Newton
//! iteration, undamped, no subdivision, misses some in every group). The normals at the poles are
//! finite and unit where Pu × Pv is zero.

use glam::{DVec3, Vec3};
use raio::geometry::bezier::{Piece, local, normal, teapot_patches};

/// The teapot's size (its largest coordinate), the scale of the tolerances.
const SCALE: f64 = 3.5;

/// A small deterministic generator (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn unit(&mut self) -> DVec3 {
        let z = 2.0 * self.next() - 1.0;
        let phi = std::f64::consts::TAU * self.next();
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), z, r * phi.sin())
    }
}

/// The patch at (u, v) by de Casteljau's construction in f64 (u along a row of four, v across
/// rows), independent of the renderer's Bernstein sums.
fn patch_point(net: &[Vec3; 16], u: f64, v: f64) -> DVec3 {
    let curve = |p: [DVec3; 4], t: f64| {
        let mut p = p;
        for level in 0..3 {
            for k in 0..3 - level {
                p[k] = p[k] * (1.0 - t) + p[k + 1] * t;
            }
        }
        p[0]
    };
    let rows: Vec<DVec3> = (0..4)
        .map(|i| curve(std::array::from_fn(|j| net[4 * i + j].as_dvec3()), u))
        .collect();
    curve([rows[0], rows[1], rows[2], rows[3]], v)
}

/// Which patches of [`teapot_patches`] have a pole on their v = 0 edge (the lid's top and the
/// bottom).
const POLES: [usize; 8] = [20, 21, 22, 23, 28, 29, 30, 31];

struct Teapot {
    nets: Vec<[Vec3; 16]>,
    /// Every piece with the index of its patch.
    pieces: Vec<(usize, Piece)>,
}

fn teapot() -> Teapot {
    let nets = teapot_patches();
    let pieces = nets
        .iter()
        .enumerate()
        .flat_map(|(k, &net)| Piece::pieces(net).into_iter().map(move |p| (k, p)))
        .collect();
    Teapot { nets, pieces }
}

fn box_hit(o: DVec3, d: DVec3, (lo, hi): (Vec3, Vec3)) -> bool {
    let (mut near, mut far) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        let (a, b) = (
            (f64::from(lo[k]) - o[k]) / d[k],
            (f64::from(hi[k]) - o[k]) / d[k],
        );
        near = near.max(a.min(b));
        far = far.min(a.max(b));
    }
    near <= far
}

/// The nearest hit of the ray over all pieces, with the piece.
fn nearest(teapot: &Teapot, o: DVec3, d: DVec3) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (i, (_, piece)) in teapot.pieces.iter().enumerate() {
        if !box_hit(o, d, piece.bounds()) {
            continue;
        }
        piece.hits(o, d, (0.0, f64::INFINITY), |t| {
            if best.is_none_or(|(b, _)| t < b) {
                best = Some((t, i));
            }
        });
    }
    best
}

/// Plain Newton on the two planes through the ray, from each piece's centre: the 2 × 2 system
/// solved by its inverse, 8 steps, accepted inside the piece's box.
fn naive_nearest(teapot: &Teapot, o: DVec3, d: DVec3) -> Option<f64> {
    let unit = d.normalize();
    let (n1, n2) = unit.any_orthonormal_pair();
    let mut best: Option<f64> = None;
    for (_, piece) in &teapot.pieces {
        if !box_hit(o, d, piece.bounds()) {
            continue;
        }
        let net = piece.net64();
        let b = piece.params();
        let (mut u, mut v) = b.center();
        for _ in 0..8 {
            let l = local(&net, u, v);
            let r = l.p - o;
            let f = (n1.dot(r), n2.dot(r));
            let j = [[n1.dot(l.pu), n1.dot(l.pv)], [n2.dot(l.pu), n2.dot(l.pv)]];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            u -= (j[1][1] * f.0 - j[0][1] * f.1) / det;
            v -= (j[0][0] * f.1 - j[1][0] * f.0) / det;
        }
        let l = local(&net, u, v);
        let miss = (l.p - o).reject_from_normalized(unit).length();
        if miss < 1e-9 * SCALE && b.holds((u, v), 1e-9) {
            let t = (l.p - o).dot(unit) / d.length();
            if t > 0.0 && best.is_none_or(|x| t < x) {
                best = Some(t);
            }
        }
    }
    best
}

/// A ray aimed at a random point of the surface: (origin, direction, the aim's t, its kind).
fn aimed_ray(teapot: &Teapot, rng: &mut Rng, i: usize) -> (DVec3, DVec3, f64, usize) {
    let kind = i % 6;
    let (patch, u, v) = match kind {
        // The poles: on the edge v = 0 itself, or within 1e-6 of it.
        0 => (
            POLES[i / 6 % 8],
            rng.next(),
            if i.is_multiple_of(12) {
                0.0
            } else {
                1e-6 * rng.next()
            },
        ),
        _ => ((rng.next() * 32.0) as usize % 32, rng.next(), rng.next()),
    };
    let net = &teapot.nets[patch];
    let aim = patch_point(net, u, v);
    let n = normal(&net.map(|p| p.as_dvec3()), u, v, SCALE);
    let d = if kind >= 4 {
        // Grazing: along the surface, tilted into it by 1e-4 to 1e-2 radians.
        let tangent = rng.unit().reject_from_normalized(n).normalize();
        (tangent - n * (1e-4 + 1e-2 * rng.next())).normalize()
    } else {
        let d = rng.unit();
        if d.dot(n) > 0.0 { -d } else { d }
    };
    let t = 1.0 + 9.0 * rng.next();
    (aim - t * d, d * (0.5 + rng.next()), t, kind)
}

#[test]
fn rays_meet_the_teapot_where_the_f64_patch_is() {
    let teapot = teapot();
    let mut rng = Rng(30);
    let (mut worst, mut misses, mut naive_misses) = (0.0f64, [0usize; 3], [0usize; 3]);
    let (mut counts, mut naive_counts) = ([0usize; 3], [0usize; 3]);
    let rays = 100_000;
    for i in 0..rays {
        let (o, d, aim_t, kind) = aimed_ray(&teapot, &mut rng, i);
        let aim_t = aim_t / d.length();
        let group = match kind {
            0 => 0,
            4 | 5 => 1,
            _ => 2,
        };
        counts[group] += 1;
        let reach = aim_t + 1e-6 * SCALE / d.length();
        if i.is_multiple_of(10) {
            naive_counts[group] += 1;
            naive_misses[group] +=
                usize::from(naive_nearest(&teapot, o, d).is_none_or(|n| n > reach));
        }
        let Some((t, index)) = nearest(&teapot, o, d).filter(|(t, _)| *t <= reach) else {
            misses[group] += 1;
            continue;
        };
        let hit = o + t * d;
        let (patch, piece) = &teapot.pieces[index];
        let (_, _, uv) = piece.surface_at(hit);
        let on_patch = patch_point(&teapot.nets[*patch], uv.x, uv.y);
        worst = worst.max(on_patch.distance(hit));
    }
    eprintln!(
        "{rays} rays (poles, grazing, other: {counts:?}): |P(u,v) - R(t)| <= {worst:.3e} (scale \
         {SCALE}); misses {misses:?}; plain Newton on every tenth ray ({naive_counts:?}) misses \
         {naive_misses:?}"
    );
    assert!(worst <= 1e-6 * SCALE, "{worst}");
    // Every ray meets the surface at its aimed point or nearer, in every group; plain Newton
    // misses some in each (the test can fail).
    assert_eq!(misses, [0; 3], "{misses:?}");
    assert!(naive_misses.iter().all(|&m| m > 0), "{naive_misses:?}");
}

#[test]
fn normals_at_the_poles_are_finite_and_unit() {
    let nets = teapot_patches();
    for &k in &POLES {
        let net = nets[k].map(|p| p.as_dvec3());
        let up = if k < 28 { 1.0 } else { -1.0 };
        for step in 0..=16 {
            let u = f64::from(step) / 16.0;
            let l = local(&net, u, 0.0);
            // The naive normal: Pu vanishes along the pole, and so does Pu × Pv.
            assert!(!l.pu.cross(l.pv).normalize().is_finite(), "patch {k} u {u}");
            let n = normal(&net, u, 0.0, SCALE);
            assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-12, "{n}");
            assert!(n.y * up > 0.999, "patch {k} u {u}: {n}");
        }
    }
}
