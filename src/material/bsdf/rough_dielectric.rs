//! Rough glass as a BSDF: a GGX microfacet interface that reflects and refracts (Walter,
//! Marschner, Li and Torrance 2007), as glTF's KHR_materials_transmission asks of a material
//! with roughness (its BTDF shares the BRDF's roughness). Each microfacet is a smooth
//! dielectric: the exact Fresnel reflectance at the viewer's angle to the microfacet normal
//! chooses between its mirror reflection and its Snell refraction. Masking is Smith's separable
//! G1(wo)·G1(wi). A microfacet normal is drawn from those visible to the viewer (Heitz 2018), as
//! the glTF BRDF's specular lobe draws it. Radiance crossing from n2 into n1 is scaled by
//! (n1/n2)², as at a smooth interface. A thin wall lets the transmitted share through unbent: the
//! reflection lobe mirrored to the far side. Under a thin film (KHR_materials_iridescence) each
//! microfacet reflects the film's colour ([`glass_reflectance`] at the viewer's angle to it):
//! the reflection is chosen by its largest channel, the refraction carries 1 − that channel,
//! as on smooth glass.

use glam::{Vec2, Vec3};

use crate::material::Iridescence;
use crate::material::brdf::iridescence::glass_reflectance;
use crate::material::bsdf::{BsdfSample, Lobe};
use crate::material::dielectric::{fresnel_reflectance, refract};
use crate::material::glossy::{ggx_distribution, sample_visible_normal, smith_masking};

/// A rough interface between the viewer's medium (index `n1`) and the other side's (`n2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectric {
    /// The index on the viewer's side.
    pub n1: f32,
    /// The index across the surface.
    pub n2: f32,
    /// The GGX width α (glTF's roughness squared).
    pub alpha: f32,
    /// k_t: the colour transmitted light is multiplied by.
    pub transmission: Vec3,
    /// A thin wall: light crosses unbent into the medium it came from.
    pub thin_walled: bool,
    /// The thin film over the interface on the viewer's side (KHR_materials_iridescence).
    pub film: Option<Iridescence>,
}

/// Where a direction `wi` leaves a rough interface seen from `wo`: the microfacet normal that
/// scatters `wo` into it, and whether it crosses.
struct Microfacet {
    h: Vec3,
    crosses: bool,
}

impl RoughDielectric {
    /// The microfacet normal (facing the viewer) that sends `wo` to `wi`; `None` where no
    /// microfacet does (a refraction the wrong way round, a grazing or degenerate pair).
    fn microfacet(&self, wo: Vec3, wi: Vec3) -> Option<Microfacet> {
        if wo.z <= 0.0 || wi.z == 0.0 {
            return None;
        }
        let crosses = wi.z < 0.0;
        let h = if !crosses {
            wo + wi
        } else if self.thin_walled {
            wo + Vec3::new(wi.x, wi.y, -wi.z)
        } else {
            // n1·wo + n2·wi lies along the microfacet normal (Walter et al.'s h_t), pointing
            // to the side of the denser medium: turn it to the surface's outside.
            let h = self.n1 * wo + self.n2 * wi;
            if h.z < 0.0 { -h } else { h }
        };
        let h = h.normalize_or_zero();
        let facing = h.z > 0.0 && wo.dot(h) > 0.0;
        let refracts_through = !crosses || self.thin_walled || wi.dot(h) < 0.0;
        (facing && refracts_through).then_some(Microfacet { h, crosses })
    }

    /// The reflectance of the microfacet `h` for the viewer `wo` (under a film, its largest
    /// channel: what chooses the reflection and what the refraction lacks).
    fn fresnel(&self, wo: Vec3, h: Vec3) -> f32 {
        match &self.film {
            None => fresnel_reflectance(wo.dot(h), self.n1, self.n2),
            Some(_) => self.reflected_colour(wo, h).max_element(),
        }
    }

    /// The colour the microfacet `h` reflects to the viewer `wo`: the exact Fresnel, or the
    /// film's.
    fn reflected_colour(&self, wo: Vec3, h: Vec3) -> Vec3 {
        glass_reflectance(self.film.as_ref(), wo.dot(h), self.n1, self.n2)
    }

    /// The radiance scale of light crossing into the viewer's medium.
    fn crossing_scale(&self) -> f32 {
        if self.thin_walled {
            1.0
        } else {
            (self.n1 / self.n2) * (self.n1 / self.n2)
        }
    }

