//! KHR_materials_anisotropy's specular lobe: GGX stretched along a direction t of the tangent
//! plane, with the extension's widths and its height-correlated visibility.
//!
//! ```text
//! α_t = mix(α, 1, strength²),  α_b = α,  α = roughness²,  b = n × t
//! D = a²·w²/π,  a = α_t·α_b,  w = a/|(α_b·t·h, α_t·b·h, a·n·h)|²
//! V = ½ / (n·l·|(α_t·t·v, α_b·b·v, n·v)| + n·v·|(α_t·t·l, α_b·b·l, n·l)|), at most 1
//! ```
//!
//! f's specular part is F·D·V where Appendix B has F·D·V with its separable V; the extension
//! replaces both terms wherever a material carries it, at strength 0 too.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use crate::material::Anisotropy;
use crate::material::brdf::MIN_ALPHA;

/// The lobe's widths (α_t along the direction, α_b across it) for a material of perceptual
/// `roughness`, each at least [`MIN_ALPHA`].
pub fn widths(roughness: f32, anisotropy: &Anisotropy) -> Vec2 {
    let alpha = roughness * roughness;
    let s2 = anisotropy.strength * anisotropy.strength;
    let along = alpha * (1.0 - s2) + s2;
    Vec2::new(along.max(MIN_ALPHA), alpha.max(MIN_ALPHA))
}

/// The direction `t` of `anisotropy` made a unit vector perpendicular to the unit normal `n`
/// (any such vector where it gives none).
pub fn direction(anisotropy: &Anisotropy, n: Vec3) -> Vec3 {
    let t = anisotropy.direction;
    (t - n * n.dot(t)).normalize_or(n.any_orthonormal_vector())
}

/// D·V of the lobe of `widths` about unit `n` with direction `t` (unit, perpendicular to
/// `n`) at unit `v`, `l` and half vector `h`; zero where `v` or `l` lies below the surface.
pub fn lobe(widths: Vec2, n: Vec3, t: Vec3, (v, l, h): (Vec3, Vec3, Vec3)) -> f32 {
    let (n_dot_v, n_dot_l, n_dot_h) = (n.dot(v), n.dot(l), n.dot(h));
    if n_dot_v <= 0.0 || n_dot_l <= 0.0 || n_dot_h <= 0.0 {
        return 0.0;
    }
    let b = n.cross(t);
    let (at, ab) = (widths.x, widths.y);
    let a2 = at * ab;
    let f = Vec3::new(ab * t.dot(h), at * b.dot(h), a2 * n_dot_h);
    let w2 = a2 / f.length_squared();
    let d = a2 * w2 * w2 / PI;
    d * visibility(widths, n, t, v, l)
}

/// The lobe's V alone (see [`lobe`]), for `v` and `l` above the surface.
pub fn visibility(widths: Vec2, n: Vec3, t: Vec3, v: Vec3, l: Vec3) -> f32 {
    let b = n.cross(t);
    let (n_dot_v, n_dot_l) = (n.dot(v), n.dot(l));
    let seen =
        |w: Vec3, cos: f32| Vec3::new(widths.x * t.dot(w), widths.y * b.dot(w), cos).length();
    (0.5 / (n_dot_l * seen(v, n_dot_v) + n_dot_v * seen(l, n_dot_l))).min(1.0)
}
