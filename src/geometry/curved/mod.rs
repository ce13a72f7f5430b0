//! The curved analytic surfaces beside the sphere — POV-Ray's cylinder, cone, disk and torus —
//! each in its own orthonormal frame (the shape's axis is the local y axis), intersected,
//! bounded and evaluated there; and the pieces of bicubic Bézier patches
//! ([`crate::geometry::bezier`]) and of curves ([`crate::geometry::curve`]), whose frame is the
//! world's.
//!
//! All of it is in f64: the frame change alone turns an f32 ray into local coordinates that have
//! lost the bits the quadratic's constant term needs near the surface (spawned rays), and the
//! torus's quartic needs them more. The quadratics use the stable root pair (q/a and c/q). The
//! torus moves the ray's origin to where the ray enters the torus's bounding sphere before it
//! forms the quartic (a distant origin makes coefficients of the size of the distance to the
//! fourth power, which cancel) and finds the roots by bracketing ([`crate::geometry::quartic`]).
//!
//! This file holds the interface the renderer uses ([`CurvedKind`], [`CurvedShape`],
//! [`CurvedPoint`]); each variant's intersection and nearest surface point sit in a file of
//! their own: `cone.rs` (cylinders and cones, with [`Cone`]), `disk.rs` and `torus.rs`.

mod cone;
mod disk;
mod torus;

use glam::{DMat3, DVec2, DVec3, Vec3};

pub use cone::Cone;
use cone::{cone_hits, cone_point};
use disk::{disk_hit, disk_point};
use torus::{torus_hits, torus_point};

use crate::geometry::bezier::Piece;
use crate::geometry::curve::Segment;

/// The shape in its local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
// A Bézier piece carries its patch's 16 control points so that the shapes stay `Copy` and
// self-contained; the other variants are small.
#[allow(clippy::large_enum_variant)]
pub enum CurvedKind {
    /// A truncated cone, a cylinder or a pointed cone.
    Cone(Cone),
    /// A flat disk in the local xz plane, its front facing +y, with an optional hole (an annulus).
    Disk {
        /// Outer radius (> 0).
        radius: f32,
        /// Radius of the hole in the middle (0 ≤ hole < radius).
        hole_radius: f32,
    },
    /// A ring torus around local y: the points at distance `minor` from the circle of radius
    /// `major` in the xz plane (0 < minor < major).
    Torus {
        /// Radius of the tube's centre circle.
        major: f32,
        /// Radius of the tube.
        minor: f32,
    },
    /// A piece of a bicubic Bézier patch, its control points in world space (the shape's frame
    /// is the identity).
    Patch(Piece),
    /// A piece of a curve's cubic segment, round or flat, its control points in world space (the
    /// shape's frame is the identity).
    Curve(Segment),
}

impl CurvedKind {
    /// The shape's name, as the scene file calls it.
    pub fn name(&self) -> &'static str {
        match *self {
            CurvedKind::Cone(Cone {
                base_radius,
                cap_radius,
                ..
            }) if base_radius == cap_radius => "cylinder",
            CurvedKind::Cone(Cone { .. }) => "cone",
            CurvedKind::Disk { .. } => "disk",
            CurvedKind::Torus { .. } => "torus",
            CurvedKind::Patch(_) => "bezier_patch",
            CurvedKind::Curve(_) => "curve",
        }
    }

    /// The same shape with every length multiplied by `s` (> 0).
    pub fn scaled(self, s: f32) -> CurvedKind {
        match self {
            CurvedKind::Cone(Cone {
                base_radius,
                cap_radius,
                height,
                open,
            }) => CurvedKind::Cone(Cone {
                base_radius: base_radius * s,
                cap_radius: cap_radius * s,
                height: height * s,
                open,
            }),
            CurvedKind::Disk {
                radius,
                hole_radius,
            } => CurvedKind::Disk {
                radius: radius * s,
                hole_radius: hole_radius * s,
            },
            CurvedKind::Torus { major, minor } => CurvedKind::Torus {
                major: major * s,
                minor: minor * s,
            },
            CurvedKind::Patch(piece) => CurvedKind::Patch(piece.mapped(|p| p * s)),
            CurvedKind::Curve(piece) => CurvedKind::Curve(piece.mapped(|p| p * s, s)),
        }
    }

    /// Whether the surface encloses a volume (so that its inside is never seen from outside).
    pub fn is_closed(&self) -> bool {
        match *self {
            CurvedKind::Cone(Cone { open, .. }) => !open,
            CurvedKind::Disk { .. } | CurvedKind::Patch(_) => false,
            CurvedKind::Torus { .. } => true,
            CurvedKind::Curve(piece) => !piece.flat,
        }
    }

    /// What is wrong with the numbers, if anything.
    fn check(&self) -> Result<(), String> {
        let ok = |x: f32| x.is_finite() && x >= 0.0;
        match *self {
            CurvedKind::Cone(Cone {
                base_radius,
                cap_radius,
                height,
                ..
            }) => {
                if !(ok(base_radius) && ok(cap_radius) && base_radius.max(cap_radius) > 0.0) {
                    return Err(format!(
                        "the radii must be finite and ≥ 0, not both 0 (found {base_radius} and {cap_radius})"
                    ));
                }
                if !(height.is_finite() && height > 0.0) {
                    return Err(format!(
                        "the axis must have a finite, non-zero length (found {height})"
                    ));
                }
            }
            CurvedKind::Disk {
                radius,
                hole_radius,
            } => {
                if !(radius.is_finite() && radius > 0.0 && ok(hole_radius) && hole_radius < radius)
                {
                    return Err(format!(
                        "needs radius > 0 and 0 ≤ hole_radius < radius (found {radius} and {hole_radius})"
                    ));
                }
            }
            CurvedKind::Torus { major, minor } => {
                if !(minor.is_finite() && minor > 0.0 && major.is_finite() && minor < major) {
                    return Err(format!(
                        "needs 0 < minor_radius < major_radius (found major {major}, minor {minor})"
                    ));
                }
            }
            CurvedKind::Patch(piece) => piece.check()?,
            CurvedKind::Curve(piece) => piece.check()?,
        }
        Ok(())
    }
}

