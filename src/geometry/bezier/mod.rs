//! Bicubic Bézier patches (POV-Ray's `bicubic_patch`, and Newell's teapot made of 32 of them),
//! traced exactly.
//!
//! A patch is cut at load time into pieces flat enough that few rays meet one twice
//! (`split.rs`); each piece goes into the BVH as a primitive of its own, boxed by its control
//! net's hull (the convex hull property: no hit is lost). A ray that reaches a piece gets the
//! nearest root in it from a subdivision of the piece's parameter box that rejects boxes by their
//! nets' hulls seen from the ray and refines by damped Newton steps on the whole patch
//! (`newton.rs`) only in boxes proven to hold at most one root (`search.rs`): rays through the
//! poles and grazing rays with two roots close together included, in bounded work. A root on a
//! seam between pieces is found by both (the same polynomial, a little slack). Normals come
//! from Pu × Pv with the poles' limit (`eval.rs`).
//!
//! All of it in f64 on the patch's f32 control points as given, in world space.

mod eval;
mod grid;
mod newton;
mod search;
mod split;
mod teapot;

use glam::{DVec2, DVec3, Vec3};

pub use eval::{Local, Net, local, normal};
pub use newton::ParamBox;
use newton::{Outcome, point_model, refine};
use search::nearest_root;
use split::{flat_pieces, hull, sub_net};
pub use teapot::teapot_patches;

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

    /// Calls `found(t)` with the nearest t in `range` where the ray o + t·d meets the piece
    /// (the caller has tested the piece's box), if any (`search.rs`).
    pub fn hits(&self, o: DVec3, d: DVec3, range: (f64, f64), mut found: impl FnMut(f64)) {
        let root = nearest_root(&self.net64(), self.params(), (o, d), range, self.scale());
        if let Some(t) = root {
            found(t);
        }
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
