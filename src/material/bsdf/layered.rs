//! glTF's metallic-roughness BSDF with its layers (KHR_materials_clearcoat and _sheen) as a
//! BSDF: f is [`crate::material::brdf::layered`]'s stack over [`GltfBsdf`]'s base. A direction
//! is drawn from one of three strategies, chosen in proportion to what each layer reflects
//! towards the viewer: the coat's GGX normals visible from the viewer about the coat's own
//! normal (a delta mirror about it at coat roughness ≤ [`MIRROR_ROUGHNESS`]), the sheen's lobe
//! by cosine (the Charlie lobe is broad), or the base's own sampling; the density is the mix of
//! all three, so that `pdf` is what `sample` draws with.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use crate::material::brdf::layered::{Stack, sheen_lobe};
use crate::material::brdf::{self, clearcoat, sheen};
use crate::material::bsdf::gltf::GltfBsdf;
use crate::material::bsdf::{BsdfSample, Frame, Lobe, cosine_hemisphere, luminance, reflected};
use crate::material::glossy::{
    MIRROR_ROUGHNESS, ggx_distribution, sample_visible_normal, smith_masking,
};

/// The layered BSDF at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayeredBsdf {
    /// The base, with the layers at the point in its material.
    pub base: GltfBsdf,
    /// The coat's unit normal in the shading frame.
    pub coat_normal: Vec3,
}

/// The probabilities of the three strategies: the coat, the sheen, the base.
struct Choice {
    coat: f32,
    sheen: f32,
    base: f32,
}

impl LayeredBsdf {
    fn layers(&self) -> &crate::material::Layers {
        &self.base.material.layers
    }

    fn coat_smooth(&self) -> bool {
        self.layers().clearcoat_roughness <= MIRROR_ROUGHNESS
    }

    /// The stack for the pair (`wi` = `wo` for what the viewer sees from all around).
    fn stack(&self, wo: Vec3, wi: Vec3) -> Stack {
        Stack::at(self.layers(), wo.dot(self.coat_normal), wo.z, wi.z)
    }

    /// Each strategy's probability for a viewer at `wo`: the coat's share c·F_c, the sheen's
    /// albedo, the base's albedo at H = N under both.
    fn choice(&self, wo: Vec3) -> Choice {
        let stack = self.stack(wo, wo);
        let (m, base) = (&self.base.material, self.base.base);
        let layers = self.layers();
        let sheen = (1.0 - stack.coat)
            * luminance(layers.sheen_color)
            * sheen::albedo(layers.sheen_roughness, wo.z);
        let albedo = brdf::mirror_weight(m, base, wo.z)
            + brdf::diffuse_albedo(m, base, wo.z)
            + brdf::transmission_albedo(m, wo.z);
        let under = stack.under() * luminance(albedo).max(0.0);
        let total = stack.coat + sheen + under;
        if total <= 0.0 {
            return Choice {
                coat: 0.0,
                sheen: 0.0,
                base: 1.0,
            };
        }
        Choice {
            coat: stack.coat / total,
            sheen: sheen / total,
            base: under / total,
        }
    }

    /// Whether a lobe other than a delta mirror carries light.
    pub fn has_smooth_lobes(&self) -> bool {
        self.base.has_smooth_lobes()
            || self.layers().sheen_color.max_element() > 0.0
            || !self.coat_smooth()
    }

