//! The lecture's TOML materials as a physically based BRDF: the modified Phong model of
//! Lafortune and Willems (1994), f = k_d/π + k_s·(n + 2)/(2π)·cosⁿα (α the angle between the
//! light's direction and the viewer's mirrored about the normal), which conserves energy while
//! k_d + k_s ≤ 1, plus k_r as a delta mirror lobe. Each lobe is sampled by its own shape —
//! cosine for the diffuse one, cosⁿα about the mirror direction for the specular one — chosen in
//! proportion to its colour's luminance. The lecture's ambient k_a has no part here: it stood
//! in for the light that bounces, which the path integrator now carries itself.

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use crate::material::bsdf::{
    BsdfSample, Frame, Lobe, cosine_hemisphere, luminance, mirror, reflected,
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
    /// k_r, the mirror lobe's colour.
    pub reflectivity: Vec3,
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

    /// f of the diffuse and specular lobes.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let norm = (self.shininess + 2.0) / TAU;
        self.diffuse * FRAC_1_PI + self.specular * (norm * self.lobe_cos_power(wo, wi))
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
        choice.diffuse * wi.z * FRAC_1_PI + choice.specular * lobe
    }

    /// A direction from one lobe chosen by `u_lobe`, weighted against the mixed density (the
    /// mirror lobe by its choice alone).
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        let choice = self.choice()?;
        if wo.z <= 0.0 {
            return None;
        }
        if u_lobe >= choice.diffuse + choice.specular {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: self.reflectivity / choice.mirror,
                pdf: choice.mirror,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            });
        }
        let (wi, lobe) = if u_lobe < choice.diffuse {
            (cosine_hemisphere(u), Lobe::DIFFUSE)
        } else {
            (self.sample_lobe(wo, u), Lobe::GLOSSY)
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
