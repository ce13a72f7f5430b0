//! Curves traced with a guaranteed bound: random rays (a third of them grazing) at round curves
//! of varying radius meet the sweep where an independent f64 evaluation puts its surface —
//! f(p) = min over u of |p − c(u)| − r(u), found by dense sampling and golden-section search —
//! to within 1e-5 of the radius, where a straight capsule per segment (the naive variant) misses
//! the bound; rays aimed inside the sweep do not miss it; flat ribbons' hits (for rays at least
//! 60° from the curve's tangent: seen end-on, a ribbon's depth is that of a point the view
//! cannot tell) lie at the depth of the curve point they name, within its radius across the
//! ray; the B-spline and Catmull–Rom conversions to Bézier segments agree with direct
//! evaluation of those splines; and rays inside a glass segment cut into several BVH pieces
//! leave it where the whole segment's sweep ends, not at the joints between pieces (where
//! pieces closed on their own, the naive variant, stop them); and a hair-thin round curve's
//! normals come from its closest sphere (within 1e-3 rad of a dense f64 search).

use glam::{DVec3, DVec4};
use raio::geometry::curve::{Basis, Ctrl, Joined, Segment, bezier_segments, eval};
use raio::geometry::curved::{CurvedKind, CurvedShape};

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn sphere(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next(), self.next(), self.next()) * 2.0 - DVec3::ONE;
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// The test curves: a bent segment thickening from 0.05 to 0.2, an S-bend of constant radius
/// and a tapering hook, each as (centre, radius) control points.
fn curves() -> Vec<Ctrl> {
    let p = |x: f64, y: f64, z: f64, r: f64| DVec4::new(x, y, z, r);
    vec![
        [
            p(0.0, 0.0, 0.0, 0.05),
            p(1.0, 1.5, 0.0, 0.1),
            p(2.0, 1.5, 0.5, 0.15),
            p(3.0, 0.0, 0.5, 0.2),
        ],
        [
            p(-1.0, 0.0, 0.0, 0.1),
            p(0.0, 2.0, 0.0, 0.1),
            p(0.0, -2.0, 1.0, 0.1),
            p(1.0, 0.0, 1.0, 0.1),
        ],
        [
            p(0.0, 0.0, 0.0, 0.3),
            p(0.0, 2.0, 0.0, 0.2),
            p(1.0, 2.5, 0.0, 0.1),
            p(1.2, 1.5, 0.3, 0.02),
        ],
    ]
}

/// The segment's point by de Casteljau's construction (independent of the renderer's sums).
fn point(c: &Ctrl, u: f64) -> DVec4 {
    let mut p = *c;
    for level in 0..3 {
        for k in 0..3 - level {
            p[k] = p[k] * (1.0 - u) + p[k + 1] * u;
        }
    }
    p[0]
}

/// The minimiser of `h` within `step` of `u` (clamped to [0, 1]), by golden-section search.
fn golden(h: impl Fn(f64) -> f64, u: f64, step: f64) -> f64 {
    let (mut a, mut b) = ((u - step).max(0.0), (u + step).min(1.0));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (x, y) = (b - g * (b - a), a + g * (b - a));
        if h(x) < h(y) {
            b = y;
        } else {
            a = x;
        }
    }
    0.5 * (a + b)
}

/// f(p) = min over u of |p − c(u)| − r(u), and the minimising u and radius: 4000 samples, then
/// golden-section search around the best.
fn sweep(c: &Ctrl, p: DVec3) -> (f64, f64) {
    let h = |u: f64| {
        let q = point(c, u);
        p.distance(q.truncate()) - q.w
    };
    const N: usize = 4000;
    let best = (0..=N)
        .map(|k| k as f64 / N as f64)
        .min_by(|a, b| h(*a).total_cmp(&h(*b)))
        .unwrap();
    let u = golden(h, best, 1.0 / N as f64);
    (h(u), point(c, u).w)
}

