//! A shadow ray's filtered walk ([`Visibility::filtered_hits`]), and the crossings it listed
//! passed in order along the ray, each surface once: what the Whitted tracer's glass and BLEND
//! shadows ([`crate::integrator::shadow`]) and the path integrator's BLEND shadows
//! ([`crate::integrator::path`]) filter their light through. The hits are sorted by t (then by
//! primitive, so that equal t keep one order) and their surface points computed on the shadow
//! ray itself.
//!
//! A ray through an edge or vertex that triangles of one mesh share meets each of them:
//! crossings of one surface, seen from the same side, whose points lie no farther apart than the
//! lengths of their two error bounds are one crossing. Each bound is a box about the exact
//! point, but one interpolated from slightly different barycentrics (each triangle's own
//! rounding) may leave it along an axis where the vertices' coordinates are near zero, hence
//! lengths, not boxes; re-spawning past a hit skipped such points the same way, its offset
//! being the bound along the normal.

use glam::Vec3;

use crate::accel::{Crossings, Filter};
use crate::geometry::ray::Ray;
use crate::integrator::Tracer;
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::material::Material;
use crate::scene::{Hit, PrimRef};

/// A surface a shadow ray has passed: which one, from which side, where.
struct Passed {
    surface: PrimRef,
    front_face: bool,
    p: Vec3,
    p_error: Vec3,
}

impl Passed {
    /// Whether `sp` on `surface` is this crossing again (see the module doc).
    fn is_met_again(&self, surface: PrimRef, sp: &SurfacePoint) -> bool {
        self.surface == surface
            && self.front_face == sp.front_face
            && self.p.distance(sp.p) <= self.p_error.length() + sp.p_error.length()
    }
}

impl<V: Visibility> Tracer<'_, V> {
    /// The material of primitive `prim` (by id), which a walk's opacity filter asks about.
    pub fn material_of_prim(&self, prim: u32) -> &Material {
        &self.scene.materials[self.scene.material_of(self.accel.prim_ref(prim))]
    }

    /// The light along `shadow` by one filtered walk of the tree: none past a primitive that
    /// `opaque` (of its id) calls opaque or past `limit` crossings listed; `listed` of the
    /// crossings where the walk lists them all, `unlisted()` where it cannot.
    pub fn filter_walk(
        &self,
        shadow: &Ray,
        (opaque, limit): (impl Fn(u32) -> bool, usize),
        listed: impl FnOnce(&mut [Hit]) -> Vec3,
        unlisted: impl FnOnce() -> Vec3,
    ) -> Vec3 {
        let filter = Filter {
            ray: *shadow,
            opaque,
            limit,
        };
        let mut crossings = Vec::new();
        match self.accel.filtered_hits(&filter, &mut crossings) {
            Crossings::Blocked => Vec3::ZERO,
            Crossings::Listed => listed(&mut crossings),
            Crossings::Unlisted => unlisted(),
        }
    }

    /// Hands the surface point of each crossing of `crossings` (hits on `shadow`) to `pass` in
    /// order of t, a surface met again skipped: true when every one passed, false as soon as
    /// `pass` says the light stops there or a crossing past the first `most` comes.
    pub fn pass_crossings(
        &self,
        shadow: &Ray,
        crossings: &mut [Hit],
        most: usize,
        mut pass: impl FnMut(&SurfacePoint) -> bool,
    ) -> bool {
        crossings.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.prim.cmp(&b.prim)));
        let mut passed: Vec<Passed> = Vec::new();
        for hit in crossings.iter() {
            let sp = surface_point(self.scene, self.accel, shadow, hit);
            let surface = self.accel.prim_ref(hit.prim).surface();
            if passed.iter().any(|p| p.is_met_again(surface, &sp)) {
                continue;
            }
            if passed.len() == most || !pass(&sp) {
                return false;
            }
            passed.push(Passed {
                surface,
                front_face: sp.front_face,
                p: sp.p,
                p_error: sp.p_error,
            });
        }
        true
    }
}
