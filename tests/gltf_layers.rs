//! KHR_materials_clearcoat and _sheen mean what their extensions say: a sphere and a plane
//! under a point light against the extensions' layering formulas computed here in f64 (the
//! naive layering that adds a coat without darkening the base shown failing), the smooth
//! coat's mirror in the Whitted tracer against its Fresnel weights, and the loader reading
//! the layers' factors and refusing bad ones by the material's name.

mod common;

use glam::{DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::material::brdf::sheen;
use raio::material::{Layers, Material, MetallicRoughness};
use raio::scene::{Plane, Scene};

use common::appendix_b::{coated, sheened, spec_brdf};
use common::point_lit::{median_and_worst, relative_errors};

/// A glTF material of base colour `base`, metallic `m`, roughness `r` and `layers`.
fn layered(base: Vec3, m: f32, r: f32, layers: Layers) -> Material {
    Material::metallic_roughness(
        "m".into(),
        MetallicRoughness {
            base_color: base,
            metallic: m,
            roughness: r,
            layers,
            ..MetallicRoughness::default()
        },
    )
}

const SPHERE: (Vec3, f32, f32) = (Vec3::new(0.8, 0.5, 0.3), 0.3, 0.4);
const PLANE: (Vec3, f32, f32) = (Vec3::new(0.6, 0.7, 0.5), 0.0, 0.7);

/// Appendix B's f of the sphere's (0) or the plane's base in f64.
fn base_f(which: usize, n: DVec3, v: DVec3, l: DVec3) -> DVec3 {
    let (base, m, r) = if which == 0 { SPHERE } else { PLANE };
    spec_brdf(base.as_dvec3(), f64::from(m), f64::from(r), n, v, l)
}

/// The sphere and plane with the layers `layers[0]` and `layers[1]` over their bases.
fn materials(layers: [Layers; 2]) -> [Material; 2] {
    let [(sb, sm, sr), (pb, pm, pr)] = [SPHERE, PLANE];
    [
        layered(sb, sm, sr, layers[0]),
        layered(pb, pm, pr, layers[1]),
    ]
}

/// Prints and checks the errors: median at most 1e-4 on both surfaces over > 500 pixels.
fn assert_close(name: &str, errors: &[Vec<f64>; 2]) {
    for (surface, e) in ["sphere", "plane"].iter().zip(errors) {
        let (median, worst) = median_and_worst(e);
        println!(
            "{name}, {surface}: median relative error {median:.2e}, worst {worst:.2e} ({} px)",
            e.len()
        );
        assert!(e.len() > 500, "{name}, {surface}: {} px", e.len());
        assert!(median <= 1e-4, "{name}, {surface}: median {median:.2e}");
    }
}

fn coat(factor: f32, roughness: f32) -> Layers {
    Layers {
        clearcoat: factor,
        clearcoat_roughness: roughness,
        ..Layers::default()
    }
}

fn sheen_layer(color: Vec3, roughness: f32) -> Layers {
    Layers {
        sheen_color: color,
        sheen_roughness: roughness,
        ..Layers::default()
    }
}

#[test]
fn a_clear_coat_under_a_point_light_matches_the_extensions_formula() {
    let layers = [coat(0.8, 0.25), coat(1.0, 0.5)];
    let params = [(0.8, 0.25), (1.0, 0.5)];
    let errors = relative_errors(materials(layers), |which, n, v, l| {
        let (c, rc) = params[which];
        coated(c, rc, n, v, l, base_f(which, n, v, l))
    });
    assert_close("clearcoat", &errors);
    // The naive coat, added over an undarkened base, is visibly off.
    let naive = relative_errors(materials(layers), |which, n, v, l| {
        let (c, rc) = params[which];
        base_f(which, n, v, l) + coated(c, rc, n, v, l, DVec3::ZERO)
    });
    let (median, _) = median_and_worst(&naive[0]);
    println!("naive coat: median relative error {median:.2e}");
    assert!(median > 1e-2, "{median}");
}

#[test]
fn a_sheen_under_a_point_light_matches_the_extensions_formula() {
    let colors = [Vec3::new(0.9, 0.4, 0.2), Vec3::new(0.3, 0.6, 0.9)];
    let roughness = [0.5f32, 0.8];
    let layers = [
        sheen_layer(colors[0], roughness[0]),
        sheen_layer(colors[1], roughness[1]),
    ];
    let reference = |which: usize, n, v, l, scaled: bool| {
        let r = roughness[which];
        // E is raio's table (checked against quadrature in its own test).
        let albedo = |mu: f64| {
            if scaled {
                f64::from(sheen::albedo(r, mu as f32))
            } else {
                0.0
            }
        };
        let color = colors[which].as_dvec3();
        sheened(
            color,
            f64::from(r),
            (n, v, l),
            base_f(which, n, v, l),
            albedo,
        )
    };
    let errors = relative_errors(materials(layers), |w, n, v, l| reference(w, n, v, l, true));
    assert_close("sheen", &errors);
    // Without the albedo scaling the base is too bright.
    let naive = relative_errors(materials(layers), |w, n, v, l| reference(w, n, v, l, false));
    let (median, _) = median_and_worst(&naive[1]);
    println!("sheen without albedo scaling: median relative error {median:.2e}");
    assert!(median > 1e-2, "{median}");
}

#[test]
fn a_clear_coat_over_a_sheen_matches_both_formulas_stacked() {
    let color = Vec3::new(0.7, 0.7, 0.9);
    let both = Layers {
        clearcoat: 0.6,
        clearcoat_roughness: 0.3,
        ..sheen_layer(color, 0.6)
    };
    let errors = relative_errors(materials([both, both]), |which, n, v, l| {
        let albedo = |mu: f64| f64::from(sheen::albedo(0.6, mu as f32));
        let under = sheened(
            color.as_dvec3(),
            0.6,
            (n, v, l),
            base_f(which, n, v, l),
            albedo,
        );
        coated(0.6, 0.3, n, v, l, under)
    });
    assert_close("clearcoat over sheen", &errors);
}

#[test]
fn a_smooth_coat_mirrors_the_background_by_its_fresnel_over_the_bases() {
    // A black dielectric plane under a smooth coat, seen at 60°, mirrors the background by
    // c·F_c + (1 − c·F_c)·F_d (F_d the base's Schlick at N·V): the coat's Fresnel over the base's.
    let background = Vec3::new(0.2, 0.5, 1.0);
    let c = 0.7f64;
    let mut scene = Scene {
        planes: vec![Plane {
            point: Vec3::ZERO,
            normal: Vec3::Z,
            material: 0,
        }],
        materials: vec![layered(Vec3::ZERO, 0.0, 0.0, coat(c as f32, 0.0))],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.background = background;
    scene.validate().unwrap();
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let tracer = Tracer::new(&scene, &accel, 3);
    let theta = 60f64.to_radians();
    let dir = DVec3::new(theta.sin(), 0.0, -theta.cos());
    let got = tracer
        .trace(
            &Ray::new(Vec3::new(0.0, 0.0, 2.0), dir.as_vec3()),
            &mut RayCounts::default(),
        )
        .color
        .as_dvec3();
    let schlick = |cos: f64| 0.04 + 0.96 * (1.0 - cos).powi(5);
    let fc = c * schlick(theta.cos());
    let weight = fc + (1.0 - fc) * schlick(theta.cos());
    let expected = background.as_dvec3() * weight;
    let rel = ((got - expected).abs() / expected).max_element();
    println!("coat mirror: got {got}, expected {expected}, relative {rel:.1e}");
    assert!(rel < 1e-5, "{got} vs {expected}");
    // Without the coat's own ray the plane shows the base's F_d alone: 1.65× darker.
    assert!(weight / schlick(theta.cos()) > 1.6);
}

/// A glTF file of one triangle whose material is `material` (JSON), loaded.
fn load_material(dir: &std::path::Path, material: &str) -> Result<Scene, String> {
    let mut json: serde_json::Value = serde_json::from_str(&common::gltf_files::embedded(
        [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
        [0, 1, 2],
    ))
    .unwrap();
    json["materials"] = serde_json::from_str(&format!("[{material}]")).unwrap();
    json["meshes"][0]["primitives"][0]["material"] = 0.into();
    json["extensionsUsed"] = serde_json::json!(["KHR_materials_clearcoat", "KHR_materials_sheen"]);
    let path = dir.join("layers.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    Scene::load(&path).map_err(|e| e.to_string())
}

#[test]
fn the_loader_reads_the_layers_and_refuses_bad_ones_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let scene = load_material(
        dir.path(),
        r#"{"name": "paint", "extensions": {
            "KHR_materials_clearcoat": {"clearcoatFactor": 0.75, "clearcoatRoughnessFactor": 2.0},
            "KHR_materials_sheen": {"sheenColorFactor": [0.5, 0.25, 1.0], "sheenRoughnessFactor": 0.3}}}"#,
    )
    .unwrap();
    let layers = scene.materials[0].gltf().unwrap().layers;
    assert_eq!(
        layers,
        Layers {
            clearcoat: 0.75,
            clearcoat_roughness: 1.0,
            sheen_color: Vec3::new(0.5, 0.25, 1.0),
            sheen_roughness: 0.3,
        }
    );
    let plain = load_material(dir.path(), r#"{"name": "plain"}"#).unwrap();
    assert!(plain.materials[0].gltf().unwrap().layers.is_empty());
    let bad = load_material(
        dir.path(),
        r#"{"name": "varnish", "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": "lots"}}}"#,
    )
    .unwrap_err();
    assert!(
        bad.contains("layers.gltf") && bad.contains("'varnish'") && bad.contains("clearcoat"),
        "{bad}"
    );
}
