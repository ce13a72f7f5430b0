//! The curved analytic surfaces beside the sphere — POV-Ray's cylinder, cone, disk and torus —
//! each in its own orthonormal frame (the shape's axis is the local y axis), intersected,
//! bounded and evaluated there.
//!
//! All of it is in f64: the frame change alone turns an f32 ray into local coordinates that have
//! lost the bits the quadratic's constant term needs near the surface (spawned rays), and the
//! torus's quartic needs them more. The quadratics use the stable root pair (q/a and c/q). The
//! torus moves the ray's origin to where the ray enters the torus's bounding sphere before it
//! forms the quartic (a distant origin makes coefficients of the size of the distance to the
//! fourth power, which cancel) and finds the roots by bracketing ([`crate::geometry::quartic`]).

use glam::{DMat3, DVec2, DVec3, Vec3};

use crate::geometry::quartic::roots_in;

/// A truncated cone around local +y, from the base circle at y = 0 to the cap circle at
/// y = `height`: a cylinder when both radii are equal, a pointed cone when one is zero. Closed by
/// flat end caps unless `open`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Radius at y = 0 (≥ 0).
    pub base_radius: f32,
    /// Radius at y = height (≥ 0; not both zero).
    pub cap_radius: f32,
    /// Length of the axis (> 0).
    pub height: f32,
    /// No end caps: the side alone, seen from inside through the ends.
    pub open: bool,
}

impl Cone {
    /// The base radius, cap radius and height in f64.
    pub fn dimensions(&self) -> (f64, f64, f64) {
        (
            f64::from(self.base_radius),
            f64::from(self.cap_radius),
            f64::from(self.height),
        )
    }
}

