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
    assert_eq!(compared, 8);
}

/// A change made to a GLB file's JSON and BIN chunks.
type Damage = Box<dyn Fn(&mut serde_json::Value, &mut Vec<u8>)>;

/// The JSON chunk and the BIN chunk of a GLB file.
fn split_glb(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let json_length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&bytes[20..20 + json_length]).unwrap();
    (json, bytes[20 + json_length + 8..].to_vec())
}

#[test]
fn a_damaged_draco_stream_is_an_error_naming_the_extension() {
    let Some(compressed) = common::shared_folder("scenes-compressed") else {
        return;
    };
    let (json, bin) = split_glb(&std::fs::read(compressed.join("Duck-draco.glb")).unwrap());
    let view =
        json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
            .as_u64()
            .unwrap() as usize;
    let offset = json["bufferViews"][view]["byteOffset"]
        .as_u64()
        .unwrap_or(0) as usize;
    let length = json["bufferViews"][view]["byteLength"].as_u64().unwrap() as usize;
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Damage, &str); 3] = [
        (
            "truncated",
            Box::new(move |json, _| json["bufferViews"][view]["byteLength"] = (length / 3).into()),
            "does not decode",
        ),
        (
            "scrambled",
            Box::new(move |_, bin| {
                for b in &mut bin[offset + 16..offset + length] {
                    *b = b.wrapping_mul(31).wrapping_add(7);
                }
            }),
            "KHR_draco_mesh_compression",
        ),
        (
            "miscounted",
            Box::new(|json, _| json["accessors"][2]["count"] = 17.into()),
            "has count 17, but the stream decodes 2399",
        ),
    ];
    for (name, damage, message) in cases {
        let (mut json, mut bin) = (json.clone(), bin.clone());
        damage(&mut json, &mut bin);
        let file = dir.path().join(format!("{name}.glb"));
        std::fs::write(&file, common::gltf_files::glb(&json.to_string(), &bin)).unwrap();
        let out = common::raio(
            &["render", file.to_str().unwrap(), "-o", "out.png"],
            dir.path(),
        );
        common::assert_refused(&out, &[message, &format!("{name}.glb")], name);
        assert!(
            !dir.path().join("out.png").exists(),
            "{name}: half-written output"
        );
    }
    // The file rewritten undamaged renders, so the cases above fail for their damage alone.
    let file = dir.path().join("intact.glb");
    std::fs::write(&file, common::gltf_files::glb(&json.to_string(), &bin)).unwrap();
    common::assert_success(
        &common::raio(
            &["render", file.to_str().unwrap(), "-o", "intact.png", "-q"],
            dir.path(),
        ),
        "intact",
    );
}

/// Every vertex of `a` within `tolerance` of some vertex of `b`; the largest distance.
fn farthest_nearest(a: &[glam::Vec3], b: &[glam::Vec3]) -> f32 {
    a.iter()
        .map(|p| {
            b.iter()
                .map(|q| p.distance(*q))
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.0, f32::max)
}

/// The triangles' total area and their area-weighted normal.
fn area_and_normal(scene: &raio::scene::Scene) -> (f32, glam::Vec3) {
    let mut area = 0.0;
    let mut normal = glam::Vec3::ZERO;
    for mesh in &scene.meshes {
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let n = (b - a).cross(c - a);
            area += n.length() / 2.0;
            normal += n / 2.0;
        }
    }
    (area, normal)
}

#[test]
fn draco_decodes_the_original_geometry_within_its_quantization_step() {
    let (Some(compressed), Some(scenes)) = (
        common::shared_folder("scenes-compressed"),
        common::shared_scenes(),
    ) else {
        return;
    };
    let pairs = [
        ("Duck", scenes.join("khronos/Duck/glTF-Binary/Duck.glb")),
        ("Suzanne", scenes.join("khronos/Suzanne/glTF/Suzanne.gltf")),
    ];
    for (name, original) in pairs {
        let original = raio::scene::Scene::load(&original).unwrap();
        let decoded =
            raio::scene::Scene::load(&compressed.join(format!("{name}-draco.glb"))).unwrap();
        let vertices = |s: &raio::scene::Scene| -> Vec<glam::Vec3> {
            s.meshes
                .iter()
                .flat_map(|m| m.positions.iter().copied())
                .collect()
        };
        let (a, b) = (vertices(&original), vertices(&decoded));
        let triangles =
            |s: &raio::scene::Scene| s.meshes.iter().map(|m| m.triangles.len()).sum::<usize>();
        assert_eq!(
            triangles(&original),
            triangles(&decoded),
            "{name}: triangle count"
        );
        // glTF-Transform's default for Draco positions: 14-bit quantization over the largest
        // extent of the bounding box, so a vertex moves at most half a step per axis.
        let (lo, hi) = a.iter().fold(
            (glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let step = (hi - lo).max_element() / 16383.0;
        let tolerance = 0.5 * step * 3f32.sqrt() * 1.01;
        let (there, back) = (farthest_nearest(&b, &a), farthest_nearest(&a, &b));
        println!(
            "{name}: step {step:.3e}, farthest decoded vertex {there:.3e}, farthest original {back:.3e}"
        );
        assert!(
            there <= tolerance && back <= tolerance,
            "{name}: {there} / {back} > {tolerance}"
        );
        // Same winding and the same surface: the area-weighted normals agree.
        let ((area_a, normal_a), (area_b, normal_b)) =
            (area_and_normal(&original), area_and_normal(&decoded));
        assert!(
            (area_a - area_b).abs() <= 2e-3 * area_a,
            "{name}: area {area_a} vs {area_b}"
        );
        assert!(
            (normal_a - normal_b).length() <= 2e-3 * area_a,
            "{name}: normal {normal_a} vs {normal_b}"
        );
    }
}
