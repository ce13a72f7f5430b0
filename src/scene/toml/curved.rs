//! `[[cylinder]]`, `[[cone]]`, `[[disk]]` and `[[torus]]`: POV-Ray's curved shapes, each with its
//! numbers checked where they are read (the cylinder's, cone's and torus's shapes also serve as
//! CSG operands).

use glam::Vec3;
use toml::Spanned;

use super::schema::{ConeTable, CylinderTable, DiskTable, Num, TorusTable, Xyz, vec3};
use super::transform::Transform;
use super::{Builder, positive, unit};
use crate::geometry::curved::{Cone, CurvedKind, CurvedShape};
use crate::scene::Curved;

/// Default minor (tube) radius of a torus; the major radius defaults to 1.
pub const DEFAULT_MINOR_RADIUS: f32 = 0.25;

/// The axis from `base` to `cap` and its length, which must be finite and non-zero.
fn axis(what: &str, base: Vec3, cap: Vec3) -> Result<(Vec3, f32), String> {
    let axis = cap - base;
    let length = axis.length();
    if !(length.is_finite() && length > 0.0) {
        return Err(format!(
            "{what}: `base` and `cap` must be distinct points a finite distance apart (found {:?} and {:?})",
            base.to_array(),
            cap.to_array()
        ));
    }
    Ok((axis, length))
}

impl Builder<'_> {
    /// Adds `shape` with `material` after the shape's own check (which catches, for one, a
    /// length that overflows f32).
    pub(super) fn add_curved(
        &mut self,
        what: &str,
        shape: CurvedShape,
        material: Option<&str>,
    ) -> Result<(), String> {
        shape.check().map_err(|e| format!("{what}: {e}"))?;
        let material = self.material_index(what, material)?;
        self.scene.curved.push(Curved { shape, material });
        Ok(())
    }

    pub(super) fn cylinder(
        &mut self,
        index: usize,
        t: Spanned<CylinderTable>,
    ) -> Result<(), String> {
        let what = self.label("cylinder", index, None, t.span());
        let t = t.into_inner();
        let shape = cylinder_shape(&what, &t)?;
        self.add_curved(&what, shape, t.material.as_deref())
    }

    pub(super) fn cone(&mut self, index: usize, t: Spanned<ConeTable>) -> Result<(), String> {
        let what = self.label("cone", index, None, t.span());
        let t = t.into_inner();
        let shape = cone_shape(&what, &t)?;
        self.add_curved(&what, shape, t.material.as_deref())
    }

    pub(super) fn disk(&mut self, index: usize, t: Spanned<DiskTable>) -> Result<(), String> {
        let what = self.label("disk", index, None, t.span());
        let t = t.into_inner();
        let normal = unit(&what, "normal", t.normal.map_or(Vec3::Y, vec3))?;
        let radius = positive(&what, "radius", t.radius.map_or(1.0, |r| r.0))?;
        let hole_radius = t.hole_radius.map_or(0.0, |r| r.0);
        if !(0.0..radius).contains(&hole_radius) {
            return Err(format!(
                "{what}: `hole_radius` must be ≥ 0 and less than `radius` ({radius}), found {hole_radius}"
            ));
        }
        let kind = CurvedKind::Disk {
            radius,
            hole_radius,
        };
        let center = t.center.map_or(Vec3::ZERO, vec3);
        self.add_curved(
            &what,
            CurvedShape::new(kind, center, normal),
            t.material.as_deref(),
        )
    }

    pub(super) fn torus(&mut self, index: usize, t: Spanned<TorusTable>) -> Result<(), String> {
        let what = self.label("torus", index, None, t.span());
        let t = t.into_inner();
        let shape = torus_shape(&what, &t)?;
        self.add_curved(&what, shape, t.material.as_deref())
    }
}

/// A cylinder or cone along `base` → `cap` (defaults: the origin and +y) with its radii.
fn axial(
    what: &str,
    (base, cap): (Option<Xyz>, Option<Xyz>),
    (base_radius, cap_radius): (f32, f32),
    open: Option<bool>,
) -> Result<CurvedShape, String> {
    let base = base.map_or(Vec3::ZERO, vec3);
    let (axis, height) = axis(what, base, cap.map_or(Vec3::Y, vec3))?;
    let kind = CurvedKind::Cone(Cone {
        base_radius,
        cap_radius,
        height,
        open: open.unwrap_or(false),
    });
    Ok(CurvedShape::new(kind, base, axis))
}

/// The shape of a `[[cylinder]]` table.
pub(super) fn cylinder_shape(what: &str, t: &CylinderTable) -> Result<CurvedShape, String> {
    let radius = positive(what, "radius", t.radius.map_or(1.0, |r| r.0))?;
    axial(what, (t.base, t.cap), (radius, radius), t.open)
}

/// The shape of a `[[cone]]` table.
pub(super) fn cone_shape(what: &str, t: &ConeTable) -> Result<CurvedShape, String> {
    let radius = |field: &str, v: Option<Num>, default: f32| {
        let r = v.map_or(default, |r| r.0);
        if r >= 0.0 {
            Ok(r)
        } else {
            Err(format!("{what}: `{field}` must be ≥ 0, found {r}"))
        }
    };
    let radii = (
        radius("base_radius", t.base_radius, 1.0)?,
        radius("cap_radius", t.cap_radius, 0.0)?,
    );
    if radii == (0.0, 0.0) {
        return Err(format!(
            "{what}: `base_radius` and `cap_radius` must not both be 0"
        ));
    }
    axial(what, (t.base, t.cap), radii, t.open)
}

/// The shape of a `[[torus]]` table.
pub(super) fn torus_shape(what: &str, t: &TorusTable) -> Result<CurvedShape, String> {
    let major = positive(what, "major_radius", t.major_radius.map_or(1.0, |r| r.0))?;
    let minor = positive(
        what,
        "minor_radius",
        t.minor_radius.map_or(DEFAULT_MINOR_RADIUS, |r| r.0),
    )?;
    if minor >= major {
        return Err(format!(
            "{what}: `minor_radius` ({minor}) must be less than `major_radius` ({major}): \
             raio draws ring tori only (POV-Ray's horn and spindle tori are not supported)"
        ));
    }
    let mut shape = CurvedShape::new(CurvedKind::Torus { major, minor }, Vec3::ZERO, Vec3::Y);
    let place = Transform::new(
        t.center.map_or(Vec3::ZERO, vec3),
        t.rotate.map_or(Vec3::ZERO, vec3),
        Vec3::ONE,
    );
    place.apply_curved(&mut shape);
    shape.check().map_err(|e| format!("{what}: {e}"))?;
    Ok(shape)
}
