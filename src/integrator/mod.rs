//! Integrators: what light a camera sample carries. A [`Tracer`] is a scene ready to be traced
//! through a [`visibility::Visibility`] (the BVH, or the f64 reference); the Whitted tree
//! ([`whitted`]) finds each hit's [`surface::SurfacePoint`], shades it locally ([`shade`], with
//! shadow rays filtered through transparent surfaces: [`shadow`]) and follows mirror, glass and
//! glossy rays; [`develop`] runs a tracer over every sample of a buffer.

pub mod crossings;
pub mod develop;
pub mod kind;
pub mod path;
pub mod shade;
pub mod shadow;
pub mod surface;
pub mod visibility;
pub mod whitted;

use glam::Vec3;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::geometry::ray::Ray;
pub use crate::integrator::kind::IntegratorKind;
use crate::integrator::path::light_choice::LightSampler;
use crate::integrator::path::lights::PathLights;
use crate::integrator::path::{PathMode, Strategy};
use crate::integrator::surface::SurfacePoint;
use crate::integrator::visibility::Visibility;
use crate::material::{AlphaMode, Material};
use crate::sampler::{PathSampler, PixelRng, SampleId, SamplerKind, sample_rng};
use crate::scene::Hit;
use crate::scene::Scene;
use crate::scene::alpha::alpha_at;
use crate::texture::differential::{RayDifferential, spp_scale};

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

/// A branch of a dielectric's ray tree is traced only while the share of the pixel it can bring
/// back, the product of the Fresnel and transmission weights above it, is at least this (in every
/// channel's largest). Mirrors of opaque materials keep only the depth limit.
pub const CONTRIBUTION_CUTOFF: f32 = 1e-3;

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
    /// Whether any glTF material is BLEND (then the path integrator's shadow rays look past
    /// such surfaces).
    pub has_blend: bool,
    /// Path mode: the path integrator and its emitters instead of the Whitted tree.
    pub path: Option<PathMode>,
}

impl<'a, V: Visibility> Tracer<'a, V> {
    /// A tracer of `scene` through `accel`, bouncing at most `max_depth` times.
    pub fn new(scene: &'a Scene, accel: &'a V, max_depth: u32) -> Tracer<'a, V> {
        Tracer {
            scene,
            accel,
            max_depth,
            has_glass: scene
                .materials
                .iter()
                .any(|m| m.dielectric.is_some() || m.blends()),
            seed: 0,
            footprint_camera: None,
            has_blend: scene.materials.iter().any(Material::blends),
            path: None,
        }
    }

    /// The same tracer in path mode, its light shared between the strategies by `strategy`,
    /// with or without Russian roulette, its numbers from `sampler`, its lights chosen by
    /// `light_sampler`.
    pub fn with_path(
        self,
        (strategy, roulette): (Strategy, bool),
        sampler: SamplerKind,
        light_sampler: LightSampler,
    ) -> Tracer<'a, V> {
        let lights = PathLights::new(self.scene, light_sampler);
        Tracer {
            path: Some(PathMode {
                lights,
                strategy,
                roulette,
                sampler,
            }),
            ..self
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
        let id = SampleId {
            pixel: (0, 0),
            index: 0,
            count: 1,
        };
        let hit = self.accel.intersect(ray);
        // The Whitted tracer's numbers: pixel (0, 0)'s own generator.
        let rng = PixelRng::new(self.seed, 0, 0);
        self.shade_with(ray, None, hit.as_ref(), (id, rng), counts)
    }

    /// What a camera sample brings back, given the first hit any visibility method found on its
    /// ray (`None`: the background): the surface point, its shading with shadow rays, and the
    /// mirror rays up to the depth limit, the sampled effects drawn for camera sample `id` (its
    /// own generator or path sampler, a function of the seed and `id` alone), textures filtered
    /// over the footprint of `differential` (see [`Tracer::sample_differential`]). The ray
    /// caster and the rasterizer both end here.
    pub fn shade_sample(
        &self,
        ray: &Ray,
        differential: Option<SampleDifferential>,
        hit: Option<&Hit>,
        id: SampleId,
        counts: &mut RayCounts,
    ) -> Sample {
        let rng = sample_rng(self.seed, id);
        self.shade_with(ray, differential, hit, (id, rng), counts)
    }

    /// [`Tracer::shade_sample`] with the Whitted tracer's generator given.
    fn shade_with(
        &self,
        ray: &Ray,
        differential: Option<SampleDifferential>,
        hit: Option<&Hit>,
        (id, mut rng): (SampleId, PixelRng),
        counts: &mut RayCounts,
    ) -> Sample {
        let Some(hit) = hit else {
            return Sample {
                color: self.escaped(ray),
                depth: f32::INFINITY,
                normal: Vec3::ZERO,
            };
        };
        match &self.path {
            Some(mode) => {
                let mut sampler = PathSampler::new(mode.sampler, self.seed, id);
                self.path_sample(ray, hit, mode, &mut sampler, counts)
            }
            None => self.whitted_sample(ray, differential, hit, &mut rng, counts),
        }
    }

    /// What a ray that leaves the scene sees: the environment along it, else the background.
    fn escaped(&self, ray: &Ray) -> Vec3 {
        match &self.scene.settings.environment {
            Some(environment) => environment.radiance(ray.dir.normalize_or_zero()),
            None => self.scene.settings.background,
        }
    }

    /// Whether `sp` is the back of a single-sided glTF triangle, which viewing rays pass through
    /// (glass is exempt: its inside is seen through its back faces).
    fn hidden_from_behind(&self, sp: &SurfacePoint) -> bool {
        let material = &self.scene.materials[sp.material];
        !sp.front_face
            && sp.face.is_some()
            && material.dielectric.is_none()
            && material.gltf().is_some_and(|m| !m.double_sided)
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
}
