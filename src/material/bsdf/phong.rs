//! The lecture's TOML materials as a physically based BRDF: the modified Phong model of
//! Lafortune and Willems (1994), f = k_d/π + k_s·(n + 2)/(2π)·cosⁿα (α the angle between the
//! light's direction and the viewer's mirrored about the normal), which conserves energy while
//! k_d + k_s ≤ 1, plus k_r as a delta mirror lobe, or, where the material's roughness is above
//! [`MIRROR_ROUGHNESS`], as the GGX lobe the Whitted tracer's glossy rays sample (f = k_r·D·G1(o)·
//! G1(i)/(4 cos θ_o cos θ_i): k_r stands for the Fresnel term). Each lobe is sampled by its own
//! shape — cosine for the diffuse one, cosⁿα about the mirror direction for the specular one, the
//! GGX normals visible from the viewer for the glossy k_r — chosen in proportion to its colour's
//! luminance. The lecture's ambient k_a has no part here: it stood
//! in for the light that bounces, which the path integrator now carries itself.

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use crate::material::bsdf::{
    BsdfSample, Frame, Lobe, cosine_hemisphere, luminance, mirror, reflected,
};
use crate::material::glossy::{
    MIRROR_ROUGHNESS, ggx_distribution, sample_visible_normal, smith_masking,
};

/// The modified Phong BRDF with a mirror lobe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModifiedPhong {
    /// k_d (times any texture).
    pub diffuse: Vec3,
    /// k_s.
    pub specular: Vec3,
    /// The exponent n.
    pub shininess: f32,
    /// k_r, the mirror (or glossy) lobe's colour.
    pub reflectivity: Vec3,
    /// Perceptual roughness of the k_r lobe (GGX α = roughness²); at most [`MIRROR_ROUGHNESS`]
    /// a delta mirror.
    pub roughness: f32,
}

/// The probabilities of choosing the diffuse, specular and mirror lobes.
struct Choice {
    diffuse: f32,
    specular: f32,
    mirror: f32,
}

impl ModifiedPhong {
    fn choice(&self) -> Option<Choice> {
        let weights =
            [self.diffuse, self.specular, self.reflectivity].map(|c| luminance(c).max(0.0));
        let sum: f32 = weights.iter().sum();
        (sum > 0.0).then(|| Choice {
            diffuse: weights[0] / sum,
            specular: weights[1] / sum,
            mirror: weights[2] / sum,
        })
    }

    /// cosⁿα of `wi` against the mirror direction of `wo`, zero behind it.
    fn lobe_cos_power(&self, wo: Vec3, wi: Vec3) -> f32 {
        let cos = mirror(wo).dot(wi);
        if cos <= 0.0 {
            0.0
        } else {
            cos.powf(self.shininess)
        }
    }

    /// The GGX width of a glossy k_r lobe; `None` for a mirror.
    fn glossy_alpha(&self) -> Option<f32> {
        (self.roughness > MIRROR_ROUGHNESS).then_some(self.roughness * self.roughness)
    }

    /// D·G1(o)·G1(i)/(4 cos θ_o cos θ_i) of the glossy k_r lobe (both directions above).
    fn glossy_lobe(alpha: f32, wo: Vec3, wi: Vec3) -> f32 {
        let h = (wo + wi).normalize_or_zero();
        ggx_distribution(h.z, alpha) * smith_masking(wo.z, alpha) * smith_masking(wi.z, alpha)
            / (4.0 * wo.z * wi.z)
    }

    /// f of the diffuse, specular and glossy k_r lobes.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let norm = (self.shininess + 2.0) / TAU;
        let f = self.diffuse * FRAC_1_PI + self.specular * (norm * self.lobe_cos_power(wo, wi));
        match self.glossy_alpha() {
            Some(alpha) => f + self.reflectivity * Self::glossy_lobe(alpha, wo, wi),
            None => f,
        }
    }

    /// The density of the diffuse and specular lobes' sampling, mixed by their choice.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(choice) = self.choice() else {
            return 0.0;
        };
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let lobe = (self.shininess + 1.0) / TAU * self.lobe_cos_power(wo, wi);
        let pdf = choice.diffuse * wi.z * FRAC_1_PI + choice.specular * lobe;
        match self.glossy_alpha() {
            // The visible normals' density of the reflected direction: G1(o)·D(h)/(4 cos θ_o).
            Some(alpha) => {
                let h = (wo + wi).normalize_or_zero();
                let glossy =
                    smith_masking(wo.z, alpha) * ggx_distribution(h.z, alpha) / (4.0 * wo.z);
                pdf + choice.mirror * glossy
            }
            None => pdf,
        }
    }

    /// A direction from one lobe chosen by `u_lobe`, weighted against the mixed density (the
    /// mirror lobe by its choice alone).
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        let choice = self.choice()?;
        if wo.z <= 0.0 {
            return None;
        }
        let kr = u_lobe >= choice.diffuse + choice.specular;
        if kr && self.glossy_alpha().is_none() {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: self.reflectivity / choice.mirror,
                pdf: choice.mirror,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            });
        }
        let (wi, lobe) = match self.glossy_alpha() {
            Some(alpha) if kr => {
                let h = sample_visible_normal(wo, alpha, u);
                (2.0 * wo.dot(h) * h - wo, Lobe::GLOSSY)
            }
            _ if u_lobe < choice.diffuse => (cosine_hemisphere(u), Lobe::DIFFUSE),
            _ => (self.sample_lobe(wo, u), Lobe::GLOSSY),
        };
        reflected(wi, self.eval(wo, wi), self.pdf(wo, wi), lobe)
    }

    /// A direction distributed as cosⁿα about the mirror direction of `wo`.
    fn sample_lobe(&self, wo: Vec3, u: Vec2) -> Vec3 {
        let cos = u.x.powf(1.0 / (self.shininess + 1.0));
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let phi = TAU * u.y;
        let around = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
        Frame::around(mirror(wo)).to_world(around)
    }
}
