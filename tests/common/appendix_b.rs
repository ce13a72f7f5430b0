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

/// GGX D·V of roughness `roughness` about the unit normal `n` in f64 (Appendix B's specular
/// term without Fresnel); zero where `v` or `l` lies below `n`.
pub fn ggx_lobe(roughness: f64, n: DVec3, v: DVec3, l: DVec3) -> f64 {
    let (nl, nv) = (n.dot(l), n.dot(v));
    if nl <= 0.0 || nv <= 0.0 {
        return 0.0;
    }
    let a2 = (roughness * roughness).powi(2);
    let h = (v + l).normalize();
    let nh = n.dot(h);
    let d = a2 / (PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
    let g1 = |c: f64| 1.0 / (c.abs() + (a2 + (1.0 - a2) * c * c).sqrt());
    d * g1(nl) * g1(nv)
}

/// KHR_materials_clearcoat's coated f in f64, from the extension's formulas: the coat of
/// factor `c` and roughness `rc` about `nc` over `base_f` (the base's f at the same pair).
pub fn coated(c: f64, rc: f64, nc: DVec3, v: DVec3, l: DVec3, base_f: DVec3) -> DVec3 {
    let fc = 0.04 + 0.96 * (1.0 - v.dot(nc).abs()).powi(5);
    base_f * (1.0 - c * fc) + DVec3::splat(c * fc * ggx_lobe(rc, nc, v, l))
}

/// KHR_materials_sheen's Charlie lobe D·V in f64 (roughness r, kept ≥ 0.07 as raio keeps it).
pub fn charlie(r: f64, n: DVec3, v: DVec3, l: DVec3) -> f64 {
    let alpha = r.max(0.07).powi(2);
    let h = (v + l).normalize();
    let sin2 = 1.0 - n.dot(h).powi(2);
    let d = (2.0 + 1.0 / alpha) * sin2.powf(0.5 / alpha) / (2.0 * PI);
    let t = (1.0 - alpha).powi(2);
    let mix = |a: f64, b: f64| a * (1.0 - t) + b * t;
    let fit = |x: f64| {
        mix(21.5473, 25.3245) / (1.0 + mix(3.82987, 3.32435) * x.powf(mix(0.19823, 0.16801)))
            + mix(-1.97760, -1.27393) * x
            + mix(-4.32054, -4.85967)
    };
    let lambda = |c: f64| {
        if c < 0.5 {
            fit(c).exp()
        } else {
            (2.0 * fit(0.5) - fit(1.0 - c)).exp()
        }
    };
    let (nv, nl) = (n.dot(v), n.dot(l));
    d / ((1.0 + lambda(nv) + lambda(nl)) * 4.0 * nv * nl)
}

/// KHR_materials_sheen's f in f64: sheenColor·sheen + base_f·s, with the albedo E(μ) the
/// caller gives (`albedo`).
pub fn sheened(
    color: DVec3,
    r: f64,
    (n, v, l): (DVec3, DVec3, DVec3),
    base_f: DVec3,
    albedo: impl Fn(f64) -> f64,
) -> DVec3 {
    let strength = color.max_element();
    let s = (1.0 - strength * albedo(n.dot(v))).min(1.0 - strength * albedo(n.dot(l)));
    color * charlie(r, n, v, l) + base_f * s
}
