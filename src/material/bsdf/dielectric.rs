//! Smooth glass as a BSDF: at each interaction the exact Fresnel reflectance chooses between the
//! mirror reflection and the refraction by Snell's law (total internal reflection leaves only
//! the first), so each ray carries its whole weight on; a thin wall lets the transmitted share
//! through unbent. Radiance crossing from index n2 into n1 is scaled by (n1/n2)² (it is L/n²
//! that is conserved along a ray), and by the transmission colour. A thin film over it
//! (KHR_materials_iridescence) colours the reflectance.

use glam::Vec3;

use crate::material::Iridescence;
use crate::material::brdf::iridescence::glass_reflectance;
use crate::material::bsdf::{BsdfSample, Lobe, mirror};
use crate::material::dielectric::{fresnel_reflectance, refract};

/// A smooth interface between the medium the viewer is in (index `n1`) and the other side's
/// (`n2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothDielectric {
    /// The index on the viewer's side.
    pub n1: f32,
    /// The index across the surface.
    pub n2: f32,
    /// k_t: the colour transmitted light is multiplied by.
    pub transmission: Vec3,
    /// A thin wall: light crosses unbent into the medium it came from.
    pub thin_walled: bool,
    /// The thin film over the interface on the viewer's side (KHR_materials_iridescence).
    pub film: Option<Iridescence>,
}

impl SmoothDielectric {
    /// Reflection (probability R) or transmission (1 − R), chosen by `u_lobe`; the local frame's
    /// +Z faces the viewer.
    pub fn sample(&self, wo: Vec3, u_lobe: f32) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (n1, n2) = (self.n1, self.n2);
        // With a film the reflectance is a colour: the reflection is chosen by its largest
        // channel and carries the colour over it.
        let (reflectance, tint) = match &self.film {
            None => (fresnel_reflectance(wo.z, n1, n2), Vec3::ONE),
            Some(film) => {
                let rgb = glass_reflectance(Some(film), wo.z, n1, n2);
                let most = rgb.max_element();
                (most, rgb / most.max(f32::MIN_POSITIVE))
            }
        };
        let crossing = if self.thin_walled {
            Some(-wo)
        } else {
            refract(-wo, Vec3::Z, n1, n2)
        };
        match crossing {
            Some(wi) if u_lobe >= reflectance => {
                let scale = if self.thin_walled {
                    1.0
                } else {
                    (n1 / n2) * (n1 / n2)
                };
                Some(BsdfSample {
                    wi: wi.normalize_or_zero(),
                    weight: self.transmission * scale,
                    pdf: 1.0 - reflectance,
                    lobe: Lobe::TRANSMISSION | Lobe::DELTA,
                })
            }
            _ => Some(BsdfSample {
                wi: mirror(wo),
                weight: tint,
                pdf: reflectance,
                lobe: Lobe::REFLECTION | Lobe::DELTA,
            }),
        }
    }
}
