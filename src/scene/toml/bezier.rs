//! `[[bezier_patch]]`: a bicubic Bézier patch from its 16 control points, or Newell's teapot
//! (`shape = "teapot"`), moved by `translate`, `rotate` and `scale` (applied to the control
//! points, which moves the surface exactly) and cut into the flat pieces the BVH holds.

use glam::Vec3;
use toml::Spanned;

use super::Builder;
use super::mesh::transform;
use super::schema::{BezierPatchTable, PatchSetName, vec3};
use crate::geometry::bezier::{Piece, teapot_patches};
use crate::geometry::curved::{CurvedKind, CurvedShape};

/// The control nets a table describes, before its transform.
fn nets(what: &str, t: &BezierPatchTable) -> Result<Vec<[Vec3; 16]>, String> {
    match (&t.points, t.shape) {
        (Some(_), Some(_)) => Err(format!(
            "{what}: give either `points` (16 control points) or `shape`, not both"
        )),
        (None, None) => Err(format!(
            "{what}: a patch needs `points` (16 control points, four rows of four) or `shape = \"teapot\"`"
        )),
        (None, Some(PatchSetName::Teapot)) => Ok(teapot_patches()),
        (Some(points), None) => {
            let net: [Vec3; 16] = points
                .iter()
                .map(|&p| vec3(p))
                .collect::<Vec<_>>()
                .try_into()
                .map_err(|_| {
                    format!(
                        "{what}: `points` must hold 16 control points (four rows of four), found {}",
                        points.len()
                    )
                })?;
            Ok(vec![net])
        }
    }
}

impl Builder<'_> {
    pub(super) fn bezier_patch(
        &mut self,
        index: usize,
        t: Spanned<BezierPatchTable>,
    ) -> Result<(), String> {
        let what = self.label("bezier_patch", index, None, t.span());
        let t = t.into_inner();
        let place = transform(&what, t.translate, t.rotate, t.scale)?;
        for net in nets(&what, &t)? {
            let moved = net.map(|p| place.matrix.transform_point3(p));
            if !moved.iter().all(|p| p.is_finite()) {
                return Err(format!(
                    "{what}: a control point is not finite after the transform"
                ));
            }
            for piece in Piece::pieces(moved) {
                let shape = CurvedShape {
                    kind: CurvedKind::Patch(piece),
                    origin: Vec3::ZERO,
                    axes: [Vec3::X, Vec3::Y, Vec3::Z],
                };
                self.add_curved(&what, shape, t.material.as_deref())?;
            }
        }
        Ok(())
    }
}
