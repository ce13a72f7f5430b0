//! KHR_materials_anisotropy means what its extension says: a sphere and a plane under a point
//! light against the extension's stretched lobe computed here in f64 (the round lobe it
//! replaces shown failing); the path integrator's sampling of the lobe against an f64
//! quadrature of the same formula (its directional albedo and the share of directions it
//! draws); and the loader reading AnisotropyStrengthTest's strengths.

mod common;

use std::f64::consts::PI;

use glam::{DVec3, Vec2, Vec3};
use raio::material::bsdf::Bsdf;
use raio::material::bsdf::gltf::GltfBsdf;
use raio::material::{Anisotropy, Material, MetallicRoughness, Model};
use raio::scene::Scene;

use common::appendix_b::spec_brdf;
use common::point_lit::{median_and_worst, relative_errors};

/// (base colour, metallic, roughness, strength, rotation) of the sphere and of the plane.
const SURFACES: [(Vec3, f32, f32, f32, f32); 2] = [
    (Vec3::new(0.9, 0.6, 0.3), 1.0, 0.35, 0.8, 0.6),
    (Vec3::new(0.6, 0.7, 0.5), 0.0, 0.3, 0.5, 1.9),
];

fn anisotropic(
    (base, metallic, roughness, strength, rotation): (Vec3, f32, f32, f32, f32),
) -> Material {
    Material::metallic_roughness(
        "brushed".into(),
        MetallicRoughness {
            base_color: base,
            metallic,
            roughness,
            anisotropy: Some(Anisotropy {
                strength,
                rotation: Vec2::new(rotation.cos(), rotation.sin()),
                direction: Vec3::ZERO,
            }),
            ..MetallicRoughness::default()
        },
    )
}

/// The extension's D·V in f64: GGX of widths α_t = mix(α, 1, s²) along unit `t` and α_b = α
/// across it, with its height-correlated V (each width at least 1e-4, as raio keeps them).
fn stretched_lobe(roughness: f64, strength: f64, n: DVec3, t: DVec3, v: DVec3, l: DVec3) -> f64 {
    let (nv, nl) = (n.dot(v), n.dot(l));
    if nv <= 0.0 || nl <= 0.0 {
        return 0.0;
    }
    let alpha = roughness * roughness;
    let s2 = strength * strength;
    let (at, ab) = ((alpha * (1.0 - s2) + s2).max(1e-4), alpha.max(1e-4));
    let b = n.cross(t);
    let h = (v + l).normalize();
    let a2 = at * ab;
    let f = DVec3::new(ab * t.dot(h), at * b.dot(h), a2 * n.dot(h));
    let w2 = a2 / f.length_squared();
    let d = a2 * w2 * w2 / PI;
    let seen = |w: DVec3, c: f64| DVec3::new(at * t.dot(w), ab * b.dot(w), c).length();
    let vis = (0.5 / (nl * seen(v, nv) + nv * seen(l, nl))).min(1.0);
    d * vis
}

/// The direction of a point without mesh tangents (a sphere's, a plane's): the tangent raio
/// takes there (any unit vector perpendicular to `n`, glam's) turned by `rotation` towards
/// n × it.
fn direction(n: DVec3, rotation: f64) -> DVec3 {
    let t = n.any_orthonormal_vector();
    (t * rotation.cos() + n.cross(t) * rotation.sin()).normalize()
}

/// Appendix B's f with the stretched lobe in place of its D·V, in f64.
fn reference(which: usize, n: DVec3, v: DVec3, l: DVec3) -> DVec3 {
    let (base, metallic, roughness, strength, rotation) = SURFACES[which];
    let (base, metallic) = (base.as_dvec3(), f64::from(metallic));
    let t = direction(n, f64::from(rotation));
    let specular = stretched_lobe(f64::from(roughness), f64::from(strength), n, t, v, l);
    let vh = v.dot((v + l).normalize());
    let schlick = |f0: DVec3| f0 + (DVec3::ONE - f0) * (1.0 - vh.abs()).powi(5);
    let metal = schlick(base) * specular;
    let fr = schlick(DVec3::splat(0.04));
    let dielectric = (DVec3::ONE - fr) * base / PI + fr * specular;
    dielectric.lerp(metal, metallic)
}

#[test]
fn an_anisotropic_lobe_under_a_point_light_matches_the_extensions_formula() {
    let materials = SURFACES.map(anisotropic);
    let errors = relative_errors(materials.clone(), reference);
    for (surface, e) in ["sphere", "plane"].iter().zip(&errors) {
        let (median, worst) = median_and_worst(e);
        println!(
            "anisotropy, {surface}: median relative error {median:.2e}, worst {worst:.2e} ({} px)",
            e.len()
        );
        assert!(e.len() > 500, "{surface}: {} px", e.len());
        assert!(median <= 1e-4, "{surface}: median {median:.2e}");
    }
    // The round lobe the extension replaces is far off.
    let round = relative_errors(materials, |which, n, v, l| {
        let (base, metallic, roughness, _, _) = SURFACES[which];
        let (m, r) = (f64::from(metallic), f64::from(roughness));
        spec_brdf(base.as_dvec3(), m, r, n, v, l)
    });
    let (median, _) = median_and_worst(&round[0]);
    println!("the round lobe instead: median relative error {median:.2e} on the sphere");
    assert!(median > 5e-2, "{median}");
}

