//! KHR_materials_iridescence means what its extension says: a sphere and a plane under a point
//! light against the extension's thin-film Fresnel computed here in f64 (the material without
//! its film shown failing), and the loader reading SunglassesKhronos's film and refusing a bad
//! one by the material's name.

mod common;

use std::f64::consts::PI;

use glam::{DMat3, DVec3, Vec3};
use raio::material::{Iridescence, Material, MetallicRoughness};
use raio::scene::Scene;

use common::appendix_b::{ggx_lobe, spec_brdf};
use common::point_lit::{median_and_worst, relative_errors};

/// (base colour, metallic, roughness, factor, film ior, thickness nm) of the sphere and plane.
const SURFACES: [(Vec3, f32, f32, f32, f32, f32); 2] = [
    (Vec3::new(0.9, 0.75, 0.5), 1.0, 0.3, 1.0, 1.8, 350.0),
    (Vec3::new(0.2, 0.3, 0.6), 0.0, 0.25, 0.7, 1.3, 520.0),
];

fn iridescent(
    (base, metallic, roughness, factor, ior, thickness): (Vec3, f32, f32, f32, f32, f32),
) -> Material {
    Material::metallic_roughness(
        "film".into(),
        MetallicRoughness {
            base_color: base,
            metallic,
            roughness,
            iridescence: Some(Iridescence {
                factor,
                ior,
                thickness_range: (100.0, thickness),
                thickness,
            }),
            ..MetallicRoughness::default()
        },
    )
}

/// The XYZ sensitivities' Fourier transform at optical path difference `opd` (nm), phase
/// `shift`, in linear Rec. 709 (the extension's Gaussian fit), f64.
fn sensitivity(opd: f64, shift: DVec3) -> DVec3 {
    let phase = 2.0 * PI * opd * 1e-9;
    let term = |val: f64, pos: f64, var: f64, shift: f64| {
        val * (2.0 * PI * var).sqrt() * (pos * phase + shift).cos() * (-phase * phase * var).exp()
    };
    let xyz = DVec3::new(
        term(5.4856e-13, 1.6810e6, 4.3278e9, shift.x)
            + term(9.7470e-14, 2.2399e6, 4.5282e9, shift.x),
        term(4.4201e-13, 1.7953e6, 9.3046e9, shift.y),
        term(5.2481e-13, 2.2084e6, 6.6121e9, shift.z),
    ) / 1.0685e-7;
    let to_rgb = DMat3::from_cols(
        DVec3::new(3.2404542, -0.9692660, 0.0556434),
        DVec3::new(-1.5371385, 1.8760108, -0.2040259),
        DVec3::new(-0.4985314, 0.0415560, 1.0572252),
    );
    to_rgb * xyz
}

/// The film's Fresnel (the extension's iridescent_fresnel), air outside, f64.
fn film(film_ior: f64, base_f0: DVec3, thickness: f64, cos1: f64) -> DVec3 {
    let schlick = |f0: f64, c: f64| f0 + (1.0 - f0) * (1.0 - c).powi(5);
    let r12 = schlick(((film_ior - 1.0) / (film_ior + 1.0)).powi(2), cos1);
    let t121 = 1.0 - r12;
    let cos2_sq = 1.0 - (1.0 - cos1 * cos1) / (film_ior * film_ior);
    if cos2_sq < 0.0 {
        return DVec3::ONE;
    }
    let cos2 = cos2_sq.sqrt();
    let opd = 2.0 * film_ior * thickness * cos2;
    let phi12 = if film_ior < 1.0 { PI } else { 0.0 };
    let mut out = DVec3::ZERO;
    for c in 0..3 {
        let root = (base_f0[c] + 1e-4).min(0.9999).sqrt();
        let base_ior = (1.0 + root) / (1.0 - root);
        let r23 = schlick(
            ((base_ior - film_ior) / (base_ior + film_ior)).powi(2),
            cos2,
        );
        let phi23 = if base_ior < film_ior { PI } else { 0.0 };
        let phi = PI - phi12 + phi23;
        let r123 = (r12 * r23).clamp(1e-5, 0.9999);
        let rs = t121 * t121 * r23 / (1.0 - r123);
        let mut value = r12 + rs;
        let mut cm = rs - t121;
        for m in 1..=2 {
            cm *= r123.sqrt();
            let m = f64::from(m);
            value += cm * 2.0 * sensitivity(m * opd, DVec3::splat(m * phi))[c];
        }
        out[c] = value.max(0.0);
    }
    out
}

