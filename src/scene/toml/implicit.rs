//! `[[isosurface]]` and `[[blob]]`: POV-Ray's implicit surfaces, each a closed solid placed by
//! its own `translate`/`rotate`/`scale` and traced as a CSG tree of one leaf (so it also serves
//! as a `[[csg.operand]]`). An isosurface needs a `function` (the expression language of
//! [`crate::geometry::implicit`]), a `threshold` (default 0), an optional `max_gradient` and a
//! `contained_by` box (`min`, `max`; default −1 to 1) or sphere (`center`, `radius`); a blob a
//! `threshold` (default 1) and `[[blob.component]]` spheres (`center`, `radius`, `strength`).

use std::sync::Arc;

use glam::{DAffine3, DVec3, Vec3};
use toml::Spanned;

use super::Builder;
use super::mesh::placement;
use super::schema::{BlobTable, ContainerTable, IsosurfaceTable, vec3};
use crate::geometry::csg::{Csg, Node, Solid, SolidKind};
use crate::geometry::implicit::{Blob, Component, Container, Implicit, Isosurface};

/// A table of a solid that stands on its own as well as in a CSG operand.
pub(super) trait LoneSolid {
    /// The table's `name`.
    fn name(&self) -> Option<&str>;
    /// The table's `material`.
    fn material(&self) -> Option<String>;
    /// The solid, placed by its own transform.
    fn solid(self, what: &str) -> Result<Solid, String>;
}

/// The trait for a table with `name` and `material` fields whose solid `$solid` builds.
macro_rules! lone_solid {
    ($table:ty, $solid:ident) => {
        impl LoneSolid for $table {
            fn name(&self) -> Option<&str> {
                self.name.as_deref()
            }
            fn material(&self) -> Option<String> {
                self.material.clone()
            }
            fn solid(self, what: &str) -> Result<Solid, String> {
                $solid(what, self, DAffine3::IDENTITY)
            }
        }
    };
}

lone_solid!(IsosurfaceTable, isosurface_solid);
lone_solid!(BlobTable, blob_solid);

impl Builder<'_> {
    /// An `[[isosurface]]` or `[[blob]]` table (`kind`) #`index`: a CSG tree of one leaf.
    pub(super) fn lone_solid(
        &mut self,
        kind: &str,
        index: usize,
        t: Spanned<impl LoneSolid>,
    ) -> Result<(), String> {
        let what = self.label(kind, index, t.get_ref().name(), t.span());
        let t = t.into_inner();
        let name = t
            .name()
            .map_or_else(|| format!("{kind} {index}"), str::to_string);
        let material = t.material();
        let solid = t.solid(&what)?;
        let material = self.material_index(&what, material.as_deref())?;
        self.push_csg(
            &what,
            name,
            Csg::new(Node::Leaf(0), vec![solid]),
            vec![material],
        )
    }
}

/// The solid of an isosurface table under `here`.
pub(super) fn isosurface_solid(
    what: &str,
    t: IsosurfaceTable,
    here: DAffine3,
) -> Result<Solid, String> {
    let function = t.function.as_deref().ok_or_else(|| {
        format!("{what}: needs a `function`, an expression in x, y and z such as \"x^2 + y^2 + z^2 - 1\"")
    })?;
    let container = container(what, t.contained_by)?;
    let threshold = f64::from(t.threshold.map_or(0.0, |v| v.0));
    let max_gradient = t.max_gradient.map(|g| f64::from(g.0));
    let surface = Isosurface::new(function, threshold, container, max_gradient)
        .map_err(|e| format!("{what}: {e}"))?;
    let own = placement(what, (t.translate, t.rotate, t.scale))?;
    placed(what, Implicit::Isosurface(surface), here * own)
}

/// The implicit solid under `transform`, checked.
fn placed(what: &str, implicit: Implicit, transform: DAffine3) -> Result<Solid, String> {
    let solid = Solid::new(SolidKind::Implicit(Arc::new(implicit)), transform);
    solid.check().map_err(|e| format!("{what}: {e}"))?;
    Ok(solid)
}

/// The container of `contained_by`: a box or a sphere, default the box from −1 to 1.
fn container(what: &str, c: Option<ContainerTable>) -> Result<Container, String> {
    let c = c.unwrap_or_default();
    let boxed = c.min.is_some() || c.max.is_some();
    let round = c.center.is_some() || c.radius.is_some();
    if boxed && round {
        return Err(format!(
            "{what}: `contained_by` is a box (min, max) or a sphere (center, radius), not both"
        ));
    }
    let d = |v: Option<[super::schema::Num; 3]>, default: Vec3| v.map_or(default, vec3).as_dvec3();
    if round {
        return Ok(Container::Sphere {
            center: d(c.center, Vec3::ZERO),
            radius: f64::from(c.radius.map_or(1.0, |r| r.0)),
        });
    }
    Ok(Container::Box {
        lo: d(c.min, Vec3::NEG_ONE),
        hi: d(c.max, Vec3::ONE),
    })
}

/// The solid of a blob table under `here`.
pub(super) fn blob_solid(what: &str, t: BlobTable, here: DAffine3) -> Result<Solid, String> {
    if t.component.is_empty() {
        return Err(format!(
            "{what}: needs at least one [[blob.component]] (center, radius, strength)"
        ));
    }
    let components = t
        .component
        .iter()
        .map(|c| Component {
            center: c.center.map_or(DVec3::ZERO, |v| vec3(v).as_dvec3()),
            radius: f64::from(c.radius.map_or(1.0, |r| r.0)),
            strength: f64::from(c.strength.map_or(1.0, |s| s.0)),
        })
        .collect();
    let blob = Blob::new(components, f64::from(t.threshold.map_or(1.0, |v| v.0)));
    let own = placement(what, (t.translate, t.rotate, t.scale))?;
    placed(what, Implicit::Blob(blob), here * own)
}
