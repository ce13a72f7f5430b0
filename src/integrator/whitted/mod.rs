//! The Whitted integrator: find the closest hit, shade it with the lecture's model (shadow rays
//! through the BVH), and add k_r times what a mirror-reflected ray sees; at a transparent
//! (dielectric) surface, split by the exact Fresnel reflectance into a reflected and a refracted
//! ray (Snell's law; total internal reflection), each media-aware (nested media give each
//! interface its two indices) and attenuated by Beer–Lambert absorption inside, up to the depth
//! limit and down to a contribution cut-off. A glTF BLEND surface shows alpha × its radiance plus
//! (1 − alpha) × what the ray finds past it; a single-sided glTF surface is not seen from behind.

mod glass;
mod reflection;

use glam::Vec3;

use crate::camera::Camera;
use crate::geometry::ray::Ray;
use crate::integrator::shade::{Viewer, glass_at, shade};
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Sample, SampleDifferential, Tracer};
use crate::material::dielectric::Media;
use crate::sampler::PixelRng;
use crate::scene::Hit;
use crate::texture::differential::{RayDifferential, SurfaceFootprint};
use crate::texture::footprint::surface_footprint;

/// A viewing ray passes at most this many surfaces it sees through (BLEND surfaces, hidden back
/// faces); past them it brings back nothing.
pub const MAX_SEE_THROUGH_LAYERS: u32 = 16;

/// Where a ray of the tree stands: its bounce depth, the light path's length so far (for the
/// 1/(r+K) attenuation), the media it travels in, its weight in the pixel, how many
/// surfaces it has passed through on its way, and, when textures are filtered over footprints,
/// its differentials (camera and mirror rays; `None` after a glossy bounce) and the camera
/// sample's spacing they were scaled by.
#[derive(Clone, Copy, Debug)]
struct Branch {
    depth: u32,
    path_length: f32,
    media: Media,
    weight: Vec3,
    layers: u32,
    differential: Option<RayDifferential>,
    spacing: f32,
}

impl Branch {
    /// The branch of a camera ray.
    const CAMERA: Branch = Branch {
        depth: 0,
        path_length: 0.0,
        media: Media::AIR,
        weight: Vec3::ONE,
        layers: 0,
        differential: None,
        spacing: 1.0,
    };

    /// The branch one bounce below this one, of a ray leaving `sp` (which `ray` found) with
    /// `weight` in the pixel through `media`; it carries no differentials (mirror and refracted
    /// rays set theirs).
    fn below(&self, ray: &Ray, sp: &SurfacePoint, weight: Vec3, media: Media) -> Branch {
        Branch {
            depth: self.depth + 1,
            path_length: self.path_length + (sp.p - ray.origin).length(),
            media,
            weight,
            layers: self.layers,
            differential: None,
            spacing: self.spacing,
        }
    }
}

/// Where the rays below a branch leave from: the surface point, the unit direction the branch's
/// ray arrived along, the branch, and how to make the branch of a ray leaving with a weight
/// through some media.
pub(super) struct Leaving<'a, F> {
    sp: &'a SurfacePoint,
    d: Vec3,
    branch: &'a Branch,
    next: &'a F,
}

