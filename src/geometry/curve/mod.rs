//! Curves for hair and fibres: cubic Bézier segments with a radius per control point (B-spline
//! and Catmull–Rom curves are converted to such segments exactly, `basis.rs`), either round —
//! POV-Ray's `sphere_sweep`, the union of the spheres along the curve (`round.rs`) — or flat —
//! a ribbon that faces each ray, as Embree's and pbrt-v4's flat curves (`flat.rs`).
//!
//! A segment is cut at load time into pieces (`Segment`), each a BVH primitive boxed by its
//! control points' spheres (which hold the whole sweep: the convex hull property). A ray that
//! reaches a piece halves it recursively, dropping every half whose box the ray misses, down to
//! leaves that are straight to within [`EPSILON`] of their radius: a leaf's centre and radius
//! differ from those of the straight, linearly thickening piece between its ends by at most its
//! deviation (`eval.rs`), so the leaf's round cone (or ribbon) is within that distance of the
//! true surface — a guaranteed bound, whatever the ray. The crossing is then refined onto the
//! exact segment by Newton's method and kept only where the refinement settles next to it; the
//! recursion is at most [`MAX_DEPTH`] deep, so nothing loops. A round piece reports the ends of
//! the union of its leaves' intervals (a ray starting inside finds its way out), less those
//! strictly inside the sweep of the stretches of its segment next to it or of the curve's
//! segments it joins (so that a curve's pieces bound one solid, as the sweep is); a flat one the
//! ribbon's crossings.
//!
//! Everything runs in f64 on the f32 control points as given, in world space.

mod basis;
mod eval;
mod flat;
mod round;
mod strip;
mod tube;

use glam::{DVec2, DVec3, DVec4, Vec3};

pub use basis::{Basis, bezier_segments};
pub use eval::{Ctrl, eval};
use eval::{deviation, halves, hull_box, max_radius, restrict, span_error};
use flat::{RayFrame, ribbon};
use round::{refine, round_cone};

/// A leaf is straight enough when its deviation is at most this fraction of its largest radius.
pub const EPSILON: f64 = 1e-6;
/// The coarse leaves, where Newton's method is tried first: deviation at most this fraction of
/// the largest radius.
const COARSE: f64 = 0.05;
/// A refined crossing whose ray makes a cosine below this with the normal is grazing: the
/// coarse leaf is searched finely.
const GRAZING: f64 = 0.3;
/// Most halvings of a piece for one ray.
pub const MAX_DEPTH: u32 = 24;
/// A piece goes into the BVH once its deviation is at most this many times its largest radius,
/// or after [`LOAD_DEPTH`] halvings.
const LOAD_STRAIGHTNESS: f64 = 2.0;
const LOAD_DEPTH: u32 = 3;
/// A round piece's crossing at a point deeper than this many largest radii inside its
/// segment's sweep is a joint between pieces inside the solid, not a surface.
const INSIDE: f64 = 1e-5;
/// A flat curve ignores crossings nearer the ray's origin than this many radii: a ray leaving a
/// ribbon would otherwise meet the same ribbon turned to face it.
const FLAT_SELF: f64 = 2.0;

/// A piece of a cubic Bézier segment with radii: the segment's control points and the
/// parameter range the piece covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The segment's four control points, world space.
    pub points: [Vec3; 4],
    /// Their radii (≥ 0).
    pub radii: [f32; 4],
    /// The piece's range of the segment's parameter, inside [0, 1] (reached by halvings).
    pub u: [f32; 2],
    /// A flat ribbon rather than a round sweep.
    pub flat: bool,
    /// The curve's segments before and after this one, for a piece that reaches the joint
    /// with them (u = 0 or u = 1): inside the tube, their sweeps hide its end cap.
    pub joined: [Option<Joined>; 2],
    /// Its box, rounded outwards.
    lo: Vec3,
    hi: Vec3,
}

/// A neighbouring segment of the same curve: its control points and radii.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joined {
    /// Control points, world space.
    pub points: [Vec3; 4],
    /// Radii.
    pub radii: [f32; 4],
}

