//! glTF 2.0's metallic-roughness BRDF (Appendix B, with KHR_materials_specular and _ior) as a
//! BSDF: f is [`crate::material::brdf::evaluate`] itself; the diffuse lobe is sampled by cosine,
//! the specular one by the GGX normals visible from the viewer (Heitz 2018), each chosen in
//! proportion to its albedo seen from the viewer (the Fresnel weight at H = N against the
//! diffuse share). At roughness ≤ [`MIRROR_ROUGHNESS`] the specular lobe is a delta mirror of
//! weight [`brdf::mirror_weight`], as in the Whitted tracer.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use crate::material::MetallicRoughness;
use crate::material::brdf;
use crate::material::bsdf::{BsdfSample, Lobe, cosine_hemisphere, luminance, mirror, reflected};
use crate::material::glossy::{
    MIRROR_ROUGHNESS, ggx_distribution, sample_visible_normal, smith_masking,
};

/// The BRDF at a point: the material's parameters with its textures applied, and its base
/// colour (factor × texture × vertex colour).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfBsdf {
    /// The parameters at the point.
    pub material: MetallicRoughness,
    /// The base colour at the point.
    pub base: Vec3,
}

impl GltfBsdf {
    fn smooth(&self) -> bool {
        self.material.roughness <= MIRROR_ROUGHNESS
    }

    fn alpha(&self) -> f32 {
        (self.material.roughness * self.material.roughness).max(brdf::MIN_ALPHA)
    }

    /// The probability of sampling the specular lobe for a viewer at `cos_v` from the normal.
    fn specular_choice(&self, cos_v: f32) -> f32 {
        let specular = luminance(brdf::mirror_weight(&self.material, self.base, cos_v)).max(0.0);
        let diffuse = luminance(brdf::diffuse_albedo(&self.material, self.base, cos_v)).max(0.0);
        if specular + diffuse <= 0.0 {
            return 0.0;
        }
        specular / (specular + diffuse)
    }

    /// Whether a lobe other than the delta mirror carries light.
    pub fn has_smooth_lobes(&self) -> bool {
        !self.smooth() || self.specular_choice(1.0) < 1.0
    }

    /// f(wo, wi): Appendix B's BRDF, or at a mirror only its diffuse part.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.smooth() {
            brdf::evaluate_diffuse(&self.material, self.base, Vec3::Z, wo, wi)
        } else {
            brdf::evaluate(&self.material, self.base, Vec3::Z, wo, wi)
        }
    }

    /// The mixed density of the cosine and visible-normal sampling.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let p_specular = self.specular_choice(wo.z);
        let diffuse = (1.0 - p_specular) * wi.z * FRAC_1_PI;
        if self.smooth() {
            return diffuse;
        }
        let h = (wo + wi).normalize_or_zero();
        let alpha = self.alpha();
        // D_v(h)/(4 v·h) with D_v(h) = G1(v)·(v·h)·D(h)/v.z.
        let specular = smith_masking(wo.z, alpha) * ggx_distribution(h.z, alpha) / (4.0 * wo.z);
        diffuse + p_specular * specular
    }

    /// A direction from the lobe `u_lobe` chooses.
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let p_specular = self.specular_choice(wo.z);
        let specular = u_lobe < p_specular;
        if specular && self.smooth() {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: brdf::mirror_weight(&self.material, self.base, wo.z) / p_specular,
                pdf: p_specular,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            });
        }
        let (wi, lobe) = if specular {
            let h = sample_visible_normal(wo, self.alpha(), u);
            (2.0 * wo.dot(h) * h - wo, Lobe::GLOSSY)
        } else {
            (cosine_hemisphere(u), Lobe::DIFFUSE)
        };
        reflected(wi, self.eval(wo, wi), self.pdf(wo, wi), lobe)
    }
}