/// The nearest crossing of the ray with a capsule of the straight piece between the segment's
/// ends, of their mean radius: the naive variant (one straight cylinder per segment).
fn capsule(c: &Ctrl, o: DVec3, d: DVec3) -> Option<f64> {
    let (a, b) = (c[0].truncate(), c[3].truncate());
    let r = 0.5 * (c[0].w + c[3].w);
    let mut best: Option<f64> = None;
    let mut take = |t: f64, ok: bool| {
        if ok && t > 0.0 && best.is_none_or(|x| t < x) {
            best = Some(t);
        }
    };
    for centre in [a, b] {
        let q = o - centre;
        let (qb, qc) = (q.dot(d), q.dot(q) - r * r);
        let disc = qb * qb - d.dot(d) * qc;
        if disc >= 0.0 {
            take((-qb - disc.sqrt()) / d.dot(d), true);
        }
    }
    let e = (b - a).normalize();
    let (q, l) = (o - a, (b - a).length());
    let (dp, qp) = (d - d.dot(e) * e, q - q.dot(e) * e);
    let (qa, qb, qc) = (dp.dot(dp), qp.dot(dp), qp.dot(qp) - r * r);
    let disc = qb * qb - qa * qc;
    if disc >= 0.0 && qa > 0.0 {
        let t = (-qb - disc.sqrt()) / qa;
        let y = (q + t * d).dot(e);
        take(t, (0.0..=l).contains(&y));
    }
    best
}

fn shape(c: &Ctrl, flat: bool) -> Vec<CurvedShape> {
    let points = c.map(|p| p.truncate().as_vec3());
    let radii = c.map(|p| p.w as f32);
    // The renderer stores f32 control points: the reference uses the same numbers.
    Segment::pieces(points, radii, flat)
        .into_iter()
        .map(|piece| CurvedShape {
            kind: CurvedKind::Curve(piece),
            origin: glam::Vec3::ZERO,
            axes: [glam::Vec3::X, glam::Vec3::Y, glam::Vec3::Z],
        })
        .collect()
}

/// The curve's control points as the renderer holds them (rounded to f32).
fn stored(c: &Ctrl) -> Ctrl {
    c.map(|p| p.as_vec4().as_dvec4())
}

/// The nearest hit of the ray with the pieces, f64.
fn nearest(pieces: &[CurvedShape], o: DVec3, d: DVec3) -> Option<f64> {
    pieces
        .iter()
        .filter_map(|s| s.intersect_f64(o, d, 0.0, f64::INFINITY))
        .min_by(f64::total_cmp)
}

/// A ray from far away aimed at the sweep: at a point of the curve offset across it by `k`
/// radii (k < 1: inside; k near 1: grazing), making a cosine of at most `along` with the
/// curve's tangent there.
fn aimed(c: &Ctrl, draw: &mut Draw, k: f64, along: f64) -> (DVec3, DVec3) {
    let u = draw.next();
    let [p, dp, _] = eval(c, u);
    let t = dp.truncate().normalize();
    let mut side = draw.sphere();
    side = (side - side.dot(t) * t).normalize();
    let target = p.truncate() + side * (k * p.w);
    // Across the curve (grazing rays skim the side), from 10 units away.
    let mut dir = draw.sphere();
    loop {
        dir = (dir - dir.dot(side) * side).normalize();
        if dir.dot(t).abs() <= along {
            return (target - 10.0 * dir, dir);
        }
        dir = draw.sphere();
    }
}

#[test]
fn round_hits_lie_on_the_sweep_to_1e5_of_the_radius() {
    let mut draw = Draw(0x1234_5678_9abc_def1);
    const RAYS: usize = 3000;
    let (mut worst, mut naive_worst, mut misses, mut hits) = (0.0f64, 0.0f64, 0, 0);
    let (mut grazing_worst, mut grazing_hits) = (0.0f64, 0);
    for c in curves() {
        let c = stored(&c);
        let pieces = shape(&c, false);
        for i in 0..RAYS {
            let grazing = i % 3 == 0;
            let k = if grazing {
                0.999 + 0.001 * draw.next()
            } else {
                0.95 * draw.next()
            };
            let (o, d) = aimed(&c, &mut draw, k, 1.0);
            let Some(t) = nearest(&pieces, o, d) else {
                misses += 1;
                continue;
            };
            let (f, r) = sweep(&c, o + t * d);
            let error = f.abs() / r;
            if grazing {
                grazing_worst = grazing_worst.max(error);
                grazing_hits += 1;
            } else {
                worst = worst.max(error);
                hits += 1;
            }
            if let Some(tn) = capsule(&c, o, d) {
                let (fn_, rn) = sweep(&c, o + tn * d);
                naive_worst = naive_worst.max(fn_.abs() / rn);
            }
        }
    }
    println!(
        "round curves: {hits} hits, worst |f|/r {worst:.2e}; grazing: {grazing_hits} hits, worst {grazing_worst:.2e}; \
         {misses} misses of rays aimed inside; naive capsule per segment: worst {naive_worst:.2e}"
    );
    assert!(
        worst <= 1e-5 && grazing_worst <= 1e-5,
        "{worst} {grazing_worst}"
    );
    assert_eq!(misses, 0);
    assert!(
        naive_worst > 1e-5,
        "the naive variant should fail the bound: {naive_worst}"
    );
}

