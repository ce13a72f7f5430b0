//! Adaptive anti-aliasing (POV-Ray's `+AM1`): a flat image is traced with exactly one camera ray
//! per pixel; at an edge the refined pixels are the ones POV-Ray's rule picks from the 1-spp
//! image, each equal to the full render's pixel and every other pixel to the 1-spp render's;
//! threshold 0 is the full render byte for byte; the image does not depend on the thread count
//! or a crop window's tiles; the scene file and the command line set it and bad values are
//! refused.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::film::Film;
use raio::film::window::PixelWindow;
use raio::job::options::RenderOptions;
use raio::job::render::{RenderStats, render};
use raio::material::Material;
use raio::sampler::SamplePattern;
use raio::scene::{Scene, Sphere};

use common::{assert_refused, assert_success, mixed_scene, perspective_camera, point_light, quad};

const W: u32 = 90;
const H: u32 = 70;

/// A material that shows its ambient colour and nothing else.
fn glow(c: Vec3) -> Material {
    Material {
        name: "glow".into(),
        ambient: c,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        reflectivity: Vec3::ZERO,
        ..Material::default()
    }
}

/// A grey wall filling the view with a white sphere in front of it, ambient light only: two flat
/// colours and the sphere's outline between them.
fn disk_scene(with_sphere: bool) -> Scene {
    let mut scene = Scene {
        meshes: vec![quad(
            Vec3::new(-50.0, -50.0, -10.0),
            Vec3::new(50.0, -50.0, -10.0),
            Vec3::new(50.0, 50.0, -10.0),
            Vec3::new(-50.0, 50.0, -10.0),
            0,
        )],
        materials: vec![glow(Vec3::splat(0.2)), glow(Vec3::ONE)],
        ..Scene::default()
    };
    if with_sphere {
        scene.spheres.push(Sphere {
            center: Vec3::new(0.3, -0.2, -5.0),
            radius: 1.3,
            material: 1,
        });
    }
    scene.settings.ambient = Vec3::ONE;
    scene.settings.shadows = false;
    scene.validate().unwrap();
    scene
}

fn lit_mixed_scene() -> Scene {
    let mut scene = mixed_scene();
    scene.materials[0].reflectivity = Vec3::splat(0.3);
    scene
        .lights
        .push(point_light(Vec3::new(2.0, 4.0, 3.0), Vec3::splat(20.0)));
    scene.validate().unwrap();
    scene
}

fn draw(scene: &Scene, eye: Vec3, options: &RenderOptions) -> (Film, RenderStats) {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let camera = Camera::new(&perspective_camera(eye, Vec3::ZERO, 45.0), W, H);
    render(scene, &accel, &camera, options).unwrap()
}

fn options(spp: u32, adaptive: Option<f32>) -> RenderOptions {
    RenderOptions {
        spp,
        seed: 7,
        adaptive,
        ..RenderOptions::default()
    }
}

const WALL_EYE: Vec3 = Vec3::new(0.0, 0.0, 5.0);

#[test]
fn a_flat_image_is_traced_once_per_pixel() {
    let scene = disk_scene(false);
    let eye = WALL_EYE;
    let (film, stats) = draw(&scene, eye, &options(16, Some(0.01)));
    let pixels = u64::from(W * H);
    assert_eq!(stats.refined, Some(0));
    assert_eq!(stats.rays.camera, pixels, "one camera ray per pixel");
    let (one, _) = draw(&scene, eye, &options(1, None));
    assert_eq!(film, one);
    // Without the adaptive setting every pixel gets its 16.
    let (_, full) = draw(&scene, WALL_EYE, &options(16, None));
    assert_eq!(full.rays.camera, 16 * pixels);
    assert_eq!(full.refined, None);
}

/// POV-Ray's rule applied to the 1-spp image: a pixel is refined when |Δr|+|Δg|+|Δb| to a
/// 4-neighbour exceeds the threshold.
fn expected_refined(one: &Film, threshold: f32) -> Vec<bool> {
    let diff = |a: Vec3, b: Vec3| {
        let d = (a.clamp(Vec3::ZERO, Vec3::ONE) - b.clamp(Vec3::ZERO, Vec3::ONE)).abs();
        d.x + d.y + d.z
    };
    let mut out = Vec::new();
    for y in 0..one.height {
        for x in 0..one.width {
            let c = one.pixel(x, y);
            let mut near = Vec::new();
            if x > 0 {
                near.push(one.pixel(x - 1, y));
            }
            if x + 1 < one.width {
                near.push(one.pixel(x + 1, y));
            }
            if y > 0 {
                near.push(one.pixel(x, y - 1));
            }
            if y + 1 < one.height {
                near.push(one.pixel(x, y + 1));
            }
            out.push(near.iter().any(|&n| diff(c, n) > threshold));
        }
    }
    out
}

