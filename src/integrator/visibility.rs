//! The visibility queries the integrator asks — closest hit, any hit, and what a primitive id
//! names — as a trait, so that the f32 BVH and the f64 reference stand behind the same integrator.

use crate::accel::Accel;
use crate::geometry::ray::Ray;
use crate::scene::{Hit, PrimRef};

/// Answers visibility questions about one scene. Primitive ids follow [`Accel`]'s numbering
/// (triangles in mesh order, then spheres, then planes), so hits from any implementation can be
/// completed into surface points the same way.
pub trait Visibility: Sync {
    /// The closest hit in (t_min, t_max); invalid rays miss.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;
    /// True when anything lies on the ray in (t_min, t_max).
    fn occluded(&self, ray: &Ray) -> bool;
    /// What a primitive id refers to.
    fn prim_ref(&self, prim: u32) -> PrimRef;
    /// The closest hit of every ray of `rays`, written to `hits` (same length). Implementations
    /// may trace neighbouring rays together; the answers are those of [`Visibility::intersect`].
    fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        for (ray, hit) in rays.iter().zip(hits) {
            *hit = self.intersect(ray);
        }
    }
}

impl Visibility for Accel {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        Accel::intersect(self, ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        Accel::occluded(self, ray)
    }

    fn prim_ref(&self, prim: u32) -> PrimRef {
        Accel::prim_ref(self, prim)
    }

    fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        Accel::intersect_batch(self, rays, hits);
    }
}
