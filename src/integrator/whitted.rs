//! The Whitted integrator: find the closest hit, shade it with the lecture's model (shadow rays
//! through the BVH), and add k_r times what a mirror-reflected ray sees; at a transparent
//! (dielectric) surface, split by the exact Fresnel reflectance into a reflected and a refracted
//! ray (Snell's law; total internal reflection), each media-aware (nested media give each
//! interface its two indices) and attenuated by Beer–Lambert absorption inside, up to the depth
//! limit and down to a contribution cut-off. A glTF BLEND surface shows alpha × its radiance plus
//! (1 − alpha) × what the ray finds past it; a single-sided glTF surface is not seen from behind.

use glam::Vec3;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::geometry::ray::Ray;
use crate::integrator::shade::{Occlusion, Viewer, base_color, glass_at, parameters_at, shade};
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::material::brdf;
use crate::material::dielectric::{Media, Medium, fresnel_reflectance, refract};
use crate::material::glossy::{MIRROR_ROUGHNESS, sample_visible_normal, smith_masking};
use crate::material::{AlphaMode, Material, Model};
use crate::sampler::{PixelRng, jittered_grid};
use crate::scene::Hit;
use crate::scene::Scene;
use crate::scene::alpha::alpha_at;
use crate::texture::differential::{RayDifferential, SurfaceFootprint, spp_scale};
use crate::texture::footprint::surface_footprint;

/// Rays cast, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    /// Camera (primary) rays.
    pub camera: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Reflection rays.
    pub reflection: u64,
    /// Refraction (transmission) rays.
    pub refraction: u64,
    /// Occlusion rays towards the environment light.
    pub environment: u64,
}

impl RayCounts {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.reflection + self.refraction + self.environment
    }

    /// Adds another tally.
    pub fn add(&mut self, other: &RayCounts) {
        self.camera += other.camera;
        self.shadow += other.shadow;
        self.reflection += other.reflection;
        self.refraction += other.refraction;
        self.environment += other.environment;
    }
}

/// A shadow ray passes at most this many transparent surfaces; more count as opaque.
pub const MAX_FILTERING_SURFACES: u32 = 16;

/// A viewing ray passes at most this many surfaces it sees through (BLEND surfaces, hidden back
/// faces); past them it brings back nothing.
pub const MAX_SEE_THROUGH_LAYERS: u32 = 16;

/// A branch of a dielectric's ray tree is traced only while the share of the pixel it can bring
/// back, the product of the Fresnel and transmission weights above it, is at least this (in every
/// channel's largest). Mirrors of opaque materials keep only the depth limit.
pub const CONTRIBUTION_CUTOFF: f32 = 1e-3;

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
    const CAMERA: Branch = Branch {
        depth: 0,
        path_length: 0.0,
        media: Media::AIR,
        weight: Vec3::ONE,
        layers: 0,
        differential: None,
        spacing: 1.0,
    };
}

/// A camera sample's ray differentials and the spacing of its pixel's samples (see
/// [`spp_scale`]), which also scales the camera's fallback for rays that lose theirs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleDifferential {
    /// The camera ray's differentials, already scaled.
    pub differential: RayDifferential,
    /// The scale.
    pub spacing: f32,
}

/// What one camera ray brings back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Linear RGB.
    pub color: Vec3,
    /// Ray distance to the first hit (+∞ on a miss).
    pub depth: f32,
    /// Shading normal at the first hit (zero on a miss).
    pub normal: Vec3,
}

/// A scene ready to be traced: by default through its BVH, or through any other [`Visibility`]
/// (the f64 reference).
pub struct Tracer<'a, V: Visibility = Accel> {
    /// The scene.
    pub scene: &'a Scene,
    /// What answers its visibility queries (the acceleration structure).
    pub accel: &'a V,
    /// Maximum number of reflection bounces.
    pub max_depth: u32,
    /// Whether any material is transparent, glass or BLEND (then shadow rays are filtered, not
    /// just blocked).
    pub has_glass: bool,
    /// Seed of the sampled effects (area lights); [`Tracer::trace`] draws from pixel (0, 0)'s.
    pub seed: u64,
    /// The camera whose ray differentials give textures their footprints; `None` samples them
    /// at the point (bilinearly).
    pub footprint_camera: Option<&'a Camera>,
}

