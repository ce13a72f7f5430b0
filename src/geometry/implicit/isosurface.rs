//! POV-Ray's `isosurface`: the points of a containing box or sphere where f(x, y, z) equals the
//! threshold, the inside being where f < threshold (and, as POV-Ray's default, the container
//! closing the solid where the inside reaches it).
//!
//! The roots of f − threshold along a line are isolated by bisection on t: each stretch [a, b]
//! gets an enclosure of the values f takes on it, and is dropped when the enclosure excludes
//! the threshold, split while it is wider than a millionth of the chord, and at that width
//! refined to full precision where its ends differ in sign. With `max_gradient` G the
//! enclosure is the Lipschitz one, f(m) ± G·|b − a|·|d|/2 (safe exactly when |∇f| ≤ G, the
//! bound sphere tracing needs); without it, interval arithmetic over the same instruction list
//! ([`super::interval`]), safe for any f. Along the rays the largest slope seen between samples
//! is kept, so that a render can warn, as POV-Ray does, when it exceeds `max_gradient`.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec3;

use super::expr::{Program, compile};
use super::interval::Interval;
use crate::geometry::bounds::slabs;

/// The shape that contains an isosurface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Container {
    /// The box [lo, hi].
    Box {
        /// Lowest corner.
        lo: DVec3,
        /// Highest corner.
        hi: DVec3,
    },
    /// A ball.
    Sphere {
        /// Centre.
        center: DVec3,
        /// Radius.
        radius: f64,
    },
}

impl Container {
    /// Where the line o + t·d is inside the container.
    pub fn span(&self, o: DVec3, d: DVec3) -> Option<(f64, f64)> {
        match *self {
            Container::Box { lo, hi } => slabs(lo, hi, o, d).filter(|(a, b)| a < b),
            Container::Sphere { center, radius } => {
                let a = d.length_squared();
                let mid = (center - o).dot(d) / a;
                let off = (o + mid * d - center).length_squared();
                let half = ((radius * radius - off) / a).sqrt();
                (half > 0.0).then_some((mid - half, mid + half))
            }
        }
    }

    /// Whether `p` lies in the container.
    pub fn contains(&self, p: DVec3) -> bool {
        match *self {
            Container::Box { lo, hi } => p.cmpge(lo).all() && p.cmple(hi).all(),
            Container::Sphere { center, radius } => (p - center).length() <= radius,
        }
    }

    /// Signed distance to the container's surface (< 0 inside; a bound for the box's corners).
    pub fn distance(&self, p: DVec3) -> f64 {
        match *self {
            Container::Box { lo, hi } => {
                let centre = 0.5 * (lo + hi);
                let q = (p - centre).abs() - 0.5 * (hi - lo);
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
            }
            Container::Sphere { center, radius } => (p - center).length() - radius,
        }
    }

    /// The container's surface point nearest `p` and its outward normal.
    pub fn surface_at(&self, p: DVec3) -> (DVec3, DVec3) {
        match *self {
            Container::Box { lo, hi } => {
                let centre = 0.5 * (lo + hi);
                let q = (p - centre) / (0.5 * (hi - lo));
                let k = q.abs().max_position();
                let mut normal = DVec3::ZERO;
                normal[k] = q[k].signum();
                let mut point = p.clamp(lo, hi);
                point[k] = if q[k] > 0.0 { hi[k] } else { lo[k] };
                (point, normal)
            }
            Container::Sphere { center, radius } => {
                let n = (p - center).normalize_or(DVec3::Y);
                (center + radius * n, n)
            }
        }
    }

    /// What is wrong with the container, if anything.
    fn check(&self) -> Result<(), String> {
        let fine = match *self {
            Container::Box { lo, hi } => lo.is_finite() && hi.is_finite() && lo.cmplt(hi).all(),
            Container::Sphere { center, radius } => {
                center.is_finite() && radius.is_finite() && radius > 0.0
            }
        };
        if fine {
            Ok(())
        } else {
            Err(
                "the container needs finite numbers, min < max on every axis or a radius > 0"
                    .to_string(),
            )
        }
    }

