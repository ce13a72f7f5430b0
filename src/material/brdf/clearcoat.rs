//! KHR_materials_clearcoat's layer: a GGX lobe about the coat's own normal N_c — Appendix B's
//! specular_brdf without its Fresnel, α = clearcoatRoughness² — weighed by clearcoat × F_c, F_c
//! being Schlick's Fresnel of ior 1.5 (f0 = 0.04) at |V·N_c| (the extension takes the viewer's
//! angle to the coat's normal, not to the microfacet, so that the layering conserves energy).
//!
//! ```text
//! F_c = 0.04 + (1 − 0.04)(1 − |V·N_c|)⁵
//! coat = D(α_c)·V(α_c) about N_c
//! ```

use glam::Vec3;

use crate::material::brdf::{MIN_ALPHA, distribution, visibility};

/// f0 of the coat (ior 1.5).
pub const COAT_F0: f32 = 0.04;

/// clearcoat × F_c: the share of light the coat takes from a viewer at `cos_v` (= V·N_c).
pub fn weight(clearcoat: f32, cos_v: f32) -> f32 {
    let m = (1.0 - cos_v.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    clearcoat * (COAT_F0 + (1.0 - COAT_F0) * (m2 * m2 * m))
}

/// The coat's GGX width for its perceptual roughness, at least [`MIN_ALPHA`] (point lights
/// see a smooth coat's highlight, as they see a smooth base's).
pub fn alpha(roughness: f32) -> f32 {
    (roughness * roughness).max(MIN_ALPHA)
}

/// The coat's lobe D·V about the unit coat normal `nc` for unit `v` and `l`, per steradian;
/// zero where either lies below the coat.
pub fn lobe(alpha: f32, nc: Vec3, v: Vec3, l: Vec3) -> f32 {
    let (n_dot_l, n_dot_v) = (nc.dot(l), nc.dot(v));
    if n_dot_l.is_nan() || n_dot_l <= 0.0 || n_dot_v.is_nan() || n_dot_v <= 0.0 {
        return 0.0;
    }
    let h = (v + l).normalize_or(nc);
    distribution(nc.dot(h), alpha) * visibility(n_dot_l, n_dot_v, l.dot(h), v.dot(h), alpha)
}
