//! `array` on `[[bezier_patch]]`, `[[curve]]`, `[[csg]]`, `[[isosurface]]` and `[[blob]]`, as on
//! `[[gltf]]`: the shape is built once in its own space (its `translate`, `rotate` and `scale`
//! set aside) as a prototype with one BVH, and drawn by one instance per copy, at transform ·
//! translate(i·dx, j·dy, k·dz). Rays meet the copies in the prototype's space, so a copy is the
//! exact image of the shape under its transform, a non-uniform scale included (without `array`,
//! a curve's radii scale by the transform's mean scale instead).

use std::mem::{replace, take};

use glam::Mat4;
use toml::Spanned;

use super::Builder;
use super::mesh::transform;
use super::place::array_offsets;
use super::schema::{
    ArrayTable, BezierPatchTable, BlobTable, CsgTable, CurveTable, IsosurfaceTable, Triple, Xyz,
};
use crate::scene::{Instance, Prototype};

/// A table's `translate`, `rotate` and `scale`.
type Placement = (Option<Xyz>, Option<Xyz>, Option<Triple>);

/// A top-level table that may carry an `array`.
pub(super) trait Arrayed {
    /// Its `array` and its placement, taken out of it (`None`, changing nothing, without one).
    fn take_array(&mut self) -> Option<(ArrayTable, Placement)>;
}

/// [`Arrayed`] for a table with `array`, `translate`, `rotate` and `scale` fields.
macro_rules! arrayed {
    ($($table:ty),*) => {$(
        impl Arrayed for $table {
            fn take_array(&mut self) -> Option<(ArrayTable, Placement)> {
                let array = self.array.take()?;
                Some((array, (self.translate.take(), self.rotate.take(), self.scale.take())))
            }
        }
    )*};
}

arrayed!(
    BezierPatchTable,
    CurveTable,
    CsgTable,
    IsosurfaceTable,
    BlobTable
);

impl Builder<'_> {
    /// Table `t` (`[[kind]]` #`index`) built by `build`: into the world, or, when it has an
    /// `array`, once into a prototype drawn by its copies.
    pub(super) fn maybe_arrayed<T: Arrayed>(
        &mut self,
        kind: &str,
        index: usize,
        mut t: Spanned<T>,
        build: impl FnOnce(&mut Self, usize, Spanned<T>) -> Result<(), String>,
    ) -> Result<(), String> {
        let Some((array, (translate, rotate, scale))) = t.get_mut().take_array() else {
            return build(self, index, t);
        };
        let what = self.label(kind, index, None, t.span());
        let offsets = array_offsets(&what, array)?;
        let place = transform(&what, translate, rotate, scale)?;
        let world = (take(&mut self.scene.curved), take(&mut self.scene.csg));
        let built = build(self, index, t);
        let curved = replace(&mut self.scene.curved, world.0);
        let csg = replace(&mut self.scene.csg, world.1);
        built?;
        let prototype = self.scene.prototypes.len();
        self.scene.prototypes.push(Prototype {
            name: what,
            meshes: Vec::new(),
            curved,
            csg,
        });
        let copies = offsets.iter().map(|&offset| Instance {
            prototype,
            world_from_object: place.matrix * Mat4::from_translation(offset),
        });
        self.scene.instances.extend(copies);
        Ok(())
    }
}