    /// The container's box.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Container::Box { lo, hi } => (lo, hi),
            Container::Sphere { center, radius } => (center - radius, center + radius),
        }
    }
}

/// The largest slope seen along the rays, as f64 bits (non-negative floats order as their bits).
#[derive(Debug, Default)]
pub struct GradientMeter(AtomicU64);

impl GradientMeter {
    /// Raises the record to `g` where it is larger.
    fn record(&self, g: f64) {
        if g.is_finite() && g > 0.0 {
            self.0.fetch_max(g.to_bits(), Ordering::Relaxed);
        }
    }

    /// The largest slope recorded (0 before any).
    pub fn seen(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
}

impl Clone for GradientMeter {
    fn clone(&self) -> GradientMeter {
        GradientMeter(AtomicU64::new(self.0.load(Ordering::Relaxed)))
    }
}

impl PartialEq for GradientMeter {
    /// What the rays saw is no part of the shape.
    fn eq(&self, _: &GradientMeter) -> bool {
        true
    }
}

/// An isosurface in its own coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Isosurface {
    /// The expression as written.
    pub function: String,
    program: Program,
    /// The value of f on the surface.
    pub threshold: f64,
    /// Where the surface is looked for.
    pub container: Container,
    /// POV-Ray's `max_gradient`: a bound of |∇f| (`None`: interval arithmetic instead).
    pub max_gradient: Option<f64>,
    /// The largest slope of f seen along the rays (with `max_gradient`).
    pub meter: GradientMeter,
}

/// The most halvings of a stretch of the chord (the stack of stretches holds one more).
const MAX_DEPTH: usize = 40;
/// The most stretches one line examines (a bound on the cost of a function whose enclosures
/// never exclude the threshold, such as one undefined nearly everywhere).
const MAX_STRETCHES: usize = 100_000;

impl Isosurface {
    /// The isosurface f = `threshold` of the expression `function` in `container`.
    pub fn new(
        function: &str,
        threshold: f64,
        container: Container,
        max_gradient: Option<f64>,
    ) -> Result<Isosurface, String> {
        let program = compile(function).map_err(|e| format!("`function` {e}"))?;
        Ok(Isosurface {
            function: function.to_string(),
            program,
            threshold,
            container,
            max_gradient,
            meter: GradientMeter::default(),
        })
    }

    /// What is wrong with the numbers, if anything.
    pub fn check(&self) -> Result<(), String> {
        if !self.threshold.is_finite() {
            return Err(format!(
                "the threshold must be finite (found {})",
                self.threshold
            ));
        }
        if let Some(g) = self.max_gradient
            && !(g.is_finite() && g > 0.0)
        {
            return Err(format!("max_gradient must be finite and > 0 (found {g})"));
        }
        self.container.check()
    }

    /// The surface point nearest `p` and its outward normal: a Newton step onto f = threshold
    /// with the gradient's direction, or the container's point where that surface is nearer.
    pub fn surface_at(&self, p: DVec3) -> (DVec3, DVec3) {
        let (g, v) = (self.gradient(p), self.value(p));
        let to_function = v.abs() / g.length();
        let nearer = to_function <= self.container.distance(p).abs();
        if !nearer {
            return self.container.surface_at(p);
        }
        (p - v * g / g.length_squared(), g.normalize())
    }

    /// f(p) − threshold.
    pub fn value(&self, p: DVec3) -> f64 {
        self.program.at(p.to_array()) - self.threshold
    }

    /// An enclosure of f − threshold over the segment o + [a, b]·d.
    fn enclosure(&self, o: DVec3, d: DVec3, a: f64, b: f64) -> Interval {
        let coordinate = |k: usize| Interval::new(o[k] + a * d[k], o[k] + b * d[k]);
        let v = self
            .program
            .run(coordinate(0), coordinate(1), coordinate(2));
        Interval::new(v.lo - self.threshold, v.hi - self.threshold).widened()
    }

