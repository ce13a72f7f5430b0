//! The Bézier teapot and isosurfaces under the path integrator and an area light: a white
//! Lambertian teapot (open patches, seen from both sides) and an isosurface sphere under a
//! uniform environment of radiance 1 render a mean of 1 to 1e-2 with all bounces on (single
//! pixels are noisy; albedo 0.95, or one bounce for the teapot, fails the bound: the test can fail), and an area-lit isosurface sphere x² + y² + z² − 1 renders
//! as the analytic sphere does under the same light (a sphere 2 % larger does not).

mod common;

use std::path::Path;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::environment::{Environment, EnvironmentRadiance};
use raio::scene::Scene;

use common::{lambert, perspective_camera};

/// The scene of the TOML `body` (its materials replaced by Lambert of albedo `a`), lit by a
/// uniform environment of radiance 1 alone.
fn under_a_sky(body: &str, a: f32) -> Scene {
    let mut scene = raio::scene::toml::parse(body, Path::new("white.toml")).unwrap();
    for m in &mut scene.materials {
        *m = lambert(Vec3::splat(a));
    }
    scene.lights.clear();
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.environment = Some(Environment {
        radiance: EnvironmentRadiance::Uniform(Vec3::ONE),
        samples: 1,
    });
    scene.validate().unwrap();
    scene
}

/// Of a 24² path-traced view from `eye` (16 spp, paths of at most `max_depth` bounces): the
/// mean pixel (over the channels), the largest |pixel − 1| and the share of pixels within 1e-2
/// of 1.
fn from_one(scene: &Scene, eye: Vec3, max_depth: u32) -> (f32, f32, f32) {
    let pixels = common::path_traced(scene, eye, 24, 16, max_depth);
    let n = pixels.len() as f32;
    let mean = pixels.iter().map(|p| p.element_sum() / 3.0).sum::<f32>() / n;
    let off: Vec<f32> = pixels
        .iter()
        .map(|p| (*p - Vec3::ONE).abs().max_element())
        .collect();
    let near = off.iter().filter(|&&e| e < 1e-2).count() as f32 / n;
    (mean, off.iter().copied().fold(0.0, f32::max), near)
}

const TEAPOT: &str = "[[material]]\nname = \"w\"\n[[bezier_patch]]\nshape = \"teapot\"\n\
                      scale = 0.5\ntranslate = [0, -0.8, 0]\nmaterial = \"w\"\n";

const ISOSPHERE: &str = "[[material]]\nname = \"w\"\n[[isosurface]]\n\
                         function = \"x*x + y*y + z*z - 1\"\n\
                         contained_by = { min = [-1.5, -1.5, -1.5], max = [1.5, 1.5, 1.5] }\n\
                         material = \"w\"\n";

#[test]
fn white_teapot_and_isosurface_under_a_uniform_sky_render_one_with_the_path_integrator() {
    // The teapot with its surroundings; the sphere seen from 1.6 away, filling the view.
    for (name, body, eye) in [
        ("teapot", TEAPOT, Vec3::new(1.5, 2.0, 2.5)),
        ("isosurface sphere", ISOSPHERE, Vec3::new(0.0, 0.0, 1.6)),
    ] {
        let (mean, worst, near) = from_one(&under_a_sky(body, 1.0), eye, 100);
        let (one_mean, ..) = from_one(&under_a_sky(body, 1.0), eye, 1);
        let (grey_mean, ..) = from_one(&under_a_sky(body, 0.95), eye, 100);
        println!(
            "{name}, white under a sky of 1: mean {mean:.5}, worst |pixel - 1| {worst:.2e}, \
             {:.1} % of pixels within 1e-2 (one bounce: mean {one_mean:.5}; albedo 0.95: mean \
             {grey_mean:.5})",
            100.0 * near
        );
        // Single pixels are noisy (the environment's and the BSDF's samples are weighed
        // together, and Russian roulette ends long paths): the mean is what must be 1.
        assert!((mean - 1.0).abs() < 1e-2, "{name}: {mean}");
        assert!((grey_mean - 1.0).abs() > 1e-2, "{name}: {grey_mean}");
        if name == "teapot" {
            // Its parts light each other: one bounce is not enough.
            assert!((one_mean - 1.0).abs() > 1e-2, "{one_mean}");
        }
    }
}

/// The mean over pixels and channels of |a − b| for two 48² Whitted renders.
fn mean_difference(a: &Scene, b: &Scene) -> f32 {
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 1.0, 3.5), Vec3::ZERO, 45.0),
        48,
        48,
    );
    let options = RenderOptions {
        spp: 4,
        seed: 5,
        ..RenderOptions::default()
    };
    let pixels = |s: &Scene| {
        let (film, _) =
            render(s, &Accel::build(s, BuildPreset::Medium), &camera, &options).unwrap();
        (0..48 * 48)
            .map(|i| film.get(i % 48, i / 48).color)
            .collect::<Vec<_>>()
    };
    let (pa, pb) = (pixels(a), pixels(b));
    let sum: f32 = pa
        .iter()
        .zip(&pb)
        .map(|(x, y)| (*x - *y).abs().element_sum())
        .sum();
    sum / (3.0 * pa.len() as f32)
}

/// A sphere-like `body` on a floor under a 4 × 4 grid rect light, Whitted tracer.
fn area_lit(body: &str) -> Scene {
    let text = format!(
        "[render]\nambient = 0\nbackground = [0, 0, 0]\n\
         [[material]]\nname = \"w\"\ndiffuse = [0.8, 0.8, 0.8]\n\
         [[light]]\ntype = \"rect\"\nposition = [-1.5, 3, 1.5]\naxis1 = [1.2, 0, 0]\n\
         axis2 = [0, 0, -1.2]\ngrid = [4, 4]\nintensity = 4\n\
         [[plane]]\npoint = [0, -1, 0]\nnormal = [0, 1, 0]\nmaterial = \"w\"\n{body}"
    );
    raio::scene::toml::parse(&text, Path::new("area.toml")).unwrap()
}

#[test]
fn an_area_lit_isosurface_sphere_renders_as_the_analytic_sphere() {
    let iso = area_lit(&ISOSPHERE.replace("[[material]]\nname = \"w\"\n", ""));
    let sphere = |r: f32| area_lit(&format!("[[sphere]]\nradius = {r}\nmaterial = \"w\"\n"));
    let same = mean_difference(&iso, &sphere(1.0));
    let larger = mean_difference(&iso, &sphere(1.02));
    println!(
        "area-lit isosurface sphere against the analytic sphere: mean |difference| {same:.2e} \
         (against a sphere of radius 1.02: {larger:.2e})"
    );
    assert!(same < 1e-3, "{same}");
    assert!(larger > 5.0 * same.max(1e-4), "{larger}");
}
