//! Local (direct) shading. TOML materials use the lecture's illumination model, per colour channel:
//! I = I_a·k_a + Σ_lights I_p·att · [k_d·(L·N) + k_s·(R·V)^n], with a light's term dropped where a
//! shadow ray finds it occluded. Constant, Gouraud and Phong shading differ only in where the
//! bracket is evaluated: once per face, at the vertices (then interpolated), or at the point.
//! glTF materials use the spec's BRDF ([`crate::material::brdf`]) at every hit: L = E + Σ f·π·I_p·att·(N·L),
//! π·I_p being the light's candela (or lux). The shadow test is a closure (how much of a light
//! gets through), so this module never sees the acceleration structure.

use std::f32::consts::PI;

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::surface::SurfacePoint;
use crate::light::{Attenuation, Light, LightKind};
use crate::material::brdf;
use crate::material::brdf::layered::{self, Normals};
use crate::material::textures::{self, MapCoordinates};
use crate::material::{Dielectric, Iridescence, Material, MetallicRoughness, Model, Shading};
use crate::sampler::PixelRng;
use crate::scene::Scene;

/// Where the viewer is: the origin of the ray that found the point, and how far light has already
/// travelled to reach that origin (non-zero for reflected rays), for the 1/(r+K) attenuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewer {
    /// The ray origin.
    pub position: Vec3,
    /// Path length from the eye to `position`.
    pub path_length: f32,
}

/// Where a light's shadow ray goes: to a point (point, spot and area lights), or off to infinity
/// along a unit direction (directional lights).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightTarget {
    /// A point of the light, world space.
    Point(Vec3),
    /// The unit direction towards a light infinitely far away.
    Direction(Vec3),
}

impl LightTarget {
    /// Where `light`'s shadow rays go (an area light's centre, for the precision checks; its
    /// shading uses [`crate::light::area::AreaLight::for_each_point`]).
    pub fn of(light: &Light) -> LightTarget {
        match light.kind {
            LightKind::Directional => LightTarget::Direction(-light.direction),
            _ => LightTarget::Point(light.position),
        }
    }

    /// Unit vector from `q` to the target and its distance (`None` for a direction).
    fn from(self, q: Vec3) -> (Vec3, Option<f32>) {
        match self {
            LightTarget::Direction(l) => (l, None),
            LightTarget::Point(p) => {
                let d = p - q;
                let dist = d.length();
                (d / dist.max(f32::MIN_POSITIVE), Some(dist))
            }
        }
    }
}

/// One point or directional source as the model sees it: a light (for its cone), where it is
/// and its I_p (an area light is many of these).
#[derive(Clone, Copy)]
struct Emitter<'a> {
    light: &'a Light,
    target: LightTarget,
    intensity: Vec3,
}

/// A point the lecture's bracket is evaluated at, with what it needs of the viewer, computed
/// once per hit rather than once per light: the unit normal `n`, the unit vector `v` towards
/// the viewer and the path length `r` from the eye (for the 1/(r+K) attenuation).
#[derive(Clone, Copy)]
struct Evaluated {
    q: Vec3,
    n: Vec3,
    v: Vec3,
    r: f32,
}

impl Evaluated {
    fn new(q: Vec3, n: Vec3, viewer: &Viewer) -> Evaluated {
        let to_viewer = viewer.position - q;
        let viewer_distance = to_viewer.length();
        Evaluated {
            q,
            n,
            v: to_viewer / viewer_distance.max(f32::MIN_POSITIVE),
            r: viewer.path_length + viewer_distance,
        }
    }
}

/// Where a shading method evaluates the bracket: at one point (constant shading: the face's
/// centroid; Phong: the hit), or at the three vertices, blended by the barycentrics (Gouraud).
enum Bracket {
    At(Evaluated),
    Vertices([Evaluated; 3], [f32; 3]),
}

/// The per-light weights that multiply k_d and k_s at `at`:
/// (I_p·att·(L·N), I_p·att·(R·V)^n).
fn light_weights(
    emitter: &Emitter,
    attenuation: Attenuation,
    material: &Material,
    at: &Evaluated,
) -> (Vec3, Vec3) {
    let (l, light_distance) = emitter.target.from(at.q);
    let n = at.n;
    let n_dot_l = n.dot(l);
    if n_dot_l.is_nan() || n_dot_l <= 0.0 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let intensity = emitter.intensity
        * emitter.light.cone_factor(-l)
        * attenuation.factor(at.r, light_distance);
    let specular = if material.has_specular() {
        let reflected = 2.0 * n_dot_l * n - l;
        let r_dot_v = reflected.dot(at.v).max(0.0);
        // 0^n = 0 for n > 0: the power is only worth computing where R·V is positive.
        let power = if r_dot_v > 0.0 || material.shininess <= 0.0 || material.shininess.is_nan() {
            r_dot_v.powf(material.shininess)
        } else {
            0.0
        };
        intensity * power
    } else {
        Vec3::ZERO
    };
    (intensity * n_dot_l, specular)
}

