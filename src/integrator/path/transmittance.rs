//! The path integrator's shadow rays in scenes with BLEND surfaces: the light of a sampled point
//! or direction passes each BLEND surface by 1 − alpha and stops at anything else, glass
//! included (light through glass arrives by the paths that refract). One filtered walk of the
//! tree ([`Visibility::filtered_hits`]) answers a ray, opaque being anything but BLEND; its
//! crossings are passed in order, a surface met again at a shared edge or vertex once
//! ([`crate::integrator::crossings`]). Where the walk cannot list every crossing (a BLEND Bézier
//! or curve piece), closest hits re-spawned past each surface answer instead.

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::path::MAX_CROSSINGS;
use crate::integrator::shade::LightTarget;
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Tracer};
use crate::scene::Hit;

/// The most hits one walk lists (duplicates at shared edges and vertices included) before the
/// ray counts as blocked: four for each surface it may pass.
const MAX_LISTED_HITS: usize = 4 * MAX_CROSSINGS as usize;

impl<V: Visibility> Tracer<'_, V> {
    /// How much of the light at `target` gets along `shadow`, a shadow ray towards it, in a
    /// scene with BLEND surfaces: 1 − alpha through each, nothing past any other surface or
    /// past [`MAX_CROSSINGS`] − 1 of them. Counts one shadow ray for the walk, and those of
    /// [`Tracer::blend_transmittance_closest`] where it falls back to it.
    pub fn blend_transmittance(
        &self,
        shadow: &Ray,
        target: LightTarget,
        counts: &mut RayCounts,
    ) -> Vec3 {
        counts.shadow += 1;
        self.filter_walk(
            shadow,
            (|prim| self.blocks_path_shadows(prim), MAX_LISTED_HITS),
            |crossings| self.through_blend(shadow, crossings),
            || self.blend_transmittance_closest(shadow, target, counts),
        )
    }

    /// The same light found by closest hits, each ray re-spawned past the BLEND surface it met
    /// towards `target` (one walk of the tree, and one shadow ray counted, per surface): what
    /// [`Tracer::blend_transmittance`] falls back to, and what answered every ray before it.
    pub fn blend_transmittance_closest(
        &self,
        shadow: &Ray,
        target: LightTarget,
        counts: &mut RayCounts,
    ) -> Vec3 {
        let mut ray = *shadow;
        let mut through = Vec3::ONE;
        for _ in 0..MAX_CROSSINGS {
            counts.shadow += 1;
            let Some(hit) = self.accel.intersect(&ray) else {
                return through;
            };
            let q = surface_point(self.scene, self.accel, &ray, &hit);
            let Some(share) = self.blend_share(&q) else {
                return Vec3::ZERO;
            };
            through *= share;
            ray = match target {
                LightTarget::Point(p) => {
                    Ray::spawn_to(q.p, q.p_error, q.geometric_normal, p).leaving(q.leaving)
                }
                LightTarget::Direction(wi) => {
                    Ray::spawn(q.p, q.p_error, q.geometric_normal, wi).leaving(q.leaving)
                }
            };
        }
        Vec3::ZERO
    }

    /// The light through the BLEND crossings the walk listed on `shadow`, in order of t.
    fn through_blend(&self, shadow: &Ray, crossings: &mut [Hit]) -> Vec3 {
        let mut through = Vec3::ONE;
        let most = MAX_CROSSINGS as usize - 1;
        let passed = self.pass_crossings(shadow, crossings, most, |q| {
            self.blend_share(q).map(|share| through *= share).is_some()
        });
        if passed { through } else { Vec3::ZERO }
    }

    /// The share of light the surface at `q` lets through, 1 − alpha; `None` where it stops
    /// the light (alpha 1, glass, any other material).
    fn blend_share(&self, q: &SurfacePoint) -> Option<f32> {
        let material = &self.scene.materials[q.material];
        let alpha = self.blend_alpha(material, q);
        (alpha < 1.0 && material.dielectric.is_none()).then_some(1.0 - alpha)
    }

    /// Whether the surface of primitive `prim` stops a path's shadow ray, by its material alone:
    /// anything but BLEND, glass included (a BLEND surface of alpha 1 stops it too, found once
    /// its point is known).
    fn blocks_path_shadows(&self, prim: u32) -> bool {
        let m = self.material_of_prim(prim);
        m.dielectric.is_some() || !m.blends()
    }
}