    /// Whether the stretch [a, b] of the line, f − threshold being `fa`, `fm`, `fb` at its ends
    /// and middle, may hold a root; records the slopes the three values show.
    fn may_cross(&self, (o, d): (DVec3, DVec3), (a, b): (f64, f64), f: [f64; 3]) -> bool {
        let half = 0.5 * (b - a) * d.length();
        match self.max_gradient {
            Some(g) => {
                let slope = ((f[1] - f[0]).abs()).max((f[2] - f[1]).abs()) / half;
                self.meter.record(slope);
                f[1].abs() <= g * half || f[1].is_nan()
            }
            None => self.enclosure(o, d, a, b).contains(0.0),
        }
    }

    /// Calls `found(t)` for each root of f − threshold on the line o + t·d in [t0, t1], in order.
    pub fn roots(&self, o: DVec3, d: DVec3, (t0, t1): (f64, f64), found: &mut impl FnMut(f64)) {
        let f = |t: f64| self.value(o + t * d);
        let smallest = 1e-6 * (t1 - t0);
        let mut stack = [(0.0, 0.0, 0.0, 0.0, 0usize); MAX_DEPTH + 1];
        stack[0] = (t0, t1, f(t0), f(t1), 0);
        let (mut n, mut budget) = (1, MAX_STRETCHES);
        while n > 0 && budget > 0 {
            n -= 1;
            budget -= 1;
            let (a, b, fa, fb, depth) = stack[n];
            let m = 0.5 * (a + b);
            let fm = f(m);
            let undefined = fa.is_nan() && fm.is_nan() && fb.is_nan();
            if undefined || !self.may_cross((o, d), (a, b), [fa, fm, fb]) {
                continue;
            }
            if b - a <= smallest || depth == MAX_DEPTH {
                if (fa < 0.0) != (fb < 0.0) && !fa.is_nan() && !fb.is_nan() {
                    found(bisect(&f, (a, fa), b));
                }
                continue;
            }
            stack[n] = (m, b, fm, fb, depth + 1);
            stack[n + 1] = (a, m, fa, fm, depth + 1);
            n += 2;
        }
    }

    /// The crossings of the line with the solid's surface: the container's ends (where the
    /// line meets it) and the roots of f − threshold between them.
    pub fn crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<f64>) {
        let Some((t0, t1)) = self.container.span(o, d) else {
            return;
        };
        out.push(t0);
        self.roots(o, d, (t0, t1), &mut |t| out.push(t));
        out.push(t1);
    }

    /// Whether `p` lies inside: in the container, where f < threshold.
    pub fn contains(&self, p: DVec3) -> bool {
        self.container.contains(p) && self.value(p) < 0.0
    }

    /// The gradient of f at `p` (central differences, steps of 10⁻⁶ of the container's size).
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        let (lo, hi) = self.container.bounds();
        let h = 1e-6 * (hi - lo).max_element();
        let axis = |e: DVec3| (self.value(p + h * e) - self.value(p - h * e)) / (2.0 * h);
        DVec3::new(axis(DVec3::X), axis(DVec3::Y), axis(DVec3::Z))
    }

    /// A warning when the rays met a slope steeper than `max_gradient`.
    pub fn gradient_warning(&self) -> Option<String> {
        let g = self.max_gradient?;
        let seen = self.meter.seen();
        (seen > g).then(|| {
            format!(
                "the function's gradient reached {seen:.4} along the rays, above max_gradient \
                 {g}: parts of the surface may be missing (POV-Ray's advice: raise max_gradient \
                 to about {:.4})",
                1.1 * seen
            )
        })
    }
}

/// The root of f in [a, b], where f(a) = `fa` and f(b) differ in sign, by bisection to the
/// precision of t.
fn bisect(f: &impl Fn(f64) -> f64, (mut a, mut fa): (f64, f64), mut b: f64) -> f64 {
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if (fm < 0.0) == (fa < 0.0) {
            (a, fa) = (m, fm);
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
