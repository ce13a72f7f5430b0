//! The Whitted integrator: find the closest hit, shade it with the lecture's model (shadow rays
//! through the BVH), and add k_r times what a mirror-reflected ray sees, up to a depth limit.

use glam::Vec3;

use crate::accel::Accel;
use crate::ray::Ray;
use crate::scene::Hit;
use crate::scene::Scene;
use crate::shade::{Viewer, base_color, shade};
use crate::surface::surface_point;
use crate::visibility::Visibility;

/// Rays cast, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    /// Camera (primary) rays.
    pub camera: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Reflection rays.
    pub reflection: u64,
}

impl RayCounts {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.reflection
    }

    /// Adds another tally.
    pub fn add(&mut self, other: &RayCounts) {
        self.camera += other.camera;
        self.shadow += other.shadow;
        self.reflection += other.reflection;
    }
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
}

impl<V: Visibility> Tracer<'_, V> {
    /// Traces a camera ray: its closest hit, then [`Tracer::shade_sample`].
    pub fn trace(&self, ray: &Ray, counts: &mut RayCounts) -> Sample {
        counts.camera += 1;
        self.shade_sample(ray, self.accel.intersect(ray).as_ref(), counts)
    }

    /// What a camera sample brings back, given the first hit any visibility method found on its
    /// ray (`None`: the background): the surface point, its shading with shadow rays, and the
    /// mirror rays up to the depth limit. The ray caster and the rasterizer both end here.
    pub fn shade_sample(&self, ray: &Ray, hit: Option<&Hit>, counts: &mut RayCounts) -> Sample {
        let Some(hit) = hit else {
            return Sample {
                color: self.scene.settings.background,
                depth: f32::INFINITY,
                normal: Vec3::ZERO,
            };
        };
        let mut first = None;
        let color = self.radiance_at(ray, hit, 0, 0.0, counts, &mut first);
        let (depth, normal) = first.unwrap_or((f32::INFINITY, Vec3::ZERO));
        Sample {
            color,
            depth,
            normal,
        }
    }

    fn radiance(
        &self,
        ray: &Ray,
        hit: Option<Hit>,
        depth: u32,
        path_length: f32,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> Vec3 {
        match hit {
            Some(hit) => self.radiance_at(ray, &hit, depth, path_length, counts, first),
            None => self.scene.settings.background,
        }
    }

    fn radiance_at(
        &self,
        ray: &Ray,
        hit: &Hit,
        depth: u32,
        path_length: f32,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> Vec3 {
        let sp = surface_point(self.scene, self.accel, ray, hit);
        let dir_len = ray.dir.length();
        if depth == 0 {
            *first = Some((hit.t * dir_len, sp.shading_normal));
        }
        let viewer = Viewer {
            position: ray.origin,
            path_length,
        };
        let mut color = shade(self.scene, &sp, &viewer, |shadow| {
            counts.shadow += 1;
            self.accel.occluded(shadow)
        });
        let material = &self.scene.materials[sp.material];
        if material.is_reflective() && depth < self.max_depth {
            let d = ray.dir / dir_len;
            let mut n = sp.shading_normal;
            let mut reflected = d - 2.0 * d.dot(n) * n;
            if reflected.dot(sp.geometric_normal) <= 0.0 {
                // A smoothed normal can send the mirror ray into the surface: use the face's.
                n = sp.geometric_normal;
                reflected = d - 2.0 * d.dot(n) * n;
            }
            let next = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, reflected);
            counts.reflection += 1;
            let travelled = path_length + (sp.p - ray.origin).length();
            let mut ignored = None;
            let hit = self.accel.intersect(&next);
            let seen = self.radiance(&next, hit, depth + 1, travelled, counts, &mut ignored);
            let (_, kr) = material.tinted_specular_and_reflectivity(base_color(self.scene, &sp));
            color += kr * seen;
        }
        color
    }
}
