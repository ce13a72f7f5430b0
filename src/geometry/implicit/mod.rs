//! Implicit surfaces: POV-Ray's `isosurface` (a function given as an expression, its inside
//! where f < threshold within a containing box or sphere) and `blob` (metaballs, inside where
//! their field exceeds the threshold), as closed solids: each gives its crossings of a whole
//! line, its exact inside test, its surface point and normal from the gradient, its box, and its
//! tessellation for the rasterizer. The CSG layer places them ([`crate::geometry::csg`]), so they
//! trace, shadow, refract and combine like its other solids.
//!
//! This file holds the interface ([`Implicit`]); the expression language is in `expr.rs`, its
//! stack-machine evaluator in `eval.rs`, interval arithmetic in `interval.rs`, the isosurface's
//! root isolation in `isosurface.rs`, the blob's piecewise quartic in `blob.rs` with its sphere
//! hierarchy in `tree.rs`, and the surface nets in `nets.rs`.

mod blob;
mod eval;
mod expr;
mod interval;
mod isosurface;
mod nets;
mod tree;

use glam::{DVec2, DVec3};

use crate::geometry::curved::CurvedPoint;

pub use blob::{Blob, Component};
pub use expr::{ExprError, Program, compile};
pub use interval::Interval;
pub use isosurface::{Container, Isosurface};

/// An implicit solid in its own coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Implicit {
    /// f(x, y, z) < threshold in a container.
    Isosurface(Isosurface),
    /// Metaballs.
    Blob(Blob),
}

impl Implicit {
    /// The solid's name, as the scene file calls it.
    pub fn name(&self) -> &'static str {
        match self {
            Implicit::Isosurface(_) => "isosurface",
            Implicit::Blob(_) => "blob",
        }
    }

    /// What is wrong with the numbers, if anything.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Implicit::Isosurface(s) => s.check(),
            Implicit::Blob(b) => b.check(),
        }
    }

    /// Appends every t where the line o + t·d crosses the surface (unsorted).
    pub fn crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<f64>) {
        match self {
            Implicit::Isosurface(s) => s.crossings(o, d, out),
            Implicit::Blob(b) => b.crossings(o, d, out),
        }
    }

    /// Whether `p` lies inside.
    pub fn contains(&self, p: DVec3) -> bool {
        match self {
            Implicit::Isosurface(s) => s.contains(p),
            Implicit::Blob(b) => b.contains(p),
        }
    }

    /// The solid's box (unpadded).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match self {
            Implicit::Isosurface(s) => s.container.bounds(),
            Implicit::Blob(b) => b.bounds(),
        }
    }

    /// A signed function of the solid, < 0 inside, and its gradient's direction (outward).
    fn signed(&self, p: DVec3) -> f64 {
        match self {
            Implicit::Isosurface(s) => s.value(p).max(s.container.distance(p)),
            Implicit::Blob(b) => b.threshold - b.field(p),
        }
    }

    /// The surface point nearest `p` (a hit point), its outward normal and coordinates: a
    /// Newton step onto the surface, the normal from the gradient (or the container's, where
    /// the container is the nearer surface).
    pub fn surface_at(&self, p: DVec3) -> CurvedPoint {
        let (lo, hi) = self.bounds();
        let (point, normal) = match self {
            Implicit::Isosurface(s) => s.surface_at(p),
            Implicit::Blob(b) => {
                let g = -b.gradient(p);
                let step = (b.field(p) - b.threshold) * g / g.length_squared();
                let q = if step.is_finite() { p + step } else { p };
                (q, g.normalize_or(DVec3::Z))
            }
        };
        let n = (point - 0.5 * (lo + hi)).normalize_or(DVec3::Z);
        let uv = DVec2::new(
            0.5 + n.x.atan2(n.z) / std::f64::consts::TAU,
            0.5 - 0.5 * n.y,
        );
        CurvedPoint {
            p: point,
            normal,
            uv,
        }
    }

    /// The solid as a closed triangle mesh of `cells` grid cells per axis (surface nets).
    pub fn tessellate(&self, cells: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        nets::surface_net(&|p| self.signed(p), self.bounds(), cells)
    }
}

/// Grid cells per axis for a solid whose bounding sphere a sphere tessellated at `segments`
/// slices would match: edges of the same length (the sphere's 2πr/segments, the grid's
/// 2r/cells), at least 8 and at most 160.
pub fn cells_for_segments(segments: u32) -> usize {
    ((f64::from(segments) / std::f64::consts::PI).ceil() as usize).clamp(8, 160)
}
