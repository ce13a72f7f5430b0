//! glTF 2.0's metallic-roughness BRDF (Appendix B, with KHR_materials_specular and _ior) as a
//! BSDF: f is [`crate::material::brdf::evaluate`] itself; the diffuse lobe is sampled by cosine,
//! the specular one by the GGX normals visible from the viewer (Heitz 2018), each chosen in
//! proportion to its albedo seen from the viewer (the Fresnel weight at H = N against the
//! diffuse share). At roughness ≤ [`crate::material::glossy::MIRROR_ROUGHNESS`] the specular
//! lobe is a delta mirror of weight [`brdf::mirror_weight`], as in the Whitted tracer. With
//! KHR_materials_anisotropy the lobe is the stretched one, sampled by its visible normals in the
//! frame of its direction. KHR_materials_diffuse_transmission adds a third lobe below the
//! surface, sampled by cosine there.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use crate::material::MetallicRoughness;
use crate::material::brdf::{self, anisotropy};
use crate::material::bsdf::{BsdfSample, Lobe, cosine_hemisphere, luminance, mirror, reflected};
use crate::material::glossy::{
    ggx_distribution, ggx_distribution_anisotropic, sample_visible_normal,
    sample_visible_normal_anisotropic, smith_masking, smith_masking_anisotropic,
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
        brdf::is_mirror(&self.material)
    }

    /// KHR_materials_anisotropy's lobe: its direction t (local, perpendicular to +Z), n × t
    /// and its widths along both.
    fn stretched(&self) -> Option<(Vec3, Vec3, Vec2)> {
        let a = self.material.anisotropy.as_ref()?;
        let t = anisotropy::direction(a, Vec3::Z);
        Some((
            t,
            Vec3::Z.cross(t),
            anisotropy::widths(self.material.roughness, a),
        ))
    }

    /// The density of the visible normal `h` (local) for a viewer at `wo`, per solid angle of
    /// the reflected direction: D_v(h)/(4 v·h) with D_v(h) = G1(v)·(v·h)·D(h)/v.z.
    fn specular_pdf(&self, wo: Vec3, h: Vec3) -> f32 {
        match self.stretched() {
            Some((t, b, widths)) => {
                let lobe = |w: Vec3| Vec3::new(w.dot(t), w.dot(b), w.z);
                smith_masking_anisotropic(lobe(wo), widths)
                    * ggx_distribution_anisotropic(lobe(h), widths)
                    / (4.0 * wo.z)
            }
            None => {
                let alpha = self.alpha();
                smith_masking(wo.z, alpha) * ggx_distribution(h.z, alpha) / (4.0 * wo.z)
            }
        }
    }

    /// A normal drawn from the specular lobe's normals visible from `wo`.
    fn sample_normal(&self, wo: Vec3, u: Vec2) -> Vec3 {
        match self.stretched() {
            Some((t, b, widths)) => {
                let v = Vec3::new(wo.dot(t), wo.dot(b), wo.z);
                let h = sample_visible_normal_anisotropic(v, widths, u);
                h.x * t + h.y * b + h.z * Vec3::Z
            }
            None => sample_visible_normal(wo, self.alpha(), u),
        }
    }

    fn alpha(&self) -> f32 {
        (self.material.roughness * self.material.roughness).max(brdf::MIN_ALPHA)
    }

    /// The probabilities of sampling the specular lobe, the diffuse reflection and the diffuse
    /// transmission (KHR_materials_diffuse_transmission) for a viewer at `cos_v` from the
    /// normal, in proportion to their albedos.
    fn lobe_choice(&self, cos_v: f32) -> [f32; 3] {
        let m = &self.material;
        let specular = luminance(brdf::mirror_weight(m, self.base, cos_v)).max(0.0);
        let diffuse = luminance(brdf::diffuse_albedo(m, self.base, cos_v)).max(0.0);
        let through = luminance(brdf::transmission_albedo(m, cos_v)).max(0.0);
        let total = specular + diffuse + through;
        if total <= 0.0 {
            return [0.0, 1.0, 0.0];
        }
        let (p_specular, p_through) = (specular / total, through / total);
        [p_specular, 1.0 - p_specular - p_through, p_through]
    }

    /// Whether a lobe other than the delta mirror carries light.
    pub fn has_smooth_lobes(&self) -> bool {
        !self.smooth() || self.lobe_choice(1.0)[0] < 1.0
    }

    /// Whether light crosses the surface (KHR_materials_diffuse_transmission).
    pub fn transmits(&self) -> bool {
        self.material
            .diffuse_transmission
            .is_some_and(|d| d.factor > 0.0)
    }

    /// f(wo, wi): Appendix B's BRDF, or at a mirror only its diffuse part; below the surface
    /// the diffuse transmission.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wi.z < 0.0 {
            brdf::evaluate_transmission(&self.material, Vec3::Z, wo, wi)
        } else if self.smooth() {
            brdf::evaluate_diffuse(&self.material, self.base, Vec3::Z, wo, wi)
        } else {
            brdf::evaluate(&self.material, self.base, Vec3::Z, wo, wi)
        }
    }

    /// The mixed density of the cosine, visible-normal and (below) transmitted cosine
    /// sampling.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z == 0.0 || wi.z.is_nan() {
            return 0.0;
        }
        let [p_specular, p_diffuse, p_through] = self.lobe_choice(wo.z);
        if wi.z < 0.0 {
            return p_through * -wi.z * FRAC_1_PI;
        }
        let diffuse = p_diffuse * wi.z * FRAC_1_PI;
        if self.smooth() {
            return diffuse;
        }
        let h = (wo + wi).normalize_or_zero();
        diffuse + p_specular * self.specular_pdf(wo, h)
    }

    /// A direction from the lobe `u_lobe` chooses.
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let [p_specular, p_diffuse, _] = self.lobe_choice(wo.z);
        let specular = u_lobe < p_specular;
        if specular && self.smooth() {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: brdf::mirror_weight(&self.material, self.base, wo.z) / p_specular,
                pdf: p_specular,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            });
        }
        if !specular && u_lobe >= p_specular + p_diffuse && self.transmits() {
            let up = cosine_hemisphere(u);
            let wi = Vec3::new(up.x, up.y, -up.z);
            let pdf = self.pdf(wo, wi);
            return (pdf > 0.0).then(|| BsdfSample {
                wi,
                weight: self.eval(wo, wi) * (up.z / pdf),
                pdf,
                lobe: Lobe::TRANSMISSION | Lobe::DIFFUSE,
            });
        }
        let (wi, lobe) = if specular {
            let h = self.sample_normal(wo, u);
            (2.0 * wo.dot(h) * h - wo, Lobe::GLOSSY)
        } else {
            (cosine_hemisphere(u), Lobe::DIFFUSE)
        };
        reflected(wi, self.eval(wo, wi), self.pdf(wo, wi), lobe)
    }
}
