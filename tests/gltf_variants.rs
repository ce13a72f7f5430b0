//! KHR_materials_variants: `--variant NAME|INDEX` (and `Scene::load_chosen`) switches exactly the
//! materials a file's mappings name for that variant, and no others; without a variant every
//! primitive keeps its own material (the file's default look). Unknown variants, mappings to
//! materials the file lacks, and a variant asked of a TOML scene are refused by name. The
//! validator's variant files load with each of their variants.

mod common;

use std::path::{Path, PathBuf};

use raio::scene::Scene;

use common::cli::{assert_refused, raio, rendered};

/// A triangle's positions, as a .bin of three little-endian f32 vectors: x from `x0` to `x0` + 1.
fn triangle_bytes(x0: f32) -> Vec<u8> {
    [[x0, -0.5, 0.0], [x0 + 1.0, -0.5, 0.0], [x0 + 0.5, 0.5, 0.0]]
        .iter()
        .flatten()
        .flat_map(|v: &f32| v.to_le_bytes())
        .collect()
}

/// A file of two one-triangle meshes, "left" (with variant mappings: 'Red' → red, 'Blue' →
/// blue, nothing for 'Plain') and "right" (without), both white by default; `mapped` is the
/// material index the left mapping gives 'Red'.
fn variants_file(dir: &Path, mapped: usize) -> PathBuf {
    let mut bin = triangle_bytes(-1.2);
    bin.extend(triangle_bytes(0.2));
    std::fs::write(dir.join("two.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0,
  "extensionsUsed": ["KHR_materials_variants"],
  "extensions": {{"KHR_materials_variants": {{"variants": [
    {{"name": "Red"}}, {{"name": "Blue"}}, {{"name": "Plain"}}]}}}},
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"mesh": 1}}],
  "materials": [
    {{"name": "white", "pbrMetallicRoughness": {{"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0}}}},
    {{"name": "red", "pbrMetallicRoughness": {{"baseColorFactor": [1, 0, 0, 1], "metallicFactor": 0}}}},
    {{"name": "blue", "pbrMetallicRoughness": {{"baseColorFactor": [0, 0, 1, 1], "metallicFactor": 0}}}}],
  "meshes": [
    {{"name": "left", "primitives": [{{"attributes": {{"POSITION": 0}}, "material": 0,
      "extensions": {{"KHR_materials_variants": {{"mappings": [
        {{"material": {mapped}, "variants": [0]}}, {{"material": 2, "variants": [1]}}]}}}}}}]}},
    {{"name": "right", "primitives": [{{"attributes": {{"POSITION": 1}}, "material": 0}}]}}],
  "buffers": [{{"uri": "two.bin", "byteLength": 72}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
                  {{"buffer": 0, "byteOffset": 36, "byteLength": 36}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
      "min": [-1.2, -0.5, 0], "max": [-0.2, 0.5, 0]}},
    {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3",
      "min": [0.2, -0.5, 0], "max": [1.2, 0.5, 0]}}]}}"#
    );
    let path = dir.join("variants.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

/// The material name of each mesh of `scene`, by mesh name ("left", "right").
fn materials_by_mesh(scene: &Scene) -> Vec<(String, String)> {
    let meshes = scene
        .meshes
        .iter()
        .chain(scene.prototypes.iter().flat_map(|p| &p.meshes));
    let mut named: Vec<(String, String)> = meshes
        .map(|m| {
            let side = if m.name.contains("left") {
                "left"
            } else {
                "right"
            };
            (side.to_string(), scene.materials[m.material].name.clone())
        })
        .collect();
    named.sort();
    named
}

fn pair(left: &str, right: &str) -> Vec<(String, String)> {
    vec![
        ("left".to_string(), left.to_string()),
        ("right".to_string(), right.to_string()),
    ]
}

#[test]
fn a_variant_switches_exactly_the_materials_its_mappings_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = variants_file(dir.path(), 1);
    let load = |variant: Option<&str>| {
        let scene = Scene::load_chosen(&path, None, None, variant)
            .unwrap_or_else(|e| panic!("{variant:?}: {e}"));
        materials_by_mesh(&scene)
    };
    // The file's default look: every primitive its own material.
    assert_eq!(load(None), pair("white", "white"));
    // A variant changes the mapped primitive only; by name or by index alike.
    assert_eq!(load(Some("Red")), pair("red", "white"));
    assert_eq!(load(Some("0")), pair("red", "white"));
    assert_eq!(load(Some("Blue")), pair("blue", "white"));
    assert_eq!(load(Some("1")), pair("blue", "white"));
    // A variant no mapping of a primitive names leaves it its own material.
    assert_eq!(load(Some("Plain")), pair("white", "white"));
}

