//! The layers over Appendix B's base, stacked as KHR_materials_clearcoat and _sheen write it:
//! the sheen lies on the base, the clear coat on both.
//!
//! ```text
//! f = c·F_c·coat + (1 − c·F_c)·(sheenColor·sheen + s·base)
//! s = min(1 − max(sheenColor)·E(N·V), 1 − max(sheenColor)·E(N·L))
//! ```
//!
//! c is the clearcoat factor, F_c the coat's Fresnel at V·N_c ([`clearcoat`]), `sheen` the
//! Charlie lobe and E its albedo ([`sheen`]); `base` is [`crate::material::brdf::evaluate`].
//! Without layers f is exactly `base`. The coat's normal N_c is its own (the clearcoat normal
//! map, else the surface's normal before the base's normal map); the sheen and base share the
//! shading normal. Emission lies under the coat and is darkened by 1 − c·F_c.

use glam::Vec3;

use crate::material::brdf::{self, clearcoat, sheen};
use crate::material::{Layers, MetallicRoughness};

/// The normals a layered point is shaded with: the base's (and the sheen's) and the coat's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normals {
    /// The shading normal (normal-mapped).
    pub base: Vec3,
    /// The clear coat's normal.
    pub coat: Vec3,
}

/// What the layers make of a pair of directions: the coat's share c·F_c and the sheen's
/// albedo scaling s of the base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stack {
    /// c·F_c at the viewer.
    pub coat: f32,
    /// s at the pair (1 without sheen).
    pub scaling: f32,
}

impl Stack {
    /// The stack for a viewer at `coat_cos_v` from the coat's normal and the pair's cosines to
    /// the shading normal.
    pub fn at(layers: &Layers, coat_cos_v: f32, n_dot_v: f32, n_dot_l: f32) -> Stack {
        Stack {
            coat: clearcoat::weight(layers.clearcoat, coat_cos_v),
            scaling: sheen::albedo_scaling(
                layers.sheen_color,
                layers.sheen_roughness,
                n_dot_v,
                n_dot_l,
            ),
        }
    }

    /// f from the layers' lobes at the pair: the coat's (`coat`, before its weight), the
    /// sheen's (`sheen`, before its colour) and the base's (`base`).
    pub fn combine(&self, layers: &Layers, coat: f32, sheen: f32, base: Vec3) -> Vec3 {
        Vec3::splat(self.coat * coat)
            + (1.0 - self.coat) * (layers.sheen_color * sheen + self.scaling * base)
    }

    /// What multiplies the base's light: (1 − c·F_c)·s.
    pub fn under(&self) -> f32 {
        (1.0 - self.coat) * self.scaling
    }
}

/// The sheen lobe of `layers` at unit `v`, `l` about the unit normal `n` (zero without sheen).
pub fn sheen_lobe(layers: &Layers, n: Vec3, v: Vec3, l: Vec3) -> f32 {
    if layers.sheen_color.max_element() <= 0.0 {
        return 0.0;
    }
    let h = (v + l).normalize_or(n);
    sheen::lobe(layers.sheen_roughness, n.dot(v), n.dot(l), n.dot(h))
}

/// The layered f(v, l) per steradian at a point of base colour `base` (what
/// [`brdf::evaluate`] is without layers, and exactly it where `m` has none).
pub fn evaluate(m: &MetallicRoughness, base: Vec3, normals: Normals, v: Vec3, l: Vec3) -> Vec3 {
    let n = normals.base;
    if m.layers.is_empty() {
        return brdf::evaluate(m, base, n, v, l);
    }
    let (n_dot_v, n_dot_l) = (n.dot(v), n.dot(l));
    if n_dot_l.is_nan() || n_dot_l <= 0.0 || n_dot_v.is_nan() || n_dot_v <= 0.0 {
        return Vec3::ZERO;
    }
    let layers = &m.layers;
    let coat_alpha = clearcoat::alpha(layers.clearcoat_roughness);
    let coat = clearcoat::lobe(coat_alpha, normals.coat, v, l);
    let stack = Stack::at(layers, normals.coat.dot(v), n_dot_v, n_dot_l);
    let sheen = sheen_lobe(layers, n, v, l);
    stack.combine(layers, coat, sheen, brdf::evaluate(m, base, n, v, l))
}

/// `albedo` (a share of the base's of light from all around) under the layers for a viewer
/// `v`, the coat adding `coat` × its weight and the sheen its albedo E(N·V) (exactly `albedo`
/// without layers).
fn all_around(m: &MetallicRoughness, normals: Normals, v: Vec3, coat: f32, albedo: Vec3) -> Vec3 {
    if m.layers.is_empty() {
        return albedo;
    }
    let layers = &m.layers;
    let n_dot_v = normals.base.dot(v).max(0.0);
    let stack = Stack::at(layers, normals.coat.dot(v), n_dot_v, n_dot_v);
    let sheen = sheen::albedo(layers.sheen_roughness, n_dot_v);
    stack.combine(layers, coat, sheen, albedo)
}

/// The share of light from all around (an ambient term) a viewer `v` receives: the base's
/// diffuse albedo and mirror weight at H = N under the layers, plus the sheen's albedo and the
/// coat's c·F_c.
pub fn ambient_albedo(m: &MetallicRoughness, base: Vec3, normals: Normals, v: Vec3) -> Vec3 {
    let n_dot_v = normals.base.dot(v).max(0.0);
    let albedo = brdf::diffuse_albedo(m, base, n_dot_v) + brdf::mirror_weight(m, base, n_dot_v);
    all_around(m, normals, v, 1.0, albedo)
}

/// The share of an environment's light (gathered over the hemisphere, as on a Lambertian
/// surface) a viewer `v` receives: the base's diffuse albedo under the layers, plus the
/// sheen's albedo — its broad lobe gathers light as the diffuse one does (an approximation).
pub fn environment_albedo(m: &MetallicRoughness, base: Vec3, normals: Normals, v: Vec3) -> Vec3 {
    let n_dot_v = normals.base.dot(v).max(0.0);
    all_around(m, normals, v, 0.0, brdf::diffuse_albedo(m, base, n_dot_v))
}

/// What the layers leave of light the base passes up towards `v` from beneath (diffuse
/// transmission, [`brdf::evaluate_transmission`]): (1 − c·F_c)·s, the sheen's scaling taken
/// at the viewer alone (an approximation: the light arrives through the base, not the sheen).
pub fn transmission_scale(layers: &Layers, normals: Normals, v: Vec3) -> f32 {
    if layers.is_empty() {
        return 1.0;
    }
    let n_dot_v = normals.base.dot(v).max(0.0);
    Stack::at(layers, normals.coat.dot(v), n_dot_v, n_dot_v).under()
}

/// The layered f(v, l) per steradian of a light `l` on the far side of the surface: the
/// base's diffuse transmission under the layers ([`transmission_scale`]).
pub fn evaluate_transmission(m: &MetallicRoughness, normals: Normals, v: Vec3, l: Vec3) -> Vec3 {
    let through = brdf::evaluate_transmission(m, normals.base, v, l);
    if through == Vec3::ZERO {
        return through;
    }
    through * transmission_scale(&m.layers, normals, v)
}

/// What the coat leaves of the light emitted beneath it towards `v`: 1 − c·F_c.
pub fn emission_scale(layers: &Layers, coat_normal: Vec3, v: Vec3) -> f32 {
    1.0 - clearcoat::weight(layers.clearcoat, coat_normal.dot(v))
}