impl Joined {
    fn ctrl(&self) -> Ctrl {
        std::array::from_fn(|i| self.points[i].as_dvec3().extend(f64::from(self.radii[i])))
    }
}

/// A leaf's crossing: ray parameter, segment parameter.
type Crossing = (f64, f64);

impl Segment {
    /// The piece of the segment over `within` (halvings of [0, 1]).
    pub fn new(points: [Vec3; 4], radii: [f32; 4], within: [f64; 2], flat: bool) -> Segment {
        let mut s = Segment {
            points,
            radii,
            u: within.map(|x| x as f32),
            flat,
            joined: [None; 2],
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
        };
        let (lo, hi) = hull_box(&restrict(&s.ctrl(), within));
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo)) + DVec3::splat(1e-30);
        (s.lo, s.hi) = ((lo - pad).as_vec3(), (hi + pad).as_vec3());
        s
    }

    /// The segment cut into the pieces the BVH holds: halved until each is within
    /// [`LOAD_STRAIGHTNESS`] radii of straight, at most [`LOAD_DEPTH`] times.
    pub fn pieces(points: [Vec3; 4], radii: [f32; 4], flat: bool) -> Vec<Segment> {
        let whole = Segment::new(points, radii, [0.0, 1.0], flat).ctrl();
        let mut out = Vec::new();
        let mut pending = vec![(whole, [0.0, 1.0], 0u32)];
        while let Some((c, range, depth)) = pending.pop() {
            let (dc, dr) = deviation(&c);
            if depth >= LOAD_DEPTH || dc + dr <= LOAD_STRAIGHTNESS * max_radius(&c) {
                out.push(Segment::new(points, radii, range, flat));
            } else {
                let mid = 0.5 * (range[0] + range[1]);
                let (a, b) = halves(&c);
                pending.push((b, [mid, range[1]], depth + 1));
                pending.push((a, [range[0], mid], depth + 1));
            }
        }
        out
    }

    /// The same piece of the segment whose control points are `map`'s images of these and whose
    /// radii are `radius_scale` times these.
    pub fn mapped(&self, map: impl Fn(Vec3) -> Vec3, radius_scale: f32) -> Segment {
        let mut out = Segment::new(
            self.points.map(&map),
            self.radii.map(|r| r * radius_scale),
            self.params(),
            self.flat,
        );
        out.joined = self.joined.map(|j| {
            j.map(|j| Joined {
                points: j.points.map(&map),
                radii: j.radii.map(|r| r * radius_scale),
            })
        });
        out
    }

    /// The piece knowing the curve's segments `before` and `after` its own, where it reaches
    /// their joints (a round curve's pieces then bound one solid across segments too).
    pub fn joined_to(mut self, before: Option<Joined>, after: Option<Joined>) -> Segment {
        let [u0, u1] = self.params();
        self.joined = [before.filter(|_| u0 == 0.0), after.filter(|_| u1 == 1.0)];
        self
    }

    /// The whole segment's control points and radii in f64.
    pub fn ctrl(&self) -> Ctrl {
        std::array::from_fn(|i| self.points[i].as_dvec3().extend(f64::from(self.radii[i])))
    }

    /// The piece's parameter range.
    pub fn params(&self) -> [f64; 2] {
        self.u.map(f64::from)
    }

    /// The box around the piece.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.lo, self.hi)
    }

    /// The centre and radius of a sphere around the piece.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let (lo, hi) = (self.lo.as_dvec3(), self.hi.as_dvec3());
        (0.5 * (lo + hi), 0.5 * (hi - lo).length())
    }

    /// What is wrong with the piece, if anything.
    pub fn check(&self) -> Result<(), String> {
        if !self.points.iter().all(|p| p.is_finite()) {
            return Err("a control point is not finite".to_string());
        }
        if !self.radii.iter().all(|r| r.is_finite() && *r >= 0.0) {
            return Err(format!(
                "the radii must be finite and ≥ 0 (found {:?})",
                self.radii
            ));
        }
        if !(0.0 <= self.u[0] && self.u[0] < self.u[1] && self.u[1] <= 1.0) {
            return Err("its parameter range is not valid".to_string());
        }
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            return Err("its bounds are not finite".to_string());
        }
        Ok(())
    }

    /// Calls `found(t)` for the t in `range` where the ray o + t·d meets the piece (the caller
    /// has tested the piece's box).
    pub fn hits(&self, o: DVec3, d: DVec3, range: (f64, f64), mut found: impl FnMut(f64)) {
        let whole = self.ctrl();
        let start = (restrict(&whole, self.params()), self.params(), 0);
        if self.flat {
            let ray = RayFrame::new(o, d);
            leaves(start, EPSILON, (o, d), range, &mut |c, within, _, _| {
                if let Some((t, u)) = ribbon(&whole, (c[0], c[3]), within, &ray) {
                    let r = eval(&whole, u)[0].w;
                    if t > range.0 && t < range.1 && t * d.length() > FLAT_SELF * r {
                        found(t);
                    }
                }
            });
            return;
        }
        let mut spans: Vec<Span> = Vec::new();
        leaves(
            start,
            COARSE,
            (o, d),
            range,
            &mut |c, within, dev, depth| {
                // The leaf's sweep lies inside its round cone thickened by its deviation.
                let thick = c.map(|p| p + DVec4::W * dev);
                if let Some(cone) = leaf_span(&thick, within, (o, d)) {
                    let sure = [(cone[0], -1.0), (cone[1], 1.0)]
                        .map(|(x, side)| settle(&whole, (o, d), x, side, within));
                    match sure {
                        [Some(t0), Some(t1)] => spans.push((t0, t1, (t0, t1))),
                        _ => leaves(
                            (*c, within, depth),
                            EPSILON,
                            (o, d),
                            range,
                            &mut |c, within, dev, _| {
                                if let Some(cone) = leaf_span(c, within, (o, d)) {
                                    let t = [0, 1].map(|k| polish(&whole, (o, d), cone[k], dev));
                                    spans.push((cone[0].0, cone[1].0, (t[0], t[1])));
                                }
                            },
                        ),
                    }
                }
            },
        );
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The segment's pieces make one solid: a crossing of this piece's surface strictly
        // inside the sweep of the neighbouring stretches of the segment (a piece's end cap at
        // a joint, seen from inside the tube) is no boundary of it.
        let [u0, u1] = self.params();
        let len = u1 - u0;
        let deep = -INSIDE * max_radius(&whole);
        let joined = self.joined.map(|j| j.map(|j| j.ctrl()));
        let inner = |t: f64| {
            let p = o + t * d;
            let here = [[u0 - len, u0], [u1, u1 + len]]
                .into_iter()
                .filter(|&[a, b]| a >= 0.0 && b <= 1.0)
                .any(|span| search(&whole, p, span).1 < deep);
            // Beyond a joint: anywhere in the neighbouring segment (never nearer than it is).
            here || (joined.iter().flatten()).any(|c| search(c, p, [0.0, 1.0]).1 < deep)
        };
        let mut report = |t: f64| {
            if t > range.0 && t < range.1 && !inner(t) {
                found(t);
            }
        };
        let mut i = 0;
        while i < spans.len() {
            let (_, mut exit, (t_in, mut t_out)) = spans[i];
            let mut j = i + 1;
            while j < spans.len() && spans[j].0 <= exit {
                if spans[j].1 > exit {
                    (exit, t_out) = (spans[j].1, spans[j].2.1);
                }
                j += 1;
            }
            report(t_in);
            report(t_out);
            i = j;
        }
    }

    /// The parameter of the segment whose sphere is nearest `p` (the minimiser of
    /// |p − c(u)| − r(u) over [0, 1]) and that least value: sampled, then Newton's method.
    pub fn closest(&self, p: DVec3) -> (f64, f64) {
        closest(&self.ctrl(), p)
    }

    /// The point of the piece's surface nearest the hit point `p` (on the surface up to the
    /// rounding of t), with its normal — from the curve's closest point out through the hit; a
    /// flat curve's points stay where they are, their normal then only across the curve (the
    /// ray's own, facing it, is set where the ray is known) — and (u, angle around) in [0, 1]².
    pub fn surface_at(&self, p: DVec3) -> (DVec3, DVec3, DVec2) {
        let c = self.ctrl();
        let (u, _) = closest(&c, p);
        let [centre, tangent, _] = eval(&c, u);
        let t = tangent.truncate().normalize_or(DVec3::X);
        let w = p - centre.truncate();
        let across = if self.flat { w - w.dot(t) * t } else { w };
        let n = across.normalize_or(t.any_orthonormal_vector());
        let x = t.any_orthonormal_vector();
        let around = 0.5 + n.dot(t.cross(x)).atan2(n.dot(x)) / std::f64::consts::TAU;
        let point = if self.flat {
            p
        } else {
            centre.truncate() + n * centre.w
        };
        (point, n, DVec2::new(u, around))
    }

    /// Vertex positions and triangles of the piece for the rasterizer: a round piece as a tube
    /// at `around` slices and `along` rings, a flat one as a strip of `along` spans facing the
    /// viewing direction `toward(p)` at each world point p.
    pub fn triangles(
        &self,
        around: u32,
        along: u32,
        toward: impl Fn(DVec3) -> DVec3,
    ) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let c = restrict(&self.ctrl(), self.params());
        if self.flat {
            strip::strip(&c, along, toward)
        } else {
            tube::tube(&c, around, along)
        }
    }

    /// A bound of the distance between the piece's surface and its [`Segment::triangles`] at
    /// `around` × `along` (a flat piece's strip has no slices around).
    pub fn triangles_error(&self, around: u32, along: u32) -> f64 {
        let c = restrict(&self.ctrl(), self.params());
        if self.flat {
            span_error(&c, along)
        } else {
            tube::tube_error(&c, around, along)
        }
    }
}

