//! Compressed and quantized glTF files (`../shared/scenes-compressed`) render like their originals: same coverage, shading within the quantization error.

mod common;

use std::path::Path;

/// Renders `scene` at 160×120 into `out` and returns its RGB pixels.
fn render(scene: &Path, out: &Path) -> image::RgbImage {
    let result = common::raio(
        &[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "160",
            "--height",
            "120",
            "-q",
            "-o",
            out.to_str().unwrap(),
        ],
        Path::new(env!("CARGO_MANIFEST_DIR")),
    );
    common::assert_success(&result, &scene.display().to_string());
    image::open(out).unwrap().to_rgb8()
}

/// Whether a pixel shows the model: it differs from the background (the top-left pixel).
fn covered(image: &image::RgbImage, x: u32, y: u32) -> bool {
    let background = image.get_pixel(0, 0).0;
    let pixel = image.get_pixel(x, y).0;
    pixel
        .iter()
        .zip(background)
        .any(|(&p, b)| p.abs_diff(b) > 2)
}

#[test]
fn compressed_files_render_like_their_originals() {
    let (Some(compressed), Some(scenes)) = (
        common::shared_folder("scenes-compressed"),
        common::shared_scenes(),
    ) else {
        return;
    };
    let originals = [
        ("Duck", scenes.join("khronos/Duck/glTF-Binary/Duck.glb")),
        ("Suzanne", scenes.join("khronos/Suzanne/glTF/Suzanne.gltf")),
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut compared = 0;
    for (name, original) in &originals {
        let reference = render(original, &dir.path().join(format!("{name}.png")));
        for variant in ["meshopt", "quantized", "webp", "draco"] {
            let file = compressed.join(format!("{name}-{variant}.glb"));
            assert!(file.is_file(), "{} is missing", file.display());
            if variant == "draco" {
                // No decoder is linked: the file is refused by the extension's name.
                let out = common::raio(
                    &["render", file.to_str().unwrap(), "-o", "refused.png"],
                    dir.path(),
                );
                let stderr = String::from_utf8_lossy(&out.stderr);
                assert!(!out.status.success());
                assert!(stderr.contains("KHR_draco_mesh_compression"), "{stderr}");
                continue;
            }
            let image = render(&file, &dir.path().join(format!("{name}-{variant}.png")));
            let (width, height) = image.dimensions();
            let mut coverage_differs = 0u32;
            let mut difference = 0u64;
            for y in 0..height {
                for x in 0..width {
                    coverage_differs +=
                        u32::from(covered(&image, x, y) != covered(&reference, x, y));
                    let (a, b) = (image.get_pixel(x, y).0, reference.get_pixel(x, y).0);
                    difference += a
                        .iter()
                        .zip(b)
                        .map(|(&a, b)| u64::from(a.abs_diff(b)))
                        .sum::<u64>();
                }
            }
            let pixels = f64::from(width * height);
            let shown = (0..height)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .filter(|&(x, y)| covered(&reference, x, y))
                .count() as f64
                / pixels;
            assert!(
                (0.05..0.95).contains(&shown),
                "{name}: the model covers {shown:.2} of the image"
            );
            let coverage = f64::from(coverage_differs) / pixels;
            let mean = difference as f64 / (3.0 * pixels);
            println!(
                "{name}-{variant}: coverage differs on {:.3}% of pixels, mean |Δ| {mean:.3}/255",
                coverage * 100.0
            );
            assert!(
                coverage < 0.005,
                "{name}-{variant}: coverage differs on {:.2}% of pixels",
                coverage * 100.0
            );
            assert!(
                mean < 1.0,
                "{name}-{variant}: mean difference {mean:.2}/255"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 6);
}
