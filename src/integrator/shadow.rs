//! Shadow rays through transparent surfaces: how much of a light reaches a point past glass
//! (its transmission colour and Beer–Lambert absorption over each chord) and BLEND surfaces
//! (1 − alpha), as POV-Ray filters its shadows; an opaque surface blocks it.

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::shade::{Occlusion, glass_at};
use crate::integrator::surface::surface_point;
use crate::integrator::visibility::Visibility;
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Tracer};

/// A shadow ray passes at most this many transparent surfaces; more count as opaque.
pub const MAX_FILTERING_SURFACES: u32 = 16;

impl<V: Visibility> Tracer<'_, V> {
    /// How much of a light reaches the end of `shadow`: nothing past an opaque surface; through
    /// transparent ones, the product of their transmission colours and of the Beer–Lambert
    /// absorption over each chord crossed (a filtered shadow, as POV-Ray makes it: the light is
    /// not bent on its way, so this is not a caustic). Scenes without
    /// a transparent material ask only whether anything is in the way.
    pub(crate) fn light_through(
        &self,
        shadow: &Ray,
        kind: Occlusion,
        counts: &mut RayCounts,
    ) -> Vec3 {
        let count = |counts: &mut RayCounts| match kind {
            Occlusion::Light => counts.shadow += 1,
            Occlusion::Environment => counts.environment += 1,
        };
        count(counts);
        if !self.has_glass {
            return if self.accel.occluded(shadow) {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
        }
        let mut filter = Vec3::ONE;
        let mut ray = *shadow;
        // Where the ray entered the transparent object it is in, for its absorption.
        let mut entered: Option<(usize, Vec3)> = None;
        for _ in 0..MAX_FILTERING_SURFACES {
            let Some(hit) = self.accel.intersect(&ray) else {
                return filter;
            };
            let sp = surface_point(self.scene, self.accel, &ray, &hit);
            let material = &self.scene.materials[sp.material];
            // A BLEND surface lets 1 − alpha of the light through besides what its glass does.
            let alpha = self.blend_alpha(material, &sp);
            match glass_at(self.scene, &sp) {
                Some(glass) => filter *= alpha * glass.transmission + (1.0 - alpha),
                None if alpha < 1.0 => filter *= 1.0 - alpha,
                None => return Vec3::ZERO,
            }
            match entered {
                Some((inside, entry)) if !sp.front_face && inside == sp.material => {
                    let absorption = material.dielectric.map_or(Vec3::ZERO, |g| g.absorption);
                    filter *= (-absorption * (sp.p - entry).length()).exp();
                    entered = None;
                }
                _ if sp.front_face && material.dielectric.is_some() => {
                    entered = Some((sp.material, sp.p));
                }
                _ => {}
            }
            if filter.max_element() < CONTRIBUTION_CUTOFF {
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
            count(counts);
        }
        Vec3::ZERO
    }
}
