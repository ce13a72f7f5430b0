//! Glossy reflection by the GGX (Trowbridge–Reitz) microfacet lobe: its distribution of normals,
//! Smith's masking term and Heitz's sampling of the normals visible from the viewer (JCGT 2018),
//! so that a sampled reflection ray weighs only the masking of its own direction; and the
//! anisotropic lobe of two widths (KHR_materials_anisotropy's), sampled the same way.
//!
//! With the separable masking-shadowing G = G1(v)·G1(l), the lobe f = F·D·G/(4|n·v||n·l|)
//! sampled by visible normals has f·|n·l|/pdf = F·G1(l): each glossy ray brings back what it
//! sees times G1(l), times the material's reflectivity F.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

/// Roughness at or below which a reflective material is a perfect mirror (one ray, no lobe):
/// α = 0.05² spreads a reflection by well under a degree.
pub const MIRROR_ROUGHNESS: f32 = 0.05;
/// Default glossy rays per camera-ray hit (one per hit further down the tree).
pub const DEFAULT_GLOSSY_SAMPLES: u32 = 8;
/// Most glossy rays per camera-ray hit.
pub const MAX_GLOSSY_SAMPLES: u32 = 1024;

/// The GGX distribution of normals D(h) for width α, in the frame where the surface normal is
/// +Z (`cos` = h.z).
pub fn ggx_distribution(cos: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = cos * cos * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// Smith's masking G1 of a direction at `cos` from the normal, for GGX of width α.
pub fn smith_masking(cos: f32, alpha: f32) -> f32 {
    if cos <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    2.0 * cos / (cos + (a2 + (1.0 - a2) * cos * cos).sqrt())
}

/// The anisotropic GGX distribution of normals D(h) for widths α_x, α_y (`alpha`) along the
/// frame's x and y axes, in the frame where the surface normal is +Z:
/// 1/(π·α_x·α_y·((h_x/α_x)² + (h_y/α_y)² + h_z²)²); [`ggx_distribution`] where they are equal.
pub fn ggx_distribution_anisotropic(h: Vec3, alpha: Vec2) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let d = Vec3::new(h.x / alpha.x, h.y / alpha.y, h.z).length_squared();
    1.0 / (PI * alpha.x * alpha.y * d * d)
}

/// Smith's masking G1 of unit `w` (normal +Z) for anisotropic GGX of widths `alpha`:
/// 2·w_z/(w_z + |(α_x·w_x, α_y·w_y, w_z)|).
pub fn smith_masking_anisotropic(w: Vec3, alpha: Vec2) -> f32 {
    if w.z <= 0.0 {
        return 0.0;
    }
    let stretched = Vec3::new(alpha.x * w.x, alpha.y * w.y, w.z).length();
    2.0 * w.z / (w.z + stretched)
}

/// A microfacet normal drawn from the GGX normals of width α visible from `v` (unit, in the
/// frame where the surface normal is +Z, v.z > 0), from the unit-square point `u`.
pub fn sample_visible_normal(v: Vec3, alpha: f32, u: Vec2) -> Vec3 {
    sample_visible_normal_anisotropic(v, Vec2::splat(alpha), u)
}

/// [`sample_visible_normal`] for anisotropic GGX of widths `alpha` along the frame's x and y.
pub fn sample_visible_normal_anisotropic(v: Vec3, alpha: Vec2, u: Vec2) -> Vec3 {
    // Stretch the view into the frame where the lobe is the hemisphere of the unit sphere.
    let vh = Vec3::new(alpha.x * v.x, alpha.y * v.y, v.z).normalize();
    let across = vh.x * vh.x + vh.y * vh.y;
    let t1 = if across > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / across.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    // A point of the unit disk, its lower half squeezed by how much of the hemisphere the
    // view's projection hides.
    let r = u.x.sqrt();
    let phi = TAU * u.y;
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
    let up = (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    let nh = p1 * t1 + p2 * t2 + up * vh;
    // Unstretch.
    Vec3::new(alpha.x * nh.x, alpha.y * nh.y, nh.z.max(0.0)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distribution_is_normalised_over_projected_area() {
        // ∫ D(h) cos θ_h dω = 1.
        for alpha in [0.05f32, 0.3, 0.8] {
            let n = 20_000;
            let mut sum = 0.0f64;
            for k in 0..n {
                let theta = (k as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
                let cos = theta.cos() as f32;
                sum += f64::from(ggx_distribution(cos, alpha))
                    * theta.cos()
                    * theta.sin()
                    * std::f64::consts::TAU
                    * (std::f64::consts::FRAC_PI_2 / n as f64);
            }
            assert!((sum - 1.0).abs() < 2e-3, "α {alpha}: {sum}");
        }
    }

    #[test]
    fn visible_normals_face_the_viewer_and_the_lobe() {
        let v = Vec3::new(0.6, 0.0, 0.8);
        for k in 0..1000 {
            let u = Vec2::new((k as f32 + 0.5) / 1000.0, (k as f32 * 0.618_034).fract());
            let h = sample_visible_normal(v, 0.4, u);
            assert!((h.length() - 1.0).abs() < 1e-5 && h.z >= 0.0);
            assert!(h.dot(v) >= -1e-6, "a hidden normal {h}");
        }
        // A nearly smooth lobe gives nearly the normal.
        let h = sample_visible_normal(v, 1e-4, Vec2::new(0.7, 0.3));
        assert!(h.z > 0.9999);
    }
}
