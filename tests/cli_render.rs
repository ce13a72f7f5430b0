//! `raio render` end to end: the built-in scene, thread-count independence, every shared glTF
//! scene, and crop / AOV output.

mod common;

use common::{assert_refused, assert_success, raio, rendered, words};

#[test]
fn no_arguments_render_the_default_scene_to_raio_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = raio(&["--help"], dir.path());
    assert_success(&out, "--help");
    let out = raio(&["render", "--width", "192", "--height", "108"], dir.path());
    assert_success(&out, "render");
    let image = image::open(dir.path().join("raio.png"))
        .expect("raio.png")
        .to_rgb8();
    assert_eq!(image.dimensions(), (192, 108));
    let first = image.get_pixel(0, 0);
    let differing = image.pixels().filter(|p| *p != first).count();
    assert!(
        differing > 1000,
        "the default scene should not be one flat colour"
    );
    let summary = common::stderr(&out);
    assert!(
        summary.contains("192x108 px") && summary.contains("Mrays/s"),
        "summary: {summary}"
    );
}

#[test]
fn the_image_bytes_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    // PNG, and EXR with its depth and normal layers: the EXR encoder compresses blocks in
    // parallel, and without a fixed block order the file's bytes varied from run to run.
    for (ext, extra) in [("png", None), ("exr", Some("--aov"))] {
        let mut files = Vec::new();
        for threads in ["1", "2"] {
            let name = format!("t{threads}.{ext}");
            let mut args = vec![
                "render",
                "-o",
                &name,
                "--spp",
                "4",
                "--threads",
                threads,
                "--width",
                "240",
                "--height",
                "135",
                "--quiet",
            ];
            args.extend(extra);
            files.push(rendered(&args, dir.path()));
        }
        assert!(
            files[0] == files[1],
            "--threads 1 and --threads 2 gave different {ext} bytes"
        );
        images.push(files.swap_remove(0));
    }
    // A different seed changes the anti-aliased edges, so the comparison above can fail.
    let args = [
        "render", "-o", "seed.png", "--spp", "4", "--seed", "9", "--width", "240", "--height",
        "135", "--quiet",
    ];
    assert!(rendered(&args, dir.path()) != images[0]);
}

#[test]
fn every_shared_scene_renders_at_320x240() {
    let Some(root) = common::shared_scenes() else {
        return;
    };
    let files = common::gltf_files(&root);
    assert_eq!(files.len(), 34, "the shared folder holds 34 glTF files");
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (i, scene) in files.iter().enumerate() {
        let output = dir.path().join(format!("{i}.png"));
        let out = raio(
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                output.to_str().unwrap(),
                "--width",
                "320",
                "--height",
                "240",
                "--quiet",
            ],
            dir.path(),
        );
        if !out.status.success() {
            failures.push(format!("{}: {}", scene.display(), common::stderr(&out)));
            continue;
        }
        let image = image::open(&output).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (320, 240), "{}", scene.display());
        let background = *image.get_pixel(0, 0);
        let covered = image.pixels().filter(|p| **p != background).count();
        if covered < 100 {
            failures.push(format!(
                "{}: only {covered} pixels differ from the background",
                scene.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "scenes that failed:\n{}",
        failures.join("\n")
    );
}

#[test]
fn crop_renders_a_window_and_aov_writes_depth_and_normals() {
    let dir = tempfile::tempdir().unwrap();
    let args = words("render -o crop.png --width 200 --height 100 --crop 0.25,0.75,0,0.5 --quiet");
    assert_success(&raio(&args, dir.path()), "crop");
    let image = image::open(dir.path().join("crop.png")).unwrap();
    assert_eq!((image.width(), image.height()), (100, 50));

    let args = [
        "render", "-o", "aov.exr", "--width", "64", "--height", "36", "--aov", "--quiet",
    ];
    assert_success(&raio(&args, dir.path()), "aov");
    let exr =
        exr::prelude::read_all_flat_layers_from_file(dir.path().join("aov.exr")).expect("exr");
    let layer = &exr.layer_data[0];
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for wanted in ["R", "G", "B", "Z", "N.X", "N.Y", "N.Z"] {
        assert!(
            names.iter().any(|n| n == wanted),
            "channel {wanted} missing from {names:?}"
        );
    }
    let z = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "Z")
        .unwrap();
    let depths: Vec<f32> = (0..64 * 36)
        .map(|i| z.sample_data.value_by_flat_index(i).to_f32())
        .collect();
    assert!(
        depths.iter().any(|d| d.is_finite() && *d > 0.0),
        "some pixels hit something"
    );
    assert!(depths.iter().any(|d| d.is_infinite()), "the sky is at +inf");

    let out = raio(&["render", "-o", "aov.png", "--aov"], dir.path());
    assert_refused(&out, &[], "--aov with a PNG output");
    assert!(!dir.path().join("aov.png").exists());
}
