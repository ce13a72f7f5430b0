//! KHR_materials_sheen's layer: the "Charlie" microfiber lobe of Conty and Kulla (2017) as the
//! extension writes it, with its visibility term and the directional albedo E(cos θ) that
//! scales the base beneath it.
//!
//! ```text
//! α_g = r²,  D = (2 + 1/α_g)·sin²θ_h^(1/(2α_g)) / 2π
//! Λ(c) = exp(L(c)) for c < 0.5, else exp(2L(0.5) − L(1 − c));  L(x) = a/(1 + b·x^c) + d·x + e
//! V = 1 / ((1 + Λ(N·V) + Λ(N·L))·4·N·V·N·L),   sheen = D·V
//! E(μ) = ∫ D·V·cos θ_l dω_l   (the lobe's albedo towards a viewer at μ = N·V)
//! ```
//!
//! The extension leaves E to a lookup table; raio computes its own, once per process and only
//! where a scene has sheen, by a midpoint quadrature (accumulated in f64) of this very lobe on
//! a grid of μ and r, and interpolates it bilinearly (`tests` measure it against a finer
//! quadrature). r is kept at least [`MIN_ROUGHNESS`]: at r = 0 the lobe's 1/α_g exponent is
//! infinite. The fitted Λ lets E pass 1 at grazing angles for small r (by 3 % at r = 0.1, μ =
//! 0.05): the table keeps it at most 1.

use std::f32::consts::PI;
use std::sync::OnceLock;

use glam::Vec3;

/// The least sheen roughness the lobe is evaluated with (α_g ≈ 0.005).
pub const MIN_ROUGHNESS: f32 = 0.07;

/// Rows (μ from 0 to 1) and columns (r from 0 to 1) of the albedo table.
const TABLE_MU: usize = 33;
const TABLE_R: usize = 25;

/// α_g of sheen roughness `r` (clamped to [`MIN_ROUGHNESS`], 1).
fn alpha_g(r: f32) -> f32 {
    let r = r.clamp(MIN_ROUGHNESS, 1.0);
    r * r
}

/// The Charlie distribution of fibre normals at `n_dot_h`.
pub fn distribution(n_dot_h: f32, alpha_g: f32) -> f32 {
    let inv = 1.0 / alpha_g;
    let sin2 = (1.0 - n_dot_h * n_dot_h).max(0.0);
    (2.0 + inv) * sin2.powf(0.5 * inv) / (2.0 * PI)
}

/// The fit L(x) of the lobe's Λ, its coefficients blended by (1 − α_g)².
fn fit(x: f32, alpha_g: f32) -> f32 {
    let t = (1.0 - alpha_g) * (1.0 - alpha_g);
    let mix = |a: f32, b: f32| a + (b - a) * t;
    let a = mix(21.5473, 25.3245);
    let b = mix(3.82987, 3.32435);
    let c = mix(0.19823, 0.16801);
    let d = mix(-1.97760, -1.27393);
    let e = mix(-4.32054, -4.85967);
    a / (1.0 + b * x.powf(c)) + d * x + e
}

/// Λ of a direction at `cos` from the normal.
fn lambda(cos: f32, alpha_g: f32) -> f32 {
    let c = cos.abs();
    if c < 0.5 {
        fit(c, alpha_g).exp()
    } else {
        (2.0 * fit(0.5, alpha_g) - fit(1.0 - c, alpha_g)).exp()
    }
}

/// The visibility V = G/(4·N·V·N·L) of the lobe.
pub fn visibility(n_dot_v: f32, n_dot_l: f32, alpha_g: f32) -> f32 {
    1.0 / ((1.0 + lambda(n_dot_v, alpha_g) + lambda(n_dot_l, alpha_g)) * (4.0 * n_dot_v * n_dot_l))
}

/// The sheen lobe D·V (per steradian, before the sheen colour) of roughness `r` at a pair of
/// cosines to the normal and the half vector's; zero where either direction lies below.
pub fn lobe(r: f32, n_dot_v: f32, n_dot_l: f32, n_dot_h: f32) -> f32 {
    if n_dot_v.is_nan() || n_dot_v <= 0.0 || n_dot_l.is_nan() || n_dot_l <= 0.0 {
        return 0.0;
    }
    let a = alpha_g(r);
    distribution(n_dot_h, a) * visibility(n_dot_v, n_dot_l, a)
}