impl<'a, V: Visibility> Tracer<'a, V> {
    /// A tracer of `scene` through `accel`, bouncing at most `max_depth` times.
    pub fn new(scene: &'a Scene, accel: &'a V, max_depth: u32) -> Tracer<'a, V> {
        Tracer {
            scene,
            accel,
            max_depth,
            has_glass: scene.materials.iter().any(|m| {
                m.dielectric.is_some() || m.gltf().is_some_and(|g| g.alpha_mode == AlphaMode::Blend)
            }),
            seed: 0,
            footprint_camera: None,
        }
    }

    /// The same tracer with the sampled effects seeded by `seed`.
    pub fn with_seed(self, seed: u64) -> Tracer<'a, V> {
        Tracer { seed, ..self }
    }

    /// The same tracer filtering textures over the footprints of `camera`'s ray differentials
    /// (when the scene has textures: without, nothing changes).
    pub fn with_footprints(self, camera: &'a Camera) -> Tracer<'a, V> {
        let footprint_camera = (!self.scene.textures.is_empty()).then_some(camera);
        Tracer {
            footprint_camera,
            ..self
        }
    }
}

impl<V: Visibility> Tracer<'_, V> {
    /// The generator of sample `index` of pixel `pixel`: a function of the seed, the pixel and
    /// the index only, so the bytes do not depend on which thread shades it.
    pub fn sample_rng(&self, pixel: (u32, u32), index: u32) -> PixelRng {
        PixelRng::new(self.seed, pixel.0, pixel.1).stream(u64::from(index))
    }

    /// The differentials of the camera sample at raster `position` of a pixel with `spp`
    /// samples, when the tracer filters textures over footprints.
    pub fn sample_differential(
        &self,
        position: glam::DVec2,
        spp: u32,
    ) -> Option<SampleDifferential> {
        let camera = self.footprint_camera?;
        let spacing = spp_scale(spp);
        Some(SampleDifferential {
            differential: camera.ray_differential(position.x, position.y, spacing),
            spacing,
        })
    }

    /// Traces a camera ray (without differentials): its closest hit, then
    /// [`Tracer::shade_sample`].
    pub fn trace(&self, ray: &Ray, counts: &mut RayCounts) -> Sample {
        counts.camera += 1;
        let mut rng = PixelRng::new(self.seed, 0, 0);
        self.shade_sample(
            ray,
            None,
            self.accel.intersect(ray).as_ref(),
            &mut rng,
            counts,
        )
    }

    /// What a camera sample brings back, given the first hit any visibility method found on its
    /// ray (`None`: the background): the surface point, its shading with shadow rays, and the
    /// mirror rays up to the depth limit, the sampled effects drawn from `rng` (the camera
    /// sample's own generator, see [`Tracer::sample_rng`]), textures filtered over the footprint
    /// of `differential` (see [`Tracer::sample_differential`]). The ray caster and the
    /// rasterizer both end here.
    pub fn shade_sample(
        &self,
        ray: &Ray,
        differential: Option<SampleDifferential>,
        hit: Option<&Hit>,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Sample {
        let Some(hit) = hit else {
            return Sample {
                color: self.escaped(ray),
                depth: f32::INFINITY,
                normal: Vec3::ZERO,
            };
        };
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

    /// What a ray that leaves the scene sees: the environment along it, else the background.
    fn escaped(&self, ray: &Ray) -> Vec3 {
        match &self.scene.settings.environment {
            Some(environment) => environment.radiance(ray.dir.normalize_or_zero()),
            None => self.scene.settings.background,
        }
    }

    /// How much of a light reaches the end of `shadow`: nothing past an opaque surface; through
    /// transparent ones, the product of their transmission colours and of the Beer–Lambert
    /// absorption over each chord crossed (a filtered shadow, as POV-Ray makes it: the light is
    /// not bent on its way, so this is not a caustic). Scenes without
    /// a transparent material ask only whether anything is in the way.
    fn light_through(&self, shadow: &Ray, kind: Occlusion, counts: &mut RayCounts) -> Vec3 {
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
            } else {
                Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, ray.dir)
            };
            count(counts);
        }
        Vec3::ZERO
    }

    /// The alpha a BLEND material shows at `sp`; 1 for every other material.
    fn blend_alpha(&self, material: &Material, sp: &SurfacePoint) -> f32 {
        match material.gltf() {
            Some(m) if m.alpha_mode == AlphaMode::Blend => {
                alpha_at(self.scene, material, sp.uv, sp.vertex_alpha).clamp(0.0, 1.0)
            }
            _ => 1.0,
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
        let hidden = !sp.front_face
            && sp.face.is_some()
            && material.dielectric.is_none()
            && material.gltf().is_some_and(|m| !m.double_sided);
        if hidden {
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
        let mut next = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, ray.dir);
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
        let mut color = shade(self.scene, sp, &viewer, rng, |shadow, kind| {
            self.light_through(shadow, kind, counts)
        });
        let material = &self.scene.materials[sp.material];
        let deeper = branch.depth < self.max_depth;
        let d = ray.dir / dir_len;
        let next = |weight: Vec3, media: Media| Branch {
            depth: branch.depth + 1,
            path_length: branch.path_length + (sp.p - ray.origin).length(),
            media,
            weight,
            layers: branch.layers,
            differential: None,
            spacing: branch.spacing,
        };
        // The mirror direction about the shading normal, or about the face's where a smoothed
        // normal would send it into the surface.
        let mirror = || {
            let n = sp.shading_normal;
            let reflected = d - 2.0 * d.dot(n) * n;
            if reflected.dot(sp.geometric_normal) > 0.0 {
                reflected
            } else {
                let n = sp.geometric_normal;
                d - 2.0 * d.dot(n) * n
            }
        };
        if let Some(glass) = glass_at(self.scene, sp) {
            if !deeper {
                return color;
            }
            // Which media lie on either side: entering the front of the surface goes into the
            // material's medium, leaving through its back returns to the one around it.
            let outside = branch.media;
            let inside = if glass.thin_walled {
                // Nothing lies behind a thin wall but what was in front.
                outside
            } else if sp.front_face {
                outside.entering(Medium {
                    material: sp.material,
                    ior: glass.ior,
                    absorption: glass.absorption,
                })
            } else {
                outside.leaving(sp.material)
            };
            let (n1, n2) = if glass.thin_walled {
                (outside.ior(), glass.ior)
            } else {
                (outside.ior(), inside.ior())
            };
            let n = sp.geometric_normal;
            let cos_i = -d.dot(n);
            let reflectance = fresnel_reflectance(cos_i, n1, n2);
            let reflected_weight = branch.weight * reflectance;
            if reflected_weight.max_element() >= CONTRIBUTION_CUTOFF {
                let dir = mirror();
                let ray = Ray::spawn(sp.p, sp.p_error, n, dir);
                counts.reflection += 1;
                let next = Branch {
                    differential: mirrored(branch, sp, d, dir),
                    ..next(reflected_weight, outside)
                };
                let seen = self.radiance(&ray, &next, rng, counts, &mut None);
                color += reflectance * seen;
            }
            let transmitted = (1.0 - reflectance) * glass.transmission;
            let transmitted_weight = branch.weight * transmitted;
            let crossing = if glass.thin_walled {
                Some(d)
            } else {
                refract(d, n, n1, n2)
            };
            if let Some(t) = crossing
                && transmitted_weight.max_element() >= CONTRIBUTION_CUTOFF
            {
                let ray = Ray::spawn(sp.p, sp.p_error, n, t);
                counts.refraction += 1;
                let eta = if glass.thin_walled { 1.0 } else { n2 / n1 };
                let next = Branch {
                    differential: refracted(branch, sp, (d, t), eta),
                    ..next(transmitted_weight, inside)
                };
                let seen = self.radiance(&ray, &next, rng, counts, &mut None);
                color += transmitted * seen;
            }
            return color;
        }
        if !deeper {
            return color;
        }
        match &material.model {
            Model::Lecture if material.is_reflective() => {
                let kr = material.reflectivity;
                color += self.reflection(
                    sp,
                    d,
                    mirror(),
                    (kr, self.scene.settings.glossy_samples),
                    material.roughness,
                    |_| Vec3::ONE,
                    branch,
                    &next,
                    rng,
                    counts,
                );
            }
            Model::MetallicRoughness(m) if !m.unlit => {
                let base = m.base_color * base_color(self.scene, sp);
                let m = &parameters_at(self.scene, sp, m);
                if m.roughness <= MIRROR_ROUGHNESS {
                    // A smooth surface mirrors by its Fresnel weight at H = N.
                    let n_dot_v = (-d).dot(sp.shading_normal).max(0.0);
                    let kr = brdf::mirror_weight(m, base, n_dot_v);
                    color += self.reflection(
                        sp,
                        d,
                        mirror(),
                        (kr, 1),
                        0.0,
                        |_| Vec3::ONE,
                        branch,
                        &next,
                        rng,
                        counts,
                    );
                } else {
                    // A rough surface reflects through the GGX lobe, each ray by the Fresnel
                    // mix of both layers at its microfacet (conductor_fresnel for the metal,
                    // the dielectric's specular layer for the rest). A dielectric's lobe carries
                    // a few per cent of the light: one ray per hit is enough for it, and its
                    // tree stops at the contribution cut-off like glass.
                    let n_dot_v = (-d).dot(sp.shading_normal).max(0.0);
                    let expected = brdf::mirror_weight(m, base, n_dot_v);
                    if (branch.weight * expected).max_element() >= CONTRIBUTION_CUTOFF {
                        let fresnel = |v_dot_h: f32| brdf::mirror_weight(m, base, v_dot_h);
                        let rays = if m.metallic > 0.0 {
                            self.scene.settings.glossy_samples
                        } else {
                            1
                        };
                        let lobe = Branch {
                            weight: branch.weight * expected,
                            ..*branch
                        };
                        color += self.reflection(
                            sp,
                            d,
                            mirror(),
                            (Vec3::ONE, rays),
                            m.roughness,
                            fresnel,
                            &lobe,
                            &next,
                            rng,
                            counts,
                        );
                    }
                }
            }
            _ => {}
        }
        color
    }

    /// What the reflection rays of `sp` (hit along unit `d`) bring back, times `kr`: one ray
    /// along `mirror` at roughness ≤ [`MIRROR_ROUGHNESS`], else `rays` rays (one deeper in the
    /// tree) drawn from the GGX normals visible from the viewer, each weighted by Smith's G1 of
    /// its direction and by `fresnel` of its V·H.
    #[allow(clippy::too_many_arguments)]
    fn reflection(
        &self,
        sp: &SurfacePoint,
        d: Vec3,
        mirror: Vec3,
        (kr, rays): (Vec3, u32),
        roughness: f32,
        fresnel: impl Fn(f32) -> Vec3,
        branch: &Branch,
        next: &impl Fn(Vec3, Media) -> Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Vec3 {
        if roughness <= MIRROR_ROUGHNESS {
            let next_ray = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, mirror);
            counts.reflection += 1;
            let next = Branch {
                differential: mirrored(branch, sp, d, mirror),
                ..next(branch.weight, branch.media)
            };
            let seen = self.radiance(&next_ray, &next, rng, counts, &mut None);
            return kr * seen;
        }
        let count = if branch.depth == 0 { rays.max(1) } else { 1 };
        let alpha = roughness * roughness;
        let n = sp.shading_normal;
        let (t, b) = n.any_orthonormal_pair();
        let to_viewer = -d;
        let v = Vec3::new(to_viewer.dot(t), to_viewer.dot(b), to_viewer.dot(n));
        let share = 1.0 / count as f32;
        let weight = next(branch.weight * kr * share, branch.media);
        let mut seen = Vec3::ZERO;
        jittered_grid(rng, count, |u, rng| {
            let h = sample_visible_normal(v.with_z(v.z.max(1e-4)), alpha, u);
            let l = 2.0 * v.dot(h) * h - v;
            let masking = smith_masking(l.z, alpha);
            let f = fresnel(v.dot(h));
            let l = l.x * t + l.y * b + l.z * n;
            // Directions under the surface (or masked) are lost to the lobe.
            if masking <= 0.0 || l.dot(sp.geometric_normal) <= 0.0 {
                return;
            }
            let ray = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, l);
            counts.reflection += 1;
            seen += masking * self.radiance(&ray, &weight, rng, counts, &mut None) * f;
        });
        kr * seen * share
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

/// The differentials of the ray mirrored at `sp` into `mirror` (the incoming ray along unit
/// `d`, with the branch's differentials): about the shading normal, with its changes, or about
/// the face's where [`Tracer`] fell back to it.
fn mirrored(branch: &Branch, sp: &SurfacePoint, d: Vec3, mirror: Vec3) -> Option<RayDifferential> {
    let (differential, f) = (branch.differential?, sp.footprint?);
    let n = sp.shading_normal;
    let about_shading = mirror == d - 2.0 * d.dot(n) * n;
    let (n, dn) = if about_shading {
        (n, (f.dndx, f.dndy))
    } else {
        (sp.geometric_normal, (Vec3::ZERO, Vec3::ZERO))
    };
    Some(differential.reflected(d, n, &f, dn))
}

/// The differentials of the ray refracted at `sp` from unit `d` into `t`, `eta` the ratio of
/// the indices: about the geometric normal the refraction uses, which changes only on analytic
/// surfaces (a triangle's is constant).
fn refracted(
    branch: &Branch,
    sp: &SurfacePoint,
    (d, t): (Vec3, Vec3),
    eta: f32,
) -> Option<RayDifferential> {
    let (differential, f) = (branch.differential?, sp.footprint?);
    let dn = match sp.face {
        Some(_) => (Vec3::ZERO, Vec3::ZERO),
        None => (f.dndx, f.dndy),
    };
    Some(differential.refracted((d, t.normalize_or_zero()), sp.geometric_normal, eta, &f, dn))
}
