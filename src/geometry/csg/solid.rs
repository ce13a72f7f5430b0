//! The closed solids a CSG tree combines — sphere, box, closed cylinder or cone, torus, closed
//! triangle mesh, isosurface and blob — each with its transform: where a line enters and leaves it (its spans), its
//! exact inside test, its surface point nearest a point, and its box.
//!
//! A sphere's and a box's spans come straight from their roots (the sphere's stable root pair,
//! the box's slabs). A cone, torus, mesh or implicit solid gives its crossings, and each stretch between two
//! crossings is classified by the exact inside test at its middle, so a tangent root (a double
//! root, or a ray through a mesh's edge found twice) never turns inside and outside around.

use std::sync::Arc;

use glam::{DAffine3, DVec2, DVec3};

use super::mesh::ClosedMesh;
use super::slabs;
use crate::geometry::curved::{CurvedKind, CurvedPoint, CurvedShape};
use crate::geometry::implicit::Implicit;

/// A solid in its own coordinates.
#[derive(Clone, Debug, PartialEq)]
// `Curved` is large for a Bézier piece (its 16 control points; patches are no CSG operands).
#[allow(clippy::large_enum_variant)]
pub enum SolidKind {
    /// A ball.
    Sphere {
        /// Centre.
        center: DVec3,
        /// Radius (> 0).
        radius: f64,
    },
    /// The axis-aligned box [lo, hi] (lo < hi on every axis).
    Box {
        /// Lowest corner.
        lo: DVec3,
        /// Highest corner.
        hi: DVec3,
    },
    /// A closed cylinder or cone, or a torus, in its frame.
    Curved(CurvedShape),
    /// A closed triangle mesh.
    Mesh(ClosedMesh),
    /// An isosurface or a blob (shared: its gradient meter is the renders').
    Implicit(Arc<Implicit>),
}

/// A solid placed in the world: its kind and, unless it is the identity, the transform from
/// its coordinates to the world's (kept apart from the solid's own numbers, so that two boxes
/// under one transform meet a ray at bit-identical parameters where their faces coincide).
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// The solid in its coordinates.
    pub kind: SolidKind,
    /// World from solid coordinates and its inverse; `None` is the identity.
    pub transform: Option<(DAffine3, DAffine3)>,
}

impl Solid {
    /// The solid `kind` with world-from-local `transform` (invertible; the identity is dropped).
    pub fn new(kind: SolidKind, transform: DAffine3) -> Solid {
        let transform = (transform != DAffine3::IDENTITY).then(|| (transform, transform.inverse()));
        Solid { kind, transform }
    }