/// Calls `visit(leaf, range, deviation, depth)` for the leaves, within `tolerance` of their
/// largest radius of straight, below `start` (a control polygon, its range and depth) whose
/// boxes the ray o + t·d meets for t in `range`.
fn leaves(
    start: (Ctrl, [f64; 2], u32),
    tolerance: f64,
    (o, d): (DVec3, DVec3),
    range: (f64, f64),
    visit: &mut impl FnMut(&Ctrl, [f64; 2], f64, u32),
) {
    let mut pending = vec![start];
    while let Some((c, within, depth)) = pending.pop() {
        if !meets_box(o, d, hull_box(&c), range) {
            continue;
        }
        let (dc, dr) = deviation(&c);
        if depth >= MAX_DEPTH || dc + dr <= tolerance * max_radius(&c) {
            visit(&c, within, dc + dr, depth);
        } else {
            let mid = 0.5 * (within[0] + within[1]);
            let (a, b) = halves(&c);
            pending.push((b, [mid, within[1]], depth + 1));
            pending.push((a, [within[0], mid], depth + 1));
        }
    }
}

/// Whether the ray o + t·d meets the box for some t in `range` (the slab test).
fn meets_box(o: DVec3, d: DVec3, (lo, hi): (DVec3, DVec3), range: (f64, f64)) -> bool {
    let inv = d.recip();
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    let near = a.min(b).max_element().max(range.0);
    let far = a.max(b).min_element().min(range.1);
    // A zero direction component gives ±inf or NaN: NaN is ignored by min/max, which keeps the
    // test right for an origin inside the slab and a miss for one outside (±inf both ways).
    near <= far
}

