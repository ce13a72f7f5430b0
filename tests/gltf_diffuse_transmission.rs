//! KHR_materials_diffuse_transmission means what its extension says: a plane lit from behind by
//! a point light shows (1 − F)·factor·colour/π of it (the extension's diffuse BTDF under the
//! specular layer's Fresnel weight, computed here in f64; the material without the extension
//! shown failing), a sphere and a plane lit from the front keep (1 − factor) of their diffuse
//! base, the path integrator's BSDF integrates over both hemispheres as the f64 quadrature of
//! the same formulas does, and the loader reads the extension and refuses a bad one by the
//! material's name.

mod common;

use std::f64::consts::PI;

use glam::{DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::material::bsdf::Bsdf;
use raio::material::bsdf::gltf::GltfBsdf;
use raio::material::{DiffuseTransmission, Material, MetallicRoughness, Model};
use raio::scene::Scene;

use common::appendix_b::spec_brdf;
use common::point_lit::{CANDELA, lit_scene, median_and_worst, relative_errors};

/// (base colour, roughness, factor, colour) of the sphere and plane.
const SURFACES: [(Vec3, f32, f32, Vec3); 2] = [
    (Vec3::new(0.7, 0.5, 0.3), 0.4, 0.6, Vec3::new(0.9, 0.8, 0.2)),
    (
        Vec3::new(0.3, 0.6, 0.4),
        0.6,
        0.35,
        Vec3::new(0.5, 1.0, 0.7),
    ),
];

fn translucent((base, roughness, factor, color): (Vec3, f32, f32, Vec3), with: bool) -> Material {
    Material::metallic_roughness(
        "leaf".into(),
        MetallicRoughness {
            base_color: base,
            metallic: 0.0,
            roughness,
            diffuse_transmission: with.then_some(DiffuseTransmission { factor, color }),
            ..MetallicRoughness::default()
        },
    )
}

/// The extension's diffuse BTDF in f64 for a light `l` on the far side of `n` from `v`:
/// (1 − F(v·h))·factor·colour/π, F Schlick's of f0 = 0.04 at the half vector of `v` and `l`
/// mirrored to the viewer's side.
fn btdf(factor: f64, color: DVec3, n: DVec3, v: DVec3, l: DVec3) -> DVec3 {
    let mirrored = l - 2.0 * n.dot(l) * n;
    let vh = v.dot((v + mirrored).normalize());
    let fresnel = 0.04 + 0.96 * (1.0 - vh).powi(5);
    (1.0 - fresnel) * factor * color / PI
}

/// The light's position under the plane y = 0.
const BELOW: DVec3 = DVec3::new(2.0, -4.0, 3.0);

/// The relative errors of a 96² view from above of the plane y = 0 (material `m`), lit from
/// below, against `expected(n, v, l)` (f of the plane at the hit).
fn lit_from_behind(m: Material, expected: impl Fn(DVec3, DVec3, DVec3) -> DVec3) -> Vec<f64> {
    let scene = lit_scene(Vec::new(), vec![m], BELOW);
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let tracer = Tracer::new(&scene, &accel, 0);
    let eye = DVec3::new(0.5, 2.5, 6.0);
    let forward = (DVec3::ZERO - eye).normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let mut errors = Vec::new();
    let n_px = 96;
    for j in 0..n_px {
        for i in 0..n_px {
            let sx = (i as f64 + 0.5) / n_px as f64 * 2.0 - 1.0;
            let sy = (j as f64 + 0.5) / n_px as f64 * 2.0 - 1.0;
            let dir = (forward + 0.6 * (sx * right - sy * up)).normalize();
            if dir.y >= -0.05 {
                continue;
            }
            let p = eye + (-eye.y / dir.y) * dir;
            let (n, v, l) = (DVec3::Y, -dir, (BELOW - p).normalize());
            let reference =
                expected(n, v, l) * (CANDELA * -n.dot(l) / (BELOW - p).length_squared());
            let ray = Ray::new(eye.as_vec3(), dir.as_vec3());
            let got = tracer.trace(&ray, &mut RayCounts::default()).color;
            let got = got.as_dvec3();
            errors.push(((got - reference).abs() / reference).max_element());
        }
    }
    errors
}

#[test]
fn a_plane_lit_from_behind_shows_the_extensions_diffuse_btdf() {
    let (_, _, factor, color) = SURFACES[1];
    let reference = |n, v, l| btdf(f64::from(factor), color.as_dvec3(), n, v, l);
    let e = lit_from_behind(translucent(SURFACES[1], true), reference);
    let (median, worst) = median_and_worst(&e);
    println!(
        "lit from behind: median relative error {median:.2e}, worst {worst:.2e} ({} px)",
        e.len()
    );
    assert!(e.len() > 3000, "{} px", e.len());
    assert!(median <= 1e-4, "median {median:.2e}");
    // Without the extension the plane is black from above.
    let plain = lit_from_behind(translucent(SURFACES[1], false), reference);
    let (median, _) = median_and_worst(&plain);
    println!("without the extension: median relative error {median:.2e}");
    assert!(median > 0.99, "{median}");
}

#[test]
fn lit_from_the_front_the_diffuse_base_keeps_what_is_not_transmitted() {
    let materials = SURFACES.map(|s| translucent(s, true));
    let reference = |which: usize, kept: bool, n, v, l| {
        let (base, roughness, factor, _) = SURFACES[which];
        let share = if kept { 1.0 - f64::from(factor) } else { 1.0 };
        spec_brdf(base.as_dvec3() * share, 0.0, f64::from(roughness), n, v, l)
    };
    let errors = relative_errors(materials.clone(), |w, n, v, l| reference(w, true, n, v, l));
    for (surface, e) in ["sphere", "plane"].iter().zip(&errors) {
        let (median, worst) = median_and_worst(e);
        println!("front-lit {surface}: median relative error {median:.2e}, worst {worst:.2e}");
        assert!(
            e.len() > 500 && median <= 1e-4,
            "{surface}: median {median:.2e}"
        );
    }
    // The whole diffuse base (the extension ignored in reflection) is far off.
    let whole = relative_errors(materials, |w, n, v, l| reference(w, false, n, v, l));
    for (surface, e) in ["sphere", "plane"].iter().zip(&whole) {
        let (median, _) = median_and_worst(e);
        assert!(median > 0.2, "{surface}: {median}");
    }
}

/// The path integrator's BSDF of the sphere's material.
fn path_bsdf() -> Bsdf {
    let Model::MetallicRoughness(material) = translucent(SURFACES[0], true).model else {
        unreachable!()
    };
    Bsdf::Gltf(GltfBsdf {
        material,
        base: SURFACES[0].0,
    })
}

/// ∫ f·|cos| dω (per channel) and ∫ pdf dω over the whole sphere of directions, by the
/// midpoint rule in f64 on a 600 × 1200 grid of (θ, φ) per hemisphere; f the f64 Appendix B
/// with the diffuse base scaled by 1 − factor above, [`btdf`] below.
fn quadrature(bsdf: &Bsdf, wo: DVec3) -> (DVec3, f64) {
    let (base, roughness, factor, color) = SURFACES[0];
    let (factor, color) = (f64::from(factor), color.as_dvec3());
    let (n_theta, n_phi) = (600, 1200);
    let (d_theta, d_phi) = (PI / 2.0 / n_theta as f64, 2.0 * PI / n_phi as f64);
    let (mut albedo, mut mass) = (DVec3::ZERO, 0.0);
    for side in [1.0, -1.0] {
        for i in 0..n_theta {
            let theta = (i as f64 + 0.5) * d_theta;
            let solid = theta.sin() * d_theta * d_phi;
            for j in 0..n_phi {
                let phi = (j as f64 + 0.5) * d_phi;
                let (s, c) = theta.sin_cos();
                let wi = DVec3::new(s * phi.cos(), s * phi.sin(), side * c);
                let f = if side > 0.0 {
                    let kept = base.as_dvec3() * (1.0 - factor);
                    spec_brdf(kept, 0.0, f64::from(roughness), DVec3::Z, wo, wi)
                } else {
                    btdf(factor, color, DVec3::Z, wo, wi)
                };
                albedo += f * c * solid;
                mass += f64::from(bsdf.pdf(wo.as_vec3(), wi.as_vec3())) * solid;
            }
        }
    }
    (albedo, mass)
}

#[test]
fn the_path_bsdf_integrates_over_both_sides_as_its_f64_quadrature() {
    let bsdf = path_bsdf();
    assert!(bsdf.transmits());
    let n = 1400u32;
    for theta in [0.2f64, 0.8, 1.25] {
        let wo = DVec3::new(theta.sin(), 0.0, theta.cos());
        let (albedo, mass) = quadrature(&bsdf, wo);
        let (sum, below, drawn) =
            common::sample_sums(&bsdf, wo.as_vec3(), n, 0x9e37_79b9_7f4a_7c15);
        let count = f64::from(n * n);
        let (estimate, share) = (sum / count, f64::from(drawn) / count);
        let error = ((estimate - albedo) / albedo).abs().max_element();
        println!(
            "θ_o {theta}: sampled {estimate:.5} (through {:.5}) against the quadrature's \
             {albedo:.5} (relative error {error:.1e}); drawn {share:.5}, ∫pdf {mass:.5}",
            below / count
        );
        assert!(error < 1e-3, "θ_o {theta}: {estimate} against {albedo}");
        assert!(
            (share - mass).abs() < 1e-3,
            "θ_o {theta}: {share} vs {mass}"
        );
        assert!(below.min_element() > 0.05 * count, "nothing went through");
    }
}

/// A one-triangle glTF file whose material "leaf" carries `extension`.
fn file_with(extension: &str) -> String {
    common::gltf_files::with_material(&format!(
        r#"{{"name": "leaf", "extensions": {{"KHR_materials_diffuse_transmission": {extension}}}}}"#
    ))
}

#[test]
fn the_loader_reads_the_extension_and_refuses_a_bad_one() {
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("leaf.gltf");
    std::fs::write(
        &path,
        file_with(
            r#"{"diffuseTransmissionFactor": 0.25, "diffuseTransmissionColorFactor": [1, 0.5, 0]}"#,
        ),
    )
    .unwrap();
    let scene = Scene::load(&path).unwrap();
    let leaf = scene.materials[0].gltf().unwrap();
    assert_eq!(
        leaf.diffuse_transmission,
        Some(DiffuseTransmission {
            factor: 0.25,
            color: Vec3::new(1.0, 0.5, 0.0)
        })
    );
    // The extension's defaults: factor 0, white.
    std::fs::write(&path, file_with("{}")).unwrap();
    let scene = Scene::load(&path).unwrap();
    let leaf = scene.materials[0].gltf().unwrap().diffuse_transmission;
    assert_eq!(leaf.map(|d| (d.factor, d.color)), Some((0.0, Vec3::ONE)));
    std::fs::write(&path, file_with(r#"{"diffuseTransmissionFactor": "half"}"#)).unwrap();
    let message = Scene::load(&path)
        .map(|_| ())
        .expect_err("a factor that is a string was accepted")
        .to_string();
    for words in [
        "leaf.gltf",
        "material 'leaf'",
        "KHR_materials_diffuse_transmission",
    ] {
        assert!(message.contains(words), "no '{words}' in: {message}");
    }
}