/// The local minima over u of the curve's distance across the ray (o, d): (u, distance,
/// radius, depth as a ray parameter), by dense sampling and golden-section search.
fn ribbon_points(c: &Ctrl, o: DVec3, d: DVec3) -> Vec<(f64, f64, f64, f64)> {
    let unit = d.normalize();
    let across = |u: f64| {
        let q = point(c, u).truncate() - o;
        (q - q.dot(unit) * unit).length()
    };
    const N: usize = 4000;
    let step = 1.0 / N as f64;
    (0..=N)
        .filter(|&k| {
            let u = k as f64 * step;
            (k == 0 || across(u) <= across(u - step)) && (k == N || across(u) < across(u + step))
        })
        .map(|k| {
            let u = k as f64 * step;
            let u = golden(across, u, step);
            let q = point(c, u);
            (u, across(u), q.w, (q.truncate() - o).dot(unit) / d.length())
        })
        .collect()
}

#[test]
fn flat_hits_lie_on_the_ribbon() {
    let mut draw = Draw(0x0bad_cafe_f00d_1234);
    let (mut worst_depth, mut worst_across, mut hits, mut disagree, mut rays) =
        (0.0f64, 0.0f64, 0, 0, 0);
    let mut naive_worst = 0.0f64;
    for c in curves() {
        let c = stored(&c);
        let pieces = shape(&c, true);
        for _ in 0..2000 {
            let k = 0.95 * draw.next();
            let (o, d) = aimed(&c, &mut draw, k, 0.5);
            rays += 1;
            // The reference: the ribbon is met at the curve's points nearest the ray (local
            // minima of the distance across it) that lie within their radius, the nearest first.
            let met: Vec<_> = ribbon_points(&c, o, d)
                .into_iter()
                .filter(|p| p.1 <= p.2)
                .collect();
            let first = met.iter().map(|p| p.3).min_by(f64::total_cmp);
            let Some(t) = nearest(&pieces, o, d) else {
                disagree += usize::from(first.is_some_and(|f| f > 0.0));
                continue;
            };
            hits += 1;
            // The reference point the hit names: the nearest in depth.
            let all = ribbon_points(&c, o, d);
            let named = all
                .iter()
                .min_by(|a, b| (a.3 - t).abs().total_cmp(&(b.3 - t).abs()))
                .unwrap();
            worst_depth = worst_depth.max((named.3 - t).abs() * d.length() / named.2);
            worst_across = worst_across.max((named.1 - named.2).max(0.0) / named.2);
            // Naive: the depth of the point of the straight chord c(0)–c(1) nearest the ray.
            let (a, b) = (c[0].truncate(), c[3].truncate());
            let e = b - a;
            let w = e - e.dot(d.normalize()) * d.normalize();
            let q = a - o - (a - o).dot(d.normalize()) * d.normalize();
            let s = (-q.dot(w) / w.dot(w)).clamp(0.0, 1.0);
            let chord_depth = (a + s * e - o).dot(d.normalize()) / d.length();
            naive_worst = naive_worst.max((chord_depth - named.3).abs() * d.length() / named.2);
            if first.is_some_and(|f| (f - t).abs() * d.length() > 1e-5 * named.2) {
                disagree += 1;
            }
        }
    }
    println!(
        "flat curves: {rays} rays, {hits} hits; worst depth error {worst_depth:.2e} radii, worst outside the ribbon \
         {worst_across:.2e} radii; {disagree} rays whose first crossing differs from the reference's; \
         naive straight chord per segment: worst depth error {naive_worst:.2e} radii"
    );
    assert!(
        naive_worst > 1e-5,
        "the naive variant should fail the bound: {naive_worst}"
    );
    assert!(
        worst_depth <= 1e-5 && worst_across <= 1e-5,
        "{worst_depth} {worst_across}"
    );
    assert!(disagree * 200 <= rays, "{disagree} of {rays}");
}