/// The shape in its local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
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
        }
    }

    /// Whether the surface encloses a volume (so that its inside is never seen from outside).
    pub fn is_closed(&self) -> bool {
        match *self {
            CurvedKind::Cone(Cone { open, .. }) => !open,
            CurvedKind::Disk { .. } => false,
            CurvedKind::Torus { .. } => true,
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
        let range = (f64::from(t_min), f64::from(t_max));
        self.hits(origin.as_dvec3(), dir.as_dvec3(), range, |t| {
            let t = t as f32;
            if t > t_min && t < t_max && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        });
        best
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
    fn hits(&self, origin: DVec3, dir: DVec3, t_range: (f64, f64), mut found: impl FnMut(f64)) {
        let m = self.local_from_world();
        let o = m * (origin - self.origin.as_dvec3());
        let d = m * dir;
        match self.kind {
            CurvedKind::Cone(cone) => {
                let (r0, r1, h) = cone.dimensions();
                cone_side_hits(r0, r1, h, o, d, &mut found);
                if !cone.open {
                    disk_hit(0.0, 0.0, r0, o, d, &mut found);
                    disk_hit(h, 0.0, r1, o, d, &mut found);
                }
            }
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
        };
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo)) + DVec3::splat(1e-30);
        ((lo - pad).as_vec3(), (hi + pad).as_vec3())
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
            CurvedKind::Disk { radius, .. } => {
                let r = f64::from(radius);
                (
                    DVec3::new(q.x, 0.0, q.z),
                    DVec3::Y,
                    DVec2::new(0.5 + 0.5 * q.x / r, 0.5 + 0.5 * q.z / r),
                )
            }
            CurvedKind::Torus { major, minor } => {
                let core = radial * f64::from(major);
                let n = (q - core).normalize_or(radial);
                let tube = 0.5 + n.y.atan2(n.dot(radial)) / std::f64::consts::TAU;
                (core + n * f64::from(minor), n, DVec2::new(around, tube))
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

/// The nearest point of a cone's side or (closed) caps to the local point `q` at distance `rho`
/// from the axis in direction `radial`: (point, outward normal, uv).
fn cone_point(
    (r0, r1, h): (f64, f64, f64),
    open: bool,
    q: DVec3,
    rho: f64,
    radial: DVec3,
    around: f64,
) -> (DVec3, DVec3, DVec2) {
    // The side's generator from (r0, 0) to (r1, h) in the (distance from axis, height) plane.
    let (gr, gy) = (r1 - r0, h);
    let s = (((rho - r0) * gr + q.y * gy) / (gr * gr + gy * gy)).clamp(0.0, 1.0);
    let (sr, sy) = (r0 + s * gr, s * gy);
    let side_distance = (rho - sr).hypot(q.y - sy);
    let slant = DVec3::new(gy, -gr, 0.0).normalize();
    let mut best = (
        side_distance,
        radial * sr + DVec3::Y * sy,
        radial * slant.x + DVec3::Y * slant.y,
        DVec2::new(around, sy / h),
    );
    if !open {
        for (y, r, normal) in [(0.0, r0, DVec3::NEG_Y), (h, r1, DVec3::Y)] {
            if r <= 0.0 {
                continue;
            }
            let reach = rho.min(r);
            let distance = (rho - reach).hypot(q.y - y);
            if distance < best.0 {
                let uv = DVec2::new(
                    0.5 + 0.5 * radial.x * reach / r,
                    0.5 + 0.5 * radial.z * reach / r,
                );
                best = (distance, radial * reach + DVec3::Y * y, normal, uv);
            }
        }
    }
    (best.1, best.2, best.3)
}

/// Calls `found(t)` for the (up to two) t where the ray o + t·d meets the side of the cone
/// x² + z² = (r0 + k·y)², k = (r1 − r0)/h, between y = 0 and y = h.
fn cone_side_hits(r0: f64, r1: f64, h: f64, o: DVec3, d: DVec3, found: &mut impl FnMut(f64)) {
    let k = (r1 - r0) / h;
    let rho = r0 + k * o.y;
    let a = d.x * d.x + d.z * d.z - k * k * d.y * d.y;
    let b_half = o.x * d.x + o.z * d.z - k * rho * d.y;
    let c = o.x * o.x + o.z * o.z - rho * rho;
    let mut side = |t: f64| {
        let y = o.y + t * d.y;
        if (0.0..=h).contains(&y) {
            found(t);
        }
    };
    if a == 0.0 {
        // Parallel to a generator (or to a cylinder's axis): at most one crossing.
        if b_half != 0.0 {
            side(-0.5 * c / b_half);
        }
        return;
    }
    let discriminant = b_half * b_half - a * c;
    if discriminant.is_nan() || discriminant < 0.0 {
        return;
    }
    let q = -(b_half + b_half.signum() * discriminant.sqrt());
    if q != 0.0 {
        side(q / a);
        side(c / q);
    }
}

/// Calls `found(t)` where the ray crosses the plane y = `y` between radii `inner` and `outer`.
fn disk_hit(y: f64, inner: f64, outer: f64, o: DVec3, d: DVec3, found: &mut impl FnMut(f64)) {
    if outer <= 0.0 || d.y == 0.0 {
        return;
    }
    let t = (y - o.y) / d.y;
    let (x, z) = (o.x + t * d.x, o.z + t * d.z);
    let r2 = x * x + z * z;
    if r2 <= outer * outer && r2 >= inner * inner {
        found(t);
    }
}

/// Calls `found(t)` for every t in `[t_min, t_max]` (and a little beyond) where the ray meets
/// the torus (x² + y² + z² + R² − r²)² = 4R²(x² + z²). The ray is cut to the chord of the
/// torus's bounding sphere (a little widened: the torus touches that sphere along its outer
/// equator), its origin moved to the chord's start and its direction made unit, so that the
/// quartic in the distance along the chord has coefficients of the torus's own size.
fn torus_hits(
    major: f64,
    minor: f64,
    o: DVec3,
    d: DVec3,
    (t_min, t_max): (f64, f64),
    found: &mut impl FnMut(f64),
) {
    let len = d.length();
    if !(len > 0.0 && len.is_finite()) {
        return;
    }
    let u = d / len;
    let bound = major + minor;
    let b = o.dot(u);
    let closest = o - b * u;
    let discriminant = bound * bound - closest.length_squared();
    if discriminant.is_nan() || discriminant < 0.0 {
        return;
    }
    let half_chord = discriminant.sqrt();
    let pad = 1e-3 * bound;
    let start = (-b - half_chord - pad).max(t_min * len);
    let end = (-b + half_chord + pad).min(t_max * len);
    if start.is_nan() || end.is_nan() || start > end {
        return;
    }
    let p = o + start * u;
    let (r2, big) = (minor * minor, major * major);
    let beta = p.dot(u);
    let k = p.length_squared() + big - r2;
    let planar = u.x * u.x + u.z * u.z;
    let coeffs = [
        k * k - 4.0 * big * (p.x * p.x + p.z * p.z),
        4.0 * beta * k - 8.0 * big * (p.x * u.x + p.z * u.z),
        4.0 * beta * beta + 2.0 * k - 4.0 * big * planar,
        4.0 * beta,
        1.0,
    ];
    for &s in roots_in(&coeffs, 0.0, end - start).as_slice() {
        found((start + s) / len);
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