/// The base colour factor at the point: texture × vertex colour.
pub fn base_color(scene: &Scene, sp: &SurfacePoint) -> Vec3 {
    let change = sp.footprint.map(|f| (f.duv_dx, f.duv_dy));
    textures::base_color(
        &scene.textures,
        &scene.materials[sp.material],
        sp.uv,
        change,
    ) * sp.vertex_color
}

/// A glTF material's parameters at `sp`: `m` with its textures read there, and its anisotropy's
/// direction in world space (the tangent-space direction in the point's tangent frame).
pub fn parameters_at(scene: &Scene, sp: &SurfacePoint, m: &MetallicRoughness) -> MetallicRoughness {
    let mut at = textures::parameters_at(&scene.textures, m, map_coordinates(sp));
    if let Some(a) = &mut at.anisotropy {
        a.direction = sp.tangent_direction(a.rotation);
    }
    at
}

/// Where `sp` reads its material's per-hit maps.
fn map_coordinates(sp: &SurfacePoint) -> MapCoordinates<'_> {
    MapCoordinates {
        uvs: &sp.map_uvs,
        changes: sp.footprint.as_ref().map(|f| &f.map_duv),
    }
}

/// The transparent medium at `sp`, if its material has one: a glTF material's transmission
/// colour, base × the share transmitted, is per texel where a metallic-roughness or
/// transmission texture varies the share.
pub fn glass_at(scene: &Scene, sp: &SurfacePoint) -> Option<Dielectric> {
    let material = &scene.materials[sp.material];
    let glass = material.dielectric?;
    let Some(m) = material.gltf() else {
        return Some(glass);
    };
    if m.maps.metallic_roughness.is_none() && m.maps.transmission.is_none() {
        return Some(glass);
    }
    let share = parameters_at(scene, sp, m).transmission;
    Some(Dielectric {
        transmission: m.base_color.clamp(Vec3::ZERO, Vec3::ONE) * share,
        ..glass
    })
}

/// The thin film (KHR_materials_iridescence) over the `glass` at `sp`, read at the point: seen
/// from outside (the front face), or from either side of a thin wall; `None` from inside a
/// volume and without a film.
pub fn film_at(scene: &Scene, sp: &SurfacePoint, glass: &Dielectric) -> Option<Iridescence> {
    let m = scene.materials[sp.material].gltf()?;
    m.iridescence?;
    if !(sp.front_face || glass.thin_walled) {
        return None;
    }
    parameters_at(scene, sp, m).iridescence
}

/// The shadow ray from `sp` towards `target`, skipping the triangle it leaves. Smoothly shaded
/// triangles start it from [`SurfacePoint::terminator_safe_point`] (from which a ray towards
/// the face's back may cross the face: that one tests it).
pub fn shadow_ray(target: LightTarget, sp: &SurfacePoint, smooth: bool) -> Ray {
    let (p, p_error) = if smooth {
        sp.terminator_safe_point()
    } else {
        (sp.p, sp.p_error)
    };
    let ray = match target {
        LightTarget::Direction(l) => Ray::spawn(p, p_error, sp.geometric_normal, l),
        LightTarget::Point(q) => Ray::spawn_to(p, p_error, sp.geometric_normal, q),
    };
    // From the lifted point a ray towards the back of the face may cross the face itself.
    if !smooth || ray.dir.dot(sp.geometric_normal) > 0.0 {
        ray.leaving(sp.leaving)
    } else {
        ray
    }
}

/// What a shading point's occlusion ray is for (they are counted apart).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Occlusion {
    /// A shadow ray towards a light (or a point of an area light).
    Light,
    /// A ray towards the environment.
    Environment,
}