/// A curved shape placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvedShape {
    /// The shape in its frame.
    pub kind: CurvedKind,
    /// The frame's origin, world space: a cone's base centre, a disk's or torus's centre.
    pub origin: Vec3,
    /// The frame's x, y and z axes, world space: orthonormal and right-handed; y is the axis.
    pub axes: [Vec3; 3],
}

/// A point on a curved shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvedPoint {
    /// Position, world space, on the surface (to f64 rounding).
    pub p: DVec3,
    /// Unit outward normal, world space (a disk's front is its +y side).
    pub normal: DVec3,
    /// Surface coordinates in [0, 1]²: around the axis and along it (a cap or disk: its plane,
    /// the radius mapped to [0, 1]; a torus: around the axis and around the tube).
    pub uv: DVec2,
}

/// The frame whose y axis is `axis` (normalised; non-zero), x and z any perpendicular pair.
pub fn frame_around(axis: Vec3) -> [Vec3; 3] {
    let y = axis.normalize();
    let x = y.any_orthonormal_vector();
    [x, y, x.cross(y)]
}

impl CurvedShape {
    /// The shape `kind` with its origin at `origin` and its axis along `axis` (non-zero).
    pub fn new(kind: CurvedKind, origin: Vec3, axis: Vec3) -> CurvedShape {
        CurvedShape {
            kind,
            origin,
            axes: frame_around(axis),
        }
    }

    /// What is wrong with the shape, if anything: non-finite values, a frame that is not
    /// orthonormal, radii the shape does not allow.
    pub fn check(&self) -> Result<(), String> {
        if !(self.origin.is_finite() && self.axes.iter().all(|a| a.is_finite())) {
            return Err("its position or axis is not finite".to_string());
        }
        let [x, y, z] = self.axes;
        let orthonormal = [x.dot(x) - 1.0, y.dot(y) - 1.0, z.dot(z) - 1.0]
            .iter()
            .chain(&[x.dot(y), y.dot(z), z.dot(x)])
            .all(|e| e.abs() < 1e-4)
            && x.cross(y).dot(z) > 0.0;
        if !orthonormal {
            return Err("its frame is not orthonormal and right-handed".to_string());
        }
        self.kind.check()
    }

    /// Local coordinates of world vectors: the transpose of the axes.
    fn local_from_world(&self) -> DMat3 {
        let [x, y, z] = self.axes.map(|a| a.as_dvec3());
        DMat3::from_cols(x, y, z).transpose()
    }

    /// The world point of local coordinates `q`, the exact inverse (to f64 rounding) of the map
    /// the intersection uses, so that a point found there maps back onto the same surface.
    pub fn to_world(&self, q: DVec3) -> DVec3 {
        self.origin.as_dvec3() + self.local_from_world().inverse() * q
    }