/// E(μ) of roughness `r` by a midpoint quadrature over the hemisphere of `wi` (cos θ in
/// `n_theta` steps, φ over [0, π] in `n_phi`, the lobe being symmetric about the plane of
/// incidence), accumulated in f64.
pub fn albedo_by_quadrature(r: f32, mu: f32, n_theta: u32, n_phi: u32) -> f64 {
    let mu = mu.clamp(1e-3, 1.0);
    let v = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let cell = (1.0 / f64::from(n_theta)) * (std::f64::consts::PI / f64::from(n_phi)) * 2.0;
    let mut sum = 0.0;
    for i in 0..n_theta {
        let z = (f64::from(i) + 0.5) / f64::from(n_theta);
        let s = (1.0 - z * z).sqrt();
        for j in 0..n_phi {
            let phi = (f64::from(j) + 0.5) / f64::from(n_phi) * std::f64::consts::PI;
            let l = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32);
            let h = (v + l).normalize();
            sum += f64::from(lobe(r, mu, l.z, h.z)) * z * cell;
        }
    }
    sum
}

/// The albedo table: rows by √μ = i/(TABLE_MU − 1) (E changes fastest at grazing angles),
/// columns by ln r from ln [`MIN_ROUGHNESS`] to 0 in equal steps (E changes fastest in r
/// where r is small).
fn table() -> &'static [f32] {
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Vec::with_capacity(TABLE_MU * TABLE_R);
        for i in 0..TABLE_MU {
            let root = i as f32 / (TABLE_MU - 1) as f32;
            for j in 0..TABLE_R {
                let r = MIN_ROUGHNESS.powf(1.0 - j as f32 / (TABLE_R - 1) as f32);
                t.push(albedo_by_quadrature(r, root * root, 64, 32).min(1.0) as f32);
            }
        }
        t
    })
}

/// E(μ) of roughness `r` at `cos` (= μ) from the table, interpolated bilinearly, at most 1
/// (the lobe's fitted Λ lets its quadrature pass 1 by a few per cent at grazing angles and
/// small r).
pub fn albedo(r: f32, cos: f32) -> f32 {
    let t = table();
    let x = cos.clamp(0.0, 1.0).sqrt() * (TABLE_MU - 1) as f32;
    let y = (1.0 - r.clamp(MIN_ROUGHNESS, 1.0).ln() / MIN_ROUGHNESS.ln()) * (TABLE_R - 1) as f32;
    let (i, j) = (
        (x as usize).min(TABLE_MU - 2),
        (y as usize).min(TABLE_R - 2),
    );
    let (fx, fy) = (x - i as f32, y - j as f32);
    let at = |i: usize, j: usize| t[i * TABLE_R + j];
    let row = |i: usize| at(i, j) + (at(i, j + 1) - at(i, j)) * fy;
    row(i) + (row(i + 1) - row(i)) * fx
}

/// What the sheen leaves of the base beneath it: min(1 − max(color)·E(N·V), 1 − max(color)·E(N·L)).
pub fn albedo_scaling(color: Vec3, r: f32, n_dot_v: f32, n_dot_l: f32) -> f32 {
    let strength = color.max_element();
    if strength <= 0.0 {
        return 1.0;
    }
    (1.0 - strength * albedo(r, n_dot_v)).min(1.0 - strength * albedo(r, n_dot_l))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_a_finer_quadrature_between_its_nodes() {
        // Between the nodes (where interpolation errs most) against 6× finer quadrature (of E
        // at most 1, as the table keeps it): within 5e-3 from r = 0.3 up, within 2.5e-2 at
        // r = 0.1, where E falls from 1 to 0 between μ = 0.05 and 0.4.
        for &(r, tolerance) in &[
            (0.1f32, 2.5e-2),
            (0.33, 5e-3),
            (0.5, 5e-3),
            (0.77, 5e-3),
            (0.97, 5e-3),
        ] {
            let mut worst = 0.0f64;
            for &mu in &[0.05f32, 0.2, 0.41, 0.66, 0.93] {
                let exact = albedo_by_quadrature(r, mu, 384, 192).min(1.0);
                worst = worst.max((f64::from(albedo(r, mu)) - exact).abs());
            }
            println!("sheen albedo table at r = {r}: worst |ΔE| {worst:.2e}");
            assert!(worst < tolerance, "r {r}: {worst}");
        }
    }

    #[test]
    fn the_albedo_stays_below_one_and_grows_with_roughness() {
        // The table keeps the albedo in [0, 1]; rougher fibres reflect more seen from above.
        for i in 0..TABLE_MU {
            let mu = i as f32 / (TABLE_MU - 1) as f32;
            for j in 0..TABLE_R {
                let e = albedo(j as f32 / (TABLE_R - 1) as f32, mu);
                assert!((0.0..=1.0).contains(&e), "E({mu}) = {e}");
            }
        }
        assert!(albedo(1.0, 1.0) > albedo(0.3, 1.0));
    }
}
