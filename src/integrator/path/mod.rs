//! The path integrator: unidirectional path tracing with next-event estimation. At every vertex one
//! light is drawn ([`lights`]: by a light tree, or by power) and a shadow ray sent to it, and the
//! BSDF ([`bsdf_at`]) draws the next direction; where both strategies can find the same light (area
//! lights, emissive triangles, the environment) each is weighed by the power heuristic, so that
//! neither a small bright light nor a sharp lobe makes noise. Russian roulette ends paths from the
//! fourth vertex on by their throughput (unbiased: survivors are divided by the chance of
//! surviving); `max_depth` bounds the number of bounces. Alpha BLEND surfaces are crossed with
//! probability 1 − alpha and single-sided glTF surfaces seen from behind are crossed, as the
//! Whitted tracer sees through them; glass tracks its media (indices and Beer–Lambert absorption).
//! Shadow rays pass BLEND surfaces by 1 − alpha and stop at anything else ([`transmittance`]):
//! light through glass arrives by the paths that refract. Without an environment the background
//! is a backdrop: cameras, mirrors and glass see it; it lights nothing.

pub mod bsdf_at;
pub mod light_choice;
pub mod lights;
pub mod transmittance;
pub mod wavefront;

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::path::bsdf_at::bsdf_at;
use crate::integrator::path::lights::{LightSample, PathLights};

use crate::integrator::shade::{LightTarget, shadow_ray};
use crate::integrator::surface::{SurfacePoint, surface_point};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Sample, Tracer};
use crate::material::Dielectric;
use crate::material::bsdf::{Bsdf, Frame, Lobe};
use crate::material::dielectric::Media;
use crate::material::textures;
use crate::material::{AlphaMode, Model};
use crate::sampler::{PathSampler, SamplerKind};
use crate::scene::Hit;

/// The bounce from which Russian roulette may end a path.
pub const ROULETTE_START: u32 = 3;

/// The default bounce limit of path mode: on the a = 0.9 furnace the light past it is
/// 0.9¹⁰⁰ ≈ 3·10⁻⁵ of the total, well under 0.1 %, and Russian roulette keeps long paths rare.
pub const DEFAULT_PATH_DEPTH: u32 = 100;

/// How many surfaces a path may cross without scattering (BLEND, hidden back faces), and the
/// bound of a shadow ray's walks past BLEND surfaces (it passes one fewer).
pub const MAX_CROSSINGS: u32 = 64;

/// The sampler dimensions of one bounce, in the order the independent sampler draws them: the
/// light's choice, the point on it (two), the BSDF's lobe, its direction (two), Russian
/// roulette; crossings draw from [`CROSSING`] with the crossing's number in the top bits.
const LIGHT_CHOICE: u32 = 0;
const LIGHT: u32 = 1;
const LOBE: u32 = 3;
const DIRECTION: u32 = 4;
const ROULETTE: u32 = 6;
const CROSSING: u32 = 7;
/// The dimensions a bounce takes.
const BOUNCE_DIMENSIONS: u32 = 8;
/// The top bits that make the crossing dimension the choice of a colour channel (no path
/// crosses 255 surfaces at one bounce).
const CHANNEL_CHOICE: u32 = 0xff << 24;

/// The sampler dimension of `slot` at `bounce`.
fn dimension(bounce: u32, slot: u32) -> u32 {
    bounce * BOUNCE_DIMENSIONS + slot
}

/// How next-event estimation and BSDF sampling share the light they can both find.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Strategy {
    /// Both, weighed by the power heuristic.
    #[default]
    Mis,
    /// Light sampling alone (BSDF rays count only the emission light sampling cannot reach).
    LightOnly,
    /// BSDF sampling alone (delta lights, which it cannot reach, still by their shadow rays).
    BsdfOnly,
}

impl Strategy {
    /// The strategy a user named (`mis`, `light`, `bsdf`).
    pub fn from_name(name: &str) -> Option<Strategy> {
        match name {
            "mis" => Some(Strategy::Mis),
            "light" => Some(Strategy::LightOnly),
            "bsdf" => Some(Strategy::BsdfOnly),
            _ => None,
        }
    }
}