impl<V: Visibility> Tracer<'_, V> {
    /// What the Whitted tree brings back along a camera ray that hit `hit`: the surface's local
    /// shading and the mirror, glass and glossy rays below it (see [`Tracer::shade_sample`]).
    pub(super) fn whitted_sample(
        &self,
        ray: &Ray,
        differential: Option<SampleDifferential>,
        hit: &Hit,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Sample {
        let mut first = None;
        let branch = match differential {
            Some(d) => Branch {
                differential: Some(d.differential),
                spacing: d.spacing,
                ..Branch::CAMERA
            },
            None => Branch::CAMERA,
        };
        let color = self.radiance_at(ray, hit, &branch, rng, counts, &mut first);
        let (depth, normal) = first.unwrap_or((f32::INFINITY, Vec3::ZERO));
        Sample {
            color,
            depth,
            normal,
        }
    }

    /// Casts a secondary ray and returns what it sees, with the absorption of the medium it
    /// crossed to get there (`first`: as in [`Tracer::radiance_at`]).
    fn radiance(
        &self,
        ray: &Ray,
        branch: &Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> Vec3 {
        let absorption = branch.media.current().map_or(Vec3::ZERO, |m| m.absorption);
        match self.accel.intersect(ray) {
            Some(hit) => {
                let seen = self.radiance_at(ray, &hit, branch, rng, counts, first);
                if absorption == Vec3::ZERO {
                    seen
                } else {
                    // Beer–Lambert over the distance travelled inside.
                    seen * (-absorption * hit.t * ray.dir.length()).exp()
                }
            }
            // A ray that leaves through nothing while inside an absorbing medium is absorbed.
            None if absorption != Vec3::ZERO => Vec3::ZERO,
            None => self.escaped(ray),
        }
    }

    /// What `ray` brings back from its hit `hit`: the surface's radiance, mixed by a BLEND
    /// material's alpha with what lies past it, or only what lies past it where a single-sided
    /// glTF surface is seen from behind (glass is exempt: its inside is seen through its back
    /// faces). `first` receives the distance from the camera and the normal of the first surface
    /// a camera ray sees (depth 0).
    fn radiance_at(
        &self,
        ray: &Ray,
        hit: &Hit,
        branch: &Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> Vec3 {
        let mut sp = surface_point(self.scene, self.accel, ray, hit);
        let material = &self.scene.materials[sp.material];
        if self.hidden_from_behind(&sp) {
            return self.past(ray, hit, &sp, branch, rng, counts, first);
        }
        if let Some(camera) = self.footprint_camera {
            sp.footprint = self.footprint(camera, ray, hit, &sp, branch);
        }
        let dir_len = ray.dir.length();
        if branch.depth == 0 && first.is_none() {
            *first = Some((branch.path_length + hit.t * dir_len, sp.shading_normal));
        }
        let alpha = self.blend_alpha(material, &sp);
        if alpha >= 1.0 {
            return self.surface_radiance(ray, &sp, branch, rng, counts);
        }
        let mut color = Vec3::ZERO;
        let seen = branch.weight * alpha;
        if seen.max_element() >= CONTRIBUTION_CUTOFF {
            let surface = Branch {
                weight: seen,
                ..*branch
            };
            color += alpha * self.surface_radiance(ray, &sp, &surface, rng, counts);
        }
        let through = branch.weight * (1.0 - alpha);
        if through.max_element() >= CONTRIBUTION_CUTOFF {
            let beyond = Branch {
                weight: through,
                ..*branch
            };
            color += (1.0 - alpha) * self.past(ray, hit, &sp, &beyond, rng, counts, first);
        }
        color
    }

    /// What `ray` (hit `hit` at `sp`) finds past the surface: the same ray, continued from just
    /// behind it as one more layer of its branch.
    #[allow(clippy::too_many_arguments)]
    fn past(
        &self,
        ray: &Ray,
        hit: &Hit,
        sp: &SurfacePoint,
        branch: &Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> Vec3 {
        if branch.layers >= MAX_SEE_THROUGH_LAYERS {
            return Vec3::ZERO;
        }
        let mut next =
            Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, ray.dir).leaving(sp.leaving);
        next.t_max = ray.t_max - hit.t;
        let beyond = Branch {
            layers: branch.layers + 1,
            path_length: branch.path_length + (sp.p - ray.origin).length(),
            ..*branch
        };
        counts.refraction += 1;
        self.radiance(&next, &beyond, rng, counts, first)
    }

    /// The radiance of the surface at `sp` towards `ray`'s origin: its shading, and the
    /// reflected and refracted rays of its branch.
    fn surface_radiance(
        &self,
        ray: &Ray,
        sp: &SurfacePoint,
        branch: &Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Vec3 {
        let dir_len = ray.dir.length();
        let viewer = Viewer {
            position: ray.origin,
            path_length: branch.path_length,
        };
        let color = shade(self.scene, sp, &viewer, rng, |shadow, kind| {
            self.light_through(shadow, kind, counts)
        });
        if branch.depth >= self.max_depth {
            return color;
        }
        let d = ray.dir / dir_len;
        let next = |weight: Vec3, media: Media| branch.below(ray, sp, weight, media);
        let at = Leaving {
            sp,
            d,
            branch,
            next: &next,
        };
        if let Some(glass) = glass_at(self.scene, sp) {
            return self.through_glass(color, &glass, &at, rng, counts);
        }
        match self.reflections(&at, rng, counts) {
            Some(reflected) => color + reflected,
            None => color,
        }
    }

    /// The footprint at `sp` (found by `ray`'s `hit`) that its textures are filtered over, and
    /// that the differentials of its mirror and refracted rays start from: where the branch's
    /// differentials meet the tangent plane, else (after a glossy bounce) the camera's
    /// approximation. Only textured points, and points reached by rays with differentials,
    /// get one.
    fn footprint(
        &self,
        camera: &Camera,
        ray: &Ray,
        hit: &Hit,
        sp: &SurfacePoint,
        branch: &Branch,
    ) -> Option<SurfaceFootprint> {
        let textured = sp.uv.is_some() || sp.emissive_uv.is_some();
        let spans = match &branch.differential {
            Some(differential) => differential.on_plane(ray, sp.p, sp.geometric_normal),
            None if textured => {
                camera.approximate_footprint(sp.p, sp.geometric_normal, branch.spacing)
            }
            None => None,
        }?;
        surface_footprint(self.scene, self.accel, hit, sp, spans)
    }
}