/// What a light's unshadowed `contribution` adds at `sp` once its shadow ray has been traced
/// (`smooth`: from the terminator-safe point): nothing when occluded, the contribution times the
/// colour that gets through.
fn unshadowed(
    scene: &Scene,
    emitter: &Emitter,
    contribution: Vec3,
    sp: &SurfacePoint,
    smooth: bool,
    light_through: &mut impl FnMut(&Ray, Occlusion) -> Vec3,
) -> Option<Vec3> {
    if contribution.max_element() <= 0.0 {
        return None;
    }
    if scene.settings.shadows && emitter.light.casts_shadows {
        let shadow = shadow_ray(emitter.target, sp, smooth);
        let through = light_through(&shadow, Occlusion::Light);
        if through == Vec3::ZERO {
            return None;
        }
        if through != Vec3::ONE {
            return Some(contribution * through);
        }
    }
    Some(contribution)
}

/// Calls `each` for every point or directional emitter lighting `sp`: each punctual light, and
/// the points an area light is sampled by (drawn from `rng`).
fn for_each_emitter(
    scene: &Scene,
    sp: &SurfacePoint,
    rng: &mut PixelRng,
    mut each: impl FnMut(&Emitter),
) {
    for light in &scene.lights {
        match light.kind {
            LightKind::Area(area) => {
                area.for_each_point(light.position, light.intensity, sp.p, rng, |p, i_p| {
                    each(&Emitter {
                        light,
                        target: LightTarget::Point(p),
                        intensity: i_p,
                    })
                });
            }
            _ => each(&Emitter {
                light,
                target: LightTarget::of(light),
                intensity: light.intensity,
            }),
        }
    }
}

/// The environment's light (1/π)∫L·cos over the hemisphere of `n` at `sp`, sampled from `rng`,
/// each direction's share times what gets through its occlusion ray.
fn environment_light(
    scene: &Scene,
    sp: &SurfacePoint,
    n: Vec3,
    smooth: bool,
    rng: &mut PixelRng,
    light_through: &mut impl FnMut(&Ray, Occlusion) -> Vec3,
) -> Vec3 {
    let settings = &scene.settings;
    let mut seen = Vec3::ZERO;
    if let Some(environment) = &settings.environment {
        environment.for_each_sample(n, rng, |sample| {
            let through = if settings.shadows {
                let ray = shadow_ray(LightTarget::Direction(sample.direction), sp, smooth);
                light_through(&ray, Occlusion::Environment)
            } else {
                Vec3::ONE
            };
            seen += sample.radiance * through;
        });
    }
    seen
}

/// The local intensity at `sp` of a glTF material `m`: its emission (under its clear coat),
/// the ambient term as an unoccluded uniform radiance (the diffuse albedo plus the mirror's
/// Fresnel weight, under the layers), every light through the spec's BRDF and its layers, and
/// the environment on the diffuse and sheen lobes; the occlusion map darkens the ambient term
/// and the environment, never a light.
fn shade_metallic_roughness(
    scene: &Scene,
    sp: &SurfacePoint,
    m: &MetallicRoughness,
    viewer: &Viewer,
    rng: &mut PixelRng,
    mut light_through: impl FnMut(&Ray, Occlusion) -> Vec3,
) -> Vec3 {
    let base = m.base_color * base_color(scene, sp);
    let mut color = textures::emission(
        &scene.textures,
        m,
        sp.emissive_uv,
        sp.footprint.map(|f| (f.emissive_duv_dx, f.emissive_duv_dy)),
    );
    if m.unlit {
        return color + base;
    }
    let m = &parameters_at(scene, sp, m);
    let occlusion = textures::occlusion(&scene.textures, m, map_coordinates(sp));
    let settings = &scene.settings;
    let n = sp.shading_normal;
    let normals = Normals {
        base: n,
        coat: sp.coat_normal,
    };
    let to_viewer = viewer.position - sp.p;
    let viewer_distance = to_viewer.length();
    let v = to_viewer / viewer_distance.max(f32::MIN_POSITIVE);
    let r = viewer.path_length + viewer_distance;
    if m.layers.clearcoat > 0.0 {
        color *= layered::emission_scale(&m.layers, sp.coat_normal, v);
    }
    // KHR_materials_diffuse_transmission: what the far side's light brings through.
    let mut through = brdf::transmission_albedo(m, n.dot(v).max(0.0));
    if through != Vec3::ZERO {
        through *= layered::transmission_scale(&m.layers, normals, v);
    }
    if settings.ambient != Vec3::ZERO {
        let albedo = layered::ambient_albedo(m, base, normals, v) + through;
        color += settings.ambient * albedo * occlusion;
    }
    for_each_emitter(scene, sp, rng, |emitter| {
        let (l, light_distance) = emitter.target.from(sp.p);
        let n_dot_l = n.dot(l);
        let behind = n_dot_l <= 0.0 && through != Vec3::ZERO;
        if n_dot_l.is_nan() || n_dot_l <= 0.0 && !behind {
            return;
        }
        // π·I_p is the light's own intensity (candela, or lux): f·I·cos/d² exactly.
        let intensity = emitter.intensity
            * PI
            * emitter.light.cone_factor(-l)
            * settings.attenuation.factor(r, light_distance);
        let contribution = if behind {
            layered::evaluate_transmission(m, normals, v, l) * intensity * -n_dot_l
        } else {
            layered::evaluate(m, base, normals, v, l) * intensity * n_dot_l
        };
        let smooth = !behind;
        if let Some(c) = unshadowed(scene, emitter, contribution, sp, smooth, &mut light_through) {
            color += c;
        }
    });
    let diffuse = layered::environment_albedo(m, base, normals, v);
    if diffuse.max_element() > 0.0 {
        color +=
            diffuse * occlusion * environment_light(scene, sp, n, true, rng, &mut light_through);
    }
    if through.max_element() > 0.0 {
        color +=
            through * occlusion * environment_light(scene, sp, -n, false, rng, &mut light_through);
    }
    color
}