/// What a tracer in path mode holds: the scene's emitters and how to sample them.
#[derive(Clone, Debug)]
pub struct PathMode {
    /// The emitters.
    pub lights: PathLights,
    /// How the strategies are combined.
    pub strategy: Strategy,
    /// Whether Russian roulette ends paths (off: every path runs to `max_depth`).
    pub roulette: bool,
    /// Where the paths' numbers come from.
    pub sampler: SamplerKind,
}

/// What the previous vertex of a path tells the next one's emission about how it was found.
#[derive(Clone, Copy, Debug)]
struct Previous {
    /// Where the ray left from.
    origin: Vec3,
    /// The unit normal of the BSDF's frame there (zero for the camera).
    normal: Vec3,
    /// The BSDF's density for the ray's direction (0 after a delta lobe or from the camera:
    /// then light sampling could not have found what it hits, and emission counts whole).
    pdf: f32,
}

/// The power heuristic (β = 2) weight of a strategy of density `a` against one of `b`.
fn power_heuristic(a: f32, b: f32) -> f32 {
    if a <= 0.0 {
        return 0.0;
    }
    // 1/(1 + (b/a)²): finite where a² or b² would overflow.
    let r = b / a;
    1.0 / (1.0 + r * r)
}

/// The weight of emission found by a BSDF-sampled ray (density `bsdf_pdf`; 0 for the camera's
/// ray or after a delta lobe, which light sampling cannot replace) against light sampling's
/// density `light_pdf`.
fn emission_weight(strategy: Strategy, bsdf_pdf: f32, light_pdf: f32) -> f32 {
    if bsdf_pdf <= 0.0 {
        return 1.0;
    }
    match strategy {
        Strategy::Mis => power_heuristic(bsdf_pdf, light_pdf),
        Strategy::LightOnly => 0.0,
        Strategy::BsdfOnly => 1.0,
    }
}

/// Where a shadow ray towards a sampled light goes.
fn light_target(light: &LightSample) -> LightTarget {
    match light.point {
        Some(p) => LightTarget::Point(p),
        None => LightTarget::Direction(light.wi),
    }
}

/// A shadow ray a path waits on, and the light it brings unless something blocks it.
#[derive(Clone, Copy, Debug)]
struct ShadowQuery {
    ray: Ray,
    /// The path's throughput when the light was sampled.
    throughput: Vec3,
    /// The light's share through the BSDF, unshadowed.
    unshadowed: Vec3,
}

impl ShadowQuery {
    /// What the path gains, given whether the shadow ray is blocked.
    fn light(&self, blocked: bool) -> Vec3 {
        let through = if blocked { Vec3::ZERO } else { Vec3::ONE };
        self.throughput * (self.unshadowed * through)
    }
}

/// What next-event estimation found: light to add now, or a shadow ray to trace first.
enum NextEvent {
    Now(Vec3),
    Shadow(Ray, Vec3),
}

/// The state of one path.
struct PathState {
    ray: Ray,
    hit: Option<Hit>,
    /// Whether `ray` waits for its closest hit (`hit` is not yet known).
    needs_hit: bool,
    /// The shadow ray of the last vertex's next-event estimation, not yet traced.
    shadow: Option<ShadowQuery>,
    throughput: Vec3,
    color: Vec3,
    media: Media,
    previous: Previous,
    path_length: f32,
    bounces: u32,
    crossings: u32,
    /// The colour channel the path is traced by since it met dispersive glass (`None`: all).
    channel: Option<usize>,
}

impl PathState {
    /// The path of a camera ray that hit `hit`.
    fn new(ray: &Ray, hit: &Hit) -> PathState {
        PathState {
            ray: *ray,
            hit: Some(*hit),
            needs_hit: false,
            shadow: None,
            throughput: Vec3::ONE,
            color: Vec3::ZERO,
            media: Media::AIR,
            previous: Previous {
                origin: ray.origin,
                normal: Vec3::ZERO,
                pdf: 0.0,
            },
            path_length: 0.0,
            bounces: 0,
            crossings: 0,
            channel: None,
        }
    }

    /// The camera sample of the finished path, whose first scattering vertex was `first`
    /// (distance, shading normal).
    fn sample(&self, first: Option<(f32, Vec3)>) -> Sample {
        let (depth, normal) = first.unwrap_or((f32::INFINITY, Vec3::ZERO));
        Sample {
            color: self.color,
            depth,
            normal,
        }
    }
}

