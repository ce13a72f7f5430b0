//! The CSG solids of a scene: each a tree of closed solids ([`crate::geometry::csg`]) with one
//! material per leaf, its primitive ids one per leaf (so that a hit names the solid whose surface
//! it is), checked with the rest of the scene.

use std::sync::Arc;

use super::Scene;
use crate::geometry::bounds::Bounds;
use crate::geometry::csg::{Csg, SolidKind};
use crate::geometry::implicit::Implicit;

/// A CSG solid placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct CsgObject {
    /// Name, for messages.
    pub name: String,
    /// The tree, world space (shared with the BVH).
    pub csg: Arc<Csg>,
    /// Per leaf, an index into `Scene::materials`.
    pub materials: Vec<usize>,
}

impl Scene {
    /// The CSG solids: a material per leaf, and solids the tree can trace.
    pub(super) fn validate_csg(&self) -> Result<(), String> {
        let instanced = self.prototypes.iter().flat_map(|p| &p.csg);
        for c in self.csg.iter().chain(instanced) {
            if c.materials.len() != c.csg.solids.len()
                || c.materials.iter().any(|&m| m >= self.materials.len())
            {
                return Err(format!("csg '{}': an operand has no material", c.name));
            }
            c.csg
                .check()
                .map_err(|e| format!("csg '{}': {e}", c.name))?;
        }
        Ok(())
    }

    /// Grows `b` by the boxes of the CSG solids.
    pub(super) fn grow_by_csg(&self, b: &mut Bounds) {
        for c in &self.csg {
            let (lo, hi) = c.csg.bounds();
            b.grow(lo);
            b.grow(hi);
        }
    }

    /// The number of CSG leaves (each a primitive id).
    pub fn csg_leaf_count(&self) -> usize {
        self.csg.iter().map(|c| c.csg.solids.len()).sum()
    }

    /// What the renders so far found wrong with the scene's isosurfaces, POV-Ray's warning:
    /// one line for each whose function's slope along the rays exceeded its `max_gradient`.
    pub fn gradient_warnings(&self) -> Vec<String> {
        let instanced = self.prototypes.iter().flat_map(|p| &p.csg);
        let solids = (self.csg.iter().chain(instanced))
            .flat_map(|c| c.csg.solids.iter().map(move |s| (&c.name, s)));
        solids
            .filter_map(|(name, s)| match &s.kind {
                SolidKind::Implicit(i) => match i.as_ref() {
                    Implicit::Isosurface(surface) => surface
                        .gradient_warning()
                        .map(|w| format!("isosurface '{name}': {w}")),
                    Implicit::Blob(_) => None,
                },
                _ => None,
            })
            .collect()
    }
}
