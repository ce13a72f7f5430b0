//! Bicubic Bézier patches (POV-Ray's `bicubic_patch`, and Newell's teapot made of 32 of them),
//! traced exactly.
//!
//! A patch is cut at load time into pieces flat enough that a ray meets each at most about once
//! (`split.rs`); each piece goes into the BVH as a primitive of its own, boxed by its control
//! net's hull (the convex hull property: no hit is lost). A ray that reaches a piece is refined
//! by damped Newton steps on the whole patch from the piece's parameter centre (`newton.rs`),
//! and its hit is accepted only when (u, v) lies inside the piece's parameter box, so that
//! neighbouring pieces share their seams exactly. A refinement that meets the patch outside the
//! box, or settles beside the ray, is a miss of the piece (it is flat: the patch's continuation
//! there is the only root near). When the refinement is lost (no convergence, or it left the box)
//! or meets the patch outside the ray's range (a ray leaving the patch may meet it again), or
//! meets it at a grazing angle (a nearer root may lie in the same piece), the piece is quartered, each quarter tested against its own hull and refined again, at most
//! [`FALLBACK_DEPTH`] levels
//! down: bounded work, no loop. Normals come from Pu × Pv with the poles' limit (`eval.rs`).
//!
//! All of it in f64 on the patch's f32 control points as given, in world space.

mod eval;
mod grid;
mod newton;
mod split;
mod teapot;

use glam::{DVec2, DVec3, Vec3};

pub use eval::{Local, Net, local, normal};
pub use newton::ParamBox;
use newton::{Outcome, point_model, ray_model, refine};
use split::{flat_pieces, hull, ray_meets_box, sub_net};
pub use teapot::teapot_patches;

/// How many times a piece is quartered, at most, when Newton's refinement fails on it.
pub const FALLBACK_DEPTH: u32 = 4;

/// A piece of a bicubic patch: the whole patch's net and the parameter box it covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// The patch's 16 control points, world space, four rows of four (see `eval.rs`).
    pub net: [Vec3; 16],
    /// The piece's u range inside [0, 1].
    pub u: [f32; 2],
    /// The piece's v range inside [0, 1].
    pub v: [f32; 2],
    /// Its box: the hull of its own net, rounded outwards.
    lo: Vec3,
    hi: Vec3,
}

/// What one refinement on a parameter box found.
enum Found {
    /// The ray meets the patch in the box at this t, inside the ray's range; `true` when it
    /// meets it at a grazing angle (another, nearer root may lie in the same box).
    Hit(f64, bool),
    /// The refinement met the patch outside the box, or settled beside the ray: for a piece flat
    /// enough, the ray misses the box's part of the patch.
    Outside,
    /// The refinement was lost or left the box, or met the patch outside the ray's range (a ray
    /// leaving the patch, which may meet it again further on): the box is searched more finely.
    Unsure,
}

/// A ray's query on one piece: the patch's net in f64 and the ray (origin, direction).
struct Query {
    net: Net,
    ray: (DVec3, DVec3),
}

/// A hit whose ray makes a cosine below this with the normal is grazing.
const GRAZING: f64 = 0.5;

/// A point found on a piece: position, unit normal (Pu × Pv's direction) and the patch's (u, v).
pub type PiecePoint = (DVec3, DVec3, DVec2);

