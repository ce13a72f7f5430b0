//! The path integrator against analytic answers: the furnace (a closed sphere of albedo a that
//! emits radiance 1 is seen at 1/(1 − a) from inside it, which only the whole series of bounces
//! gives: a depth limit of 5 misses it), a white Lambert sphere under a uniform environment of 1
//! renders 1 with all bounces on, a real emissive-only glTF file (the Bevy Cornell box) is lit
//! by its emitter alone, with the same bytes on one thread and two, and the Cornell boxes of
//! `scenes/make_cornell.py` (a point light; an emissive quad) match Mitsuba 3's and Cycles'
//! path-traced references (`tests/data/path_refs`, made by `benches/path_peers.py refs`), where
//! the Whitted tracer's direct light falls far short; so does the box with a block of rough
//! glass, where smooth glass does not.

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

use common::{icosphere, lambert, perspective_camera, raio, read_rgb};

/// The mean colour of a `size`² path-traced view of `scene` from `eye` towards the origin.
fn mean_radiance(scene: &Scene, eye: Vec3, size: u32, spp: u32, max_depth: u32) -> Vec3 {
    let pixels = common::path_traced(scene, eye, size, spp, max_depth);
    pixels.iter().sum::<Vec3>() / pixels.len() as f32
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

/// A 64×64 render of a Cornell box at `spp` with `options` (box filter, black background as
/// the peers'), its pixels.
fn cornell_render(
    file: &std::path::Path,
    out: &std::path::Path,
    spp: &str,
    options: &[&str],
) -> Vec<Vec3> {
    let mut all = vec![
        "--width", "64", "--height", "64", "--spp", spp, "--filter", "box",
    ];
    all.extend(["--environment", "0"]);
    all.extend_from_slice(options);
    let run = render_to(file, &all, out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    read_rgb(out).2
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
            cornell_render(&file, &out, spp, &["--integrator", integrator])
        };
        let w = 64;
        let path = render("path", "1024");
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
        let whitted = render("whitted", "64");
        let (_, _, mitsuba) = read_rgb(&refs.join(format!("{scene}_mitsuba_path.exr")));
        let (ratio, _) = agreement(&whitted, &mitsuba, w);
        println!("{scene}: raio whitted / mitsuba path: means {ratio}");
        assert!(ratio.max_element() < 0.9, "{scene}: {ratio}");
    }
}

#[test]
fn rough_glass_matches_mitsubas_rough_dielectric() {
    // cornell_glass: the tall block of glTF rough glass (transmission 1, a volume, ior 1.5,
    // roughness 0.5), lit by the emissive quad, against Mitsuba 3's `roughdielectric` and Cycles'
    // GGX glass. The same file with the glass made smooth (what raio rendered before it had a
    // rough BTDF) is shown to fail the same bounds.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let refs = root.join("tests/data/path_refs");
    let dir = tempfile::tempdir().unwrap();
    let file = root.join("scenes/cornell_glass.gltf");
    let text = std::fs::read_to_string(&file).unwrap();
    let rough = "\"roughnessFactor\": 0.5";
    assert_eq!(text.matches(rough).count(), 1, "the glass's roughness");
    let smooth = dir.path().join("smooth_glass.gltf");
    std::fs::write(&smooth, text.replace(rough, "\"roughnessFactor\": 0.0")).unwrap();
    let options = ["--integrator", "path"];
    let ours = cornell_render(&file, &dir.path().join("rough.exr"), "2048", &options);
    let naive = cornell_render(&smooth, &dir.path().join("smooth.exr"), "256", &options);
    for peer in ["mitsuba", "cycles"] {
        let (_, _, theirs) = read_rgb(&refs.join(format!("cornell_glass_{peer}_path.exr")));
        let (ratio, block) = agreement(&ours, &theirs, 64);
        let (naive_ratio, naive_block) = agreement(&naive, &theirs, 64);
        println!(
            "cornell_glass: raio / {peer}: means {ratio}, 8x8-block median {block:.4}; \
             smooth glass: {naive_ratio}, {naive_block:.4}"
        );
        // Cycles' GGX masking is the height-correlated G2, which loses less light than the
        // separable G1·G1 of raio and Mitsuba: it is 0.5 % above Mitsuba here, so its bounds
        // are twice as wide (tests/data/path_refs/README.md).
        let tolerance = if peer == "mitsuba" { 1.0 } else { 2.0 };
        let off = (ratio - Vec3::ONE).abs().max_element();
        assert!(off < 5e-3 * tolerance, "against {peer}: mean ratio {ratio}");
        assert!(
            block < 0.01 * tolerance,
            "against {peer}: block median {block}"
        );
        assert!(
            naive_block > 0.04,
            "smooth glass passes against {peer}: {naive_block}"
        );
    }
}

