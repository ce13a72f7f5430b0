//! KHR_materials_dispersion on the path integrator's glass: the index of each colour channel is
//! the extension's Cauchy fit at the channel's Fraunhofer line (green the material's own index,
//! n_F − n_C = (n_d − 1)/V_d), a dispersive glass sphere splits a white light into colours where
//! the same sphere without dispersion shows none, and in a white furnace it still renders 1 in
//! every channel (tracing one channel three times over is unbiased); the loader reads the
//! extension on glass with a volume and refuses an out-of-range one by the material's name.

mod common;

use glam::Vec3;
use raio::light::environment::{Environment, EnvironmentRadiance};
use raio::material::dielectric::{CHANNEL_WAVELENGTHS, dispersed_ior};
use raio::material::{Dielectric, Material, MetallicRoughness};
use raio::scene::{Scene, Sphere};

/// The extension's index at wavelength `lambda` (nm), in f64.
fn cauchy(ior: f64, dispersion: f64, lambda: f64) -> f64 {
    let abbe = 20.0 / dispersion;
    (ior + (ior - 1.0) / abbe * (523_655.0 / (lambda * lambda) - 1.5168)).max(1.0)
}

#[test]
fn each_channel_sees_the_extensions_index_at_its_line() {
    for (ior, dispersion) in [(1.5f32, 0.33f32), (2.4, 0.36), (1.5, 1.0), (1.05, 100.0)] {
        let n: Vec<f32> = (0..3).map(|c| dispersed_ior(ior, dispersion, c)).collect();
        for (c, &lambda) in CHANNEL_WAVELENGTHS.iter().enumerate() {
            let expected = cauchy(f64::from(ior), f64::from(dispersion), f64::from(lambda));
            assert!(
                (f64::from(n[c]) - expected).abs() < 1e-6,
                "{ior} {dispersion} {c}"
            );
        }
        if n[0] > 1.0 {
            // The Abbe number's definition: (n_d − 1)/(n_F − n_C) = V_d, to the rounding of
            // the fit's constants (523655/587.6² = 1.51662, not 1.5168).
            let abbe = f64::from(ior - 1.0) / f64::from(n[2] - n[0]);
            assert!(
                (abbe - 20.0 / f64::from(dispersion)).abs() < 1e-3 * abbe,
                "{abbe}"
            );
            assert!(
                (n[1] - ior).abs() < 1e-3 * ior,
                "green {} against {ior}",
                n[1]
            );
        }
    }
    // Red is clamped at 1 for extreme dispersion; without dispersion every channel is n_d.
    assert_eq!(dispersed_ior(1.05, 100.0, 0), 1.0);
    assert_eq!(dispersed_ior(1.5, 0.0, 2), 1.5);
}

fn glass(dispersion: f32) -> Material {
    Material {
        name: "prism".into(),
        diffuse: Vec3::ZERO,
        ambient: Vec3::ZERO,
        dielectric: Some(Dielectric {
            ior: 1.5,
            transmission: Vec3::ONE,
            absorption: Vec3::ZERO,
            thin_walled: false,
            dispersion,
        }),
        ..Material::default()
    }
}

/// A glass sphere of dispersion `dispersion` at the origin before a small white emitter, in a
/// black world, path-traced from the front.
fn sphere_before_a_light(dispersion: f32) -> Vec<Vec3> {
    let mut scene = Scene::default();
    scene.materials.push(glass(dispersion));
    scene.materials.push(Material::metallic_roughness(
        "lamp".into(),
        MetallicRoughness {
            base_color: Vec3::ZERO,
            emission: Vec3::splat(40.0),
            ..MetallicRoughness::default()
        },
    ));
    scene.spheres.push(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
        material: 0,
    });
    scene.spheres.push(Sphere {
        center: Vec3::new(0.4, 0.3, -3.0),
        radius: 0.15,
        material: 1,
    });
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.background = Vec3::ZERO;
    scene.validate().unwrap();
    common::path_traced(&scene, Vec3::new(0.0, 0.0, 3.0), 48, 64, 16)
}