#[test]
fn edge_pixels_get_the_full_render_and_flat_pixels_the_one_sample_render() {
    for (scene, eye, pattern, spp) in [
        (disk_scene(true), WALL_EYE, SamplePattern::Stratified, 16),
        (disk_scene(true), WALL_EYE, SamplePattern::CenterGrid, 5),
        (
            lit_mixed_scene(),
            Vec3::new(0.0, 1.5, 5.0),
            SamplePattern::Stratified,
            8,
        ),
    ] {
        let with = |spp, adaptive| RenderOptions {
            pattern,
            ..options(spp, adaptive)
        };
        let threshold = 0.3;
        let (adaptive, stats) = draw(&scene, eye, &with(spp, Some(threshold)));
        let (full, _) = draw(&scene, eye, &with(spp, None));
        // One sample is the pixel centre whatever the pattern (center-grid cannot place one).
        let (one, _) = draw(&scene, eye, &options(1, None));
        let refine = expected_refined(&one, threshold);
        let refined = refine.iter().filter(|&&r| r).count() as u64;
        assert!(refined > 0, "{pattern:?}: the outline is refined");
        assert!(
            refined < u64::from(W * H) / 2,
            "{pattern:?}: {refined} pixels refined, most of the image is flat"
        );
        assert_eq!(stats.refined, Some(refined), "{pattern:?}");
        assert_eq!(
            stats.rays.camera,
            u64::from(W * H) + u64::from(spp) * refined,
            "{pattern:?}: one centre ray per pixel, then the full set for the refined ones"
        );
        let mut partial = 0;
        for y in 0..H {
            for x in 0..W {
                let got = adaptive.pixel(x, y);
                if refine[(y * W + x) as usize] {
                    assert_eq!(got, full.pixel(x, y), "{pattern:?}: refined ({x}, {y})");
                    partial += usize::from(got != one.pixel(x, y));
                } else {
                    assert_eq!(got, one.pixel(x, y), "{pattern:?}: flat ({x}, {y})");
                }
            }
        }
        assert!(partial > 0, "{pattern:?}: refining changed the outline");
    }
}

#[test]
fn threshold_zero_refines_every_pixel_into_the_full_render() {
    let eye = Vec3::new(0.0, 1.5, 5.0);
    for (pattern, spp) in [
        (SamplePattern::Stratified, 4),
        (SamplePattern::CenterGrid, 5),
    ] {
        let with = |adaptive| RenderOptions {
            pattern,
            aov: true,
            ..options(spp, adaptive)
        };
        let (full, _) = draw(&lit_mixed_scene(), eye, &with(None));
        let (zero, stats) = draw(&lit_mixed_scene(), eye, &with(Some(0.0)));
        assert_eq!(stats.refined, Some(u64::from(W * H)));
        assert_eq!(zero.to_srgb8(), full.to_srgb8(), "{pattern:?}");
        assert_eq!(zero, full, "{pattern:?}: every layer, bit for bit");
    }
}

#[test]
fn the_image_does_not_depend_on_threads_tiles_or_a_crop() {
    let scene = lit_mixed_scene();
    let eye = Vec3::new(0.0, 1.5, 5.0);
    // 90x70 px is not a whole number of 16-pixel tiles; the crop's tiles start elsewhere.
    let at = |threads| RenderOptions {
        threads,
        ..options(8, Some(0.1))
    };
    let (one, one_stats) = draw(&scene, eye, &at(1));
    let (two, two_stats) = draw(&scene, eye, &at(2));
    assert_eq!(one.to_srgb8(), two.to_srgb8());
    assert_eq!(one, two);
    assert_eq!(one_stats.rays, two_stats.rays);
    assert_eq!(one_stats.refined, two_stats.refined);
    let crop = PixelWindow {
        x0: 7,
        x1: 61,
        y0: 13,
        y1: 50,
    };
    let (part, _) = draw(
        &scene,
        eye,
        &RenderOptions {
            crop: Some(crop),
            ..at(2)
        },
    );
    for y in crop.y0..crop.y1 {
        for x in crop.x0..crop.x1 {
            assert_eq!(
                part.pixel(x - crop.x0, y - crop.y0),
                one.pixel(x, y),
                "({x}, {y}): its neighbours outside the crop count too"
            );
        }
    }
}

#[test]
fn the_scene_file_and_the_command_line_set_it_and_bad_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = |name: &'static str, render: &str| {
        let text = format!(
            "[render]\nwidth = 40\nheight = 30\n{render}\n[[sphere]]\ncenter = [0, 0, -5]\nradius = 1\n"
        );
        common::write(d, name, text);
        name
    };
    let run = |args: &[&str]| {
        let mut all = vec!["render"];
        all.extend(args);
        all.extend(["-o", "out.png"]);
        common::raio(&all, d)
    };
    for (args, said) in [
        (
            vec![scene("s1.toml", "spp = 4\nadaptive = 0.3")],
            "(adaptive, threshold 0.3)",
        ),
        (
            vec![scene("s2.toml", "spp = 4"), "--adaptive", "0.1"],
            "(adaptive, threshold 0.1)",
        ),
    ] {
        let out = run(&args);
        assert_success(&out, &format!("{args:?}"));
        let stderr = common::stderr(&out);
        assert!(stderr.contains(said), "{stderr}");
    }
    for (args, message) in [
        (
            vec![scene("s3.toml", "spp = 4\nadaptive = -1")],
            "`adaptive` is the anti-aliasing threshold",
        ),
        (
            vec![scene("s4.toml", "adaptive = 0.3")],
            "needs at least 2 samples per pixel",
        ),
        (
            vec![scene("s5.toml", "spp = 4"), "--adaptive", "3.5"],
            "expected 0 to 3",
        ),
        (
            vec![scene("s6.toml", "spp = 4"), "--adaptive", "nan"],
            "expected 0 to 3",
        ),
        (
            vec![scene("s7.toml", ""), "--adaptive", "0.3"],
            "needs at least 2 samples per pixel",
        ),
    ] {
        assert_refused(&run(&args), &[message], &format!("{args:?}"));
    }
}
