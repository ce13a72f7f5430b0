//! Area lights — rectangles, disks and spheres that emit over their surface — as the point lights
//! a shading point sees: stratified points seeded per camera sample, or POV-Ray's regular grid.
//!
//! Units are the lecture's: a point light's I_p gives k_d·I_p·(N·L) with k_d the fraction of light
//! reflected (as in POV-Ray), which makes I_p a physical intensity divided by π. A Lambertian patch
//! of radiance L and area dA therefore acts as a point light of I_p = L·cos θ·dA/π, and a white
//! (k_d = 1) surface that sees radiance L over its whole hemisphere is shaded exactly L.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use crate::sampler::{PixelRng, concentric_disk, jittered_grid};

/// The emitting surface, centred on the light's position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AreaShape {
    /// A parallelogram with edge vectors `axis1` and `axis2` (full lengths, as POV-Ray's
    /// `area_light`); its emitting side is the one `axis1 × axis2` points to.
    Rect { axis1: Vec3, axis2: Vec3 },
    /// A disk of `radius` emitting towards the unit `normal`.
    Disk { normal: Vec3, radius: f32 },
    /// A sphere of `radius`, emitting outwards.
    Sphere { radius: f32 },
}

/// What the light's intensity means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Emission {
    /// The total I_p of a point light spread evenly over the surface, every part shining equally
    /// in all directions: POV-Ray's `area_light`.
    Spread,
    /// The radiance L of a Lambertian emitter (the one-sided rectangle and disk; the sphere's
    /// outside).
    Radiance,
}

/// How the surface is sampled for each camera sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaSampling {
    /// `count` points, jittered on the most nearly square k1 × k2 grid, seeded per camera sample.
    Stratified { count: u32 },
    /// A regular n1 × n2 grid over the rectangle, corners included and no jitter: the points of
    /// POV-Ray's `area_light axis1, axis2, n1, n2` without `jitter` (whose weights are equal only
    /// for powers of two; see scenes/README.md).
    Grid { n1: u32, n2: u32 },
}

/// An area light's shape, emission and sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// The surface.
    pub shape: AreaShape,
    /// What the light's intensity means.
    pub emission: Emission,
    /// How it is sampled.
    pub sampling: AreaSampling,
}

/// Default number of stratified points per camera sample.
pub const DEFAULT_AREA_SAMPLES: u32 = 16;
/// Most points per area light and camera sample.
pub const MAX_AREA_SAMPLES: u32 = 4096;

impl AreaLight {
    /// The surface's area.
    pub fn area(&self) -> f32 {
        match self.shape {
            AreaShape::Rect { axis1, axis2 } => axis1.cross(axis2).length(),
            AreaShape::Disk { radius, .. } => PI * radius * radius,
            AreaShape::Sphere { radius } => 4.0 * PI * radius * radius,
        }
    }

    /// Points (and so shadow rays) per camera sample.
    pub fn sample_count(&self) -> u32 {
        match self.sampling {
            AreaSampling::Stratified { count } => count,
            AreaSampling::Grid { n1, n2 } => n1 * n2,
        }
    }

    /// The radiance of a Lambertian emitter of this shape radiating `power` (W, per channel).
    pub fn radiance_of_power(&self, power: Vec3) -> Vec3 {
        power / (PI * self.area()).max(f32::MIN_POSITIVE)
    }

