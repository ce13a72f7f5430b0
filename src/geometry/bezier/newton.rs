//! Newton refinement of a point on the patch: (u, v) where the patch meets a ray, or where it is
//! nearest a point, found from a start inside a parameter box by damped Gauss–Newton steps.
//!
//! Both problems minimise |a·du + b·dv − r|² at each step (for the ray, a, b and r are Pu, Pv
//! and the miss with their components along the ray removed, so the step is Newton's on the two
//! planes through the ray). The normal equations' diagonal is raised by 1e-9 of itself
//! (Marquardt's damping, blind to how differently Pu and Pv are scaled): a regular step is
//! Newton's to that factor, a singular one (at a pole, where Pu vanishes, or for a
//! ray tangent to the patch) stays finite. The loop cannot run away: at most [`MAX_STEPS`]
//! steps, none longer than the box, and it stops once (u, v) leaves the box by a box's width.

use glam::DVec3;

use super::eval::{Local, Net, local};

/// The most steps one refinement takes.
pub const MAX_STEPS: usize = 24;

/// A parameter box [u0, u1] × [v0, v1] inside [0, 1]².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamBox {
    /// u range.
    pub u: [f64; 2],
    /// v range.
    pub v: [f64; 2],
}

impl ParamBox {
    /// The whole patch.
    pub const WHOLE: ParamBox = ParamBox {
        u: [0.0, 1.0],
        v: [0.0, 1.0],
    };

    /// The box's centre.
    pub fn center(&self) -> (f64, f64) {
        (0.5 * (self.u[0] + self.u[1]), 0.5 * (self.v[0] + self.v[1]))
    }

    /// The larger of its two widths.
    pub fn width(&self) -> f64 {
        (self.u[1] - self.u[0]).max(self.v[1] - self.v[0])
    }

    /// Whether (u, v) lies in the box grown by `margin` on every side.
    pub fn holds(&self, (u, v): (f64, f64), margin: f64) -> bool {
        u >= self.u[0] - margin
            && u <= self.u[1] + margin
            && v >= self.v[0] - margin
            && v <= self.v[1] + margin
    }

    /// Its four quarters.
    pub fn quarters(&self) -> [ParamBox; 4] {
        let (um, vm) = self.center();
        let [u0, u1] = self.u;
        let [v0, v1] = self.v;
        [
            ParamBox {
                u: [u0, um],
                v: [v0, vm],
            },
            ParamBox {
                u: [um, u1],
                v: [v0, vm],
            },
            ParamBox {
                u: [u0, um],
                v: [vm, v1],
            },
            ParamBox {
                u: [um, u1],
                v: [vm, v1],
            },
        ]
    }
}

/// The damped least-squares step (du, dv) that best makes a·du + b·dv equal r.
fn step(a: DVec3, b: DVec3, r: DVec3) -> (f64, f64) {
    let (aa, ab, bb) = (a.dot(a), a.dot(b), b.dot(b));
    let damp = |x: f64| x * (1.0 + 1e-9) + f64::MIN_POSITIVE;
    let (aa, bb) = (damp(aa), damp(bb));
    let (ga, gb) = (a.dot(r), b.dot(r));
    let det = aa * bb - ab * ab;
    ((bb * ga - ab * gb) / det, (aa * gb - ab * ga) / det)
}

/// A refined point: (u, v), the patch there and the residual's length.
pub type Refined = (f64, f64, Local, f64);

/// How a refinement ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// The residual fell to the tolerance (or within 1000 times it when the steps stopped or
    /// ran out).
    Met(Refined),
    /// The steps stopped (below 1e-9 of the box's width) with the residual above 1000 times
    /// the tolerance: the nearest the patch comes, a miss for a ray.
    Settled(Refined),
    /// (u, v) wandered off the box by more than its width: what it heads for lies elsewhere.
    /// With the point of least residual met before.
    Left(Refined),
    /// A step was not finite, or the steps ran out. With the point of least residual met
    /// before, if any.
    Lost(Option<Refined>),
}

/// Refines (u, v) from the centre of `within` with the residual `model` gives (a, b, r) at each
/// point.
pub fn refine(
    net: &Net,
    within: ParamBox,
    tolerance: f64,
    model: impl Fn(&Local) -> (DVec3, DVec3, DVec3),
) -> Outcome {
    let (mut u, mut v) = within.center();
    let width = within.width();
    let mut best: Option<Refined> = None;
    for _ in 0..MAX_STEPS {
        let l = local(net, u, v);
        let (a, b, r) = model(&l);
        let miss = r.length();
        if best.is_none_or(|b| miss < b.3) {
            best = Some((u, v, l, miss));
        }
        if miss <= tolerance {
            return Outcome::Met((u, v, l, miss));
        }
        let (mut du, mut dv) = step(a, b, r);
        let length = du.hypot(dv);
        if length <= 1e-9 * width {
            let point = (u, v, l, miss);
            return if miss <= 1000.0 * tolerance {
                Outcome::Met(point)
            } else {
                Outcome::Settled(point)
            };
        }
        if !length.is_finite() {
            return Outcome::Lost(best);
        }
        if length > width {
            (du, dv) = (du * width / length, dv * width / length);
        }
        (u, v) = ((u + du).clamp(0.0, 1.0), (v + dv).clamp(0.0, 1.0));
        if !within.holds((u, v), width) {
            return Outcome::Left(best.unwrap_or((u, v, l, miss)));
        }
    }
    match best {
        Some(b) if b.3 <= 1000.0 * tolerance => Outcome::Met(b),
        _ => Outcome::Lost(best),
    }
}

/// The ray's residual model: Pu, Pv and the miss P − o, each less its part along the unit
/// direction `d`, so that r is the patch point's offset from the ray, perpendicular to it.
pub fn ray_model(o: DVec3, d: DVec3) -> impl Fn(&Local) -> (DVec3, DVec3, DVec3) {
    let across = move |x: DVec3| x - x.dot(d) * d;
    move |l: &Local| (across(l.pu), across(l.pv), across(o - l.p))
}

/// The nearest-point model: Pu, Pv and the offset q − P.
pub fn point_model(q: DVec3) -> impl Fn(&Local) -> (DVec3, DVec3, DVec3) {
    move |l: &Local| (l.pu, l.pv, q - l.p)
}
