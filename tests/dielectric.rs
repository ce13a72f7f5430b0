//! Dielectrics: the Fresnel reflectance plus the transmittance computed independently (from
//! the amplitude transmission coefficients) is 1 at every angle; total internal reflection beyond
//! the critical angle; ((n−1)/(n+1))² at normal incidence; Snell's law; a glass slab shifts a ray
//! sideways by h·sin(θ−θt)/cos θt; a clear glass sphere in a uniform background renders the
//! background (energy is conserved through the whole ray tree, to the cut-off's error); an
//! absorbing slab transmits exactly (1−R)²e^(−σd)/(1 − R²e^(−2σd)) of what lies behind it.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::material::dielectric::{fresnel_reflectance, refract};
use raio::material::{Dielectric, Material};
use raio::scene::{Scene, Sphere};

use common::{orthographic_camera, perspective_camera, quad};

/// The transmittance from the Fresnel amplitude transmission coefficients, independently of the
/// reflectance: T = (n2 cos t)/(n1 cos i) · (t_s² + t_p²)/2.
fn transmittance(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 0.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let ts = 2.0 * n1 * cos_i / (n1 * cos_i + n2 * cos_t);
    let tp = 2.0 * n1 * cos_i / (n2 * cos_i + n1 * cos_t);
    (n2 * cos_t) / (n1 * cos_i) * 0.5 * (ts * ts + tp * tp)
}

#[test]
fn fresnel_conserves_energy_reflects_totally_beyond_the_critical_angle_and_matches_normal_incidence()
 {
    for (n1, n2) in [(1.0f32, 1.5f32), (1.5, 1.0), (1.33, 1.5), (1.0, 2.4)] {
        for k in 0..=200 {
            let cos_i = k as f32 / 200.0;
            let r = fresnel_reflectance(cos_i, n1, n2);
            let t = transmittance(f64::from(cos_i), f64::from(n1), f64::from(n2));
            if cos_i > 0.0 {
                assert!(
                    (f64::from(r) + t - 1.0).abs() < 1e-5,
                    "{n1}->{n2} cos {cos_i}: R {r} + T {t}"
                );
            }
        }
        let normal = ((n2 - n1) / (n2 + n1)).powi(2);
        assert!((fresnel_reflectance(1.0, n1, n2) - normal).abs() < 1e-7);
    }
    // From glass (1.5) to air the critical angle is asin(1/1.5) ≈ 41.8°.
    let critical = (1.0f32 / 1.5).asin();
    for degrees in [42.0f32, 50.0, 80.0, 89.0] {
        let theta = degrees.to_radians();
        assert!(theta > critical);
        assert_eq!(
            fresnel_reflectance(theta.cos(), 1.5, 1.0),
            1.0,
            "{degrees}°"
        );
        let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
        assert_eq!(refract(d, Vec3::Y, 1.5, 1.0), None, "{degrees}°");
    }
    assert!(fresnel_reflectance(40f32.to_radians().cos(), 1.5, 1.0) < 1.0);
}

