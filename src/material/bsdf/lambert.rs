//! The Lambertian BSDF: f = albedo/π on the upper hemisphere, sampled by cosine.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use crate::material::bsdf::{BsdfSample, Lobe, cosine_hemisphere};

/// A Lambertian reflector of `albedo`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lambert {
    /// The share of light reflected, per channel.
    pub albedo: Vec3,
}

impl Lambert {
    /// albedo/π where both directions lie above the surface.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        self.albedo * FRAC_1_PI
    }

    /// cos θ_i/π.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        wi.z * FRAC_1_PI
    }

    /// A cosine-distributed direction: its weight is the albedo.
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = cosine_hemisphere(u);
        (wi.z > 0.0).then_some(BsdfSample {
            wi,
            weight: self.albedo,
            pdf: wi.z * FRAC_1_PI,
            lobe: Lobe::REFLECTION | Lobe::DIFFUSE,
        })
    }
}
