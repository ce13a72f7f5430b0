//! glTF 2.0's metallic-roughness BRDF (Appendix B) with KHR_materials_specular and _ior: GGX D, the separable Smith V, Schlick Fresnel, fresnel_mix and conductor_fresnel.
//!
//! ```text
//! f = mix(dielectric, metal, metallic)
//! dielectric = (1 − s·max(F_d))·(1 − transmission)·base/π + s·F_d·D·V
//! metal      = F_m·D·V
//! F_d = f0_d + (1 − f0_d)(1 − |V·H|)⁵,  f0_d = min(((ior − 1)/(ior + 1))²·specularColor, 1)
//! F_m = base + (1 − base)(1 − |V·H|)⁵
//! D = α²·χ⁺(N·H) / (π((N·H)²(α² − 1) + 1)²),  α = roughness²
//! V = χ⁺(H·L)/(|N·L| + √(α² + (1 − α²)(N·L)²)) · χ⁺(H·V)/(|N·V| + √(α² + (1 − α²)(N·V)²))
//! ```
//!
//! s is specularFactor (1 without the extension, where f0_d = 0.04 and max(F_d) = F_d: the core
//! spec's fresnel_mix). A smooth surface's (roughness 0) D is a delta: α is kept at least
//! [`MIN_ALPHA`] for point lights, whose reflection of a delta lobe would otherwise be nothing.
//!
//! KHR_materials_diffuse_transmission moves the share `factor` of the diffuse base to a
//! Lambertian transmitter of its colour ([`evaluate_transmission`]), the Fresnel weighting kept.
//!
//! KHR_materials_anisotropy replaces D·V by its stretched lobe ([`anisotropy`]);
//! KHR_materials_iridescence mixes its thin film's Fresnel into F_d and F_m by its factor k
//! ([`iridescence`]): s·F_d becomes mix(s·F_d, F_film(s·f0_d), k) and F_m mix(F_m,
//! F_film(base), k), both at V·H, and max(s·F_d) the largest channel of the mix.
//!
//! The folder: this base BRDF here, its anisotropic lobe, the layers glTF's extensions put over
//! it — the clear coat ([`clearcoat`]) and the sheen ([`sheen`]) — and the layering formula that
//! stacks them ([`layered`]).

pub mod anisotropy;
pub mod clearcoat;
pub mod iridescence;
pub mod layered;
pub mod sheen;

use std::f32::consts::PI;

use glam::Vec3;

use crate::material::MetallicRoughness;
use crate::material::glossy::MIRROR_ROUGHNESS;

/// The smallest α the lobe is evaluated with (roughness 0.01): D stays finite for point lights.
pub const MIN_ALPHA: f32 = 1e-4;

/// Whether `m`'s specular lobe is a mirror (a delta): roughness at most [`MIRROR_ROUGHNESS`]
/// and, with KHR_materials_anisotropy, its stretched width α_t at most MIRROR_ROUGHNESS².
pub fn is_mirror(m: &MetallicRoughness) -> bool {
    let smooth = m.roughness <= MIRROR_ROUGHNESS;
    match &m.anisotropy {
        None => smooth,
        Some(a) => {
            smooth && anisotropy::widths(m.roughness, a).x <= MIRROR_ROUGHNESS * MIRROR_ROUGHNESS
        }
    }
}

