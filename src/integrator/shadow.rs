//! Shadow rays through transparent surfaces: how much of a light reaches a point past glass
//! (its transmission colour and Beer–Lambert absorption over each chord) and BLEND surfaces
//! (1 − alpha), as POV-Ray filters its shadows; an opaque surface blocks it.
//!
//! One walk of the tree per shadow ray ([`Visibility::filtered_hits`]) stops at the first opaque
//! surface it meets, told apart by its material alone, or lists every crossing of a transparent
//! one; those are sorted by t, their surface points computed on the shadow ray itself, and the
//! light filtered through them in order. A ray through an edge or vertex that triangles of one
//! mesh share meets each of them: crossings of one surface, seen from the same side, whose
//! points lie no farther apart than the lengths of their two error bounds are one crossing.
//! Each bound is a box about the exact point, but one interpolated from slightly different
//! barycentrics (each triangle's own rounding) may leave it along an axis where the vertices'
//! coordinates are near zero, hence lengths, not boxes; re-spawning past a hit skipped such
//! points the same way, its offset being the bound along the normal.
//! Where the walk cannot list every crossing (a transparent Bézier or curve piece), the ray is
//! filtered as before, by closest hits re-spawned past each surface.

use glam::Vec3;

use crate::accel::{Crossings, Filter};
use crate::geometry::ray::Ray;
use crate::integrator::shade::{Occlusion, glass_at};
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Tracer};
use crate::material::AlphaMode;
use crate::scene::{Hit, PrimRef};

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
        let filter = Filter {
            ray: *shadow,
            opaque: |prim: u32| self.is_opaque(prim),
            limit: MAX_LISTED_HITS,
        };
        let mut crossings = Vec::new();
        match self.accel.filtered_hits(&filter, &mut crossings) {
            Crossings::Blocked => Vec3::ZERO,
            Crossings::Listed => self.filter_crossings(shadow, &mut crossings),
            Crossings::Unlisted => self.light_through_closest(shadow),
        }
    }

    /// Whether the surface of primitive `prim` blocks light, by its material: neither glass nor
    /// BLEND (a BLEND surface of alpha 1 blocks too, found once its point is known).
    fn is_opaque(&self, prim: u32) -> bool {
        let material = self.scene.material_of(self.accel.prim_ref(prim));
        let m = &self.scene.materials[material];
        m.dielectric.is_none() && !m.gltf().is_some_and(|g| g.alpha_mode == AlphaMode::Blend)
    }

    /// The light through every crossing of transparent surfaces on `shadow`, in order of t.
    fn filter_crossings(&self, shadow: &Ray, crossings: &mut [Hit]) -> Vec3 {
        crossings.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.prim.cmp(&b.prim)));
        let mut filter = Passing::new();
        let mut passed: Vec<Passed> = Vec::new();
        for hit in crossings.iter() {
            let sp = surface_point(self.scene, self.accel, shadow, hit);
            let surface = self.accel.prim_ref(hit.prim).surface();
            if passed.iter().any(|p| p.is_met_again(surface, &sp)) {
                continue;
            }
            if passed.len() == MAX_FILTERING_SURFACES as usize || !filter.cross(self, &sp) {
                return Vec3::ZERO;
            }
            passed.push(Passed {
                surface,
                front_face: sp.front_face,
                p: sp.p,
                p_error: sp.p_error,
            });
        }
        filter.light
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
