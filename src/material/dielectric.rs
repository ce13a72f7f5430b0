//! Light at the interface of two transparent media: Snell's law, the exact (unpolarised) Fresnel
//! reflectance with total internal reflection, and the stack of media a ray is inside, so that
//! nested media (a glass in water) give each interface the index ratio of its two sides.

use glam::Vec3;

use crate::material::Dielectric;

/// The fraction of unpolarised light reflected at an interface from index `n1` to index `n2`,
/// for an incidence cosine `cos_i` (> 0): the mean of the s- and p-polarised reflectances,
/// R_s = ((n1 cos i − n2 cos t)/(n1 cos i + n2 cos t))², R_p = ((n1 cos t − n2 cos i)/(n1 cos t +
/// n2 cos i))². 1 beyond the critical angle (total internal reflection).
pub fn fresnel_reflectance(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// The refracted unit direction of unit direction `d` through an interface with unit normal `n`
/// facing the incoming side (d·n < 0), from index `n1` to `n2`; `None` on total internal
/// reflection. Snell: n1 sin i = n2 sin t, in the plane of d and n.
pub fn refract(d: Vec3, n: Vec3, n1: f32, n2: f32) -> Option<Vec3> {
    let eta = n1 / n2;
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((eta * d + (eta * cos_i - cos_t) * n).normalize())
}

/// The wavelengths (nm) the red, green and blue channels are traced at through dispersive glass:
/// Fraunhofer's C, d and F lines, those of the Abbe number V_d = (n_d − 1)/(n_F − n_C), so that
/// green sees the material's own index and red and blue the ends of its spread.
pub const CHANNEL_WAVELENGTHS: [f32; 3] = [656.3, 587.6, 486.1];

/// KHR_materials_dispersion's index at channel `channel` ([`CHANNEL_WAVELENGTHS`]) of glass of
/// index `ior` (n_d) and dispersion `dispersion` (20/V_d): the two-term Cauchy fit the extension
/// gives, max(n_d + (n_d − 1)/V_d·(523655/λ² − 1.5168), 1). `ior` itself without dispersion.
pub fn dispersed_ior(ior: f32, dispersion: f32, channel: usize) -> f32 {
    if dispersion <= 0.0 {
        return ior;
    }
    let lambda = CHANNEL_WAVELENGTHS[channel.min(2)];
    let inverse_abbe = dispersion / 20.0;
    (ior + (ior - 1.0) * inverse_abbe * (523_655.0 / (lambda * lambda) - 1.5168)).max(1.0)
}

impl Media {
    /// The index of refraction the ray travels in now, at channel `channel` where it is
    /// traced by one channel through dispersive glass.
    pub fn ior_at(&self, channel: Option<usize>) -> f32 {
        match (self.current(), channel) {
            (Some(m), Some(c)) => dispersed_ior(m.ior, m.dispersion, c),
            (Some(m), None) => m.ior,
            (None, _) => 1.0,
        }
    }

    /// Whether the ray travels in dispersive glass.
    pub fn disperses(&self) -> bool {
        self.current().is_some_and(|m| m.dispersion > 0.0)
    }
}

/// A medium a ray travels in: which material bounds it, its index of refraction and its
/// Beer–Lambert absorption coefficient per colour channel (per unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Medium {
    /// The material whose surface bounds the medium.
    pub material: usize,
    /// Index of refraction.
    pub ior: f32,
    /// Absorption coefficient σ: radiance falls by exp(−σ·d) over a distance d.
    pub absorption: Vec3,
    /// Its glass's dispersion (20/V_d, 0: none).
    pub dispersion: f32,
}

/// The most media one ray can be inside at once; deeper nesting keeps the innermost.
pub const MAX_NESTING: usize = 8;

/// The media a ray is inside, innermost last; empty is the surrounding air (index 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Media {
    stack: [Option<Medium>; MAX_NESTING],
    len: usize,
}

impl Media {
    /// Outside every medium: the surrounding air.
    pub const AIR: Media = Media {
        stack: [None; MAX_NESTING],
        len: 0,
    };

    /// The medium the ray travels in now (`None`: air).
    pub fn current(&self) -> Option<Medium> {
        self.len.checked_sub(1).and_then(|i| self.stack[i])
    }

    /// The index of refraction the ray travels in now.
    pub fn ior(&self) -> f32 {
        self.current().map_or(1.0, |m| m.ior)
    }

    /// The media after entering `medium`.
    pub fn entering(&self, medium: Medium) -> Media {
        let mut next = *self;
        if next.len == MAX_NESTING {
            next.stack.copy_within(1.., 0);
            next.len -= 1;
        }
        next.stack[next.len] = Some(medium);
        next.len += 1;
        next
    }

    /// The media across a surface of `glass` (material `material`) met from its front or its
    /// back: entering the front goes into the material's medium, leaving through the back
    /// returns to the one around it, and nothing lies behind a thin wall but what was in front.
    pub fn beyond(&self, glass: &Dielectric, material: usize, front_face: bool) -> Media {
        if glass.thin_walled {
            *self
        } else if front_face {
            self.entering(Medium {
                material,
                ior: glass.ior,
                absorption: glass.absorption,
                dispersion: glass.dispersion,
            })
        } else {
            self.leaving(material)
        }
    }

    /// The media after leaving the innermost medium bounded by `material` (unchanged when the ray
    /// was not inside it: a surface met from inside without having been entered).
    pub fn leaving(&self, material: usize) -> Media {
        let mut next = *self;
        if let Some(i) = (0..next.len)
            .rev()
            .find(|&i| next.stack[i].is_some_and(|m| m.material == material))
        {
            next.stack.copy_within(i + 1..next.len, i);
            next.len -= 1;
            next.stack[next.len] = None;
        }
        next
    }
}