#[test]
fn refraction_follows_snell_and_a_slab_shifts_a_ray_by_the_analytic_amount() {
    for degrees in [0.0f32, 10.0, 30.0, 60.0, 85.0] {
        let theta = degrees.to_radians();
        let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
        let t = refract(d, Vec3::Y, 1.0, 1.5).unwrap();
        let sin_t = t.x / t.length();
        assert!((theta.sin() - 1.5 * sin_t).abs() < 1e-6, "{degrees}°");
        assert!((t.length() - 1.0).abs() < 1e-6 && t.y < 0.0);
    }
    // A slab between y = 0 and y = −h, through a BVH: enter, cross, leave; the ray leaves
    // parallel to how it came, shifted sideways by h·sin(θ − θt)/cos θt.
    let h = 0.8f32;
    let s = 50.0;
    let mut scene = Scene::default();
    scene.materials.push(Material::default());
    scene.meshes.push(quad(
        Vec3::new(-s, 0.0, s),
        Vec3::new(s, 0.0, s),
        Vec3::new(s, 0.0, -s),
        Vec3::new(-s, 0.0, -s),
        0,
    ));
    scene.meshes.push(quad(
        Vec3::new(-s, -h, -s),
        Vec3::new(s, -h, -s),
        Vec3::new(s, -h, s),
        Vec3::new(-s, -h, s),
        0,
    ));
    let accel = Accel::build(&scene, BuildPreset::Medium);
    for degrees in [15.0f32, 40.0, 70.0] {
        let theta = degrees.to_radians();
        let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
        let start = Vec3::new(0.0, 2.0, 0.0);
        let entry = accel.intersect(&Ray::new(start, d)).unwrap();
        let p1 = start + d * entry.t;
        let inside = refract(d, Vec3::Y, 1.0, 1.5).unwrap();
        let exit = accel
            .intersect(&Ray::new(p1 + inside * 1e-4, inside))
            .unwrap();
        let p2 = p1 + inside * (1e-4 + exit.t);
        let out = refract(inside, Vec3::Y, 1.5, 1.0).unwrap();
        assert!(
            out.abs_diff_eq(d, 1e-5),
            "{degrees}°: leaves along {out}, came along {d}"
        );
        // Distance between the outgoing line and the incoming line, perpendicular to d.
        let shift = (p2 - p1 - d * (p2 - p1).dot(d)).length();
        let theta_t = (theta.sin() / 1.5).asin();
        let expected = h * (theta - theta_t).sin() / theta_t.cos();
        assert!(
            (shift - expected).abs() < 1e-4,
            "{degrees}°: shift {shift}, expected {expected}"
        );
    }
}

fn glass(ior: f32, absorption: Vec3) -> Material {
    Material {
        name: "glass".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        dielectric: Some(Dielectric {
            ior,
            transmission: Vec3::ONE,
            absorption,
            thin_walled: false,
            dispersion: 0.0,
        }),
        ..Material::default()
    }
}

#[test]
fn a_clear_glass_sphere_in_a_uniform_background_renders_the_background() {
    let background = Vec3::new(0.3, 0.5, 0.7);
    let mut scene = Scene {
        materials: vec![glass(1.5, Vec3::ZERO)],
        spheres: vec![Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            material: 0,
        }],
        ..Scene::default()
    };
    scene.settings.background = background;
    scene.settings.ambient = Vec3::ZERO;
    scene.validate().unwrap();
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0),
        64,
        64,
    );
    let options = RenderOptions {
        max_depth: 24,
        ..RenderOptions::default()
    };
    let (film, stats) = render(&scene, &accel, &camera, &options).unwrap();
    let worst = film
        .color
        .iter()
        .map(|c| ((*c - background) / background).abs().max_element())
        .fold(0.0f32, f32::max);
    println!("worst relative deviation {worst:.2e}; {:?}", stats.rays);
    assert!(stats.rays.refraction > 1000);
    assert!(worst < 5e-3, "energy lost or gained: {worst}");
}

#[test]
fn an_absorbing_slab_transmits_the_beer_lambert_fraction() {
    let (d, n) = (0.5f32, 1.5f32);
    let remaining_after_one = Vec3::new(0.2, 0.5, 0.9);
    let sigma = -remaining_after_one.map(f32::ln);
    let background = Vec3::ONE;
    let s = 20.0;
    let mut scene = Scene {
        materials: vec![glass(n, sigma)],
        ..Scene::default()
    };
    // Front face at z = 0 facing +z, back face at z = −d facing −z.
    scene.meshes.push(quad(
        Vec3::new(-s, -s, 0.0),
        Vec3::new(s, -s, 0.0),
        Vec3::new(s, s, 0.0),
        Vec3::new(-s, s, 0.0),
        0,
    ));
    scene.meshes.push(quad(
        Vec3::new(-s, -s, -d),
        Vec3::new(-s, s, -d),
        Vec3::new(s, s, -d),
        Vec3::new(s, -s, -d),
        0,
    ));
    scene.settings.background = background;
    scene.settings.ambient = Vec3::ZERO;
    scene.validate().unwrap();
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let camera = Camera::new(
        &orthographic_camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 2.0),
        8,
        8,
    );
    let options = RenderOptions {
        max_depth: 40,
        ..RenderOptions::default()
    };
    let (film, _) = render(&scene, &accel, &camera, &options).unwrap();
    let r = ((n - 1.0) / (n + 1.0)).powi(2);
    let a = (-sigma * d).exp();
    // The direct pass plus every pair of internal reflections; the light reflected back at the
    // first face returns what is in front (the background too, seen through the mirror ray).
    let transmitted = (1.0 - r) * (1.0 - r) * a / (Vec3::ONE - r * r * a * a);
    let reflected = r + (1.0 - r) * (1.0 - r) * r * a * a / (Vec3::ONE - r * r * a * a);
    let expected = background * (transmitted + reflected);
    let pixel = film.pixel(4, 4);
    println!("pixel {pixel}, expected {expected}");
    assert!(
        ((pixel - expected) / expected).abs().max_element() < 2e-3,
        "pixel {pixel}, expected {expected}"
    );
    // Without absorption the series sums to 1: the slab loses nothing.
    let clear =
        (1.0 - r) * (1.0 - r) / (1.0 - r * r) + r + (1.0 - r) * (1.0 - r) * r / (1.0 - r * r);
    assert!((clear - 1.0).abs() < 1e-6);
}