impl Piece {
    /// The piece of `net` over `within` (a box with f32-exact ends, as halvings are).
    pub fn new(net: [Vec3; 16], within: ParamBox) -> Piece {
        let wide = net.map(|p| p.as_dvec3());
        let (lo, hi) = hull(&sub_net(&wide, within));
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo)) + DVec3::splat(1e-30);
        Piece {
            net,
            u: within.u.map(|x| x as f32),
            v: within.v.map(|x| x as f32),
            lo: (lo - pad).as_vec3(),
            hi: (hi + pad).as_vec3(),
        }
    }

    /// The patch of `net` cut into flat pieces.
    pub fn pieces(net: [Vec3; 16]) -> Vec<Piece> {
        let wide = net.map(|p| p.as_dvec3());
        flat_pieces(&wide)
            .into_iter()
            .map(|b| Piece::new(net, b))
            .collect()
    }

    /// The same piece of the patch whose control points are `map`'s images of these.
    pub fn mapped(&self, map: impl Fn(Vec3) -> Vec3) -> Piece {
        Piece::new(self.net.map(map), self.params())
    }

    /// The net in f64.
    pub fn net64(&self) -> Net {
        self.net.map(|p| p.as_dvec3())
    }

    /// The parameter box.
    pub fn params(&self) -> ParamBox {
        ParamBox {
            u: self.u.map(f64::from),
            v: self.v.map(f64::from),
        }
    }

    /// The box around the piece.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.lo, self.hi)
    }

    /// The size the tolerances scale with: the largest coordinate of the box plus its diagonal.
    pub fn scale(&self) -> f64 {
        let (lo, hi) = (self.lo.as_dvec3(), self.hi.as_dvec3());
        lo.abs().max(hi.abs()).max_element() + (hi - lo).length()
    }

    /// What is wrong with the piece, if anything.
    pub fn check(&self) -> Result<(), String> {
        if !self.net.iter().all(|p| p.is_finite()) {
            return Err("a control point is not finite".to_string());
        }
        let ordered = |r: [f32; 2]| 0.0 <= r[0] && r[0] < r[1] && r[1] <= 1.0;
        if !(ordered(self.u) && ordered(self.v) && self.lo.is_finite() && self.hi.is_finite()) {
            return Err("its parameter box or bounds are not valid".to_string());
        }
        Ok(())
    }

    /// Where the ray meets the patch inside `within` for t in `range`, from Newton's refinement
    /// started at the box's centre.
    fn solve(&self, q: &Query, within: ParamBox, range: (f64, f64)) -> Found {
        let (o, d) = q.ray;
        let length = d.length();
        let unit = d / length;
        let tolerance = 1e-13 * (self.scale() + o.abs().max_element());
        match refine(&q.net, within, tolerance, ray_model(o, unit)) {
            Outcome::Met((u, v, l, _)) => {
                if !within.holds((u, v), 1e-9) {
                    return Found::Outside;
                }
                let t = (l.p - o).dot(unit) / length;
                if t > range.0 && t < range.1 {
                    let n = l.pu.cross(l.pv);
                    Found::Hit(t, n.dot(unit).abs() < GRAZING * n.length())
                } else {
                    Found::Unsure
                }
            }
            Outcome::Settled(_) => Found::Outside,
            Outcome::Left(_) | Outcome::Lost(_) => Found::Unsure,
        }
    }

    /// Refines on `within` (first tested against its own hull when `hull`) and reports the hit,
    /// searching its quarters `depth` more times where the refinement is unsure, or found a
    /// grazing hit (then for nearer roots only).
    fn search(
        &self,
        q: &Query,
        (within, hull_first): (ParamBox, bool),
        depth: u32,
        range: (f64, f64),
        found: &mut impl FnMut(f64),
    ) {
        if hull_first {
            let (lo, hi) = hull(&sub_net(&q.net, within));
            let pad = DVec3::splat(1e-9 * self.scale());
            if !ray_meets_box(q.ray.0, q.ray.1, (lo - pad, hi + pad), range) {
                return;
            }
        }
        let range = match self.solve(q, within, range) {
            Found::Hit(t, grazing) => {
                found(t);
                if !grazing {
                    return;
                }
                (range.0, t)
            }
            Found::Unsure => range,
            Found::Outside => return,
        };
        if depth > 0 {
            for quarter in within.quarters() {
                self.search(q, (quarter, true), depth - 1, range, found);
            }
        }
    }

    /// Calls `found(t)` for the t in `range` where the ray o + t·d meets the piece (the caller
    /// has tested the piece's box).
    pub fn hits(&self, o: DVec3, d: DVec3, range: (f64, f64), mut found: impl FnMut(f64)) {
        let q = Query {
            net: self.net64(),
            ray: (o, d),
        };
        self.search(
            &q,
            (self.params(), false),
            FALLBACK_DEPTH,
            range,
            &mut found,
        );
    }

    /// The point of the piece nearest `q` (a hit point: on the surface up to the rounding of
    /// t), with its normal and the patch's (u, v): refined from the box's centre, and from its
    /// quarters' when that does not settle within 1e-6 of the piece's size; the point of least
    /// residual met on the way (at a pole, where u is free, the refinement may wander in u).
    pub fn surface_at(&self, q: DVec3) -> PiecePoint {
        let net = self.net64();
        let scale = self.scale();
        let project = |within: ParamBox| match refine(&net, within, 1e-15 * scale, point_model(q)) {
            Outcome::Met(p) | Outcome::Settled(p) | Outcome::Left(p) | Outcome::Lost(Some(p)) => {
                Some(p)
            }
            Outcome::Lost(None) => None,
        };
        let whole = self.params();
        let mut best = project(whole);
        if best.is_none_or(|p| p.3 > 1e-6 * scale) {
            for p in whole.quarters().into_iter().filter_map(project) {
                if best.is_none_or(|b| p.3 < b.3) {
                    best = Some(p);
                }
            }
        }
        let (u, v, l) = match best {
            Some((u, v, l, _)) => (u, v, l),
            None => {
                let (u, v) = whole.center();
                (u, v, local(&net, u, v))
            }
        };
        (l.p, normal(&net, u, v, scale), DVec2::new(u, v))
    }

    /// The centre and radius of a sphere around the piece.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let (lo, hi) = (self.lo.as_dvec3(), self.hi.as_dvec3());
        (0.5 * (lo + hi), 0.5 * (hi - lo).length())
    }
}