/// Schlick's Fresnel from f0 towards 1 at `cos` (= |V·H|).
pub fn schlick(f0: Vec3, cos: f32) -> Vec3 {
    let m = (1.0 - cos.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    f0 + (Vec3::ONE - f0) * (m2 * m2 * m)
}

/// The dielectric's f0: ((ior − 1)/(ior + 1))² tinted by the specular colour, at most 1.
pub fn dielectric_f0(m: &MetallicRoughness) -> Vec3 {
    let r = (m.ior - 1.0) / (m.ior + 1.0);
    (r * r * m.specular_color).min(Vec3::ONE)
}

/// GGX D of the half vector at `n_dot_h` from the normal.
pub fn distribution(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// The visibility term V = G/(4|N·L||N·V|) of the separable Smith G, as the spec writes it.
pub fn visibility(n_dot_l: f32, n_dot_v: f32, h_dot_l: f32, h_dot_v: f32, alpha: f32) -> f32 {
    if h_dot_l <= 0.0 || h_dot_v <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let one = |c: f32| 1.0 / (c.abs() + (a2 + (1.0 - a2) * c * c).sqrt());
    one(n_dot_l) * one(n_dot_v)
}

/// The BRDF f(v, l) (per steradian) at a point of base colour `base` (factor × texture × vertex
/// colour), unit normal `n`, unit directions `v` to the viewer and `l` to the light; zero where
/// either lies below the surface.
pub fn evaluate(m: &MetallicRoughness, base: Vec3, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
    let n_dot_l = n.dot(l);
    let n_dot_v = n.dot(v);
    if n_dot_l.is_nan() || n_dot_l <= 0.0 || n_dot_v.is_nan() || n_dot_v <= 0.0 {
        return Vec3::ZERO;
    }
    let h = (v + l).normalize_or(n);
    let v_dot_h = v.dot(h);
    let specular = match &m.anisotropy {
        Some(a) => {
            let t = anisotropy::direction(a, n);
            anisotropy::lobe(anisotropy::widths(m.roughness, a), n, t, (v, l, h))
        }
        None => {
            let alpha = (m.roughness * m.roughness).max(MIN_ALPHA);
            distribution(n.dot(h), alpha) * visibility(n_dot_l, n_dot_v, l.dot(h), v_dot_h, alpha)
        }
    };
    let diffuse = base * (diffuse_share(m) / PI);
    let mut f = Vec3::ZERO;
    if m.metallic < 1.0 {
        let dielectric = match &m.iridescence {
            None => {
                let fr = schlick(dielectric_f0(m), v_dot_h);
                (1.0 - m.specular * fr.max_element()) * diffuse + m.specular * fr * specular
            }
            Some(_) => {
                let weight = dielectric_fresnel(m, v_dot_h);
                (1.0 - weight.max_element()) * diffuse + weight * specular
            }
        };
        f += (1.0 - m.metallic) * dielectric;
    }
    if m.metallic > 0.0 {
        f += m.metallic * conductor_fresnel(m, base, v_dot_h) * specular;
    }
    f
}

/// The dielectric's specular weight s·F_d at `cos` (= |V·H|), the film's mixed in by its
/// factor where the material is iridescent.
pub fn dielectric_fresnel(m: &MetallicRoughness, cos: f32) -> Vec3 {
    let weight = m.specular * schlick(dielectric_f0(m), cos);
    match &m.iridescence {
        Some(i) if i.factor > 0.0 => {
            let film = iridescence::fresnel(
                1.0,
                i.ior,
                m.specular * dielectric_f0(m),
                i.thickness,
                cos.abs(),
            );
            weight.lerp(film, i.factor)
        }
        _ => weight,
    }
}

/// The metal's Fresnel F_m at `cos` (= |V·H|) for base colour `base`, the film's mixed in by
/// its factor where the material is iridescent.
pub fn conductor_fresnel(m: &MetallicRoughness, base: Vec3, cos: f32) -> Vec3 {
    let fresnel = schlick(base, cos);
    match &m.iridescence {
        Some(i) if i.factor > 0.0 => {
            let film = iridescence::fresnel(1.0, i.ior, base, i.thickness, cos.abs());
            fresnel.lerp(film, i.factor)
        }
        _ => fresnel,
    }
}

/// The diffuse part of [`evaluate`] alone (its Fresnel layer taken at the half vector): what a
/// smooth surface, whose specular lobe is a delta, scatters besides its mirror image.
pub fn evaluate_diffuse(m: &MetallicRoughness, base: Vec3, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
    let n_dot_l = n.dot(l);
    let n_dot_v = n.dot(v);
    if n_dot_l.is_nan() || n_dot_l <= 0.0 || n_dot_v.is_nan() || n_dot_v <= 0.0 {
        return Vec3::ZERO;
    }
    let v_dot_h = v.dot((v + l).normalize_or(n));
    let fr = dielectric_fresnel(m, v_dot_h).max_element();
    (1.0 - m.metallic) * (1.0 - fr) * diffuse_share(m) / PI * base
}

/// What multiplies the light a smooth surface mirrors towards a viewer at `n_dot_v` from its
/// normal (H = N): the mix of the dielectric's s·F_d and the metal's F_m.
pub fn mirror_weight(m: &MetallicRoughness, base: Vec3, n_dot_v: f32) -> Vec3 {
    if m.iridescence.is_some() {
        return (1.0 - m.metallic) * dielectric_fresnel(m, n_dot_v)
            + m.metallic * conductor_fresnel(m, base, n_dot_v);
    }
    (1.0 - m.metallic) * m.specular * schlick(dielectric_f0(m), n_dot_v)
        + m.metallic * schlick(base, n_dot_v)
}

/// The diffuse share of light from all around (an environment, an ambient term) at a viewer at
/// `n_dot_v`: (1 − metallic)(1 − s·max F_d(N·V))(1 − transmission)·base, the diffuse lobe's
/// albedo with the Fresnel of its layer taken at H = N (exact for a smooth surface, an
/// approximation for a rough one).
pub fn diffuse_albedo(m: &MetallicRoughness, base: Vec3, n_dot_v: f32) -> Vec3 {
    let fr = dielectric_fresnel(m, n_dot_v).max_element();
    (1.0 - m.metallic) * (1.0 - fr) * diffuse_share(m) * base
}

/// The share of the diffuse base that is reflected: what KHR_materials_transmission leaves of
/// it, less KHR_materials_diffuse_transmission's factor.
fn diffuse_share(m: &MetallicRoughness) -> f32 {
    let through = m.diffuse_transmission.map_or(0.0, |d| d.factor);
    (1.0 - m.transmission) * (1.0 - through)
}

/// What KHR_materials_diffuse_transmission passes through the surface, per steradian, from a
/// light `l` on the other side of the unit normal `n` from the viewer `v`:
/// (1 − metallic)(1 − s·max F_d)(1 − transmission)·factor·colour/π, the Fresnel weight taken at
/// the half vector of `v` and `l` mirrored to the viewer's side (the layer the light crosses
/// is the specular one above the base). Zero without the extension or with both on one side.
pub fn evaluate_transmission(m: &MetallicRoughness, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
    let Some(d) = m.diffuse_transmission else {
        return Vec3::ZERO;
    };
    let (n_dot_v, n_dot_l) = (n.dot(v), n.dot(l));
    if n_dot_v.is_nan() || n_dot_v <= 0.0 || n_dot_l.is_nan() || n_dot_l >= 0.0 {
        return Vec3::ZERO;
    }
    let mirrored = l - 2.0 * n_dot_l * n;
    let v_dot_h = v.dot((v + mirrored).normalize_or(n));
    let fr = dielectric_fresnel(m, v_dot_h).max_element();
    (1.0 - m.metallic) * (1.0 - fr) * (1.0 - m.transmission) * d.factor / PI * d.color
}

/// The share of light from all around the far side that KHR_materials_diffuse_transmission
/// passes to a viewer at `n_dot_v` (the Fresnel weight at H = N, as [`diffuse_albedo`] takes
/// it).
pub fn transmission_albedo(m: &MetallicRoughness, n_dot_v: f32) -> Vec3 {
    let Some(d) = m.diffuse_transmission else {
        return Vec3::ZERO;
    };
    let fr = dielectric_fresnel(m, n_dot_v).max_element();
    (1.0 - m.metallic) * (1.0 - fr) * (1.0 - m.transmission) * d.factor * d.color
}