#[test]
fn bspline_and_catmull_rom_convert_exactly() {
    let mut draw = Draw(0x5eed_5eed_5eed_5eed);
    let points: Vec<DVec4> = (0..9)
        .map(|_| DVec4::new(draw.next(), draw.next(), draw.next(), 0.1 + draw.next()))
        .collect();
    // Direct evaluation: the uniform B-spline's and Catmull–Rom's basis functions on span i.
    let bspline = |i: usize, s: f64| {
        let b = [
            (1.0 - s).powi(3) / 6.0,
            (3.0 * s.powi(3) - 6.0 * s * s + 4.0) / 6.0,
            (-3.0 * s.powi(3) + 3.0 * s * s + 3.0 * s + 1.0) / 6.0,
            s.powi(3) / 6.0,
        ];
        (0..4).map(|k| points[i + k] * b[k]).sum::<DVec4>()
    };
    let catmull = |i: usize, s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        let b = [
            0.5 * (-s3 + 2.0 * s2 - s),
            0.5 * (3.0 * s3 - 5.0 * s2 + 2.0),
            0.5 * (-3.0 * s3 + 4.0 * s2 + s),
            0.5 * (s3 - s2),
        ];
        (0..4).map(|k| points[i + k] * b[k]).sum::<DVec4>()
    };
    let mut worst = [0.0f64; 2];
    let mut naive = 0.0f64;
    for (b, (basis, direct)) in [
        (Basis::BSpline, &bspline as &dyn Fn(usize, f64) -> DVec4),
        (Basis::CatmullRom, &catmull),
    ]
    .into_iter()
    .enumerate()
    {
        let segments = bezier_segments(basis, &points).unwrap();
        assert_eq!(segments.len(), points.len() - 3);
        for (i, seg) in segments.iter().enumerate() {
            for k in 0..=20 {
                let s = k as f64 / 20.0;
                worst[b] = worst[b].max((point(seg, s) - direct(i, s)).abs().max_element());
                // Naive: the spline's own points taken as Bézier control points.
                let raw = [points[i], points[i + 1], points[i + 2], points[i + 3]];
                naive = naive.max((point(&raw, s) - direct(i, s)).abs().max_element());
            }
        }
    }
    println!(
        "conversion to Bézier: worst B-spline {:.1e}, Catmull–Rom {:.1e}; control points taken as Bézier: {naive:.2}",
        worst[0], worst[1]
    );
    assert!(worst[0] <= 1e-14 && worst[1] <= 1e-14, "{worst:?}");
    assert!(naive > 1e-3);
    assert!(bezier_segments(Basis::Bezier, &points[..5]).is_err());
    assert!(bezier_segments(Basis::BSpline, &points[..3]).is_err());
}

/// `c` over [a, b] ⊂ [0, 1], reparametrised to [0, 1]: two de Casteljau splits.
fn sub_curve(c: &Ctrl, a: f64, b: f64) -> Ctrl {
    let split = |c: &Ctrl, u: f64| {
        let mut rows = vec![*c];
        for level in 0..3 {
            let prev: &Ctrl = &rows[level];
            let mut next = *prev;
            for k in 0..3 - level {
                next[k] = prev[k] * (1.0 - u) + prev[k + 1] * u;
            }
            rows.push(next);
        }
        // Left: the first point of each row; right: the last of each, from the deepest.
        let left: Ctrl = std::array::from_fn(|i| rows[i][0]);
        let right: Ctrl = std::array::from_fn(|i| rows[3 - i][i]);
        (left, right)
    };
    let (_, right) = split(c, a);
    split(&right, (b - a) / (1.0 - a)).0
}

/// A ray from inside the tube at the curve's point `u`: off the axis by up to half the radius,
/// its direction within about 37° of the tangent, either way.
fn inside_ray(c: &Ctrl, u: f64, draw: &mut Draw) -> (DVec3, DVec3) {
    let [p, dp, _] = eval(c, u);
    let t = dp.truncate().normalize();
    let mut side = draw.sphere();
    side = (side - side.dot(t) * t).normalize();
    let o = p.truncate() + side * (0.5 * p.w * draw.next());
    let sign = if draw.next() < 0.5 { -1.0 } else { 1.0 };
    (
        o,
        (sign * t + 0.75 * draw.next() * draw.sphere()).normalize(),
    )
}

