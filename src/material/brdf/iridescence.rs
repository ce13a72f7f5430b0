//! KHR_materials_iridescence's thin-film Fresnel: a film of index `film_ior` and thickness d
//! (nm) between the outside and the base, whose two interfaces' reflections interfere (Belcour
//! and Barla 2017, in the extension's approximation: Schlick's Fresnel at both interfaces,
//! phases 0 or π, and the spectral integration done analytically in Fourier space with the
//! CIE XYZ sensitivities fitted by Gaussians, then taken to linear Rec. 709 RGB).
//!
//! ```text
//! R12 = Schlick(((η_f − η_o)/(η_f + η_o))², cos θ1),  T121 = 1 − R12
//! cos θ2 = √(1 − (η_o/η_f)²(1 − cos² θ1))              (1 for total internal reflection)
//! η_b = (1 + √(F0 + 10⁻⁴))/(1 − √(F0 + 10⁻⁴)),  R23 = Schlick(((η_b − η_f)/(η_b + η_f))², cos θ2)
//! OPD = 2·η_f·d·cos θ2,  φ = (π − φ12) + φ23       (φ12 = π where η_f < η_o; φ23 = π where η_b < η_f)
//! R123 = clamp(R12·R23, 10⁻⁵, 0.9999),  Rs = T121²·R23/(1 − R123)
//! F = max(R12 + Rs + Σ_{m=1,2} (Rs − T121)·√R123^m · 2·S(m·OPD, m·φ), 0)
//! ```
//!
//! On smooth glass the film's reflectance is mixed into the exact Fresnel
//! ([`glass_reflectance`]): the reflected ray carries it (RGB), the refracted one 1 − its largest
//! channel, as the extension's rgb_mix weighs a transmissive base.

use std::f32::consts::PI;

use glam::{Mat3, Vec3};

use super::schlick;
use crate::material::Iridescence;
use crate::material::dielectric::fresnel_reflectance;

/// CIE XYZ to linear Rec. 709 RGB (D65).
const XYZ_TO_REC709: Mat3 = Mat3::from_cols_array(&[
    3.240_454_2,
    -0.969_266,
    0.055_643_4,
    -1.537_138_5,
    1.876_010_8,
    -0.204_025_9,
    -0.498_531_4,
    0.041_556,
    1.057_225_2,
]);

/// The reflectance at normal incidence of the interface from index `incident` to
/// `transmitted`.
fn normal_reflectance(transmitted: Vec3, incident: f32) -> Vec3 {
    let r = (transmitted - Vec3::splat(incident)) / (transmitted + Vec3::splat(incident));
    r * r
}

/// The Fourier transform of the XYZ sensitivities at optical path difference `opd` (nm) with
/// phase `shift` per channel, in RGB.
fn sensitivity(opd: f32, shift: Vec3) -> Vec3 {
    let phase = 2.0 * PI * opd * 1.0e-9;
    let val = Vec3::new(5.4856e-13, 4.4201e-13, 5.2481e-13);
    let pos = Vec3::new(1.6810e+06, 1.7953e+06, 2.2084e+06);
    let var = Vec3::new(4.3278e+09, 9.3046e+09, 6.6121e+09);
    let gauss = |v: f32, p: f32, s: f32, shift: f32| {
        v * (2.0 * PI * s).sqrt() * (p * phase + shift).cos() * (-phase * phase * s).exp()
    };
    let mut xyz = Vec3::new(
        gauss(val.x, pos.x, var.x, shift.x),
        gauss(val.y, pos.y, var.y, shift.y),
        gauss(val.z, pos.z, var.z, shift.z),
    );
    xyz.x += gauss(9.7470e-14, 2.2399e+06, 4.5282e+09, shift.x);
    XYZ_TO_REC709 * (xyz / 1.0685e-7)
}

/// The thin film's Fresnel reflectance (RGB) at `cos1` from the normal (the viewer's, V·H),
/// outside index `outside_ior`, film index `film_ior`, base reflectance at normal incidence
/// `base_f0` and film thickness `thickness` (nm).
pub fn fresnel(outside_ior: f32, film_ior: f32, base_f0: Vec3, thickness: f32, cos1: f32) -> Vec3 {
    let r12 = schlick(normal_reflectance(Vec3::splat(film_ior), outside_ior), cos1).x;
    let t121 = 1.0 - r12;
    let ratio = outside_ior / film_ior;
    let cos2_sq = 1.0 - ratio * ratio * (1.0 - cos1 * cos1);
    if cos2_sq < 0.0 {
        return Vec3::ONE;
    }
    let cos2 = cos2_sq.sqrt();
    let root = (base_f0 + Vec3::splat(1e-4))
        .min(Vec3::splat(0.9999))
        .powf(0.5);
    let base_ior = (Vec3::ONE + root) / (Vec3::ONE - root);
    let r23 = schlick(normal_reflectance(base_ior, film_ior), cos2);
    let opd = 2.0 * film_ior * thickness * cos2;
    let phi12 = if film_ior < outside_ior { PI } else { 0.0 };
    let phi23 = Vec3::select(
        base_ior.cmplt(Vec3::splat(film_ior)),
        Vec3::splat(PI),
        Vec3::ZERO,
    );
    let phi = Vec3::splat(PI - phi12) + phi23;
    let r123 = (r12 * r23).clamp(Vec3::splat(1e-5), Vec3::splat(0.9999));
    let root123 = r123.powf(0.5);
    let rs = t121 * t121 * r23 / (Vec3::ONE - r123);
    let mut reflectance = Vec3::splat(r12) + rs;
    let mut cm = rs - Vec3::splat(t121);
    for m in 1..=2 {
        cm *= root123;
        let m = m as f32;
        reflectance += cm * 2.0 * sensitivity(m * opd, m * phi);
    }
    reflectance.max(Vec3::ZERO)
}

/// The reflectance of smooth glass of index `n2` seen from index `n1` at `cos_i` from its
/// normal, under `film`: the exact Fresnel mixed with the film's (over a base of the
/// interface's f0 = ((n2 − n1)/(n2 + n1))², the viewer's medium outside) by the film's factor,
/// at most 1; the exact Fresnel alone without a film and under total internal reflection.
pub fn glass_reflectance(film: Option<&Iridescence>, cos_i: f32, n1: f32, n2: f32) -> Vec3 {
    let exact = fresnel_reflectance(cos_i, n1, n2);
    match film {
        Some(f) if f.factor > 0.0 && exact < 1.0 => {
            let r = (n2 - n1) / (n2 + n1);
            let thin = fresnel(n1, f.ior, Vec3::splat(r * r), f.thickness, cos_i);
            Vec3::splat(exact).lerp(thin, f.factor).min(Vec3::ONE)
        }
        _ => Vec3::splat(exact),
    }
}