    /// Calls `each(point, I_p)` for every point of the light (centred at `center`, of intensity
    /// `intensity` in the sense of [`AreaLight::emission`]) that lights `q`. The I_p sum to what
    /// the whole surface sends towards `q`, so the points replace the light in the model.
    pub fn for_each_point(
        &self,
        center: Vec3,
        intensity: Vec3,
        q: Vec3,
        rng: &mut PixelRng,
        mut each: impl FnMut(Vec3, Vec3),
    ) {
        let count = self.sample_count().max(1);
        let share = 1.0 / count as f32;
        if let (AreaShape::Sphere { radius }, Emission::Radiance) = (self.shape, self.emission) {
            sphere_cone_points(center, radius, intensity * share, q, rng, count, each);
            return;
        }
        let area = self.area();
        let mut emit = |u: Vec2| {
            let (p, normal) = self.surface_point(center, u);
            let i_p = match (self.emission, normal) {
                (Emission::Spread, _) => intensity * share,
                (Emission::Radiance, Some(n)) => {
                    let to_q = q - p;
                    let cos = n.dot(to_q) / to_q.length().max(f32::MIN_POSITIVE);
                    if cos.is_nan() || cos <= 0.0 {
                        return;
                    }
                    intensity * (area * cos * share / PI)
                }
                (Emission::Radiance, None) => return,
            };
            each(p, i_p);
        };
        match self.sampling {
            AreaSampling::Grid { n1, n2 } => {
                let at = |i: u32, n: u32| {
                    if n > 1 {
                        i as f32 / (n - 1) as f32
                    } else {
                        0.5
                    }
                };
                for j in 0..n2 {
                    for i in 0..n1 {
                        emit(Vec2::new(at(i, n1), at(j, n2)));
                    }
                }
            }
            AreaSampling::Stratified { count } => jittered_grid(rng, count, |u, _| emit(u)),
        }
    }

    /// The surface point of unit-square coordinates `u`, with the emitting side's normal where
    /// the shape emits to one side only.
    pub fn surface_point(&self, center: Vec3, u: Vec2) -> (Vec3, Option<Vec3>) {
        match self.shape {
            AreaShape::Rect { axis1, axis2 } => (
                center + (u.x - 0.5) * axis1 + (u.y - 0.5) * axis2,
                axis1.cross(axis2).try_normalize(),
            ),
            AreaShape::Disk { normal, radius } => {
                let (t, b) = normal.any_orthonormal_pair();
                let d = concentric_disk(u) * radius;
                (center + d.x * t + d.y * b, Some(normal))
            }
            AreaShape::Sphere { radius } => {
                let z = 1.0 - 2.0 * u.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = TAU * u.y;
                let n = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                (center + radius * n, Some(n))
            }
        }
    }
}

/// A Lambertian sphere light of radiance `radiance_share` (already divided by the count) seen
/// from `q`: directions uniform in the cone the sphere subtends, each the point where it meets the
/// sphere, with I_p = L·t²·Ω/π (t the distance to the point, Ω the cone's solid angle), the
/// point-light equivalent of the patch that direction sees. A point inside the sphere is not lit.
fn sphere_cone_points(
    center: Vec3,
    radius: f32,
    radiance_share: Vec3,
    q: Vec3,
    rng: &mut PixelRng,
    count: u32,
    mut each: impl FnMut(Vec3, Vec3),
) {
    let axis = center - q;
    let d = axis.length();
    if d.is_nan() || d <= radius * (1.0 + 1e-4) {
        return;
    }
    let w = axis / d;
    let (t, b) = w.any_orthonormal_pair();
    let sin2_max = (radius / d) * (radius / d);
    let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
    // 1 − cos θ_max without the cancellation of a small cone.
    let one_minus_cos_max = sin2_max / (1.0 + cos_max);
    let solid_angle = TAU * one_minus_cos_max;
    jittered_grid(rng, count, |u, _| {
        let one_minus_cos = u.x * one_minus_cos_max;
        let cos = 1.0 - one_minus_cos;
        let sin2 = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0);
        let sin = sin2.sqrt();
        let phi = TAU * u.y;
        let dir = cos * w + sin * (phi.cos() * t + phi.sin() * b);
        // The nearer root of |q + s·dir − center| = radius.
        let s = d * cos - (radius * radius - d * d * sin2).max(0.0).sqrt();
        each(q + s * dir, radiance_share * (s * s * solid_angle / PI));
    });
}
