//! The environment light against analytic answers: the white furnace (a white Lambert sphere and
//! a flat-shaded cube in a uniform environment render its radiance exactly, where the
//! luminance-sampled map of the same constant is only right on average), a clear glass sphere
//! renders the environment, a square roof takes its configuration factor out of a floor point's
//! light, a map with a sun matches the quadrature over its texels, and the map files (.hdr, .exr),
//! TOML table and command-line options with their errors.

mod common;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::environment::{Environment, EnvironmentRadiance, RadianceMap};
use raio::material::{Dielectric, Material};
use raio::scene::{Mesh, Plane, Scene, Sphere};

use common::{lambert, perspective_camera, quad, raio, write};

const SKY: Vec3 = Vec3::new(0.3, 0.5, 0.7);

fn uniform(l: Vec3, samples: u32) -> Environment {
    Environment {
        radiance: EnvironmentRadiance::Uniform(l),
        samples,
    }
}

/// A `w`×`h` map of radiance `f(x, y)`.
fn map(w: usize, h: usize, f: impl Fn(usize, usize) -> Vec3, samples: u32) -> Environment {
    let texels = (0..w * h).map(|i| f(i % w, i / w)).collect();
    Environment {
        radiance: EnvironmentRadiance::Map(Arc::new(RadianceMap::new(w, h, texels, 0.0).unwrap())),
        samples,
    }
}

fn lit_by(mut scene: Scene, environment: Environment) -> Scene {
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.environment = Some(environment);
    scene.validate().unwrap();
    scene
}

/// The colour of every pixel of a 48×36 view of `scene` from (0, 0, 4).
fn pixels(scene: &Scene, spp: u32) -> Vec<Vec3> {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 0.3, 4.0), Vec3::ZERO, 40.0),
        48,
        36,
    );
    let options = RenderOptions {
        spp,
        seed: 3,
        max_depth: scene.settings.max_depth,
        ..RenderOptions::default()
    };
    let (film, _) = render(scene, &accel, &camera, &options).unwrap();
    let mut out = Vec::new();
    for y in 0..36 {
        for x in 0..48 {
            out.push(film.get(x, y).color);
        }
    }
    out
}

/// A unit cube of six flat quads (their own face normals, flat shading).
fn cube() -> Vec<Mesh> {
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z) * 0.8;
    vec![
        quad(
            c(-1., -1., 1.),
            c(1., -1., 1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
            0,
        ),
        quad(
            c(1., -1., -1.),
            c(-1., -1., -1.),
            c(-1., 1., -1.),
            c(1., 1., -1.),
            0,
        ),
        quad(
            c(1., -1., 1.),
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(1., 1., 1.),
            0,
        ),
        quad(
            c(-1., -1., -1.),
            c(-1., -1., 1.),
            c(-1., 1., 1.),
            c(-1., 1., -1.),
            0,
        ),
        quad(
            c(-1., 1., 1.),
            c(1., 1., 1.),
            c(1., 1., -1.),
            c(-1., 1., -1.),
            0,
        ),
        quad(
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., -1., 1.),
            c(-1., -1., 1.),
            0,
        ),
    ]
}

#[test]
fn the_white_furnace_renders_the_environment_on_every_pixel() {
    let mut white = lambert(Vec3::ONE);
    white.shading = Some(raio::material::Shading::Flat);
    let sphere = Scene {
        spheres: vec![Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            material: 0,
        }],
        materials: vec![white.clone()],
        ..Scene::default()
    };
    let box_scene = Scene {
        meshes: cube(),
        materials: vec![white],
        ..Scene::default()
    };
    for (name, scene) in [("sphere", sphere), ("cube", box_scene)] {
        for samples in [1, 16] {
            let scene = lit_by(scene.clone(), uniform(SKY, samples));
            // Cosine-weighted directions make every sample worth exactly L: no noise at all.
            for (i, c) in pixels(&scene, 1).iter().enumerate() {
                assert!(
                    (*c - SKY).abs().max_element() < 1e-6,
                    "{name}, {samples} samples, pixel {i}: {c}"
                );
            }
        }
        // The same constant as a map is sampled by luminance × sin θ, not by cos θ: right on
        // average, but not exact per pixel (the naive strategy for a diffuse surface).
        let scene = lit_by(scene.clone(), map(8, 4, |_, _| SKY, 16));
        let seen = pixels(&scene, 1);
        let worst = seen
            .iter()
            .map(|c| (*c - SKY).abs().max_element())
            .fold(0.0, f32::max);
        let mean = seen.iter().copied().sum::<Vec3>() / seen.len() as f32;
        assert!(worst > 1e-2, "{name}: the map sampler is noisy ({worst})");
        assert!(
            (mean - SKY).abs().max_element() < 0.02 * SKY.max_element(),
            "{name}: mean {mean}"
        );
    }
}