/// Root-mean-square difference of two images' pixels (all channels).
fn rmse(a: &[Vec3], b: &[Vec3]) -> f32 {
    let sum: f32 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (*p - *q).length_squared())
        .sum();
    (sum / (3 * a.len()) as f32).sqrt()
}

#[test]
fn owen_scrambled_sobol_lowers_the_error_of_independent_numbers_at_equal_samples() {
    // The point-lit box at 64 spp against Mitsuba 3's 16384-spp image: Sobol' points at each
    // bounce (the pixel positions are stratified either way) cut the squared error by 1.7x
    // (RMSE 0.0704 against 0.0926 when measured); asserted at 1.4x.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("scenes/cornell_point.gltf");
    let (_, _, reference) =
        read_rgb(&root.join("tests/data/path_refs/cornell_point_mitsuba_path.exr"));
    let dir = tempfile::tempdir().unwrap();
    let error = |sampler: &str| {
        let out = dir.path().join(format!("{sampler}.exr"));
        let options = ["--integrator", "path", "--sampler", sampler];
        rmse(&cornell_render(&file, &out, "64", &options), &reference)
    };
    let (sobol, independent) = (error("sobol"), error("independent"));
    let gain = (independent / sobol).powi(2);
    println!("RMSE at 64 spp: sobol {sobol:.4}, independent {independent:.4}; MSE ratio {gain:.2}");
    assert!(gain > 1.4, "sobol {sobol}, independent {independent}");
}

/// The directional albedo E(μ_o) = ∫ f·cos θ_i dω_i of glTF's GGX lobe with F = 1 (a conductor
/// of F0 = 1: Appendix B's D and separable visibility V, written out again here in f64), for a
/// viewer at cos θ_o = `mu`: a midpoint rule over θ_i and φ_i.
fn ggx_albedo_f64(alpha: f64, mu: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let a2 = alpha * alpha;
    let v = glam::DVec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
    let masking = |c: f64| 1.0 / (c.abs() + (a2 + (1.0 - a2) * c * c).sqrt());
    let (nt, np) = (1024, 1024);
    let (dt, dp) = (FRAC_PI_2 / nt as f64, TAU / np as f64);
    let mut sum = 0.0;
    for i in 0..nt {
        let theta = (i as f64 + 0.5) * dt;
        let (sin_t, cos_t) = theta.sin_cos();
        for j in 0..np {
            let phi = (j as f64 + 0.5) * dp;
            let l = glam::DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
            let h = (v + l).normalize();
            let d = a2 / (PI * (h.z * h.z * (a2 - 1.0) + 1.0).powi(2));
            sum += d * masking(l.z) * masking(v.z) * cos_t * sin_t * dt * dp;
        }
    }
    sum
}

/// The mean green radiance of an 8×8 render of a plane of `material` under a uniform sky of
/// 1, seen through a 0.5° camera at cos θ_o = `mu`.
fn plane_under_sky(material: Material, mu: f32, options: RenderOptions) -> f32 {
    let mut scene = Scene::default();
    scene.planes.push(raio::scene::Plane {
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: 0,
    });
    scene.materials.push(material);
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.environment = Some(Environment {
        radiance: EnvironmentRadiance::Uniform(Vec3::ONE),
        samples: 1,
    });
    scene.validate().unwrap();
    let eye = 10.0 * Vec3::new(0.0, mu.max(1e-3), (1.0 - mu * mu).max(0.0).sqrt() + 1e-3);
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let camera = Camera::new(&perspective_camera(eye, Vec3::ZERO, 0.5), 8, 8);
    let (film, _) = render(&scene, &accel, &camera, &options).unwrap();
    (0..64).map(|k| film.get(k % 8, k / 8).color.y).sum::<f32>() / 64.0
}