    /// The solid's name, as the scene file calls it.
    pub fn name(&self) -> &'static str {
        match &self.kind {
            SolidKind::Sphere { .. } => "sphere",
            SolidKind::Box { .. } => "box",
            SolidKind::Curved(c) => c.kind.name(),
            SolidKind::Mesh(_) => "mesh",
            SolidKind::Implicit(i) => i.name(),
        }
    }

    /// What is wrong with the solid, if anything.
    pub fn check(&self) -> Result<(), String> {
        if let Some((m, inverse)) = &self.transform
            && !(m.is_finite() && inverse.is_finite() && m.matrix3.determinant() != 0.0)
        {
            return Err(format!("{}: its transform is not invertible", self.name()));
        }
        let fine = match &self.kind {
            SolidKind::Sphere { center, radius } => {
                center.is_finite() && radius.is_finite() && *radius > 0.0
            }
            SolidKind::Box { lo, hi } => lo.is_finite() && hi.is_finite() && lo.cmplt(*hi).all(),
            SolidKind::Curved(c) => {
                c.check()?;
                if !c.kind.is_closed() {
                    return Err(format!(
                        "an open {} encloses no volume: a CSG operand must be a closed solid",
                        c.kind.name()
                    ));
                }
                true
            }
            SolidKind::Mesh(_) => true,
            SolidKind::Implicit(i) => {
                i.check().map_err(|e| format!("{}: {e}", i.name()))?;
                true
            }
        };
        if fine {
            Ok(())
        } else {
            Err(format!(
                "{}: needs finite numbers, a radius > 0 and min < max on every axis",
                self.name()
            ))
        }
    }

    /// The ray in solid coordinates (the same parameter t).
    fn local_ray(&self, o: DVec3, d: DVec3) -> (DVec3, DVec3) {
        match &self.transform {
            None => (o, d),
            Some((_, inverse)) => (inverse.transform_point3(o), inverse.transform_vector3(d)),
        }
    }

    /// Calls `span(t_in, t_out)` for each stretch of the line o + t·d inside the solid, in
    /// order along the line.
    pub fn spans(&self, o: DVec3, d: DVec3, span: &mut impl FnMut(f64, f64)) {
        let (o, d) = self.local_ray(o, d);
        match &self.kind {
            SolidKind::Sphere { center, radius } => sphere_span(o - *center, d, *radius, span),
            SolidKind::Box { lo, hi } => box_span(*lo, *hi, o, d, span),
            SolidKind::Curved(c) => {
                let mut ts = Vec::with_capacity(4);
                c.hits(o, d, (f64::NEG_INFINITY, f64::INFINITY), |t| ts.push(t));
                classified(ts, o, d, |p| curved_inside(c, p), span);
            }
            SolidKind::Mesh(m) => {
                let mut ts = Vec::new();
                m.crossings(o, d, &mut ts);
                classified(ts, o, d, |p| m.contains(p), span);
            }
            SolidKind::Implicit(i) => {
                let mut ts = Vec::new();
                i.crossings(o, d, &mut ts);
                classified(ts, o, d, |p| i.contains(p), span);
            }
        }
    }

    /// True when the world point `p` lies inside the solid (or on its surface).
    pub fn contains(&self, p: DVec3) -> bool {
        let (p, _) = self.local_ray(p, DVec3::ZERO);
        match &self.kind {
            SolidKind::Sphere { center, radius } => {
                (p - *center).length_squared() <= radius * radius
            }
            SolidKind::Box { lo, hi } => p.cmpge(*lo).all() && p.cmple(*hi).all(),
            SolidKind::Curved(c) => curved_inside(c, p),
            SolidKind::Mesh(m) => m.contains(p),
            SolidKind::Implicit(i) => i.contains(p),
        }
    }

    /// The surface point nearest the world point `p` (a hit point), with the outward normal
    /// and surface coordinates, in world space.
    pub fn surface_at(&self, p: DVec3) -> CurvedPoint {
        let (q, _) = self.local_ray(p, DVec3::ZERO);
        let local = match &self.kind {
            SolidKind::Sphere { center, radius } => {
                let n = (q - *center).normalize_or(DVec3::Z);
                let uv = DVec2::new(
                    0.5 + n.x.atan2(n.z) / std::f64::consts::TAU,
                    0.5 - 0.5 * n.y,
                );
                CurvedPoint {
                    p: *center + n * *radius,
                    normal: n,
                    uv,
                }
            }
            SolidKind::Box { lo, hi } => box_point(*lo, *hi, q),
            SolidKind::Curved(c) => c.surface_at(q),
            SolidKind::Mesh(m) => m.surface_at(q),
            SolidKind::Implicit(i) => i.surface_at(q),
        };
        match &self.transform {
            None => local,
            Some((m, inverse)) => CurvedPoint {
                p: m.transform_point3(local.p),
                normal: (inverse.matrix3.transpose() * local.normal).normalize_or(local.normal),
                uv: local.uv,
            },
        }
    }

    /// A world box around the solid (padded beyond rounding).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let (lo, hi) = match &self.kind {
            SolidKind::Sphere { center, radius } => (*center - *radius, *center + *radius),
            SolidKind::Box { lo, hi } => (*lo, *hi),
            SolidKind::Curved(c) => {
                let (lo, hi) = c.bounds();
                (lo.as_dvec3(), hi.as_dvec3())
            }
            SolidKind::Mesh(m) => m.bounds(),
            SolidKind::Implicit(i) => i.bounds(),
        };
        let (lo, hi) = match &self.transform {
            None => (lo, hi),
            Some((m, _)) => (0..8).fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), k| {
                let pick = |bit: usize, l: f64, h: f64| if k >> bit & 1 == 0 { l } else { h };
                let corner = DVec3::new(
                    pick(0, lo.x, hi.x),
                    pick(1, lo.y, hi.y),
                    pick(2, lo.z, hi.z),
                );
                let w = m.transform_point3(corner);
                (a.min(w), b.max(w))
            }),
        };
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo)) + DVec3::splat(1e-30);
        (lo - pad, hi + pad)
    }
}

/// The span of a sphere of radius `r` around the origin on the line o + t·d (stable roots).
fn sphere_span(o: DVec3, d: DVec3, r: f64, span: &mut impl FnMut(f64, f64)) {
    let a = d.length_squared();
    let b_half = o.dot(d);
    // c = |o|² − r², with the projection of o onto the line taken out first for accuracy.
    let closest = o - (b_half / a) * d;
    let discriminant = a * (r * r - closest.length_squared());
    if !(discriminant > 0.0 && a > 0.0) {
        return;
    }
    let q = -(b_half + b_half.signum() * discriminant.sqrt());
    let c = o.length_squared() - r * r;
    let (t0, t1) = if q == 0.0 {
        let h = (discriminant.sqrt()) / a;
        (-h, h)
    } else {
        (q / a, c / q)
    };
    span(t0.min(t1), t0.max(t1));
}

