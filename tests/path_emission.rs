//! Emission that lights the scene in path mode: TOML `emission` (emissive mesh triangles by
//! next-event estimation and MIS, other emissive shapes by BSDF sampling alone; seen by cameras
//! in both integrators) and emissive instances (their triangles sampled where their transforms
//! put them); each against the configuration factor of its shape.

mod common;

use std::f64::consts::PI;

use common::{raio, read_rgb};
use glam::{Mat4, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::integrator::IntegratorKind;
use raio::integrator::path::Strategy;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::material::{Material, MetallicRoughness};

/// The configuration factor from a point to a parallel a × b rectangle above one of its corners
/// at height h.
fn corner_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// A Lambert floor of albedo 0.5 (TOML's lecture material, k_a 0) under `emitter`, no lights,
/// black background, seen straight down from height 0.3 through a 2° camera.
fn scene(emitter: &str) -> String {
    format!(
        r#"
[render]
width = 8
height = 8
ambient = 0
background = 0
attenuation = "none"

[camera]
eye = [0.0, 0.3, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 2

[[material]]
name = "floor"
ambient = 0
diffuse = 0.5

[[material]]
name = "glow"
ambient = 0
diffuse = 0
emission = 4

[[plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"
{emitter}
"#
    )
}

/// The mean red channel of the 8×8 render of `toml` with `options`.
fn render_mean(toml: &str, options: &[&str]) -> (f32, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scene.toml");
    std::fs::write(&file, toml).unwrap();
    let out = dir.path().join("out.exr");
    let mut args = vec![
        "render",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(options);
    let run = raio(&args, dir.path());
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "{stderr}");
    let (_, _, pixels) = read_rgb(&out);
    let mean = pixels.iter().map(|p| p.x).sum::<f32>() / pixels.len() as f32;
    (mean, stderr)
}

const QUAD: &str = r#"
[[mesh]]
positions = [[-1.0, 1.0, -1.0], [1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]]
triangles = [[0, 1, 2], [0, 2, 3]]
material = "glow"
"#;

const SPHERE: &str = r#"
[[sphere]]
center = [0.0, 2.0, 0.0]
radius = 1.0
material = "glow"
"#;

#[test]
fn an_emissive_toml_quad_lights_the_floor_by_its_configuration_factor() {
    // A 2 × 2 quad of radiance 4 at height 1 over the floor point: L = ρ·Le·F.
    let expected = 0.5 * 4.0 * 4.0 * corner_factor(1.0, 1.0, 1.0);
    let (path, _) = render_mean(&scene(QUAD), &["--integrator", "path", "--spp", "1024"]);
    println!("emissive quad: floor {path} against {expected}");
    assert!(
        (f64::from(path) / expected - 1.0).abs() < 1e-3,
        "{path} against {expected}"
    );
    // The Whitted tracer does not carry emitted light to other surfaces (only lights light).
    let (whitted, _) = render_mean(&scene(QUAD), &["--spp", "4"]);
    assert!(whitted.abs() < 1e-6, "whitted floor {whitted}");
}

#[test]
fn an_emissive_sphere_lights_the_floor_through_bsdf_sampling() {
    // A sphere of radius R whose centre is d above the point: F = (R/d)², all of it found by
    // the cosine-sampled rays that hit it (spheres are not sampled as lights).
    let expected = 0.5 * 4.0 * 0.25;
    let (path, _) = render_mean(&scene(SPHERE), &["--integrator", "path", "--spp", "4096"]);
    println!("emissive sphere: floor {path} against {expected}");
    assert!(
        (f64::from(path) / expected - 1.0).abs() < 3e-3,
        "{path} against {expected}"
    );
}

#[test]
fn cameras_see_emission_in_both_integrators() {
    // Looking straight up at the quad from the floor point: its radiance, 4.
    let up = scene(QUAD).replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 1.0, 0.0]");
    for options in [&["--spp", "1"][..], &["--integrator", "path", "--spp", "4"]] {
        let (seen, _) = render_mean(&up, options);
        assert!((seen - 4.0).abs() < 1e-4, "{options:?}: {seen}");
    }
}

/// The mean red radiance of an 8×8 path-traced view straight down onto the floor point at the
/// origin of `scene` (from height 0.3, a 2° camera), at `spp`.
fn floor_radiance(scene: &raio::scene::Scene, spp: u32, strategy: Strategy) -> f64 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let mut spec = common::perspective_camera(Vec3::new(0.0, 0.3, 0.0), Vec3::ZERO, 2.0);
    spec.world_from_camera = raio::camera::look_at(Vec3::new(0.0, 0.3, 0.0), Vec3::ZERO, Vec3::Z);
    let camera = Camera::new(&spec, 8, 8);
    let options = RenderOptions {
        spp,
        seed: 2,
        integrator: IntegratorKind::Path,
        strategy,
        max_depth: 100,
        ..RenderOptions::default()
    };
    let (film, _) = render(scene, &accel, &camera, &options).unwrap();
    (0..64)
        .map(|k| f64::from(film.get(k % 8, k / 8).color.x))
        .sum::<f64>()
        / 64.0
}

#[test]
fn emissive_instances_are_sampled_as_lights_where_their_transforms_put_them() {
    // One single-sided glTF quad (2 × 2, radiance 4, facing down), drawn by two instances: one
    // at height 1 over the floor point, one mirrored (x → −x: its winding turns, its front
    // stays down) and moved to x ∈ [2, 4]. The floor's radiance is ρ·L_e·(F_A + F_B).
    let glow = Material::metallic_roughness(
        "glow".into(),
        MetallicRoughness {
            base_color: Vec3::ZERO,
            metallic: 0.0,
            specular: 0.0,
            emission: Vec3::splat(4.0),
            double_sided: false,
            ..MetallicRoughness::default()
        },
    );
    let corner = |x: f32, z: f32| Vec3::new(x, 0.0, z);
    let panel = common::quad(
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, 1.0),
        1,
    );
    let mut scene = raio::scene::Scene {
        planes: vec![raio::scene::Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: 0,
        }],
        materials: vec![common::lambert(Vec3::splat(0.5)), glow],
        prototypes: vec![raio::scene::Prototype {
            name: "panel".into(),
            meshes: vec![panel],
            ..Default::default()
        }],
        ..raio::scene::Scene::default()
    };
    let over = Mat4::from_translation(Vec3::Y);
    let beside = Mat4::from_translation(Vec3::new(3.0, 1.0, 0.0))
        * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    for world_from_object in [over, beside] {
        scene.instances.push(raio::scene::Instance {
            prototype: 0,
            world_from_object,
        });
    }
    scene.settings.ambient = Vec3::ZERO;
    scene.validate().unwrap();
    let factor = 4.0 * corner_factor(1.0, 1.0, 1.0)
        + 2.0 * (corner_factor(4.0, 1.0, 1.0) - corner_factor(2.0, 1.0, 1.0));
    let expected = 0.5 * 4.0 * factor;
    let mis = floor_radiance(&scene, 1024, Strategy::Mis);
    println!("two emissive instances: floor {mis} against {expected}");
    assert!(
        (mis / expected - 1.0).abs() < 2e-3,
        "{mis} against {expected}"
    );
    // Light sampling alone reaches the same answer: the instances' triangles are in the light
    // table, where their transforms put them, facing the way the hits see them.
    let light = floor_radiance(&scene, 1024, Strategy::LightOnly);
    println!("light sampling alone: {light}");
    assert!(
        (light / expected - 1.0).abs() < 2e-3,
        "{light} against {expected}"
    );
}