#[test]
fn a_clear_glass_sphere_renders_the_environment() {
    let glass = Material {
        name: "glass".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        dielectric: Some(Dielectric {
            ior: 1.5,
            transmission: Vec3::ONE,
            absorption: Vec3::ZERO,
            thin_walled: false,
            dispersion: 0.0,
        }),
        ..Material::default()
    };
    let mut scene = lit_by(
        Scene {
            spheres: vec![Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
                material: 0,
            }],
            materials: vec![glass],
            ..Scene::default()
        },
        uniform(SKY, 4),
    );
    scene.settings.max_depth = 24;
    for (i, c) in pixels(&scene, 1).iter().enumerate() {
        // What the depth limit and the cut-off drop, as in tests/dielectric.rs.
        assert!(
            ((*c - SKY) / SKY).abs().max_element() < 5e-3,
            "pixel {i}: {c} against {SKY}"
        );
    }
}

/// The configuration factor from a point to a parallel a × b rectangle above one of its corners
/// at height h (the share of cosine-weighted directions it takes).
fn corner_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// What floor point (x, 0, z) is shaded, from straight above at height 0.5.
fn floor_value(scene: &Scene, x: f32, z: f32) -> Vec3 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 0).with_seed(5);
    let mut counts = RayCounts::default();
    let c = tracer.trace(&Ray::new(Vec3::new(x, 0.5, z), Vec3::NEG_Y), &mut counts);
    assert!(counts.environment > 0 && counts.shadow == 0);
    c.color
}

fn floor(meshes: Vec<Mesh>) -> Scene {
    Scene {
        planes: vec![Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: 0,
        }],
        meshes,
        materials: vec![lambert(Vec3::splat(0.8))],
        ..Scene::default()
    }
}

#[test]
fn a_roof_takes_its_configuration_factor_out_of_the_floors_environment_light() {
    // A 2 × 2 roof 1 above the floor point under its centre: four corner rectangles of 1 × 1.
    let (half, h) = (1.0f32, 1.0f32);
    let roof = quad(
        Vec3::new(-half, h, -half),
        Vec3::new(half, h, -half),
        Vec3::new(half, h, half),
        Vec3::new(-half, h, half),
        0,
    );
    let scene = lit_by(floor(vec![roof]), uniform(SKY, 4096));
    let factor = 4.0 * corner_factor(half.into(), half.into(), h.into());
    let expected = 0.8 * f64::from(SKY.y) * (1.0 - factor);
    let got = f64::from(floor_value(&scene, 0.0, 0.0).y);
    assert!(
        (got / expected - 1.0).abs() < 2e-3,
        "{got} against {expected} (F = {factor})"
    );
    // Far from the roof, the whole sky: k_d·L exactly.
    let open = floor_value(&scene, 40.0, 0.0);
    assert!(
        ((open - 0.8 * SKY) / SKY).abs().max_element() < 1e-4,
        "{open}"
    );
}

#[test]
fn a_map_with_a_sun_lights_the_floor_as_the_quadrature_over_its_texels() {
    let (w, h) = (128usize, 64usize);
    let radiance = |x: usize, y: usize| {
        if (30..33).contains(&x) && (12..15).contains(&y) {
            Vec3::new(400.0, 380.0, 300.0)
        } else if y < h / 2 {
            Vec3::new(0.2, 0.3, 0.6)
        } else {
            Vec3::splat(0.05)
        }
    };
    // (1/π)∫ L cos θ dω over the upper hemisphere, texel by texel (cos at the texel's centre,
    // its exact solid angle).
    let mut expected = 0.0f64;
    for y in 0..h / 2 {
        let (t0, t1) = (PI * y as f64 / h as f64, PI * (y + 1) as f64 / h as f64);
        let solid = 2.0 * PI / w as f64 * (t0.cos() - t1.cos());
        // ∫ cos θ sin θ dθ over the band, per unit of its solid angle.
        let mean_cos = 0.5 * (t1.sin().powi(2) - t0.sin().powi(2)) / (t0.cos() - t1.cos());
        for x in 0..w {
            expected += f64::from(radiance(x, y).y) * mean_cos * solid / PI;
        }
    }
    let scene = lit_by(floor(vec![]), map(w, h, radiance, 4096));
    let got = f64::from(floor_value(&scene, 0.0, 0.0).y) / 0.8;
    assert!(
        (got / expected - 1.0).abs() < 0.01,
        "{got} against {expected}"
    );
    // The sun makes most of it: a map sampler that missed it would be far off.
    let sky_only = lit_by(
        floor(vec![]),
        map(
            w,
            h,
            |x, y| {
                if radiance(x, y).y > 100.0 {
                    Vec3::new(0.2, 0.3, 0.6)
                } else {
                    radiance(x, y)
                }
            },
            64,
        ),
    );
    assert!(f64::from(floor_value(&sky_only, 0.0, 0.0).y) / 0.8 < 0.5 * expected);
}