/// Appendix B's f with the film's Fresnel mixed in, in f64.
fn reference(which: usize, n: DVec3, v: DVec3, l: DVec3) -> DVec3 {
    let (base, metallic, roughness, factor, ior, thickness) = SURFACES[which];
    let (base, k) = (base.as_dvec3(), f64::from(factor));
    let lobe = ggx_lobe(f64::from(roughness), n, v, l);
    let vh = v.dot((v + l).normalize());
    let schlick = |f0: DVec3| f0 + (DVec3::ONE - f0) * (1.0 - vh).powi(5);
    let (ior, thickness) = (f64::from(ior), f64::from(thickness));
    let metal = schlick(base).lerp(film(ior, base, thickness, vh), k) * lobe;
    let f0 = DVec3::splat(0.04);
    let weight = schlick(f0).lerp(film(ior, f0, thickness, vh), k);
    let dielectric = (1.0 - weight.max_element()) * base / PI + weight * lobe;
    dielectric.lerp(metal, f64::from(metallic))
}

#[test]
fn an_iridescent_film_under_a_point_light_matches_the_extensions_formula() {
    let materials = SURFACES.map(iridescent);
    let errors = relative_errors(materials.clone(), reference);
    for (surface, e) in ["sphere", "plane"].iter().zip(&errors) {
        let (median, worst) = median_and_worst(e);
        println!(
            "iridescence, {surface}: median relative error {median:.2e}, worst {worst:.2e} ({} px)",
            e.len()
        );
        assert!(e.len() > 500, "{surface}: {} px", e.len());
        assert!(median <= 1e-4, "{surface}: median {median:.2e}");
    }
    // Without its film the material is far off.
    let plain = relative_errors(materials, |which, n, v, l| {
        let (base, metallic, roughness, ..) = SURFACES[which];
        spec_brdf(
            base.as_dvec3(),
            f64::from(metallic),
            f64::from(roughness),
            n,
            v,
            l,
        )
    });
    // The plane's dielectric reflects a few per cent, so its diffuse base hides most of it.
    for ((surface, e), least) in ["sphere", "plane"].iter().zip(&plain).zip([0.1, 1e-3]) {
        let (median, _) = median_and_worst(e);
        println!("without the film, {surface}: median relative error {median:.2e}");
        assert!(median > least, "{surface}: {median}");
    }
}

#[test]
fn the_loader_reads_the_sunglasses_film_and_refuses_a_bad_one() {
    let Some(dir) = common::shared_folder("gltf-corpus/anim-materials/SunglassesKhronos") else {
        return;
    };
    let scene = Scene::load(&dir.join("SunglassesKhronos.glb")).unwrap();
    let lens = scene
        .materials
        .iter()
        .find(|m| m.name.contains("lens_exterior"))
        .and_then(|m| m.gltf())
        .expect("lens_exterior");
    let film = lens.iridescence.expect("the lens's film");
    assert_eq!((film.factor, film.ior), (1.0, 2.0));
    assert!((film.thickness - 300.01).abs() < 1e-3, "{film:?}");
    assert_eq!(film.thickness_range.0, 100.0);
    // A film of index 0 is refused, naming the material.
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("bad.gltf");
    std::fs::write(
        &path,
        common::gltf_files::with_material(
            r#"{"name": "oil", "extensions": {"KHR_materials_iridescence":
                {"iridescenceFactor": 1, "iridescenceIor": 0}}}"#,
        ),
    )
    .unwrap();
    let message = Scene::load(&path)
        .map(|_| ())
        .expect_err("a film of index 0 was accepted")
        .to_string();
    for words in [
        "bad.gltf",
        "material 'oil'",
        "KHR_materials_iridescence",
        "ior 0",
    ] {
        assert!(message.contains(words), "no '{words}' in: {message}");
    }
}

