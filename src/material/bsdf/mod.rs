//! Materials as BSDFs: the one seam the path integrator asks a surface through. Every variant
//! answers, in its local shading frame (+Z the shading normal, `wo` towards the viewer, `wi`
//! towards the light), `eval(wo, wi)` (f, per steradian, of its non-delta lobes), `pdf(wo, wi)`
//! (the density per solid angle [`Bsdf::sample`] draws `wi` with, non-delta lobes only) and
//! `sample(wo, u, u_lobe)` (a direction with its weight f·|cos θ|/pdf and its lobe), the way
//! pbrt-v4's BxDFs and Mitsuba 3's BSDFs do.
//!
//! The variants, one to a file: [`lambert`] (k_d/π), [`phong`] (the lecture's TOML materials as
//! the energy-conserving modified Phong BRDF of Lafortune and Willems, with k_r as a mirror
//! lobe), [`gltf`] (glTF's Appendix B: Lambert + GGX with visible-normal sampling and the spec's
//! Fresnel mix, a delta mirror at roughness ≤ [`crate::material::glossy::MIRROR_ROUGHNESS`]) and
//! [`dielectric`] (smooth glass: the Fresnel choice between reflection and refraction, total
//! internal reflection, thin walls) and [`rough_dielectric`] (rough glass: a GGX microfacet
//! interface that reflects and refracts, glTF's transmission with roughness) and [`layered`]
//! (the glTF BSDF under its clear coat and sheen).

pub mod dielectric;
pub mod gltf;
pub mod lambert;
pub mod layered;
pub mod phong;
pub mod rough_dielectric;

use std::ops::BitOr;

use glam::{Vec2, Vec3};

use crate::material::bsdf::dielectric::SmoothDielectric;
use crate::material::bsdf::gltf::GltfBsdf;
use crate::material::bsdf::lambert::Lambert;
use crate::material::bsdf::layered::LayeredBsdf;
use crate::material::bsdf::phong::ModifiedPhong;
use crate::material::bsdf::rough_dielectric::RoughDielectric;

/// Which kind of scattering a lobe does: flags that combine with `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Lobe(u8);

impl Lobe {
    /// Light leaves on the side it arrived from.
    pub const REFLECTION: Lobe = Lobe(1);
    /// Light crosses the surface.
    pub const TRANSMISSION: Lobe = Lobe(2);
    /// Spread over the hemisphere (Lambert).
    pub const DIFFUSE: Lobe = Lobe(4);
    /// Spread around a direction (a microfacet or Phong lobe).
    pub const GLOSSY: Lobe = Lobe(8);
    /// One direction only (a mirror, smooth glass): no light sampling can find it.
    pub const DELTA: Lobe = Lobe(16);

    /// Whether every flag of `other` is set here.
    pub fn contains(self, other: Lobe) -> bool {
        self.0 & other.0 == other.0
    }

    /// Whether this is a delta lobe.
    pub fn is_delta(self) -> bool {
        self.contains(Lobe::DELTA)
    }
}

impl BitOr for Lobe {
    type Output = Lobe;
    fn bitor(self, other: Lobe) -> Lobe {
        Lobe(self.0 | other.0)
    }
}

/// A direction drawn by [`Bsdf::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// The unit direction towards the light, local frame.
    pub wi: Vec3,
    /// f·|cos θ_i|/pdf: what the light arriving along `wi` is multiplied by.
    pub weight: Vec3,
    /// The density `wi` was drawn with: per solid angle, or the lobe's probability for a delta.
    pub pdf: f32,
    /// The lobe that scattered.
    pub lobe: Lobe,
}

/// An orthonormal frame around a unit normal: the shading frame of a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    t: Vec3,
    b: Vec3,
    n: Vec3,
}

impl Frame {
    /// The frame whose +Z is the unit `n`.
    pub fn around(n: Vec3) -> Frame {
        let (t, b) = n.any_orthonormal_pair();
        Frame { t, b, n }
    }

    /// The unit normal, +Z.
    pub fn normal(&self) -> Vec3 {
        self.n
    }

    /// World direction `d` in the frame.
    pub fn to_local(&self, d: Vec3) -> Vec3 {
        Vec3::new(d.dot(self.t), d.dot(self.b), d.dot(self.n))
    }

    /// Local direction `d` in world space.
    pub fn to_world(&self, d: Vec3) -> Vec3 {
        d.x * self.t + d.y * self.b + d.z * self.n
    }
}

/// A surface's scattering at one point, its textures already looked up. It lives on the stack
/// for one path vertex: the glTF variant's size costs less than a heap allocation per bounce.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// A Lambertian reflector.
    Lambert(Lambert),
    /// The lecture's material as the modified Phong BRDF.
    Phong(ModifiedPhong),
    /// glTF's metallic-roughness BRDF.
    Gltf(GltfBsdf),
    /// glTF's BRDF under its clear coat and sheen.
    Layered(LayeredBsdf),
    /// Smooth glass.
    Dielectric(SmoothDielectric),
    /// Rough glass.
    RoughDielectric(RoughDielectric),
}