impl<V: Visibility> Tracer<'_, V> {
    /// What a camera ray that hit `hit` brings back along the path drawn from `sampler`.
    pub(super) fn path_sample(
        &self,
        ray: &Ray,
        hit: &Hit,
        mode: &PathMode,
        sampler: &mut PathSampler,
        counts: &mut RayCounts,
    ) -> Sample {
        let mut state = PathState::new(ray, hit);
        let mut first = None;
        loop {
            let more = self.path_step(&mut state, mode, sampler, counts, &mut first);
            if let Some(query) = state.shadow.take() {
                state.color += query.light(self.accel.occluded(&query.ray));
            }
            if !more {
                break;
            }
            if state.needs_hit {
                state.hit = self.accel.intersect(&state.ray);
                state.needs_hit = false;
            }
        }
        state.sample(first)
    }

    /// One vertex of the path: what the ray found (emission, or the environment on a miss),
    /// light sampled there, and the next ray. False when the path ends.
    fn path_step(
        &self,
        s: &mut PathState,
        mode: &PathMode,
        sampler: &mut PathSampler,
        counts: &mut RayCounts,
        first: &mut Option<(f32, Vec3)>,
    ) -> bool {
        let t_hit = s.hit.map_or(f32::INFINITY, |h| h.t);
        if let Some((_, radiance, pdf)) =
            mode.lights
                .area_hit(self.scene, (&s.ray, s.previous.normal), t_hit)
        {
            s.color +=
                s.throughput * radiance * emission_weight(mode.strategy, s.previous.pdf, pdf);
        }
        let Some(hit) = s.hit else {
            self.path_escaped(s, mode);
            return false;
        };
        let sp = surface_point(self.scene, self.accel, &s.ray, &hit);
        let travelled = (sp.p - s.ray.origin).length();
        if let Some(absorption) = s.media.current().map(|m| m.absorption) {
            s.throughput *= (-absorption * travelled).exp();
        }
        if self.crosses(
            &sp,
            sampler,
            dimension(s.bounces, CROSSING) ^ (s.crossings << 24),
        ) {
            return self.cross(s, &sp, travelled, counts);
        }
        if first.is_none() {
            *first = Some((s.path_length + travelled, sp.shading_normal));
        }
        s.path_length += travelled;
        self.add_emission(s, &sp, hit.prim, mode);
        if s.channel.is_none() && self.disperses_at(&sp, &s.media) {
            self.choose_channel(s, sampler);
        }
        let Some((bsdf, glass)) = bsdf_at(self.scene, &sp, &s.media, s.channel) else {
            s.color += s.throughput * self.unlit_color(&sp);
            return false;
        };
        if s.bounces >= self.max_depth {
            return false;
        }
        let wo_world = -s.ray.dir.normalize_or_zero();
        let frame = if bsdf.geometric_frame() {
            Frame::around(sp.geometric_normal)
        } else {
            Frame::around(sp.shading_normal)
        };
        let wo = frame.to_local(wo_world);
        if bsdf.has_smooth_lobes() {
            match self.next_event(&sp, (&bsdf, &frame, wo), s, mode, sampler, counts) {
                NextEvent::Now(light) => s.color += s.throughput * light,
                NextEvent::Shadow(ray, unshadowed) => {
                    s.shadow = Some(ShadowQuery {
                        ray,
                        throughput: s.throughput,
                        unshadowed,
                    });
                }
            }
        }
        self.scatter(
            s,
            (&sp, &bsdf, glass),
            &frame,
            wo,
            mode.roulette,
            sampler,
            counts,
        )
    }

    /// Whether the path crosses `sp` without scattering: a single-sided glTF surface seen from
    /// behind, or a BLEND surface with probability 1 − alpha.
    fn crosses(&self, sp: &SurfacePoint, sampler: &mut PathSampler, dim: u32) -> bool {
        let material = &self.scene.materials[sp.material];
        let Some(m) = material.gltf() else {
            return false;
        };
        if self.hidden_from_behind(sp) {
            return true;
        }
        if m.alpha_mode != AlphaMode::Blend {
            return false;
        }
        sampler.get_1d(dim) >= self.blend_alpha(material, sp)
    }

    /// Whether the path meets dispersive glass at `sp` (KHR_materials_dispersion), or travels
    /// in it.
    fn disperses_at(&self, sp: &SurfacePoint, media: &Media) -> bool {
        media.disperses()
            || self.scene.materials[sp.material]
                .dielectric
                .is_some_and(|d| d.dispersion > 0.0)
    }

    /// Traces the rest of the path by one colour channel, drawn uniformly: its index varies
    /// with the channel's wavelength, and the throughput keeps that channel alone, three times
    /// over (unbiased: the mean over the three draws is the whole colour).
    fn choose_channel(&self, s: &mut PathState, sampler: &mut PathSampler) {
        let u = sampler.get_1d(dimension(s.bounces, CROSSING) ^ CHANNEL_CHOICE);
        let channel = ((u * 3.0) as usize).min(2);
        let mut keep = Vec3::ZERO;
        keep[channel] = 3.0;
        s.throughput *= keep;
        s.channel = Some(channel);
    }

    /// Continues the path's ray from just past `sp`.
    fn cross(
        &self,
        s: &mut PathState,
        sp: &SurfacePoint,
        travelled: f32,
        counts: &mut RayCounts,
    ) -> bool {
        s.crossings += 1;
        if s.crossings > MAX_CROSSINGS {
            return false;
        }
        let mut next =
            Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, s.ray.dir).leaving(sp.leaving);
        next.t_max = s.ray.t_max - s.hit.map_or(0.0, |h| h.t);
        s.path_length += travelled;
        s.ray = next;
        counts.refraction += 1;
        s.needs_hit = true;
        true
    }

    /// Adds what the environment (or background) shows a path that left the scene.
    fn path_escaped(&self, s: &mut PathState, mode: &PathMode) {
        if s.media
            .current()
            .is_some_and(|m| m.absorption != Vec3::ZERO)
        {
            return;
        }
        let d = s.ray.dir.normalize_or_zero();
        let radiance = self.escaped(&s.ray);
        // The background (no environment) is a backdrop: what cameras, mirrors and glass see
        // past the scene, lighting nothing.
        let weight = match self.scene.settings.environment {
            Some(_) => {
                let light_pdf = mode.lights.environment_pdf(self.scene, d);
                emission_weight(mode.strategy, s.previous.pdf, light_pdf)
            }
            None if s.previous.pdf > 0.0 => return,
            None => 1.0,
        };
        s.color += s.throughput * radiance * weight;
    }

    /// Adds the emission of the surface at `sp` (primitive `prim`), weighed against the light
    /// sampling that could have found it (emissive triangles; other emissive shapes only BSDF
    /// sampling finds).
    fn add_emission(&self, s: &mut PathState, sp: &SurfacePoint, prim: u32, mode: &PathMode) {
        let material = &self.scene.materials[sp.material];
        if !material.emits() {
            return;
        }
        let emitted = textures::material_emission(&self.scene.textures, material, sp.emissive_uv);
        let from = (s.previous.origin, s.previous.normal);
        let light_pdf = mode
            .lights
            .triangle_pdf(prim, from, sp.p, sp.geometric_normal);
        s.color +=
            s.throughput * emitted * emission_weight(mode.strategy, s.previous.pdf, light_pdf);
    }

    /// What an unlit glTF surface shows: its emission and base colour.
    fn unlit_color(&self, sp: &SurfacePoint) -> Vec3 {
        match &self.scene.materials[sp.material].model {
            Model::MetallicRoughness(m) => {
                m.base_color * crate::integrator::shade::base_color(self.scene, sp)
            }
            Model::Lecture => Vec3::ZERO,
        }
    }

    /// Next-event estimation at `sp`: one light drawn for it, its share through the BSDF
    /// weighed against BSDF sampling, and the shadow ray that decides whether it arrives (traced
    /// here past BLEND surfaces; otherwise left to the caller).
    fn next_event(
        &self,
        sp: &SurfacePoint,
        (bsdf, frame, wo): (&Bsdf, &Frame, Vec3),
        s: &PathState,
        mode: &PathMode,
        sampler: &mut PathSampler,
        counts: &mut RayCounts,
    ) -> NextEvent {
        // Numbers are drawn only where they are used (one light needs no choice, a point light
        // no point): the Sobol' dimensions stay where they are, the independent stream moves up.
        let Some(choice) = mode.lights.choose(sp.p, frame.normal(), || {
            sampler.get_1d(dimension(s.bounces, LIGHT_CHOICE))
        }) else {
            return NextEvent::Now(Vec3::ZERO);
        };
        let at = (sp.p, s.path_length);
        let Some(light) = mode.lights.sample(self.scene, choice, at, || {
            sampler.get_2d(dimension(s.bounces, LIGHT))
        }) else {
            return NextEvent::Now(Vec3::ZERO);
        };
        if !light.delta && mode.strategy == Strategy::BsdfOnly {
            return NextEvent::Now(Vec3::ZERO);
        }
        let wi = frame.to_local(light.wi);
        let f = bsdf.eval(wo, wi);
        let behind = light.wi.dot(sp.geometric_normal) <= 0.0;
        if f == Vec3::ZERO || behind && !bsdf.transmits() {
            return NextEvent::Now(Vec3::ZERO);
        }
        let weight = if light.delta || mode.strategy != Strategy::Mis {
            1.0
        } else {
            power_heuristic(light.pdf, bsdf.pdf(wo, wi))
        };
        let unshadowed = f * wi.z.abs() * light.radiance * (weight / light.pdf);
        if unshadowed.max_element() <= 0.0 || !self.scene.settings.shadows {
            return NextEvent::Now(unshadowed);
        }
        let smooth = !bsdf.transmits();
        let target = light_target(&light);
        let ray = shadow_ray(target, sp, smooth);
        if self.has_blend {
            return NextEvent::Now(unshadowed * self.blend_transmittance(&ray, target, counts));
        }
        counts.shadow += 1;
        NextEvent::Shadow(ray, unshadowed)
    }

    /// Draws the next direction from the BSDF, with Russian roulette; false when the path ends.
    #[allow(clippy::too_many_arguments)]
    fn scatter(
        &self,
        s: &mut PathState,
        (sp, bsdf, glass): (&SurfacePoint, &Bsdf, Option<Dielectric>),
        frame: &Frame,
        wo: Vec3,
        roulette: bool,
        sampler: &mut PathSampler,
        counts: &mut RayCounts,
    ) -> bool {
        let u_lobe = sampler.get_1d(dimension(s.bounces, LOBE));
        let u = sampler.get_2d(dimension(s.bounces, DIRECTION));
        let Some(sample) = bsdf.sample(wo, u, u_lobe) else {
            return false;
        };
        let wi = frame.to_world(sample.wi);
        let transmits = sample.lobe.contains(Lobe::TRANSMISSION);
        if transmits == (wi.dot(sp.geometric_normal) > 0.0) {
            return false;
        }
        s.throughput *= sample.weight;
        if s.bounces >= ROULETTE_START && roulette {
            let survive = s.throughput.max_element().min(1.0);
            if sampler.get_1d(dimension(s.bounces, ROULETTE)) >= survive {
                return false;
            }
            s.throughput /= survive;
        }
        if s.throughput.max_element() <= 0.0 || !s.throughput.is_finite() {
            return false;
        }
        if transmits {
            if let Some(glass) = glass {
                s.media = s.media.beyond(&glass, sp.material, sp.front_face);
            }
            counts.refraction += 1;
        } else {
            counts.reflection += 1;
        }
        s.previous = Previous {
            origin: sp.p,
            normal: frame.normal(),
            pdf: if sample.lobe.is_delta() {
                0.0
            } else {
                sample.pdf
            },
        };
        s.ray = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, wi).leaving(sp.leaving);
        s.needs_hit = true;
        s.bounces += 1;
        s.crossings = 0;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_power_heuristic_stays_finite_where_the_squares_overflow() {
        // Light sampling's density at a grazing point of a small light can pass 1e19, where a²
        // overflows f32: the textbook a²/(a² + b²) gives NaN there (it did, on the MIS test).
        let (a, b) = (4e19f32, 2e19f32);
        let naive = (a * a) / (a * a + b * b);
        assert!(naive.is_nan());
        assert!((power_heuristic(a, b) - 0.8).abs() < 1e-6);
        assert_eq!(power_heuristic(0.0, 1.0), 0.0);
        assert_eq!(power_heuristic(1.0, 0.0), 1.0);
        assert!((power_heuristic(1.0, 1.0) - 0.5).abs() < 1e-7);
    }
}