#[test]
fn toml_glass_is_checked_and_loads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(&dir.join("scenes/glass.toml")).unwrap();
    let glass: Vec<&Dielectric> = scene
        .materials
        .iter()
        .filter_map(|m| m.dielectric.as_ref())
        .collect();
    assert_eq!(glass.len(), 2);
    // absorption 0.3 left after 1 unit: σ = −ln 0.3.
    assert!((glass[1].absorption.x + 0.3f32.ln()).abs() < 1e-6 && glass[1].ior == 1.33);
    let source = std::path::Path::new("test.toml");
    for (body, message) in [
        ("transmission = 2", "`transmission` must lie in [0, 1]"),
        ("transmission = 1\nior = 0", "`ior` must be > 0"),
        ("ior = 1.5", "`ior` has no effect here"),
        ("transmission = 1\nabsorption = 0", "`absorption`"),
        (
            "transmission = 1\nabsorption_distance = -1",
            "`absorption_distance` must be > 0",
        ),
    ] {
        let text = format!("[[material]]\n{}\n", body.replace("\\n", "\n"));
        let err = raio::scene::toml::parse(&text, source)
            .unwrap_err()
            .to_string();
        assert!(err.contains(message), "{body}: {err}");
    }
}

#[test]
fn nested_media_give_each_interface_the_indices_of_its_two_sides() {
    // A clear glass sphere (1.5) inside an absorbing water sphere (1.33), seen along the axis
    // through both centres: every interface is met at normal incidence.
    let remaining = 0.3f32; // what water leaves after one unit
    let mut water = glass(1.33, Vec3::splat(-remaining.ln()));
    water.name = "water".into();
    let mut scene = Scene {
        materials: vec![water, glass(1.5, Vec3::ZERO)],
        spheres: vec![
            Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
                material: 0,
            },
            Sphere {
                center: Vec3::ZERO,
                radius: 0.5,
                material: 1,
            },
        ],
        ..Scene::default()
    };
    scene.settings.background = Vec3::ONE;
    scene.settings.ambient = Vec3::ZERO;
    scene.validate().unwrap();
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let camera = Camera::new(
        &orthographic_camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 0.01),
        1,
        1,
    );
    let options = RenderOptions {
        max_depth: 30,
        ..RenderOptions::default()
    };
    let pixel = render(&scene, &accel, &camera, &options)
        .unwrap()
        .0
        .pixel(0, 0)
        .x;
    let r = |a: f32, b: f32| ((b - a) / (b + a)).powi(2);
    // The paths with at most one reflection inside (those with more add under 1e-5 here): the
    // front reflection; the straight pass through four interfaces and 1 unit of water; back
    // from the glass's front face (1 unit of water) or its back face (1 unit, glass twice); back
    // from the water's far side (2 units of water, glass four times).
    let expected = |inner: f32| {
        let (ra, rm) = (r(1.0, 1.33), r(inner, 1.5));
        let (ta, tm) = (1.0 - ra, 1.0 - rm);
        ra + ta * ta * tm * tm * remaining
            + ta * ta * rm * remaining
            + ta * ta * tm * tm * rm * remaining
            + ta * ta * tm.powi(4) * ra * remaining * remaining
    };
    let (right, naive) = (expected(1.33), expected(1.0));
    println!("pixel {pixel}: water|glass interfaces {right}, air|glass (naive) {naive}");
    assert!(
        (pixel - right).abs() < 5e-5,
        "pixel {pixel}, expected {right}"
    );
    // Air|glass indices at the inner sphere lose more on the way through and reflect more back:
    // the two nearly cancel, but not to 5e-4.
    assert!(
        (pixel - naive).abs() > 5e-4,
        "the naive indices should be told apart: {naive}"
    );
}

