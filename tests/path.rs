//! The path integrator against analytic answers: the furnace (a closed sphere of albedo a that
//! emits radiance 1 is seen at 1/(1 − a) from inside it, which only the whole series of bounces
//! gives: a depth limit of 5 misses it), a white Lambert sphere under a uniform environment of 1
//! renders 1 with all bounces on, a real emissive-only glTF file (the Bevy Cornell box) is lit
//! by its emitter alone, with the same bytes on one thread and two, and the Cornell boxes of
//! `scenes/make_cornell.py` (a point light; an emissive quad) match Mitsuba 3's and Cycles'
//! path-traced references (`tests/data/path_refs`, made by `benches/path_peers.py refs`), where
//! the Whitted tracer's direct light falls far short.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::integrator::IntegratorKind;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::environment::{Environment, EnvironmentRadiance};
use raio::material::{Material, MetallicRoughness};
use raio::scene::{Scene, Sphere};

use common::{icosphere, lambert, perspective_camera, raio};

/// The mean colour of a `size`² path-traced view of `scene` from `eye` towards the origin.
fn mean_radiance(scene: &Scene, eye: Vec3, size: u32, spp: u32, max_depth: u32) -> Vec3 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let camera = Camera::new(&perspective_camera(eye, Vec3::ZERO, 60.0), size, size);
    let options = RenderOptions {
        spp,
        seed: 11,
        max_depth,
        integrator: IntegratorKind::Path,
        ..RenderOptions::default()
    };
    let (film, _) = render(scene, &accel, &camera, &options).unwrap();
    let mut sum = Vec3::ZERO;
    for y in 0..size {
        for x in 0..size {
            sum += film.get(x, y).color;
        }
    }
    sum / (size * size) as f32
}

/// A closed sphere of Lambertian albedo `a` (glTF: specular 0, roughness 1) emitting radiance 1
/// from both sides.
fn furnace(a: f32) -> Scene {
    let mut scene = Scene::default();
    scene.meshes.push(icosphere(3, 2.0, Vec3::ZERO));
    scene.materials.push(Material::metallic_roughness(
        "furnace".into(),
        MetallicRoughness {
            base_color: Vec3::splat(a),
            metallic: 0.0,
            roughness: 1.0,
            specular: 0.0,
            emission: Vec3::ONE,
            double_sided: true,
            ..MetallicRoughness::default()
        },
    ));
    scene.settings.ambient = Vec3::ZERO;
    scene.validate().unwrap();
    scene
}

#[test]
fn inside_an_emitting_furnace_of_albedo_a_the_radiance_is_one_over_one_minus_a() {
    for (a, spp) in [(0.5f32, 256), (0.9, 256)] {
        let expected = 1.0 / (1.0 - a);
        let seen = mean_radiance(&furnace(a), Vec3::new(0.1, 0.2, 0.3), 32, spp, 100);
        let error = ((seen - Vec3::splat(expected)) / expected)
            .abs()
            .max_element();
        println!("furnace a = {a}: {seen} against {expected}, relative error {error:.2e}");
        assert!(error < 1e-3, "a = {a}: {seen} against {expected}");
    }
    // Five bounces hold 1 + a + ... + a⁵ of it: the series must run on.
    let truncated = mean_radiance(&furnace(0.9), Vec3::new(0.1, 0.2, 0.3), 16, 16, 5).x;
    let five = (0..=5).map(|k| 0.9f32.powi(k)).sum::<f32>();
    println!("furnace a = 0.9 at depth 5: {truncated} (the series' first six terms: {five})");
    assert!(
        (truncated - five).abs() < 0.05 * five,
        "{truncated} against {five}"
    );
}

#[test]
fn a_white_lambert_sphere_under_a_uniform_environment_of_one_renders_one() {
    let mut scene = Scene::default();
    scene.spheres.push(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
        material: 0,
    });
    scene.materials.push(lambert(Vec3::ONE));
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.environment = Some(Environment {
        radiance: EnvironmentRadiance::Uniform(Vec3::ONE),
        samples: 1,
    });
    scene.validate().unwrap();
    let seen = mean_radiance(&scene, Vec3::new(0.0, 0.0, 3.0), 32, 64, 100);
    println!("white sphere under a uniform sky of 1: {seen}");
    assert!((seen - Vec3::ONE).abs().max_element() < 1e-3, "{seen}");
}