    /// The local coordinates of world point `p`.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        self.local_from_world() * (p - self.origin.as_dvec3())
    }

    /// The smallest t whose f32 value lies in (t_min, t_max) where the ray meets the surface.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
        let mut best: Option<f32> = None;
        self.crossings(origin, dir, (t_min, t_max), |t| {
            if best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        });
        best
    }

    /// Whether [`CurvedShape::crossings`] lists every crossing in its interval: a cone's, disk's
    /// and torus's roots are all found; a Bézier or curve piece reports only its nearest hit.
    pub fn lists_every_crossing(&self) -> bool {
        matches!(
            self.kind,
            CurvedKind::Cone(_) | CurvedKind::Disk { .. } | CurvedKind::Torus { .. }
        )
    }

    /// Calls `found(t)` for each t whose f32 value lies in (t_min, t_max) where the ray meets
    /// the surface (every one where [`CurvedShape::lists_every_crossing`]), in no order.
    pub fn crossings(
        &self,
        origin: Vec3,
        dir: Vec3,
        (t_min, t_max): (f32, f32),
        mut found: impl FnMut(f32),
    ) {
        let range = (f64::from(t_min), f64::from(t_max));
        self.hits(origin.as_dvec3(), dir.as_dvec3(), range, |t| {
            let t = t as f32;
            if t > t_min && t < t_max {
                found(t);
            }
        });
    }

    /// The smallest t in (t_min, t_max) where the f64 ray meets the surface.
    pub fn intersect_f64(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        self.hits(origin, dir, (t_min, t_max), |t| {
            if t > t_min && t < t_max && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        });
        best
    }

    /// Calls `found(t)` for every t where the ray meets the surface (the torus only looks in
    /// `t_range`, and a little beyond).
    pub fn hits(&self, origin: DVec3, dir: DVec3, t_range: (f64, f64), mut found: impl FnMut(f64)) {
        let m = self.local_from_world();
        let o = m * (origin - self.origin.as_dvec3());
        let d = m * dir;
        match self.kind {
            CurvedKind::Cone(cone) => cone_hits(cone, o, d, &mut found),
            CurvedKind::Disk {
                radius,
                hole_radius,
            } => disk_hit(
                0.0,
                f64::from(hole_radius),
                f64::from(radius),
                o,
                d,
                &mut found,
            ),
            CurvedKind::Torus { major, minor } => torus_hits(
                f64::from(major),
                f64::from(minor),
                o,
                d,
                t_range,
                &mut found,
            ),
            CurvedKind::Patch(piece) => piece.hits(o, d, t_range, found),
            CurvedKind::Curve(piece) => piece.hits(o, d, t_range, found),
        }
    }

    /// The centre and radius of a sphere around the shape.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        match self.kind {
            CurvedKind::Cone(Cone {
                base_radius,
                cap_radius,
                height,
                ..
            }) => {
                let half = 0.5 * f64::from(height);
                let r = f64::from(base_radius.max(cap_radius));
                (
                    self.to_world(DVec3::new(0.0, half, 0.0)),
                    (half * half + r * r).sqrt(),
                )
            }
            CurvedKind::Disk { radius, .. } => (self.origin.as_dvec3(), f64::from(radius)),
            CurvedKind::Torus { major, minor } => {
                (self.origin.as_dvec3(), f64::from(major) + f64::from(minor))
            }
            CurvedKind::Patch(piece) => piece.bounding_sphere(),
            CurvedKind::Curve(piece) => piece.bounding_sphere(),
        }
    }

    /// A box around the shape, padded beyond the f32 rounding of its corners.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let axis = self.axes[1].as_dvec3().normalize();
        // A circle of radius r around the axis reaches r·√(1 − axis_k²) along world axis k.
        let reach = |r: f64| (DVec3::ONE - axis * axis).max(DVec3::ZERO).sqrt() * r;
        let o = self.origin.as_dvec3();
        let (lo, hi) = match self.kind {
            CurvedKind::Cone(Cone {
                base_radius,
                cap_radius,
                height,
                ..
            }) => {
                let top = self.to_world(DVec3::new(0.0, f64::from(height), 0.0));
                let (e0, e1) = (reach(f64::from(base_radius)), reach(f64::from(cap_radius)));
                ((o - e0).min(top - e1), (o + e0).max(top + e1))
            }
            CurvedKind::Disk { radius, .. } => {
                let e = reach(f64::from(radius));
                (o - e, o + e)
            }
            CurvedKind::Torus { major, minor } => {
                let e = reach(f64::from(major)) + DVec3::splat(f64::from(minor));
                (o - e, o + e)
            }
            CurvedKind::Patch(piece) => {
                let (lo, hi) = piece.bounds();
                (lo.as_dvec3(), hi.as_dvec3())
            }
            CurvedKind::Curve(piece) => {
                let (lo, hi) = piece.bounds();
                (lo.as_dvec3(), hi.as_dvec3())
            }
        };
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo)) + DVec3::splat(1e-30);
        ((lo - pad).as_vec3(), (hi + pad).as_vec3())
    }

    /// [`CurvedShape::surface_at`] for a hit by a ray along `dir`: a flat curve's normal faces
    /// the ray.
    pub fn surface_seen(&self, p: DVec3, dir: DVec3) -> CurvedPoint {
        let mut point = self.surface_at(p);
        if let CurvedKind::Curve(Segment { flat: true, .. }) = self.kind {
            point.normal = -dir.normalize_or(point.normal);
        }
        point
    }

    /// The point of the surface nearest the world point `p` (a hit point: on the surface up to
    /// the rounding of t), with its outward normal and surface coordinates.
    pub fn surface_at(&self, p: DVec3) -> CurvedPoint {
        let q = self.to_local(p);
        let rho = q.x.hypot(q.z);
        // Unit vector from the axis towards q, in the xz plane.
        let radial = if rho > 0.0 {
            DVec3::new(q.x / rho, 0.0, q.z / rho)
        } else {
            DVec3::Z
        };
        let around = 0.5 + radial.x.atan2(radial.z) / std::f64::consts::TAU;
        let (point, normal, uv) = match self.kind {
            CurvedKind::Cone(cone) => {
                cone_point(cone.dimensions(), cone.open, q, rho, radial, around)
            }
            CurvedKind::Disk { radius, .. } => disk_point(f64::from(radius), q),
            CurvedKind::Torus { major, minor } => {
                torus_point(f64::from(major), f64::from(minor), q, radial, around)
            }
            CurvedKind::Patch(piece) => {
                let (p, normal, uv) = piece.surface_at(p);
                return CurvedPoint { p, normal, uv };
            }
            CurvedKind::Curve(piece) => {
                let (p, normal, uv) = piece.surface_at(p);
                return CurvedPoint { p, normal, uv };
            }
        };
        let to_world = self.local_from_world().inverse();
        CurvedPoint {
            p: self.origin.as_dvec3() + to_world * point,
            normal: (to_world * normal).normalize(),
            uv,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder() -> CurvedShape {
        CurvedShape::new(
            CurvedKind::Cone(Cone {
                base_radius: 1.0,
                cap_radius: 1.0,
                height: 2.0,
                open: false,
            }),
            Vec3::ZERO,
            Vec3::Y,
        )
    }

    #[test]
    fn frames_are_orthonormal_and_shapes_check() {
        for axis in [Vec3::Y, Vec3::NEG_Y, Vec3::new(1.0, 2.0, -3.0)] {
            let s = CurvedShape::new(
                CurvedKind::Torus {
                    major: 1.0,
                    minor: 0.5,
                },
                Vec3::ONE,
                axis,
            );
            assert!(s.check().is_ok(), "{axis}");
            assert!(s.axes[1].abs_diff_eq(axis.normalize(), 1e-6));
        }
        let bad = CurvedShape::new(
            CurvedKind::Torus {
                major: 1.0,
                minor: 1.0,
            },
            Vec3::ZERO,
            Vec3::Y,
        );
        assert!(bad.check().unwrap_err().contains("minor"));
        assert_eq!(cylinder().kind.name(), "cylinder");
    }

    #[test]
    fn surface_points_project_onto_the_right_part() {
        let c = cylinder();
        let side = c.surface_at(DVec3::new(1.0 + 1e-9, 1.0, 0.0));
        assert!(side.normal.abs_diff_eq(DVec3::X, 1e-12));
        assert!((side.p.x - 1.0).abs() < 1e-15);
        let cap = c.surface_at(DVec3::new(0.2, 2.0 - 1e-9, 0.1));
        assert!(cap.normal.abs_diff_eq(DVec3::Y, 1e-12));
        assert_eq!(cap.p.y, 2.0);
        let base = c.surface_at(DVec3::new(0.2, 1e-9, 0.1));
        assert!(base.normal.abs_diff_eq(DVec3::NEG_Y, 1e-12));
    }

    #[test]
    fn boxes_hold_the_shapes() {
        let s = CurvedShape::new(
            CurvedKind::Cone(Cone {
                base_radius: 1.0,
                cap_radius: 0.5,
                height: 3.0,
                open: true,
            }),
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(1.0, 1.0, 0.0),
        );
        let (lo, hi) = s.bounds();
        for k in 0..64 {
            let a = k as f64 * std::f64::consts::TAU / 64.0;
            for (y, r) in [(0.0, 1.0), (3.0, 0.5)] {
                let p = s
                    .to_world(DVec3::new(r * a.sin(), y, r * a.cos()))
                    .as_vec3();
                assert!(
                    p.cmpge(lo).all() && p.cmple(hi).all(),
                    "{p} outside {lo} {hi}"
                );
            }
        }
    }
}