#[test]
fn a_dispersive_sphere_splits_white_light_into_colours() {
    let split = |pixels: &[Vec3]| {
        let (mut apart, mut total) = (0.0f64, 0.0f64);
        for p in pixels {
            apart += f64::from((p.x - p.z).abs());
            total += f64::from(p.x + p.z);
        }
        apart / total
    };
    let (plain, dispersed) = (sphere_before_a_light(0.0), sphere_before_a_light(2.0));
    let (plain_split, dispersed_split) = (split(&plain), split(&dispersed));
    println!("red against blue: {plain_split:.2e} without dispersion, {dispersed_split:.3} with");
    // Grey glass before a white light: every path carries the same light in every channel.
    assert_eq!(plain_split, 0.0);
    assert!(dispersed_split > 0.2, "{dispersed_split}");
}

#[test]
fn a_dispersive_sphere_in_a_white_furnace_renders_one_in_every_channel() {
    let mut scene = Scene::default();
    scene.materials.push(glass(1.0));
    scene.spheres.push(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
        material: 0,
    });
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.environment = Some(Environment {
        radiance: EnvironmentRadiance::Uniform(Vec3::ONE),
        samples: 1,
    });
    scene.validate().unwrap();
    let pixels = common::path_traced(&scene, Vec3::new(0.0, 0.0, 2.5), 32, 96, 100);
    let mean = pixels.iter().sum::<Vec3>() / pixels.len() as f32;
    println!("dispersive glass in a furnace of 1: {mean}");
    assert!((mean - Vec3::ONE).abs().max_element() < 5e-3, "{mean}");
}

/// A one-triangle glTF file whose glass material "gem" (transmission 1, a volume) carries
/// `dispersion` as its KHR_materials_dispersion object.
fn glass_file(dispersion: &str) -> String {
    common::gltf_files::with_material(&format!(
        r#"{{"name": "gem", "pbrMetallicRoughness": {{"metallicFactor": 0}}, "extensions": {{
            "KHR_materials_transmission": {{"transmissionFactor": 1}},
            "KHR_materials_volume": {{"thicknessFactor": 1}},
            "KHR_materials_dispersion": {dispersion}}}}}"#
    ))
}

#[test]
fn the_loader_reads_dispersion_on_glass_and_refuses_a_negative_one() {
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("gem.gltf");
    std::fs::write(&path, glass_file(r#"{"dispersion": 0.36}"#)).unwrap();
    let scene = Scene::load(&path).unwrap();
    let gem = scene.materials[0].dielectric.expect("glass");
    assert!(!gem.thin_walled && gem.dispersion == 0.36, "{gem:?}");
    std::fs::write(&path, glass_file(r#"{"dispersion": -0.5}"#)).unwrap();
    let message = Scene::load(&path)
        .map(|_| ())
        .expect_err("a negative dispersion was accepted")
        .to_string();
    for words in [
        "gem.gltf",
        "material 'gem'",
        "KHR_materials_dispersion",
        "-0.5",
    ] {
        assert!(message.contains(words), "no '{words}' in: {message}");
    }
    // The validator's valid file loads (its materials transmit nothing: no glass to disperse).
    let Some(dir) = common::shared_folder("gltf-corpus/khronos-validator") else {
        return;
    };
    let valid = dir.join("test/ext/KHR_materials_dispersion/data/material/valid.gltf");
    Scene::load(&valid).unwrap();
}

#[test]
fn toml_glass_takes_a_dispersion_and_refuses_a_bad_one() {
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("prism.toml");
    let scene_with = |extra: &str| {
        format!(
            "[[material]]\nname = \"gem\"\ntransmission = 1\n{extra}\n\n\
             [[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gem\"\n"
        )
    };
    std::fs::write(&path, scene_with("dispersion = 0.5")).unwrap();
    let scene = Scene::load(&path).unwrap();
    assert_eq!(
        scene.materials[0].dielectric.map(|d| d.dispersion),
        Some(0.5)
    );
    for (extra, words) in [
        ("dispersion = -1", "`dispersion` must be ≥ 0"),
        ("dispersion = 1\nthin_walled = true", "thin wall"),
    ] {
        std::fs::write(&path, scene_with(extra)).unwrap();
        let message = Scene::load(&path).map(|_| ()).expect_err(extra).to_string();
        for w in ["prism.toml", words] {
            assert!(message.contains(w), "no '{w}' in: {message}");
        }
    }
}
