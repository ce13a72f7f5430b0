//! The visibility queries the integrator asks — closest hit, any hit, the crossings of a shadow
//! ray through transparent surfaces, and what a primitive id names — as a trait, so that the f32
//! BVH and the f64 reference stand behind the same integrator.

use crate::accel::{Accel, Crossings, Filter};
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
    /// Whether many incoherent rays are traced faster as one batch than one at a time (trees
    /// larger than the caches hold); the answers are the same either way.
    fn prefers_batches(&self) -> bool {
        false
    }
    /// Whether each ray of `rays` is blocked, written to `blocked` (same length); the answers
    /// are those of [`Visibility::occluded`].
    fn occluded_batch(&self, rays: &[Ray], blocked: &mut [bool]) {
        for (ray, b) in rays.iter().zip(blocked) {
            *b = self.occluded(ray);
        }
    }
    /// The hits on the ray of `f` in (t_min, t_max) of primitives that `f.opaque` (of a
    /// primitive id) calls transparent, into `out` (emptied first, in any order), for a shadow
    /// ray filtered through them: [`Crossings::Blocked`] when the ray meets an opaque one or more
    /// than `f.limit` crossings; [`Crossings::Unlisted`] when the list may miss some. Every
    /// crossing counts, so a ray through an edge two triangles share may list both at (nearly)
    /// the same t.
    ///
    /// This default asks closest hits along the same ray, each from just past the last one's t;
    /// the BVH answers in one walk (`Accel::filtered_hits`).
    fn filtered_hits(&self, f: &Filter<impl Fn(u32) -> bool>, out: &mut Vec<Hit>) -> Crossings {
        out.clear();
        let mut rest = f.ray;
        while let Some(hit) = self.intersect(&rest) {
            if (f.opaque)(hit.prim) || out.len() == f.limit {
                return Crossings::Blocked;
            }
            out.push(hit);
            // Strictly past the hit (its t rounded to f32 may lie below the exact one).
            rest.t_min = hit.t.next_up();
        }
        Crossings::Listed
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

    fn occluded_batch(&self, rays: &[Ray], blocked: &mut [bool]) {
        Accel::occluded_batch(self, rays, blocked);
    }

    fn filtered_hits(&self, f: &Filter<impl Fn(u32) -> bool>, out: &mut Vec<Hit>) -> Crossings {
        Accel::filtered_hits(self, f, out)
    }

    fn prefers_batches(&self) -> bool {
        self.bvh_bytes() + self.top_level_bytes() >= BATCHES_FROM_BYTES
    }
}

/// The tree size from which incoherent rays are traced in batches: path mode on this project's
/// machine (1 MiB of L2 a core) gained nothing at 1.3 MB of tree (DamagedHelmet), 3 % at
/// 7.7 MB (the 100k knot), 9 % at 23 MB and 17 % at 76 MB, and lost 6 % on the 2 KB Cornell box
/// (docs/path.md).
const BATCHES_FROM_BYTES: usize = 4 << 20;