    /// f(wo, wi): the stack of the coat's lobe (none for a smooth coat, whose mirror is a
    /// delta), the sheen's and the base's; below the surface the base's diffuse transmission
    /// under the layers.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z > 0.0 && wi.z < 0.0 {
            return self.base.eval(wo, wi) * self.stack(wo, wo).under();
        }
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let layers = self.layers();
        let coat = if self.coat_smooth() {
            0.0
        } else {
            let alpha = clearcoat::alpha(layers.clearcoat_roughness);
            clearcoat::lobe(alpha, self.coat_normal, wo, wi)
        };
        let sheen = sheen_lobe(layers, Vec3::Z, wo, wi);
        self.stack(wo, wi)
            .combine(layers, coat, sheen, self.base.eval(wo, wi))
    }

    /// The density of the coat's visible normals for the pair, in the coat's frame.
    fn coat_pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let frame = Frame::around(self.coat_normal);
        let (o, i) = (frame.to_local(wo), frame.to_local(wi));
        if o.z <= 0.0 || i.z <= 0.0 {
            return 0.0;
        }
        let h = (o + i).normalize_or_zero();
        let alpha = clearcoat::alpha(self.layers().clearcoat_roughness);
        smith_masking(o.z, alpha) * ggx_distribution(h.z, alpha) / (4.0 * o.z)
    }

    /// The mixed density of the three strategies (their non-delta lobes); below the surface
    /// the base's alone.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z > 0.0 && wi.z < 0.0 {
            return self.choice(wo).base * self.base.pdf(wo, wi);
        }
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let choice = self.choice(wo);
        let coat = if self.coat_smooth() || choice.coat <= 0.0 {
            0.0
        } else {
            choice.coat * self.coat_pdf(wo, wi)
        };
        coat + choice.sheen * wi.z * FRAC_1_PI + choice.base * self.base.pdf(wo, wi)
    }

    /// A direction from the strategy `u_lobe` chooses (its remainder picks the base's lobe).
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let choice = self.choice(wo);
        if u_lobe < choice.coat {
            return self.sample_coat(wo, u, choice.coat);
        }
        if u_lobe < choice.coat + choice.sheen {
            let wi = cosine_hemisphere(u);
            return reflected(wi, self.eval(wo, wi), self.pdf(wo, wi), Lobe::GLOSSY);
        }
        let rest = ((u_lobe - choice.coat - choice.sheen) / choice.base).min(1.0 - f32::EPSILON);
        let s = self.base.sample(wo, u, rest)?;
        if s.lobe.contains(Lobe::TRANSMISSION) {
            let pdf = self.pdf(wo, s.wi);
            return (pdf > 0.0).then(|| BsdfSample {
                weight: self.eval(wo, s.wi) * (-s.wi.z / pdf),
                pdf,
                ..s
            });
        }
        if s.lobe.is_delta() {
            return Some(BsdfSample {
                weight: s.weight * (self.stack(wo, s.wi).under() / choice.base),
                pdf: s.pdf * choice.base,
                ..s
            });
        }
        reflected(s.wi, self.eval(wo, s.wi), self.pdf(wo, s.wi), s.lobe)
    }

    /// A direction of the coat: its mirror image about the coat's normal, or a reflection off
    /// one of its GGX normals visible from the viewer.
    fn sample_coat(&self, wo: Vec3, u: Vec2, p_coat: f32) -> Option<BsdfSample> {
        let nc = self.coat_normal;
        if self.coat_smooth() {
            let wi = 2.0 * wo.dot(nc) * nc - wo;
            if wi.z <= 0.0 || wo.dot(nc) <= 0.0 {
                return None;
            }
            return Some(BsdfSample {
                wi,
                weight: Vec3::splat(self.stack(wo, wi).coat / p_coat),
                pdf: p_coat,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            });
        }
        let frame = Frame::around(nc);
        let o = frame.to_local(wo);
        if o.z <= 0.0 {
            return None;
        }
        let alpha = clearcoat::alpha(self.layers().clearcoat_roughness);
        let h = sample_visible_normal(o, alpha, u);
        let wi = frame.to_world(2.0 * o.dot(h) * h - o);
        reflected(wi, self.eval(wo, wi), self.pdf(wo, wi), Lobe::GLOSSY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Layers, MetallicRoughness};

    fn layered(metallic: f32, roughness: f32, layers: Layers, coat_normal: Vec3) -> LayeredBsdf {
        LayeredBsdf {
            base: GltfBsdf {
                material: MetallicRoughness {
                    metallic,
                    roughness,
                    layers,
                    ..MetallicRoughness::default()
                },
                base: Vec3::new(0.8, 0.6, 0.4),
            },
            coat_normal: coat_normal.normalize(),
        }
    }

    fn coat(roughness: f32) -> Layers {
        Layers {
            clearcoat: 0.9,
            clearcoat_roughness: roughness,
            ..Layers::default()
        }
    }

    fn sheen(roughness: f32) -> Layers {
        Layers {
            sheen_color: Vec3::new(0.9, 0.7, 0.5),
            sheen_roughness: roughness,
            ..Layers::default()
        }
    }

    /// A unit direction at polar angle θ in the xz-plane.
    fn at(theta: f32) -> Vec3 {
        Vec3::new(theta.sin(), 0.0, theta.cos())
    }

    /// ∫ f·cos dω (red channel) and ∫ pdf dω over the hemisphere, by a midpoint rule in
    /// (cos θ, φ) accumulated in f64.
    fn by_quadrature(b: &LayeredBsdf, wo: Vec3) -> (f64, f64) {
        let (n_theta, n_phi) = (1000, 400);
        let cell = 1.0 / f64::from(n_theta) * std::f64::consts::TAU / f64::from(n_phi);
        let (mut albedo, mut density) = (0.0, 0.0);
        for i in 0..n_theta {
            let z = (f64::from(i) + 0.5) / f64::from(n_theta);
            let r = (1.0 - z * z).sqrt();
            for j in 0..n_phi {
                let phi = (f64::from(j) + 0.5) * std::f64::consts::TAU / f64::from(n_phi);
                let wi = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                albedo += f64::from(b.eval(wo, wi).x) * z * cell;
                density += f64::from(b.pdf(wo, wi)) * cell;
            }
        }
        (albedo, density)
    }

    /// The mean sampled weight (red) of n² stratified samples, of the delta ones, and the
    /// share of samples that are delta or lost (below the surface), each sample's weight
    /// checked against eval·cos/pdf.
    fn by_sampling(b: &LayeredBsdf, wo: Vec3, n: u32) -> (f64, f64, f64) {
        let (mut smooth, mut delta, mut not_smooth) = (0.0, 0.0, 0.0);
        for (u, u_lobe) in crate::material::bsdf::test_samples(n, 3) {
            let Some(s) = b.sample(wo, u, u_lobe) else {
                not_smooth += 1.0;
                continue;
            };
            if s.lobe.is_delta() {
                delta += f64::from(s.weight.x);
                not_smooth += 1.0;
                continue;
            }
            let pdf = b.pdf(wo, s.wi);
            assert!((s.pdf - pdf).abs() <= 1e-4 * pdf, "{} vs {pdf}", s.pdf);
            let expected = b.eval(wo, s.wi) * s.wi.z / pdf;
            assert!((s.weight - expected).abs().max_element() <= 1e-4 * expected.x.max(1.0));
            smooth += f64::from(s.weight.x);
        }
        let count = f64::from(n * n);
        (smooth / count, delta / count, not_smooth / count)
    }

    #[test]
    fn sampling_integrates_what_eval_gives_and_the_density_is_normalised() {
        // For rough and smooth coats (one tilted), sheen, and both on a rough or mirror base:
        // the mean sampled weight of the non-delta lobes equals the quadrature of f·cos, and
        // ∫ pdf over the hemisphere is what the delta lobes and the samples lost below the
        // surface leave of 1.
        let tilted = Vec3::new(0.3, -0.2, 1.0);
        let both = Layers {
            clearcoat: 0.7,
            clearcoat_roughness: 0.3,
            ..sheen(0.5)
        };
        let cases = [
            ("rough coat", layered(0.0, 0.6, coat(0.3), Vec3::Z)),
            ("tilted rough coat", layered(0.5, 0.4, coat(0.2), tilted)),
            ("smooth coat", layered(0.0, 0.5, coat(0.0), Vec3::Z)),
            (
                "smooth coat, mirror base",
                layered(1.0, 0.0, coat(0.0), tilted),
            ),
            ("sheen", layered(0.0, 0.8, sheen(0.3), Vec3::Z)),
            ("rough sheen", layered(0.3, 0.5, sheen(1.0), Vec3::Z)),
            ("coat and sheen", layered(0.0, 0.5, both, tilted)),
        ];
        for (name, b) in cases {
            for theta in [0.3f32, 1.0, 1.4] {
                let wo = at(theta);
                let (quadrature, density) = by_quadrature(&b, wo);
                let (sampled, _, elsewhere) = by_sampling(&b, wo, 256);
                let message = format!(
                    "{name}, θ {theta}: quadrature {quadrature:.5}, sampled {sampled:.5}, \
                     ∫pdf {density:.5}, delta or lost {elsewhere:.5}"
                );
                assert!(
                    (quadrature - sampled).abs() < 3e-3 * quadrature.max(0.1),
                    "{message}"
                );
                assert!((density + elsewhere - 1.0).abs() < 3e-3, "{message}");
            }
        }
    }

    #[test]
    fn a_white_furnace_loses_light_but_never_gains_it() {
        // A white, non-metallic base under a full coat and a white sheen: the albedo (smooth
        // lobes by quadrature, the coat's mirror by its weight) stays at or below one, within
        // what Appendix B's own base gains at grazing angles (its diffuse share takes the
        // Fresnel at V·H, not the specular lobe's albedo).
        let white = |layers| {
            let mut b = layered(0.0, 0.5, layers, Vec3::Z);
            b.base.base = Vec3::ONE;
            b
        };
        let full = Layers {
            clearcoat: 1.0,
            clearcoat_roughness: 0.0,
            sheen_color: Vec3::ONE,
            sheen_roughness: 0.5,
        };
        for theta in [0.0f32, 0.6, 1.2, 1.5] {
            let wo = at(theta);
            let b = white(full);
            let (smooth, _) = by_quadrature(&b, wo);
            let (_, delta, _) = by_sampling(&b, wo, 64);
            let total = smooth + delta;
            let (base_alone, _) = by_quadrature(&white(Layers::default()), wo);
            println!(
                "θ {theta}: albedo {total:.4} (coat mirror {delta:.4}), base alone {base_alone:.4}"
            );
            assert!(
                total <= base_alone.max(1.0) + 1e-3 && total > 0.5,
                "θ {theta}: {total}"
            );
        }
    }
}