#[test]
fn shadows_through_glass_are_filtered_by_its_transmission_and_absorption() {
    use raio::light::{Light, LightKind};
    let transmission = Vec3::new(0.5, 0.8, 1.0);
    let sigma = Vec3::new(0.7, 0.2, 0.05);
    let (bottom, top, s) = (1.0f32, 1.4f32, 1.0f32);
    let floor = quad(
        Vec3::new(-5.0, 0.0, 5.0),
        Vec3::new(5.0, 0.0, 5.0),
        Vec3::new(5.0, 0.0, -5.0),
        Vec3::new(-5.0, 0.0, -5.0),
        0,
    );
    // A slab above the floor: its top faces +y, its bottom −y (its sides are never crossed).
    let slab_top = quad(
        Vec3::new(-s, top, s),
        Vec3::new(s, top, s),
        Vec3::new(s, top, -s),
        Vec3::new(-s, top, -s),
        1,
    );
    let slab_bottom = quad(
        Vec3::new(-s, bottom, -s),
        Vec3::new(s, bottom, -s),
        Vec3::new(s, bottom, s),
        Vec3::new(-s, bottom, s),
        1,
    );
    let mut lit = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(0.5),
        ..Material::default()
    };
    lit.name = "floor".into();
    let mut tinted = glass(1.5, sigma);
    tinted.dielectric.as_mut().unwrap().transmission = transmission;
    let light = Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        position: Vec3::ZERO,
        direction: Vec3::NEG_Y,
        intensity: Vec3::ONE,
        casts_shadows: true,
    };
    let floor_seen = |meshes: Vec<raio::scene::Mesh>, slab: Material| {
        let mut scene = Scene {
            meshes,
            materials: vec![lit.clone(), slab],
            lights: vec![light.clone()],
            ..Scene::default()
        };
        scene.settings.ambient = Vec3::ZERO;
        scene.settings.attenuation = raio::light::Attenuation::None;
        scene.validate().unwrap();
        let accel = Accel::build(&scene, BuildPreset::Medium);
        let tracer = Tracer::new(&scene, &accel, 4);
        // From the side, below the slab, at the floor under its centre.
        let eye = Vec3::new(6.0, 0.5, 0.0);
        let ray = Ray::new(eye, (Vec3::new(0.0, 0.0, 0.0) - eye).normalize());
        tracer.trace(&ray, &mut RayCounts::default()).color
    };
    let open = floor_seen(vec![floor.clone()], glass(1.5, Vec3::ZERO));
    let filtered = floor_seen(
        vec![floor.clone(), slab_top.clone(), slab_bottom.clone()],
        tinted,
    );
    let expected = open * transmission * transmission * (-sigma * (top - bottom)).exp();
    println!("open {open}, through the slab {filtered}, expected {expected}");
    assert!(open.min_element() > 0.1);
    assert!(
        ((filtered - expected) / expected).abs().max_element() < 1e-5,
        "through the slab {filtered}, expected {expected}"
    );
    // An opaque slab blocks the light: the filter is what a blocked shadow would lose.
    let blocked = floor_seen(vec![floor, slab_top, slab_bottom], lit.clone());
    assert_eq!(blocked, Vec3::ZERO);
}

