//! The lecture's illumination model, per colour channel:
//! I = I_a·k_a + Σ_lights I_p·att · [k_d·(L·N) + k_s·(R·V)^n], with a light's term dropped where a
//! shadow ray finds it occluded. Constant, Gouraud and Phong shading differ only in where the
//! bracket is evaluated: once per face, at the vertices (then interpolated), or at the point.
//! The shadow test is a closure (how much of a light gets through), so this module never sees the
//! acceleration structure.

use glam::Vec3;

use crate::light::{Attenuation, Light, LightKind};
use crate::material::{Material, Shading};
use crate::ray::Ray;
use crate::scene::Scene;
use crate::surface::SurfacePoint;

/// Where the viewer is: the origin of the ray that found the point, and how far light has already
/// travelled to reach that origin (non-zero for reflected rays), for the 1/(r+K) attenuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewer {
    /// The ray origin.
    pub position: Vec3,
    /// Path length from the eye to `position`.
    pub path_length: f32,
}

/// Unit vector from `q` to the light and the light's distance (`None` for directional lights).
fn towards_light(light: &Light, q: Vec3) -> (Vec3, Option<f32>) {
    match light.kind {
        LightKind::Directional => (-light.direction, None),
        LightKind::Point | LightKind::Spot { .. } => {
            let d = light.position - q;
            let dist = d.length();
            (d / dist.max(f32::MIN_POSITIVE), Some(dist))
        }
    }
}

/// The per-light weights that multiply k_d and k_s at point `q` with unit normal `n`:
/// (I_p·att·(L·N), I_p·att·(R·V)^n).
fn light_weights(
    light: &Light,
    attenuation: Attenuation,
    material: &Material,
    q: Vec3,
    n: Vec3,
    viewer: &Viewer,
) -> (Vec3, Vec3) {
    let (l, light_distance) = towards_light(light, q);
    let n_dot_l = n.dot(l);
    if n_dot_l.is_nan() || n_dot_l <= 0.0 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let to_viewer = viewer.position - q;
    let viewer_distance = to_viewer.length();
    let r = viewer.path_length + viewer_distance;
    let intensity = light.intensity * light.cone_factor(-l) * attenuation.factor(r, light_distance);
    let specular = if material.has_specular() {
        let v = to_viewer / viewer_distance.max(f32::MIN_POSITIVE);
        let reflected = 2.0 * n_dot_l * n - l;
        let r_dot_v = reflected.dot(v).max(0.0);
        intensity * r_dot_v.powf(material.shininess)
    } else {
        Vec3::ZERO
    };
    (intensity * n_dot_l, specular)
}

/// The base colour factor at the point: texture × vertex colour.
pub fn base_color(scene: &Scene, sp: &SurfacePoint) -> Vec3 {
    let material = &scene.materials[sp.material];
    let texel = match (material.base_color_texture, sp.uv) {
        (Some(t), Some(uv)) => scene.textures[t].sample(uv).truncate(),
        _ => Vec3::ONE,
    };
    texel * sp.vertex_color
}

/// The shadow ray from `sp` towards `light`. Smoothly shaded triangles start it from
/// [`SurfacePoint::terminator_safe_point`].
pub fn shadow_ray(light: &Light, sp: &SurfacePoint, smooth: bool) -> Ray {
    let (p, p_error) = if smooth {
        sp.terminator_safe_point()
    } else {
        (sp.p, sp.p_error)
    };
    match light.kind {
        LightKind::Directional => Ray::spawn(p, p_error, sp.geometric_normal, -light.direction),
        LightKind::Point | LightKind::Spot { .. } => {
            Ray::spawn_to(p, p_error, sp.geometric_normal, light.position)
        }
    }
}

/// The local (direct) intensity at `sp`: ambient plus every light, each times the fraction of
/// it that reaches `sp` along its shadow ray (`light_through`: zero when occluded, one when
/// free, a colour through transparent surfaces).
pub fn shade(
    scene: &Scene,
    sp: &SurfacePoint,
    viewer: &Viewer,
    mut light_through: impl FnMut(&Ray) -> Vec3,
) -> Vec3 {
    let material = &scene.materials[sp.material];
    let base = base_color(scene, sp);
    let settings = &scene.settings;
    let mut color = settings.ambient * material.ambient * base;
    let method = match sp.face {
        Some(_) => scene.shading_of(sp.material),
        // Analytic surfaces have exact normals everywhere: every method is Phong there.
        None => Shading::Phong,
    };
    let kd = material.diffuse * base;
    let (ks, _) = material.tinted_specular_and_reflectivity(base);
    for light in &scene.lights {
        let (diffuse, specular) = match (method, sp.face) {
            (Shading::Flat, Some(face)) => {
                let centroid =
                    (face.positions[0] + face.positions[1] + face.positions[2]) * (1.0 / 3.0);
                let n = sp.geometric_normal;
                light_weights(light, settings.attenuation, material, centroid, n, viewer)
            }
            (Shading::Gouraud, Some(face)) => {
                let mut d = Vec3::ZERO;
                let mut s = Vec3::ZERO;
                for k in 0..3 {
                    let (dk, sk) = light_weights(
                        light,
                        settings.attenuation,
                        material,
                        face.positions[k],
                        face.normals[k],
                        viewer,
                    );
                    d += dk * face.bary[k];
                    s += sk * face.bary[k];
                }
                (d, s)
            }
            _ => light_weights(
                light,
                settings.attenuation,
                material,
                sp.p,
                sp.shading_normal,
                viewer,
            ),
        };
        let contribution = kd * diffuse + ks * specular;
        if contribution.max_element() <= 0.0 {
            continue;
        }
        if settings.shadows && light.casts_shadows {
            let through = light_through(&shadow_ray(light, sp, method != Shading::Flat));
            if through == Vec3::ZERO {
                continue;
            }
            if through != Vec3::ONE {
                color += contribution * through;
                continue;
            }
        }
        color += contribution;
    }
    color
}