/// A leaf's interval along the ray: where it enters and leaves (ray and segment parameters) on
/// the leaf's own straight piece, in the order found (approximant t's), and the t's kept.
type Span = (f64, f64, (f64, f64));

/// The leaf's round cone's crossings, with the segment's u at each.
fn leaf_span(c: &Ctrl, within: [f64; 2], (o, d): (DVec3, DVec3)) -> Option<[Crossing; 2]> {
    let [(t0, s0), (t1, s1)] = round_cone(c[0], c[3], o, d)?;
    let at = |s: f64| within[0] + s * (within[1] - within[0]);
    Some([(t0, at(s0)), (t1, at(s1))])
}

/// The crossing of a fine leaf (deviation `dev`) refined onto the segment, where the
/// refinement settles within reach of it; else the leaf's own crossing (within `dev` of the
/// surface).
fn polish(whole: &Ctrl, (o, d): (DVec3, DVec3), (t, u): Crossing, dev: f64) -> f64 {
    let window = 4.0 * (dev + (dev * max_radius(whole)).sqrt()) / d.length();
    match refine(whole, o, d, (t, u)) {
        Some((tn, _)) if (tn - t).abs() <= window => tn,
        _ => t,
    }
}

/// The crossing of a coarse leaf (over `within`) refined onto the segment when the refinement
/// is sure: it settles with u inside the leaf, the ray crossing the surface the way `side` says
/// (−1 entering, +1 leaving) at no grazing angle. `None` sends the leaf to the fine search.
fn settle(
    whole: &Ctrl,
    (o, d): (DVec3, DVec3),
    (t, u): Crossing,
    side: f64,
    within: [f64; 2],
) -> Option<f64> {
    let (tn, un) = refine(whole, o, d, (t, u))?;
    // Settling in a neighbouring leaf is as good: the point is on the sweep either way.
    let margin = within[1] - within[0];
    if un < within[0] - margin || un > within[1] + margin {
        return None;
    }
    let centre = eval(whole, un)[0].truncate();
    let n = (o + tn * d - centre).normalize_or_zero();
    (side * n.dot(d.normalize()) >= GRAZING).then_some(tn)
}