const ENV_SCENE: &str = r#"
[render]
width = 32
height = 24
ambient = 0

[camera]
eye = [0, 0, 4]
target = [0, 0, 0]
fov = 40

[[material]]
name = "white"
ambient = 0
diffuse = 1

[[sphere]]
center = [0, -0.5, 0]
radius = 0.4
material = "white"
"#;

/// Writes a 16 × 8 map whose texel (x, y) is (x, y, 1)/16 as `name` (.hdr or .exr) in `dir`.
fn write_map(dir: &Path, name: &str) {
    let texel = |x: u32, y: u32| [x as f32 / 16.0, y as f32 / 16.0, 1.0 / 16.0];
    let path = dir.join(name);
    if name.ends_with(".exr") {
        exr::prelude::write_rgb_file(&path, 16, 8, |x, y| {
            let t = texel(x as u32, y as u32);
            (t[0], t[1], t[2])
        })
        .unwrap();
    } else {
        let data: Vec<f32> = (0..8)
            .flat_map(|y| (0..16).flat_map(move |x| texel(x, y)))
            .collect();
        image::Rgb32FImage::from_raw(16, 8, data)
            .unwrap()
            .save(&path)
            .unwrap();
    }
}

#[test]
fn maps_load_from_hdr_and_exr_and_the_options_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    write_map(dir.path(), "sky.exr");
    write_map(dir.path(), "sky.hdr");
    let d = dir.path();
    write(d, "plain.toml", ENV_SCENE);
    write(
        d,
        "exr.toml",
        format!("{ENV_SCENE}\n[environment]\nfile = \"sky.exr\"\n"),
    );
    let exr_out = dir.path().join("exr.exr");
    let out = raio(&["render", "exr.toml", "-o", "exr.exr"], dir.path());
    common::assert_success(&out, "exr.toml");
    assert!(common::stderr(&out).contains("environment "));
    // The camera looks along −Z, at the map's centre: texel (8, 4) = (0.5, 0.25, 0.0625).
    let film = read_exr_centre(&exr_out);
    assert!(
        (film - Vec3::new(0.5, 0.25, 0.0625)).abs().max_element() < 1e-6,
        "{film}"
    );
    // Radiance HDR stores 8-bit mantissas with a shared exponent: the same map to ~1%.
    let out = raio(
        &[
            "render",
            "plain.toml",
            "-o",
            "hdr.exr",
            "--environment",
            "sky.hdr",
        ],
        dir.path(),
    );
    common::assert_success(&out, "--environment sky.hdr");
    let hdr = read_exr_centre(&dir.path().join("hdr.exr"));
    assert!(
        (hdr - film).abs().max_element() < 0.01 * film.max_element(),
        "{hdr} / {film}"
    );

    for (table, message) in [
        ("[environment]\nfile = \"missing.hdr\"\n", "does not exist"),
        (
            "[environment]\nfile = \"exr.toml\"\n",
            "must be a Radiance .hdr or OpenEXR .exr",
        ),
        (
            "[environment]\ncolor = [1, 1, 1]\nfile = \"sky.exr\"\n",
            "not both",
        ),
        (
            "[environment]\ncolor = [1, 1, 1]\nrotate = 30\n",
            "`rotate` has no effect",
        ),
        ("[environment]\nsamples = 0\n", "samples must be 1 to 4096"),
        ("[environment]\nfile = \"../sky.exr\"\n", "'..'"),
    ] {
        write(d, "bad.toml", format!("{ENV_SCENE}\n{table}"));
        let out = raio(&["render", "bad.toml", "-o", "x.png"], dir.path());
        common::assert_refused(&out, &["bad.toml", message], table);
    }
    write(d, "broken.exr", "not an exr");
    for (args, message) in [
        (
            vec!["--environment", "broken.exr"],
            "broken.exr: not a readable OpenEXR",
        ),
        (
            vec!["--environment", "1,2"],
            "must be a Radiance .hdr or OpenEXR .exr",
        ),
        (vec!["--environment=-1"], "must be finite and ≥ 0"),
        (
            vec!["--environment-samples", "8"],
            "the scene has no environment",
        ),
    ] {
        let mut all = vec!["render", "plain.toml", "-o", "x.png"];
        all.extend(args.iter());
        common::assert_refused(&raio(&all, dir.path()), &[message], &format!("{args:?}"));
    }
    assert!(!dir.path().join("x.png").exists());
}

fn read_exr_centre(path: &Path) -> Vec3 {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![Vec3::ZERO; res.width() * res.height()]),
        |(w, px): &mut (usize, Vec<Vec3>), p, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[p.y() * *w + p.x()] = Vec3::new(r, g, b);
        },
    )
    .unwrap();
    let (w, px) = &image.layer_data.channel_data.pixels;
    px[12 * w + 16]
}