/// The BSDF the path integrator builds for the sphere's material, its direction `rotation`
/// from the local x axis.
fn path_bsdf(rotation: f32) -> Bsdf {
    let Model::MetallicRoughness(mut material) = anisotropic(SURFACES[0]).model else {
        unreachable!()
    };
    if let Some(a) = &mut material.anisotropy {
        a.direction = Vec3::new(rotation.cos(), rotation.sin(), 0.0);
    }
    Bsdf::Gltf(GltfBsdf {
        material,
        base: SURFACES[0].0,
    })
}

/// ∫ f·cos dω (per channel) and ∫ pdf dω over the upper hemisphere, by the midpoint rule in
/// f64 on a 600 × 1200 grid of (θ, φ); f from [`stretched_lobe`] with the metal's Schlick.
fn quadrature(bsdf: &Bsdf, wo: DVec3, rotation: f64) -> (DVec3, f64) {
    let (base, _, roughness, strength, _) = SURFACES[0];
    let t = DVec3::new(rotation.cos(), rotation.sin(), 0.0);
    let (n_theta, n_phi) = (600, 1200);
    let (d_theta, d_phi) = (PI / 2.0 / n_theta as f64, 2.0 * PI / n_phi as f64);
    let (mut albedo, mut mass) = (DVec3::ZERO, 0.0);
    for i in 0..n_theta {
        let theta = (i as f64 + 0.5) * d_theta;
        let solid = theta.sin() * d_theta * d_phi;
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * d_phi;
            let wi = DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let lobe = stretched_lobe(
                f64::from(roughness),
                f64::from(strength),
                DVec3::Z,
                t,
                wo,
                wi,
            );
            let vh = wo.dot((wo + wi).normalize());
            let base = base.as_dvec3();
            let fresnel = base + (DVec3::ONE - base) * (1.0 - vh).powi(5);
            albedo += fresnel * lobe * wi.z * solid;
            mass += f64::from(bsdf.pdf(wo.as_vec3(), wi.as_vec3())) * solid;
        }
    }
    (albedo, mass)
}

#[test]
fn the_sampled_lobe_integrates_as_its_f64_quadrature() {
    let rotation = 0.5f32;
    let bsdf = path_bsdf(rotation);
    let n = 700u32;
    for theta in [0.3f64, 0.9, 1.3] {
        let wo = DVec3::new(theta.sin() * 0.6, theta.sin() * 0.8, theta.cos());
        let (albedo, mass) = quadrature(&bsdf, wo, f64::from(rotation));
        let (sum, _, drawn) = common::sample_sums(&bsdf, wo.as_vec3(), n, 0x2545_f491_4f6c_dd1d);
        let count = f64::from(n * n);
        let (estimate, share) = (sum / count, f64::from(drawn) / count);
        let error = ((estimate - albedo) / albedo).abs().max_element();
        println!(
            "θ_o {theta}: albedo sampled {estimate:.5} against the quadrature's {albedo:.5} \
             (relative error {error:.1e}); directions drawn {share:.5}, ∫pdf {mass:.5}"
        );
        assert!(error < 1e-3, "θ_o {theta}: {estimate} against {albedo}");
        assert!(
            (share - mass).abs() < 1e-3,
            "θ_o {theta}: {share} against {mass}"
        );
    }
}

#[test]
fn the_loader_reads_anisotropy_strength_test() {
    let Some(dir) = common::shared_folder("gltf-corpus/anim-materials/AnisotropyStrengthTest")
    else {
        return;
    };
    let scene = Scene::load(&dir.join("AnisotropyStrengthTest.glb")).unwrap();
    let mut strengths: Vec<f32> = scene
        .materials
        .iter()
        .filter_map(|m| m.gltf().and_then(|g| g.anisotropy))
        .map(|a| a.strength)
        .collect();
    strengths.sort_by(f32::total_cmp);
    strengths.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    // Seven rows of strength 0, 1/6, ..., 1.
    let expected: Vec<f32> = (0..7).map(|k| k as f32 / 6.0).collect();
    assert_eq!(strengths.len(), 7, "{strengths:?}");
    for (got, want) in strengths.iter().zip(&expected) {
        assert!((got - want).abs() < 1e-6, "{strengths:?}");
    }
    // Its primitives carry TANGENT: no warning of an arbitrary direction.
    assert!(
        !scene
            .warnings
            .iter()
            .any(|w| w.contains("arbitrary direction")),
        "{:?}",
        scene.warnings
    );
}
