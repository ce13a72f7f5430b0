//! Shadow rays through transparent surfaces: how much of a light reaches a point past glass
//! (its transmission colour and Beer–Lambert absorption over each chord) and BLEND surfaces
//! (1 − alpha), as POV-Ray filters its shadows; an opaque surface blocks it.
//!
//! One walk of the tree per shadow ray ([`Visibility::filtered_hits`]) stops at the first opaque
//! surface it meets, told apart by its material alone, or lists every crossing of a transparent
//! one; those are passed in order of t, each surface once
//! ([`crate::integrator::crossings`]), the light filtered through them.
//!
//! Where the walk cannot list every crossing (a transparent Bézier or curve piece), the ray is
//! filtered as before, by closest hits re-spawned past each surface.

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::shade::{Occlusion, glass_at};
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Tracer};
use crate::scene::Hit;

/// A shadow ray passes at most this many transparent surfaces; more count as opaque.
pub const MAX_FILTERING_SURFACES: u32 = 16;

/// The most hits the walk lists (duplicates at shared edges and vertices included) before the
/// ray counts as blocked: four for each surface it may pass.
const MAX_LISTED_HITS: usize = 4 * MAX_FILTERING_SURFACES as usize;

/// The light left on a shadow ray so far, and where it entered the glass it is in.
struct Passing {
    light: Vec3,
    /// The material and point where the ray entered the transparent object it is in.
    entered: Option<(usize, Vec3)>,
}

impl<V: Visibility> Tracer<'_, V> {
    /// How much of a light reaches the end of `shadow`: nothing past an opaque surface; through
    /// transparent ones, the product of their transmission colours and of the Beer–Lambert
    /// absorption over each chord crossed (a filtered shadow, as POV-Ray makes it: the light is
    /// not bent on its way, so this is not a caustic). Scenes without a transparent material
    /// ask only whether anything is in the way. Counts one ray of `kind` either way.
    pub fn light_through(&self, shadow: &Ray, kind: Occlusion, counts: &mut RayCounts) -> Vec3 {
        match kind {
            Occlusion::Light => counts.shadow += 1,
            Occlusion::Environment => counts.environment += 1,
        }
        if !self.has_glass {
            return if self.accel.occluded(shadow) {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
        }
        self.filter_walk(
            shadow,
            (|prim| self.is_opaque(prim), MAX_LISTED_HITS),
            |crossings| self.filter_crossings(shadow, crossings),
            || self.light_through_closest(shadow),
        )
    }

    /// Whether the surface of primitive `prim` blocks light, by its material: neither glass nor
    /// BLEND (a BLEND surface of alpha 1 blocks too, found once its point is known).
    fn is_opaque(&self, prim: u32) -> bool {
        let m = self.material_of_prim(prim);
        m.dielectric.is_none() && !m.blends()
    }

    /// The light through every crossing of transparent surfaces on `shadow`, in order of t.
    fn filter_crossings(&self, shadow: &Ray, crossings: &mut [Hit]) -> Vec3 {
        let mut filter = Passing::new();
        let most = MAX_FILTERING_SURFACES as usize;
        if self.pass_crossings(shadow, crossings, most, |sp| filter.cross(self, sp)) {
            filter.light
        } else {
            Vec3::ZERO
        }
    }

    /// The light through the transparent surfaces on `shadow` found by closest hits, each ray
    /// re-spawned past the surface it met (one walk of the tree per surface): what
    /// [`Tracer::light_through`] falls back to for rays whose crossings the walk cannot list,
    /// and answered for every ray before it had the walk. Counts no ray.
    pub fn light_through_closest(&self, shadow: &Ray) -> Vec3 {
        let mut filter = Passing::new();
        let mut ray = *shadow;
        for passed in 0..=MAX_FILTERING_SURFACES {
            let Some(hit) = self.accel.intersect(&ray) else {
                return filter.light;
            };
            let sp = surface_point(self.scene, self.accel, &ray, &hit);
            if passed == MAX_FILTERING_SURFACES || !filter.cross(self, &sp) {
                return Vec3::ZERO;
            }
            // Go on past this surface: towards the same light point (a ray made by
            // `Ray::spawn_to` ends just short of `at(1)`), or in the same direction.
            ray = if ray.t_max.is_finite() {
                Ray::spawn_to(sp.p, sp.p_error, sp.geometric_normal, ray.at(1.0))
                    .leaving(sp.leaving)
            } else {
                Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, ray.dir).leaving(sp.leaving)
            };
        }
        Vec3::ZERO
    }
}

impl Passing {
    fn new() -> Passing {
        Passing {
            light: Vec3::ONE,
            entered: None,
        }
    }

    /// Passes the light through the surface at `sp` (met in order along the ray); false when
    /// nothing worth tracing gets past it.
    fn cross<V: Visibility>(&mut self, tracer: &Tracer<'_, V>, sp: &SurfacePoint) -> bool {
        let material = &tracer.scene.materials[sp.material];
        // A BLEND surface lets 1 − alpha of the light through besides what its glass does.
        let alpha = tracer.blend_alpha(material, sp);
        match glass_at(tracer.scene, sp) {
            Some(glass) => self.light *= alpha * glass.transmission + (1.0 - alpha),
            None if alpha < 1.0 => self.light *= 1.0 - alpha,
            None => return false,
        }
        match self.entered {
            Some((inside, entry)) if !sp.front_face && inside == sp.material => {
                let absorption = material.dielectric.map_or(Vec3::ZERO, |g| g.absorption);
                self.light *= (-absorption * (sp.p - entry).length()).exp();
                self.entered = None;
            }
            _ if sp.front_face && material.dielectric.is_some() => {
                self.entered = Some((sp.material, sp.p));
            }
            _ => {}
        }
        self.light.max_element() >= CONTRIBUTION_CUTOFF
    }
}