#[test]
fn the_lectures_rough_mirror_is_the_glossy_lobe_in_path_mode_as_in_the_whitted_tracer() {
    // A TOML-style material of k_r 0.8 and roughness 0.5 (nothing else) under a uniform sky
    // of 1 reflects 0.8·E(μ), E the GGX lobe's albedo (the quadrature below). Path mode draws
    // the lobe as a BSDF; the Whitted tracer's glossy rays sample the same lobe.
    let material = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        reflectivity: Vec3::splat(0.8),
        roughness: 0.5,
        ..Material::default()
    };
    let mu = 0.7f32;
    let expected = 0.8 * ggx_albedo_f64(0.25, f64::from(mu));
    let path = RenderOptions {
        spp: 4096,
        seed: 5,
        integrator: IntegratorKind::Path,
        max_depth: 100,
        ..RenderOptions::default()
    };
    let seen = f64::from(plane_under_sky(material.clone(), mu, path));
    let whitted = RenderOptions {
        spp: 256,
        seed: 5,
        max_depth: 1,
        ..RenderOptions::default()
    };
    let glossy = f64::from(plane_under_sky(material, mu, whitted));
    println!(
        "glossy k_r 0.8, roughness 0.5, cos θ_o {mu}: path {seen:.5}, whitted {glossy:.5}, quadrature {expected:.5}"
    );
    assert!(
        (seen - expected).abs() < 2e-3,
        "path {seen} against {expected}"
    );
    assert!(
        (glossy - expected).abs() < 2e-3,
        "whitted {glossy} against {expected}"
    );
    // The test can fail: as a mirror the plane would reflect the sky at 0.8 exactly.
    assert!(0.8 - expected > 0.02, "{expected}");
}

#[test]
fn a_rough_conductor_of_f0_one_loses_only_what_single_scattering_ggx_loses() {
    // A glTF plane of metallic 1, base colour 1 (F = 1), under a uniform environment of 1, seen
    // through a narrow camera at cos θ_o = μ: its radiance is the lobe's albedo E(μ), below 1
    // by the energy single-scattering GGX loses (light that would scatter again among the
    // microfacets), which the f64 quadrature gives.
    for (roughness, mu) in [(0.5f32, 1.0f32), (1.0, 1.0), (1.0, 0.5)] {
        let conductor = Material::metallic_roughness(
            "conductor".into(),
            MetallicRoughness {
                base_color: Vec3::ONE,
                metallic: 1.0,
                roughness,
                ..MetallicRoughness::default()
            },
        );
        let options = RenderOptions {
            spp: 4096,
            seed: 3,
            integrator: IntegratorKind::Path,
            max_depth: 100,
            ..RenderOptions::default()
        };
        let seen = plane_under_sky(conductor, mu, options);
        let alpha = f64::from(roughness).powi(2);
        let expected = ggx_albedo_f64(alpha, f64::from(mu));
        println!(
            "GGX F0 = 1, roughness {roughness}, cos θ_o {mu}: {seen:.5} against the quadrature's \
             {expected:.5} (single scattering loses {:.2} %)",
            100.0 * (1.0 - expected)
        );
        assert!(
            (f64::from(seen) - expected).abs() < 2e-3,
            "{seen} against {expected}"
        );
        if roughness == 1.0 && mu == 1.0 {
            // At α = 1 the integral has a closed form: ∫₀¹ c/(1 + c) dc = 1 − ln 2.
            assert!((expected - (1.0 - 2f64.ln())).abs() < 1e-5, "{expected}");
        }
        // The test can fail: energy conservation (1) is not what single scattering gives.
        assert!(1.0 - expected > 0.02, "the lobe loses {}", 1.0 - expected);
    }
}
