//! glTF 2.0 Appendix B's metallic-roughness BRDF in f64, written from the spec's formulas, as the tests' reference.

use std::f64::consts::PI;

use glam::DVec3;

/// Appendix B's f(v, l) in f64, from the spec's formulas (no KHR_materials_specular, ior 1.5).
pub fn spec_brdf(
    base: DVec3,
    metallic: f64,
    roughness: f64,
    n: DVec3,
    v: DVec3,
    l: DVec3,
) -> DVec3 {
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    let h = (v + l).normalize();
    let (nl, nv, nh, vh, hl) = (n.dot(l), n.dot(v), n.dot(h), v.dot(h), h.dot(l));
    let d = a2 / (PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
    let g1 = |c: f64| 1.0 / (c.abs() + (a2 + (1.0 - a2) * c * c).sqrt());
    let vis = if hl > 0.0 && vh > 0.0 {
        g1(nl) * g1(nv)
    } else {
        0.0
    };
    let specular = vis * d;
    let schlick = |f0: DVec3| f0 + (DVec3::ONE - f0) * (1.0 - vh.abs()).powi(5);
    let metal = schlick(base) * specular;
    let fr = schlick(DVec3::splat(0.04));
    let dielectric = (DVec3::ONE - fr) * base / PI + fr * specular;
    dielectric.lerp(metal, metallic)
}