/// The local (direct) intensity at `sp`: ambient plus every light, each times the fraction of
/// it that reaches `sp` along its shadow ray (`light_through`: zero when occluded, one when
/// free, a colour through transparent surfaces), plus the environment's light on the diffuse
/// term. Area lights and the environment are sampled by numbers drawn from `rng` (the camera
/// sample's generator).
pub fn shade(
    scene: &Scene,
    sp: &SurfacePoint,
    viewer: &Viewer,
    rng: &mut PixelRng,
    mut light_through: impl FnMut(&Ray, Occlusion) -> Vec3,
) -> Vec3 {
    let material = &scene.materials[sp.material];
    if let Model::MetallicRoughness(m) = &material.model {
        return shade_metallic_roughness(scene, sp, m, viewer, rng, light_through);
    }
    let base = base_color(scene, sp);
    let settings = &scene.settings;
    let mut color = material.emission + settings.ambient * material.ambient * base;
    let method = match sp.face {
        Some(_) => scene.shading_of(sp.material),
        // Analytic surfaces have exact normals everywhere: every method is Phong there.
        None => Shading::Phong,
    };
    let kd = material.diffuse * base;
    let ks = material.specular;
    // Where the bracket is evaluated: the face's centroid, its vertices, or the point.
    let bracket = match (method, sp.face) {
        (Shading::Flat, Some(face)) => {
            let centroid =
                (face.positions[0] + face.positions[1] + face.positions[2]) * (1.0 / 3.0);
            Bracket::At(Evaluated::new(centroid, sp.geometric_normal, viewer))
        }
        (Shading::Gouraud, Some(face)) => Bracket::Vertices(
            [0, 1, 2].map(|k| Evaluated::new(face.positions[k], face.normals[k], viewer)),
            face.bary,
        ),
        _ => Bracket::At(Evaluated::new(sp.p, sp.shading_normal, viewer)),
    };
    for_each_emitter(scene, sp, rng, |emitter| {
        let weights = |at: &Evaluated| light_weights(emitter, settings.attenuation, material, at);
        let (diffuse, specular) = match &bracket {
            Bracket::At(at) => weights(at),
            Bracket::Vertices(vertices, bary) => {
                let mut d = Vec3::ZERO;
                let mut s = Vec3::ZERO;
                for (at, &b) in vertices.iter().zip(bary) {
                    let (dk, sk) = weights(at);
                    d += dk * b;
                    s += sk * b;
                }
                (d, s)
            }
        };
        let contribution = kd * diffuse + ks * specular;
        let smooth = method != Shading::Flat;
        if let Some(c) = unshadowed(scene, emitter, contribution, sp, smooth, &mut light_through) {
            color += c;
        }
    });
    if settings.environment.is_some() && kd.max_element() > 0.0 {
        let smooth = method != Shading::Flat;
        let n = if smooth {
            sp.shading_normal
        } else {
            sp.geometric_normal
        };
        color += kd * environment_light(scene, sp, n, smooth, rng, &mut light_through);
    }
    color
}