/// Rays from inside a glass tube along it, each from a point of the curve, off the axis by up to
/// half the radius, its direction within about 37° of the tangent: how many of the pieces'
/// nearest crossings are no exit — inside the sweep by more than 1e-5 of the radius, or outside
/// it, or missing — and the worst |f|/r of the right ones.
fn inside_exits(c: &Ctrl, pieces: &[CurvedShape], draw: &mut Draw, rays: usize) -> (usize, f64) {
    let (mut wrong, mut worst) = (0, 0.0f64);
    for _ in 0..rays {
        let u = 0.05 + 0.9 * draw.next();
        let (o, d) = inside_ray(c, u, draw);
        let Some(hit) = nearest(pieces, o, d) else {
            wrong += 1;
            continue;
        };
        let (f, r) = sweep(c, o + hit * d);
        if f.abs() > 1e-5 * r {
            wrong += 1;
        } else {
            worst = worst.max(f.abs() / r);
        }
    }
    (wrong, worst)
}

#[test]
fn glass_curves_exit_where_the_whole_segment_ends() {
    // A fat, strongly bent segment: the BVH holds it as several pieces.
    let p = |x: f64, y: f64, z: f64, r: f64| DVec4::new(x, y, z, r);
    let bent = stored(&[
        p(0.0, 0.0, 0.0, 0.2),
        p(1.5, 3.0, 0.0, 0.25),
        p(3.0, 3.0, 0.5, 0.25),
        p(4.5, 0.0, 0.5, 0.15),
    ]);
    let mut draw = Draw(0x0dd_ba11_cafe_f00d);
    const RAYS: usize = 2000;
    let pieces = shape(&bent, false);
    let (wrong, worst) = inside_exits(&bent, &pieces, &mut draw, RAYS);
    // Naive: every piece its own closed sweep, as if it were a segment of its own.
    let naive_pieces: Vec<CurvedShape> = pieces
        .iter()
        .map(|s| {
            let CurvedKind::Curve(piece) = s.kind else {
                unreachable!()
            };
            let [a, b] = piece.params();
            let part = sub_curve(&bent, a, b);
            let (points, radii) = (
                part.map(|q| q.truncate().as_vec3()),
                part.map(|q| q.w as f32),
            );
            CurvedShape {
                kind: CurvedKind::Curve(Segment::new(points, radii, [0.0, 1.0], false)),
                ..*s
            }
        })
        .collect();
    let (naive_wrong, _) =
        inside_exits(&bent, &naive_pieces, &mut Draw(0x0dd_ba11_cafe_f00d), RAYS);
    println!(
        "glass curve of {} pieces, {RAYS} rays from inside along it: {wrong} wrong exits (worst \
         |f|/r of the right ones {worst:.1e}); every piece closed on its own: {naive_wrong} wrong",
        pieces.len()
    );
    assert!(pieces.len() >= 4, "{} pieces", pieces.len());
    assert_eq!(wrong, 0);
    assert!(worst <= 1e-5);
    assert!(
        naive_wrong > RAYS / 20,
        "the naive variant should fail: {naive_wrong}"
    );
}

#[test]
fn thin_round_curves_get_their_normals_from_the_closest_sphere() {
    // A hair of the hair ball's size: 2.4 long, radius 0.004 to 0.001.
    let p = |x: f64, y: f64, z: f64, r: f64| DVec4::new(x, y, z, r);
    let hair = stored(&[
        p(-1.2, 0.0, 0.0, 0.004),
        p(-0.4, 0.1, 0.5, 0.003),
        p(0.4, -0.1, -0.5, 0.002),
        p(1.2, 0.0, 0.0, 0.001),
    ]);
    let pieces = shape(&hair, false);
    let mut draw = Draw(0xface_b00c_0123_4567);
    const POINTS: usize = 2000;
    let (mut worst, mut naive_worst) = (0.0f64, 0.0f64);
    for _ in 0..POINTS {
        let u0 = draw.next();
        let [c, dc, _] = eval(&hair, u0);
        let t = dc.truncate().normalize();
        let mut side = draw.sphere();
        side = (side - side.dot(t) * t).normalize();
        let q = c.truncate() + side * c.w;
        // The reference: the sphere nearest q, by 4000 samples and golden-section search.
        let h = |u: f64| {
            let s = point(&hair, u);
            q.distance(s.truncate()) - s.w
        };
        let best = (0..=4000)
            .map(|k| k as f64 / 4000.0)
            .min_by(|a, b| h(*a).total_cmp(&h(*b)))
            .unwrap();
        let u = golden(h, best, 1.0 / 4000.0);
        let normal = (q - point(&hair, u).truncate()).normalize();
        let piece = pieces
            .iter()
            .find_map(|s| match s.kind {
                CurvedKind::Curve(piece) if piece.params()[0] <= u0 && u0 <= piece.params()[1] => {
                    Some(piece)
                }
                _ => None,
            })
            .unwrap();
        let (_, n, _) = piece.surface_at(q);
        worst = worst.max(n.angle_between(normal));
        // Naive: the best of 16 samples, not refined.
        let coarse = (0..=16)
            .map(|k| k as f64 / 16.0)
            .min_by(|a, b| h(*a).total_cmp(&h(*b)))
            .unwrap();
        let n16 = (q - point(&hair, coarse).truncate()).normalize();
        naive_worst = naive_worst.max(n16.angle_between(normal));
    }
    println!(
        "thin round curve, {POINTS} surface points: worst normal error {worst:.2e} rad; the best \
         of 16 samples: {naive_worst:.2e} rad"
    );
    assert!(worst <= 1e-3, "{worst}");
    assert!(
        naive_worst > 0.1,
        "the naive variant should fail: {naive_worst}"
    );
}

