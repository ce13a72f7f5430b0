//! The path integrator's choice of light among many (`--light-sampler tree|power`), on
//! scenes/many_lights.toml (64 small lamps of different strengths): both choices converge to
//! the same image (each is unbiased, and each gives multiple importance sampling the
//! probability it drew with, for the lamps BSDF rays also find), the tree with less than half
//! the error at equal samples; the tree's render has the same bytes on 1 and 2 threads, and
//! the same bytes whether paths are traced one at a time or in flight together.

mod common;

use std::path::Path;

use common::{raio, read_rgb};
use glam::{DVec3, Vec3};

/// The 96 × 54 render of scenes/many_lights.toml with `spp`, `seed` and `extra` arguments,
/// as linear RGB (EXR).
fn render(dir: &Path, (spp, seed): (u32, u32), extra: &[&str]) -> Vec<Vec3> {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/many_lights.toml");
    let out = dir.join(format!("out_{spp}_{seed}_{}.exr", extra.join("_")));
    let (spp, seed) = (spp.to_string(), seed.to_string());
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "--width",
        "96",
        "--height",
        "54",
        "--spp",
        &spp,
        "--seed",
        &seed,
        "-q",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = raio(&args, dir);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    read_rgb(&out).2
}

fn mean(pixels: &[Vec3]) -> DVec3 {
    pixels.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / pixels.len() as f64
}

/// The root mean square difference of two images, over the channels.
fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p.as_dvec3() - q.as_dvec3()).length_squared())
        .sum();
    (sum / (3 * a.len()) as f64).sqrt()
}

#[test]
fn the_light_tree_and_the_power_table_converge_to_one_image_the_tree_with_less_noise() {
    let dir = tempfile::tempdir().unwrap();
    let tree_long = render(dir.path(), (1024, 1), &[]);
    let power_long = render(dir.path(), (1024, 2), &["--light-sampler", "power"]);
    let (tree_mean, power_mean) = (mean(&tree_long), mean(&power_long));
    let reference: Vec<Vec3> = tree_long
        .iter()
        .zip(&power_long)
        .map(|(a, b)| 0.5 * (*a + *b))
        .collect();
    let tree = render(dir.path(), (16, 3), &[]);
    let power = render(dir.path(), (16, 3), &["--light-sampler", "power"]);
    let (tree_error, power_error) = (rmse(&tree, &reference), rmse(&power, &reference));
    println!(
        "mean at 1024 spp: tree {tree_mean:.5}, power {power_mean:.5}; RMSE at 16 spp: tree \
         {tree_error:.5}, power {power_error:.5} ({:.1}x)",
        power_error / tree_error
    );
    for c in 0..3 {
        let off = tree_mean[c] / power_mean[c] - 1.0;
        assert!(
            off.abs() < 5e-3,
            "channel {c}: {tree_mean} against {power_mean}"
        );
    }
    assert!(2.0 * tree_error < power_error, "{tree_error} {power_error}");
}

#[test]
fn the_light_tree_beside_an_environment_stays_unbiased() {
    // The environment is drawn by power beside the tree as a whole.
    let dir = tempfile::tempdir().unwrap();
    let sky = ["--environment", "0.2,0.25,0.3"];
    let tree = mean(&render(dir.path(), (256, 1), &sky));
    let power = mean(&render(
        dir.path(),
        (256, 2),
        &[sky[0], sky[1], "--light-sampler", "power"],
    ));
    println!("with an environment: tree {tree:.5}, power {power:.5}");
    for c in 0..3 {
        assert!((tree[c] / power[c] - 1.0).abs() < 5e-3, "{tree} {power}");
    }
}

#[test]
fn the_light_trees_render_has_the_same_bytes_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let one = render(dir.path(), (4, 5), &["--threads", "1"]);
    let two = render(dir.path(), (4, 5), &["--threads", "2"]);
    assert!(
        one.iter()
            .zip(&two)
            .all(|(a, b)| a.to_array() == b.to_array())
    );
}

#[test]
fn paths_in_flight_together_give_the_bytes_of_one_path_at_a_time() {
    // RAIO_PATH_STREAMS forces either way (by default the tree's size decides); glass with
    // dispersion, area lights, an environment map, a glTF mesh and depth of field.
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenes = [
        ("scenes/dispersion.toml", vec![]),
        ("scenes/cornell_area.gltf", vec!["--integrator", "path"]),
        ("scenes/many_lights.toml", vec![]),
        ("scenes/showcase.toml", vec!["--integrator", "path"]),
    ];
    for (scene, extra) in scenes {
        let mut images = Vec::new();
        for streams in ["on", "off"] {
            let out = dir.path().join(format!("{streams}.exr"));
            let mut args = vec![
                "render",
                scene,
                "--width",
                "48",
                "--height",
                "32",
                "--spp",
                "4",
                "-q",
                "-o",
                out.to_str().unwrap(),
            ];
            args.extend_from_slice(&extra);
            let run = common::cli::command(&args, root)
                .env("RAIO_PATH_STREAMS", streams)
                .output()
                .unwrap();
            assert!(
                run.status.success(),
                "{}",
                String::from_utf8_lossy(&run.stderr)
            );
            images.push(std::fs::read(&out).unwrap());
        }
        assert!(images[0] == images[1], "{scene}: the bytes differ");
    }
}