#[test]
fn a_film_on_glass_colours_its_reflection_in_both_integrators() {
    use raio::material::brdf::iridescence::glass_reflectance;
    use raio::material::bsdf::dielectric::SmoothDielectric;
    let film = SUNGLASSES_FILM;
    let glass = SmoothDielectric {
        n1: 1.0,
        n2: 1.0,
        transmission: Vec3::ONE,
        thin_walled: true,
        film: Some(film),
    };
    for cos in [0.95f32, 0.6, 0.2] {
        let expected = film_on(2.0, 300.0, f64::from(cos));
        // The Whitted tracer's split: the reflected ray carries the film's colour.
        let whitted = glass_reflectance(Some(&film), cos, 1.0, 1.0).as_dvec3();
        // The path integrator's choice: reflection by the largest channel, the colour over it.
        let n = 4096;
        let wo = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let (mut reflected, mut transmitted) = (DVec3::ZERO, DVec3::ZERO);
        for k in 0..n {
            let sample = glass.sample(wo, (k as f32 + 0.5) / n as f32).unwrap();
            if sample.wi.z > 0.0 {
                reflected += sample.weight.as_dvec3();
            } else {
                transmitted += sample.weight.as_dvec3();
            }
        }
        let (reflected, transmitted) = (reflected / f64::from(n), transmitted / f64::from(n));
        println!(
            "cos {cos}: film {expected:.5}, Whitted {whitted:.5}, path {reflected:.5}, \
             transmitted {transmitted:.5}"
        );
        assert!(
            (whitted - expected).abs().max_element() < 1e-5,
            "{whitted} vs {expected}"
        );
        assert!(
            (reflected - expected).abs().max_element() < 1e-3,
            "{reflected} vs {expected}"
        );
        let through = 1.0 - expected.max_element();
        assert!((transmitted - DVec3::splat(through)).abs().max_element() < 1e-3);
        // Without the film an index-1 lens reflects nothing.
        assert!(expected.max_element() > 0.05, "{expected}");
    }
}

/// SunglassesKhronos's outer lens's film: index 2, 300 nm, over glass of index 1.
const SUNGLASSES_FILM: Iridescence = Iridescence {
    factor: 1.0,
    ior: 2.0,
    thickness_range: (100.0, 300.0),
    thickness: 300.0,
};

/// The film's Fresnel over an index-matched interface (f0 = 0), air outside.
fn film_on(film_ior: f64, thickness: f64, cos: f64) -> DVec3 {
    film(film_ior, DVec3::ZERO, thickness, cos)
}

#[test]
fn a_film_on_rough_glass_colours_each_microfacets_reflection() {
    use raio::material::bsdf::rough_dielectric::RoughDielectric;
    let film = SUNGLASSES_FILM;
    let rough = |alpha: f32, film: Option<Iridescence>| RoughDielectric {
        n1: 1.0,
        n2: 1.0,
        alpha,
        transmission: Vec3::ONE,
        thin_walled: true,
        film,
    };
    let means = |glass: &RoughDielectric, cos: f32| {
        let n = 1000u32;
        let wo = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let (mut reflected, mut transmitted) = (DVec3::ZERO, DVec3::ZERO);
        for k in 0..n * n {
            let u = glam::Vec2::new(
                ((k / n) as f32 + 0.5) / n as f32,
                ((k % n) as f32 + 0.5) / n as f32,
            );
            let u_lobe = ((k * 7919) % (n * n)) as f32 / (n * n) as f32;
            if let Some(s) = glass.sample(wo, u, u_lobe) {
                if s.wi.z > 0.0 {
                    reflected += s.weight.as_dvec3();
                } else {
                    transmitted += s.weight.as_dvec3();
                }
            }
        }
        let count = f64::from(n * n);
        (reflected / count, transmitted / count)
    };
    for cos in [0.95f32, 0.6] {
        // Nearly smooth, the microfacets all face +Z: the smooth film's colour and 1 − its
        // largest channel.
        let (reflected, transmitted) = means(&rough(1e-3, Some(film)), cos);
        let expected = film_on(2.0, 300.0, f64::from(cos));
        println!("cos {cos}: α 1e-3 reflects {reflected:.5}, the film {expected:.5}");
        assert!(
            (reflected - expected).abs().max_element() < 2e-3,
            "{reflected}"
        );
        let through = 1.0 - expected.max_element();
        assert!((transmitted - DVec3::splat(through)).abs().max_element() < 2e-3);
        // Rough, the film still tints the reflection; without it an index-1 wall reflects
        // nothing.
        let (tinted, _) = means(&rough(0.3, Some(film)), cos);
        let (plain, _) = means(&rough(0.3, None), cos);
        println!("cos {cos}: α 0.3 reflects {tinted:.5} with the film, {plain:.5} without");
        assert!(tinted.max_element() > 0.05 && plain.max_element() < 1e-6);
        assert!(
            tinted.max_element() > 1.2 * tinted.min_element(),
            "{tinted}"
        );
    }
}