#[test]
fn unknown_variants_and_bad_mappings_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = variants_file(dir.path(), 1);
    let message = Scene::load_chosen(&path, None, None, Some("Green"))
        .map(|_| ())
        .expect_err("an unknown variant was accepted")
        .to_string();
    for words in [
        "variants.gltf",
        "no material variant 'Green'",
        "0 'Red', 1 'Blue', 2 'Plain'",
    ] {
        assert!(message.contains(words), "no '{words}' in: {message}");
    }
    // A mapping to material 7 of a file of 3 is refused once its variant is shown.
    let bad = variants_file(dir.path(), 7);
    let message = Scene::load_chosen(&bad, None, None, Some("Red"))
        .map(|_| ())
        .expect_err("a mapping to a missing material was accepted")
        .to_string();
    for words in ["maps variant 0 to material 7, which does not exist", "left"] {
        assert!(message.contains(words), "no '{words}' in: {message}");
    }
    // The same file shows its other variants and its default look.
    assert!(Scene::load_chosen(&bad, None, None, Some("Blue")).is_ok());
    assert!(Scene::load_chosen(&bad, None, None, None).is_ok());
}

#[test]
fn render_variant_shows_the_variant_and_a_toml_scene_refuses_one() {
    let dir = tempfile::tempdir().unwrap();
    variants_file(dir.path(), 1);
    let size = ["--width", "60", "--height", "30", "--quiet"];
    let render = |variant: &[&str], out: &str| {
        let mut args = vec!["render", "variants.gltf", "-o", out];
        args.extend(size);
        args.extend(variant);
        rendered(&args, dir.path());
        common::read_rgb(&dir.path().join(out))
    };
    let (width, _, plain) = render(&[], "plain.exr");
    let (_, _, red) = render(&["--variant", "Red"], "red.exr");
    // 'Red' turns the left triangle red: its pixels keep their red and lose their green and
    // blue but for the white specular reflection of a dielectric (F0 = 0.04); every other pixel (the right triangle, which has no mapping, and the background)
    // keeps its value.
    let mut changed = 0;
    for (i, (p, r)) in plain.iter().zip(&red).enumerate() {
        if p == r {
            continue;
        }
        changed += 1;
        assert!(
            i % width < width / 2,
            "pixel {i} changed outside the left half: {p} -> {r}"
        );
        assert!(
            r.y < 0.05 * p.y && r.z < 0.05 * p.z && (r.x - p.x).abs() < 1e-6,
            "{p} -> {r}"
        );
        assert!(p.y > 0.05, "the default look is not white: {p}");
    }
    assert!(changed > 20, "only {changed} pixels changed");
    let out = raio(
        &[
            "render",
            "variants.gltf",
            "--variant",
            "Green",
            "-o",
            "x.png",
        ],
        dir.path(),
    );
    assert_refused(&out, &["no material variant 'Green'"], "an unknown variant");
    assert!(!dir.path().join("x.png").exists(), "an image was written");
    common::cli::write(
        dir.path(),
        "s.toml",
        "[[sphere]]\ncenter = [0, 0, -3]\nradius = 1\n",
    );
    let out = raio(
        &["render", "s.toml", "--variant", "Red", "-o", "y.png"],
        dir.path(),
    );
    assert_refused(&out, &["s.toml", "no material variants"], "a TOML variant");
}

#[test]
fn the_validators_variant_files_load_with_each_of_their_variants() {
    let Some(dir) =
        common::shared_folder("gltf-corpus/khronos-validator/test/ext/KHR_materials_variants/data")
    else {
        return;
    };
    let files: [(&str, &[&str]); 4] = [
        ("primitive/valid.gltf", &["variant0", "variant1"]),
        ("primitive/custom_property.gltf", &["variant0"]),
        ("variant/valid.gltf", &["variant0", "variant1"]),
        ("variant/custom_property.gltf", &["v0"]),
    ];
    for (file, variants) in files {
        let path = dir.join(file);
        for variant in std::iter::once(None).chain(variants.iter().copied().map(Some)) {
            if let Err(e) = Scene::load_chosen(&path, None, None, variant) {
                panic!("{file} with {variant:?}: {e}");
            }
        }
    }
}