impl Bsdf {
    /// f(wo, wi) of the non-delta lobes, per steradian.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            Bsdf::Lambert(b) => b.eval(wo, wi),
            Bsdf::Phong(b) => b.eval(wo, wi),
            Bsdf::Gltf(b) => b.eval(wo, wi),
            Bsdf::Layered(b) => b.eval(wo, wi),
            Bsdf::Dielectric(_) => Vec3::ZERO,
            Bsdf::RoughDielectric(b) => b.eval(wo, wi),
        }
    }

    /// The density per solid angle with which [`Bsdf::sample`] draws `wi` (non-delta lobes).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Lambert(b) => b.pdf(wo, wi),
            Bsdf::Phong(b) => b.pdf(wo, wi),
            Bsdf::Gltf(b) => b.pdf(wo, wi),
            Bsdf::Layered(b) => b.pdf(wo, wi),
            Bsdf::Dielectric(_) => 0.0,
            Bsdf::RoughDielectric(b) => b.pdf(wo, wi),
        }
    }

    /// A direction towards the light drawn from the unit-square point `u`, the lobe chosen by
    /// `u_lobe`; `None` where nothing scatters.
    pub fn sample(&self, wo: Vec3, u: Vec2, u_lobe: f32) -> Option<BsdfSample> {
        match self {
            Bsdf::Lambert(b) => b.sample(wo, u),
            Bsdf::Phong(b) => b.sample(wo, u, u_lobe),
            Bsdf::Gltf(b) => b.sample(wo, u, u_lobe),
            Bsdf::Layered(b) => b.sample(wo, u, u_lobe),
            Bsdf::Dielectric(b) => b.sample(wo, u_lobe),
            Bsdf::RoughDielectric(b) => b.sample(wo, u, u_lobe),
        }
    }

    /// Whether some lobe is not a delta (so light sampling can reach it).
    pub fn has_smooth_lobes(&self) -> bool {
        match self {
            Bsdf::Lambert(_) | Bsdf::Phong(_) | Bsdf::RoughDielectric(_) => true,
            Bsdf::Gltf(b) => b.has_smooth_lobes(),
            Bsdf::Layered(b) => b.has_smooth_lobes(),
            Bsdf::Dielectric(_) => false,
        }
    }

    /// Whether light crosses the surface (glass, glTF's diffuse transmission): light from
    /// below it can reach the viewer.
    pub fn transmits(&self) -> bool {
        match self {
            Bsdf::Dielectric(_) | Bsdf::RoughDielectric(_) => true,
            Bsdf::Gltf(b) => b.transmits(),
            Bsdf::Layered(b) => b.base.transmits(),
            Bsdf::Lambert(_) | Bsdf::Phong(_) => false,
        }
    }

    /// Whether the local frame is the geometric normal turned to the viewer (glass, which
    /// refracts about it) rather than the shading normal.
    pub fn geometric_frame(&self) -> bool {
        matches!(self, Bsdf::Dielectric(_) | Bsdf::RoughDielectric(_))
    }
}

/// A cosine-distributed direction of the upper hemisphere (Malley: a uniform point of the disk
/// lifted onto it), density cos θ/π.
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = crate::sampler::concentric_disk(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// The perceived brightness of a linear RGB colour (Rec. 709 weights), for choosing lobes.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// The sample of a reflection lobe that drew `wi` (local), where the BSDF's f is `f` and its
/// mixed density `pdf`: `None` below the surface or where the density vanishes.
pub fn reflected(wi: Vec3, f: Vec3, pdf: f32, lobe: Lobe) -> Option<BsdfSample> {
    if wi.z <= 0.0 || pdf <= 0.0 {
        return None;
    }
    Some(BsdfSample {
        wi,
        weight: f * (wi.z / pdf),
        pdf,
        lobe: Lobe::REFLECTION | lobe,
    })
}

/// The mirror image of local `wo` about +Z.
pub fn mirror(wo: Vec3) -> Vec3 {
    Vec3::new(-wo.x, -wo.y, wo.z)
}

/// The sample points the BSDF tests draw with: an n×n jittered grid of u (seeded) and, for the
/// lobe choice, a Weyl sequence (spread evenly, unrelated to u's grid).
#[cfg(test)]
pub(crate) fn test_samples(n: u32, seed: u64) -> impl Iterator<Item = (Vec2, f32)> {
    let mut rng = crate::sampler::PixelRng::new(seed, 1, 2);
    (0..n * n).map(move |k| {
        let (i, j) = (k / n, k % n);
        let u = Vec2::new(
            (i as f32 + rng.next_f32()) / n as f32,
            (j as f32 + rng.next_f32()) / n as f32,
        );
        (u, (f64::from(k) * 0.618_033_988_749_895).fract() as f32)
    })
}