/// The pieces of two joined segments `a` then `b`, each knowing the other where they meet
/// (`joined`), or not.
fn chained(a: &Ctrl, b: &Ctrl, joined: bool) -> Vec<CurvedShape> {
    let as_joined = |c: &Ctrl| Joined {
        points: c.map(|q| q.truncate().as_vec3()),
        radii: c.map(|q| q.w as f32),
    };
    let (before, after) = (as_joined(a), as_joined(b));
    let tie = |shapes: Vec<CurvedShape>, j: [Option<Joined>; 2]| {
        shapes.into_iter().map(move |s| {
            let CurvedKind::Curve(piece) = s.kind else {
                unreachable!()
            };
            let piece = if joined {
                piece.joined_to(j[0], j[1])
            } else {
                piece
            };
            CurvedShape {
                kind: CurvedKind::Curve(piece),
                ..s
            }
        })
    };
    (tie(shape(a, false), [None, Some(after)]))
        .chain(tie(shape(b, false), [Some(before), None]))
        .collect()
}

#[test]
fn glass_curves_exit_where_the_whole_curve_ends_across_its_joints() {
    // Two segments of a Bézier chain, tangent-continuous at their joint, fat and bent.
    let p = |x: f64, y: f64, z: f64, r: f64| DVec4::new(x, y, z, r);
    let a = stored(&[
        p(0.0, 0.0, 0.0, 0.2),
        p(1.0, 1.5, 0.0, 0.25),
        p(2.0, 2.0, 0.3, 0.25),
        p(3.0, 2.0, 0.5, 0.22),
    ]);
    let b = stored(&[
        a[3],
        a[3] * 2.0 - a[2],
        p(5.0, 0.5, 0.2, 0.2),
        p(6.0, 0.0, 0.0, 0.15),
    ]);
    const RAYS: usize = 2000;
    // From inside, near the joint (the last fifth of a, the first of b), along the tube.
    let exits = |pieces: &[CurvedShape]| {
        let mut draw = Draw(0x5eed_f00d_0bad_cafe);
        let mut wrong = 0;
        for k in 0..RAYS {
            let (c, u) = if k % 2 == 0 {
                (&a, 0.8 + 0.2 * draw.next())
            } else {
                (&b, 0.2 * draw.next())
            };
            let (o, d) = inside_ray(c, u, &mut draw);
            let Some(hit) = nearest(pieces, o, d) else {
                wrong += 1;
                continue;
            };
            let x = o + hit * d;
            let ((fa, ra), (fb, rb)) = (sweep(&a, x), sweep(&b, x));
            if fa.min(fb).abs() > 1e-5 * ra.max(rb) {
                wrong += 1;
            }
        }
        wrong
    };
    let (wrong, naive) = (
        exits(&chained(&a, &b, true)),
        exits(&chained(&a, &b, false)),
    );
    println!(
        "glass curve of two segments, {RAYS} rays from inside near the joint: {wrong} wrong \
         exits; segments that do not know each other: {naive} wrong"
    );
    assert_eq!(wrong, 0);
    assert!(naive > RAYS / 20, "the naive variant should fail: {naive}");
}