#[test]
fn an_emissive_only_gltf_file_is_lit_by_its_emitter_with_the_same_bytes_on_any_thread_count() {
    let Some(shared) = common::shared_scenes() else {
        return;
    };
    let file = shared.join("bevy/CornellBox/CornellBox.glb");
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("cornell_{threads}.png"));
        let size = [
            "--integrator",
            "path",
            "--width",
            "48",
            "--height",
            "48",
            "--spp",
            "8",
            "--threads",
            threads,
        ];
        let run = render_to(&file, &size, &out);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!stderr.contains("default light"), "{stderr}");
        outputs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outputs[0], outputs[1], "1 and 2 threads differ");
    let image = image::open(dir.path().join("cornell_1.png"))
        .unwrap()
        .to_rgb8();
    let mean: f32 = image
        .pixels()
        .map(|p| f32::from(p.0[0]) + f32::from(p.0[1]) + f32::from(p.0[2]))
        .sum::<f32>()
        / (3 * image.width() * image.height()) as f32;
    println!("Cornell box, path mode, mean sRGB value {mean} of 255");
    assert!(mean > 20.0, "the box is dark: {mean}");
}

/// Runs `raio render FILE OPTIONS -o OUT`.
fn render_to(
    file: &std::path::Path,
    options: &[&str],
    out: &std::path::Path,
) -> std::process::Output {
    let mut args = vec!["render", file.to_str().unwrap()];
    args.extend_from_slice(options);
    args.extend(["-o", out.to_str().unwrap()]);
    raio(&args, out.parent().unwrap())
}

/// A linear RGB OpenEXR image: (width, height, pixels row by row from the top).
fn read_rgb(path: &std::path::Path) -> (usize, usize, Vec<Vec3>) {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |size, _| (size.width(), vec![Vec3::ZERO; size.width() * size.height()]),
        |(w, pixels): &mut (usize, Vec<Vec3>), at, (r, g, b, _): (f32, f32, f32, f32)| {
            pixels[at.y() * *w + at.x()] = Vec3::new(r, g, b);
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (w, pixels) = image.layer_data.channel_data.pixels;
    let h = pixels.len() / w;
    (w, h, pixels)
}

/// Per channel, the ratio of the images' means; and the median over 8×8-pixel blocks and
/// channels of the blocks' relative difference.
fn agreement(ours: &[Vec3], theirs: &[Vec3], width: usize) -> (Vec3, f32) {
    let mean = |p: &[Vec3]| p.iter().copied().sum::<Vec3>() / p.len() as f32;
    let ratio = mean(ours) / mean(theirs);
    let height = ours.len() / width;
    let mut differences = Vec::new();
    for by in (0..height).step_by(8) {
        for bx in (0..width).step_by(8) {
            let block = |p: &[Vec3]| {
                (by..by + 8)
                    .flat_map(|y| (bx..bx + 8).map(move |x| p[y * width + x]))
                    .sum::<Vec3>()
            };
            let (a, b) = (block(ours), block(theirs));
            for c in 0..3 {
                if b[c] > 0.0 {
                    differences.push(((a[c] - b[c]) / b[c]).abs());
                }
            }
        }
    }
    differences.sort_by(f32::total_cmp);
    (ratio, differences[differences.len() / 2])
}

#[test]
fn the_cornell_boxes_match_mitsuba_3_and_cycles() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let refs = root.join("tests/data/path_refs");
    let dir = tempfile::tempdir().unwrap();
    for scene in ["cornell_point", "cornell_area"] {
        let file = root.join(format!("scenes/{scene}.gltf"));
        let render = |integrator: &str, spp: &str| {
            let out = dir.path().join(format!("{scene}_{integrator}.exr"));
            let options = [
                "--integrator",
                integrator,
                "--width",
                "64",
                "--height",
                "64",
                "--spp",
                spp,
                "--filter",
                "box",
                "--environment",
                "0",
            ];
            let run = render_to(&file, &options, &out);
            assert!(
                run.status.success(),
                "{}",
                String::from_utf8_lossy(&run.stderr)
            );
            read_rgb(&out)
        };
        let (w, _, path) = render("path", "1024");
        for peer in ["mitsuba", "cycles"] {
            let (_, _, theirs) = read_rgb(&refs.join(format!("{scene}_{peer}_path.exr")));
            let (ratio, block) = agreement(&path, &theirs, w);
            println!(
                "{scene}: raio path / {peer} path: means {ratio}, 8x8-block median {block:.4}"
            );
            let off = (ratio - Vec3::ONE).abs().max_element();
            assert!(off < 5e-3, "{scene} against {peer}: mean ratio {ratio}");
            assert!(block < 0.01, "{scene} against {peer}: block median {block}");
        }
        // The Whitted tracer's light, one bounce deep, is far from the full path's (the point
        // light's box: the emitter's has no light the Whitted tracer reads).
        if scene != "cornell_point" {
            continue;
        }
        let (_, _, whitted) = render("whitted", "64");
        let (_, _, mitsuba) = read_rgb(&refs.join(format!("{scene}_mitsuba_path.exr")));
        let (ratio, _) = agreement(&whitted, &mitsuba, w);
        println!("{scene}: raio whitted / mitsuba path: means {ratio}");
        assert!(ratio.max_element() < 0.9, "{scene}: {ratio}");
    }
}