    /// f(wo, wi): the microfacet BRDF above the surface, the BTDF below it.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let Some(Microfacet { h, crosses }) = self.microfacet(wo, wi) else {
            return Vec3::ZERO;
        };
        let reflectance = self.fresnel(wo, h);
        let (cos_o, cos_i) = (wo.z, wi.z.abs());
        let dg = ggx_distribution(h.z, self.alpha)
            * smith_masking(cos_o, self.alpha)
            * smith_masking(cos_i, self.alpha);
        if !crosses {
            if self.film.is_some() {
                return self.reflected_colour(wo, h) * (dg / (4.0 * cos_o * cos_i));
            }
            return Vec3::splat(reflectance * dg / (4.0 * cos_o * cos_i));
        }
        let share = (1.0 - reflectance) * dg / (cos_o * cos_i);
        let spread = if self.thin_walled {
            0.25
        } else {
            // |wo·h||wi·h|·n2²/(n1 wo·h + n2 wi·h)²: the refraction's solid-angle change.
            let (oh, ih) = (wo.dot(h), wi.dot(h));
            let denom = self.n1 * oh + self.n2 * ih;
            oh * ih.abs() * self.n2 * self.n2 / (denom * denom)
        };
        self.transmission * (share * spread * self.crossing_scale())
    }

    /// The density per solid angle with which [`RoughDielectric::sample`] draws `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(Microfacet { h, crosses }) = self.microfacet(wo, wi) else {
            return 0.0;
        };
        let reflectance = self.fresnel(wo, h);
        // The visible normals' density D_v(h) = G1(wo)·(wo·h)·D(h)/wo.z.
        let oh = wo.dot(h);
        let visible =
            smith_masking(wo.z, self.alpha) * oh * ggx_distribution(h.z, self.alpha) / wo.z;
        if !crosses {
            return reflectance * visible / (4.0 * oh);
        }
        let jacobian = if self.thin_walled {
            1.0 / (4.0 * oh)
        } else {
            let ih = wi.dot(h);
            let denom = self.n1 * oh + self.n2 * ih;
            self.n2 * self.n2 * ih.abs() / (denom * denom)
        };
        (1.0 - reflectance) * visible * jacobian
    }

    /// A microfacet normal drawn from those the viewer sees (`u`), then its reflection
    /// (probability R, the microfacet's Fresnel reflectance) or refraction, chosen by `u_lobe`.
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let h = sample_visible_normal(wo, self.alpha, u);
        let oh = wo.dot(h);
        if oh <= 0.0 {
            return None;
        }
        let mirrored = 2.0 * oh * h - wo;
        let (wi, lobe) = if u_lobe < self.fresnel(wo, h) {
            (mirrored, Lobe::REFLECTION)
        } else if self.thin_walled {
            (
                Vec3::new(mirrored.x, mirrored.y, -mirrored.z),
                Lobe::TRANSMISSION,
            )
        } else {
            (refract(-wo, h, self.n1, self.n2)?, Lobe::TRANSMISSION)
        };
        let pdf = self.pdf(wo, wi);
        let crosses = lobe == Lobe::TRANSMISSION;
        if pdf <= 0.0 || crosses != (wi.z < 0.0) {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wo, wi) * (wi.z.abs() / pdf),
            pdf,
            lobe: lobe | Lobe::GLOSSY,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glass(alpha: f32, thin_walled: bool) -> RoughDielectric {
        RoughDielectric {
            n1: 1.0,
            n2: 1.5,
            alpha,
            transmission: Vec3::ONE,
            thin_walled,
            film: None,
        }
    }

    /// A unit direction at polar angle θ in the xz-plane (z > 0 for θ < π/2).
    fn at(theta: f64) -> Vec3 {
        Vec3::new(theta.sin() as f32, 0.0, theta.cos() as f32)
    }

    /// ∫ f(wo, wi)·|cos θ_i| dω_i over the whole sphere, reflected and transmitted apart, by
    /// a midpoint rule in (cos θ, φ) accumulated in f64.
    fn albedo_by_quadrature(b: &RoughDielectric, wo: Vec3) -> (f64, f64) {
        let (n_theta, n_phi) = (2000, 400);
        let (mut reflected, mut transmitted) = (0.0, 0.0);
        for i in 0..n_theta {
            let z = -1.0 + (f64::from(i) + 0.5) * 2.0 / f64::from(n_theta);
            let r = (1.0 - z * z).sqrt();
            for j in 0..n_phi {
                let phi = (f64::from(j) + 0.5) * std::f64::consts::TAU / f64::from(n_phi);
                let wi = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                let cell = 2.0 / f64::from(n_theta) * std::f64::consts::TAU / f64::from(n_phi);
                let value = f64::from(b.eval(wo, wi).x) * z.abs() * cell;
                if z > 0.0 {
                    reflected += value;
                } else {
                    transmitted += value;
                }
            }
        }
        (reflected, transmitted)
    }

    /// The mean weight of `n` stratified samples, reflected and transmitted apart.
    fn albedo_by_sampling(b: &RoughDielectric, wo: Vec3, n: u32) -> (f64, f64) {
        let (mut reflected, mut transmitted) = (0.0, 0.0);
        for (u, u_lobe) in crate::material::bsdf::test_samples(n, 5) {
            let Some(s) = b.sample(wo, u, u_lobe) else {
                continue;
            };
            let expected = b.eval(wo, s.wi) * s.wi.z.abs() / b.pdf(wo, s.wi);
            assert!((s.weight - expected).abs().max_element() <= 1e-4 * expected.x.max(1.0));
            let w = f64::from(s.weight.x);
            if s.wi.z > 0.0 {
                reflected += w;
            } else {
                transmitted += w;
            }
        }
        let count = f64::from(n * n);
        (reflected / count, transmitted / count)
    }

    #[test]
    fn sampling_integrates_what_eval_gives_on_both_sides() {
        // The sampled weights' mean must equal the f64 quadrature of f·|cos| reflected and
        // transmitted apart, for a refracting and a thin wall, at three angles and widths.
        for thin in [false, true] {
            for (alpha, theta) in [(0.1, 0.3), (0.3, 0.9), (0.6, 1.3)] {
                let b = glass(alpha, thin);
                let wo = at(theta);
                let (qr, qt) = albedo_by_quadrature(&b, wo);
                let (sr, st) = albedo_by_sampling(&b, wo, 256);
                let message = format!(
                    "α {alpha}, θ {theta}, thin {thin}: quadrature ({qr:.5}, {qt:.5}), sampling ({sr:.5}, {st:.5})"
                );
                assert!(
                    (qr - sr).abs() < 2e-3 && (qt - st).abs() < 4e-3,
                    "{message}"
                );
                // Single-scattering GGX loses energy, never gains it.
                assert!(
                    qr + qt * f64::from(1.0 / b.crossing_scale()) <= 1.0 + 2e-3,
                    "{message}"
                );
            }
        }
    }

    #[test]
    fn a_narrow_lobe_splits_light_as_the_smooth_interface_does() {
        // At α = 0.002 the reflected share is Fresnel's R(θ) and the transmitted one
        // (1 − R)·(n1/n2)²; the naive BTDF without the radiance scale gives (1 − R).
        let b = glass(0.002, false);
        for theta in [0.2f64, 0.8, 1.2] {
            let wo = at(theta);
            let r = f64::from(fresnel_reflectance(wo.z, 1.0, 1.5));
            let (sr, st) = albedo_by_sampling(&b, wo, 64);
            assert!(
                (sr - r).abs() < 2e-3,
                "θ {theta}: reflected {sr}, Fresnel {r}"
            );
            let scaled = (1.0 - r) / 2.25;
            assert!(
                (st - scaled).abs() < 2e-3,
                "θ {theta}: transmitted {st} vs {scaled}"
            );
            assert!((st - (1.0 - r)).abs() > 0.1);
        }
    }

    #[test]
    fn the_btdf_keeps_the_generalised_reciprocity() {
        // Veach (1997, §5.2): f(wi→wo)/η_o² = f(wo→wi)/η_i² for radiance, η the index on each
        // direction's side. eval(wo, wi) is f(wi→wo); the reverse pair is seen from the glass.
        let outside = glass(0.4, false);
        let inside = RoughDielectric {
            n1: 1.5,
            n2: 1.0,
            ..outside
        };
        let flip = |d: Vec3| Vec3::new(d.x, d.y, -d.z);
        for (a, b) in [(0.3f64, -2.9f64), (0.7, -2.6), (1.1, -2.3)] {
            let (wo, wi) = (at(a), at(b));
            let forward = outside.eval(wo, wi).x / (1.0 * 1.0);
            let backward = inside.eval(flip(wi), flip(wo)).x / (1.5 * 1.5);
            assert!(forward > 0.0, "({a}, {b}) transmits");
            let rel = (forward - backward).abs() / forward;
            assert!(rel < 1e-4, "({a}, {b}): {forward} vs {backward}");
            // A BTDF without the (n1/n2)² radiance scale breaks it by a factor of 1.5⁴.
            let naive_forward = forward / outside.crossing_scale();
            let naive_backward = backward / inside.crossing_scale();
            assert!((naive_forward / naive_backward - 1.5f32.powi(4)).abs() < 1e-3);
        }
    }
}