/// A one-triangle glTF (large, facing +Z at z = 0) whose material has `extensions`.
fn transmissive_gltf(dir: &std::path::Path, extensions: &str) -> std::path::PathBuf {
    let mut json: serde_json::Value = serde_json::from_str(&common::gltf_files::embedded(
        [[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [0.0, 5.0, 0.0]],
        [0, 1, 2],
    ))
    .unwrap();
    json["materials"] = serde_json::from_str(&format!(
        r#"[{{"pbrMetallicRoughness": {{"baseColorFactor": [1.0, 0.5, 0.25, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 1.0}}, "extensions": {extensions}}}]"#
    ))
    .unwrap();
    json["meshes"][0]["primitives"][0]["material"] = 0.into();
    let path = dir.join("glass.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    path
}

#[test]
fn gltf_transmission_is_a_thin_wall_and_a_volume_a_refracting_absorbing_medium() {
    let dir = tempfile::tempdir().unwrap();
    // Transmission alone: a thin wall. At normal incidence R = 0.04 sees the background
    // behind the camera, and 0.96 × the base colour crosses unbent to the background behind.
    let path = transmissive_gltf(
        dir.path(),
        r#"{"KHR_materials_transmission": {"transmissionFactor": 1.0}}"#,
    );
    let mut scene = Scene::load(&path).unwrap();
    let glass = scene.materials[0].dielectric.unwrap();
    assert!(glass.thin_walled && glass.ior == 1.5 && glass.absorption == Vec3::ZERO);
    assert_eq!(
        scene.materials[0].gltf().unwrap().transmission,
        1.0,
        "all of the diffuse lobe transmits"
    );
    let background = Vec3::new(0.2, 0.6, 1.0);
    scene.settings.background = background;
    // Only the background: the default light's reflection in the specular layer is the BRDF's.
    scene.lights.clear();
    scene.settings.ambient = Vec3::ZERO;
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let tracer = Tracer::new(&scene, &accel, 4);
    let ray = Ray::new(Vec3::new(0.3, -0.2, 3.0), Vec3::NEG_Z);
    let got = tracer.trace(&ray, &mut RayCounts::default()).color;
    let expected = background * 0.04 + background * Vec3::new(1.0, 0.5, 0.25) * 0.96;
    assert!(
        (got - expected).abs().max_element() < 1e-6,
        "{got} against {expected}"
    );
    // An oblique ray crosses too: one transmission ray, into no medium.
    let oblique = Ray::new(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::new(0.5, 0.0, -1.0).normalize(),
    );
    let mut counts = RayCounts::default();
    tracer.trace(&oblique, &mut counts);
    assert_eq!(counts.refraction, 1);

    // With a volume and an index: refracting, absorbing by σ = −ln(c)/d.
    let path = transmissive_gltf(
        dir.path(),
        r#"{"KHR_materials_transmission": {"transmissionFactor": 0.5},
            "KHR_materials_ior": {"ior": 1.33},
            "KHR_materials_volume": {"thicknessFactor": 1.0,
                "attenuationColor": [0.5, 0.25, 1.0], "attenuationDistance": 2.0}}"#,
    );
    let scene = Scene::load(&path).unwrap();
    let material = &scene.materials[0];
    let glass = material.dielectric.unwrap();
    assert!(!glass.thin_walled && glass.ior == 1.33);
    let sigma = Vec3::new(2f32.ln() / 2.0, 4f32.ln() / 2.0, 0.0);
    assert!((glass.absorption - sigma).abs().max_element() < 1e-6);
    assert!(
        (glass.transmission - Vec3::new(0.5, 0.25, 0.125))
            .abs()
            .max_element()
            < 1e-6
    );
    // Half of the diffuse base transmits; the BRDF keeps the rest.
    let gltf = material.gltf().unwrap();
    assert!(gltf.transmission == 0.5 && gltf.ior == 1.33);
    // A bad volume is refused by name.
    let path = transmissive_gltf(
        dir.path(),
        r#"{"KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationColor": [0.0, 1.0, 1.0]}}"#,
    );
    let err = Scene::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("glass.gltf") && err.contains("KHR_materials_volume"),
        "{err}"
    );
}

#[test]
fn the_lamp_sample_loads_its_glass() {
    let Some(root) = common::shared_scenes() else {
        return;
    };
    let path = root.join("khronos/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf");
    let scene = Scene::load(&path).unwrap();
    let glass: Vec<_> = scene
        .materials
        .iter()
        .filter_map(|m| m.dielectric)
        .collect();
    assert!(!glass.is_empty() && glass.iter().all(|g| g.thin_walled));
}