/// The span of the box [lo, hi] on the line o + t·d (slabs).
fn box_span(lo: DVec3, hi: DVec3, o: DVec3, d: DVec3, span: &mut impl FnMut(f64, f64)) {
    if let Some((near, far)) = slabs(lo, hi, o, d)
        && near < far
    {
        span(near, far);
    }
}

/// The spans of a solid whose line crossings are `ts`: each stretch between two crossings is
/// inside when its middle is (by the exact test `inside`).
fn classified(
    mut ts: Vec<f64>,
    o: DVec3,
    d: DVec3,
    inside: impl Fn(DVec3) -> bool,
    span: &mut impl FnMut(f64, f64),
) {
    ts.retain(|t| t.is_finite());
    ts.sort_unstable_by(f64::total_cmp);
    ts.dedup();
    let mut open: Option<f64> = None;
    for pair in ts.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let middle = o + (0.5 * (a + b)) * d;
        match (inside(middle), open) {
            (true, None) => open = Some(a),
            (false, Some(start)) => {
                span(start, a);
                open = None;
            }
            _ => {}
        }
    }
    if let (Some(start), Some(&end)) = (open, ts.last()) {
        span(start, end);
    }
}

/// The exact inside test of a closed cone, cylinder or torus at the point `p`.
fn curved_inside(c: &CurvedShape, p: DVec3) -> bool {
    let q = c.to_local(p);
    let rho = q.x.hypot(q.z);
    match c.kind {
        CurvedKind::Cone(cone) => {
            let (r0, r1, h) = cone.dimensions();
            (0.0..=h).contains(&q.y) && rho <= r0 + (r1 - r0) * q.y / h
        }
        CurvedKind::Torus { major, minor } => {
            let (big, small) = (f64::from(major), f64::from(minor));
            (rho - big).powi(2) + q.y * q.y <= small * small
        }
        CurvedKind::Disk { .. } | CurvedKind::Patch(_) | CurvedKind::Curve(_) => false,
    }
}

/// The point of the box [lo, hi] nearest `q`: on the face whose plane is nearest, with that
/// face's normal and the face's coordinates as uv.
fn box_point(lo: DVec3, hi: DVec3, q: DVec3) -> CurvedPoint {
    let mut best = (f64::INFINITY, 0, 1.0);
    for k in 0..3 {
        for (plane, sign) in [(lo[k], -1.0), (hi[k], 1.0)] {
            let distance = (q[k] - plane).abs();
            if distance < best.0 {
                best = (distance, k, sign);
            }
        }
    }
    let (_, k, sign) = best;
    let mut p = q.clamp(lo, hi);
    p[k] = if sign > 0.0 { hi[k] } else { lo[k] };
    let mut normal = DVec3::ZERO;
    normal[k] = sign;
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let along = |axis: usize| (p[axis] - lo[axis]) / (hi[axis] - lo[axis]);
    CurvedPoint {
        p,
        normal,
        uv: DVec2::new(along(u), along(v)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_of_a_sphere_and_a_box() {
        let ball = Solid::new(
            SolidKind::Sphere {
                center: DVec3::ZERO,
                radius: 1.0,
            },
            DAffine3::IDENTITY,
        );
        let mut found = Vec::new();
        ball.spans(DVec3::new(0.0, 0.0, -5.0), DVec3::Z, &mut |a, b| {
            found.push((a, b))
        });
        assert_eq!(found, vec![(4.0, 6.0)]);
        let cube = Solid::new(
            SolidKind::Box {
                lo: DVec3::splat(-1.0),
                hi: DVec3::splat(1.0),
            },
            DAffine3::from_translation(DVec3::X),
        );
        found.clear();
        cube.spans(DVec3::new(-5.0, 0.5, 0.0), DVec3::X, &mut |a, b| {
            found.push((a, b))
        });
        assert_eq!(found, vec![(5.0, 7.0)]);
        assert!(
            cube.contains(DVec3::new(1.9, 0.0, 0.0))
                && !cube.contains(DVec3::ZERO - DVec3::X * 0.1)
        );
        let top = cube.surface_at(DVec3::new(1.0, 1.0 - 1e-12, 0.2));
        assert_eq!(top.normal, DVec3::Y);
    }
}