/// The least of |p − c(u)| − r(u) found over u in `span`, and its u: 16 samples, then
/// golden-section search around the least. A value found is never below the minimum, so a point
/// on the sweep's boundary is never found inside; on a thin curve, where that function is a
/// narrow V around its minimum, the search still closes in (Newton's method alone overshoots).
fn search(c: &Ctrl, p: DVec3, [lo, hi]: [f64; 2]) -> (f64, f64) {
    let h = |u: f64| {
        let q = eval(c, u)[0];
        p.distance(q.truncate()) - q.w
    };
    const SAMPLES: u32 = 16;
    let step = (hi - lo) / f64::from(SAMPLES);
    let mut best = (0..=SAMPLES)
        .map(|k| lo + step * f64::from(k))
        .map(|u| (u, h(u)))
        .fold((lo, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let (mut a, mut b) = ((best.0 - step).max(lo), (best.0 + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (x, y) = (b - g * (b - a), a + g * (b - a));
        let (hx, hy) = (h(x), h(y));
        for candidate in [(x, hx), (y, hy)] {
            if candidate.1 < best.1 {
                best = candidate;
            }
        }
        if hx < hy {
            b = y;
        } else {
            a = x;
        }
    }
    best
}

/// See [`Segment::closest`].
fn closest(c: &Ctrl, p: DVec3) -> (f64, f64) {
    let h = |u: f64| {
        let q = eval(c, u)[0];
        p.distance(q.truncate()) - q.w
    };
    let mut best = search(c, p, [0.0, 1.0]);
    let mut u = best.0;
    for _ in 0..24 {
        let [q, dq, ddq] = eval(c, u);
        let w = p - q.truncate();
        let rho = w.length();
        if rho == 0.0 {
            break;
        }
        let n = w / rho;
        let (c1, c2) = (dq.truncate(), ddq.truncate());
        let slope = -n.dot(c1) - dq.w;
        let bend = (c1.dot(c1) - w.dot(c2) - n.dot(c1).powi(2)) / rho - ddq.w;
        if bend <= 0.0 {
            break;
        }
        let next = (u - slope / bend).clamp(0.0, 1.0);
        let v = h(next);
        if v > best.1 {
            break;
        }
        best = (next, v);
        if (next - u).abs() < 1e-15 {
            break;
        }
        u = next;
    }
    best
}
