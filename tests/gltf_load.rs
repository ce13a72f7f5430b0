//! glTF loading: the shared sample files load with the expected content, and malformed files give
//! clear errors (never panics).

mod common;

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use raio::camera::projection::Projection;
use raio::light::{Attenuation, LightKind};
use raio::scene::Scene;

use common::gltf_files::{TRIANGLE, embedded, glb, triangle_bin, triangle_glb, triangle_json};

// ---------------------------------------------------------------------------------------------
// The shared sample files
// ---------------------------------------------------------------------------------------------

fn sample(relative: &str) -> Option<Scene> {
    let path = common::shared_scenes()?.join(relative);
    match Scene::load(&path) {
        Ok(scene) => Some(scene),
        Err(e) => panic!("{relative}: {e}"),
    }
}

fn gltf_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            gltf_files(&path, out);
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
        {
            out.push(path);
        }
    }
}

#[test]
fn every_sample_file_loads() {
    let Some(dir) = common::shared_scenes() else {
        return;
    };
    let mut files = Vec::new();
    gltf_files(&dir, &mut files);
    assert!(
        files.len() >= 34,
        "expected the 34 sample files, found {}",
        files.len()
    );
    for path in &files {
        let start = Instant::now();
        let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        let elapsed = start.elapsed();
        assert!(
            scene.primitive_count() >= 1,
            "{}: no triangles",
            path.display()
        );
        assert!(!scene.lights.is_empty(), "{}: no light", path.display());
        assert!(!scene.materials.is_empty());
        println!(
            "{:<70} {:>9} triangles {:>3} meshes {:>2} textures {:>2} cameras {:>2} lights {:>8.1} ms",
            path.strip_prefix(&dir).unwrap().display(),
            scene.triangle_count(),
            scene.meshes.len(),
            scene.textures.len(),
            scene.cameras.len(),
            scene.lights.len(),
            elapsed.as_secs_f64() * 1e3
        );
        for w in &scene.warnings {
            println!("    warning: {w}");
        }
    }
}

#[test]
fn box_has_12_triangles_in_both_forms() {
    for file in [
        "khronos/Box/glTF/Box.gltf",
        "khronos/Box/glTF-Binary/Box.glb",
    ] {
        let Some(scene) = sample(file) else { return };
        assert_eq!(scene.triangle_count(), 12, "{file}");
        // No light in the file: one default light, and a warning saying so.
        assert_eq!(scene.lights.len(), 1);
        assert_eq!(scene.lights[0].kind, LightKind::Directional);
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.contains("no lights in file"))
        );
        assert!(scene.cameras.is_empty());
        assert_eq!(scene.settings.attenuation, Attenuation::InverseSquare);
    }
}

#[test]
fn metal_rough_spheres_load_quickly() {
    let Some(dir) = common::shared_scenes() else {
        return;
    };
    let path =
        dir.join("khronos/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb");
    let start = Instant::now();
    let scene = Scene::load(&path).unwrap();
    let elapsed = start.elapsed();
    println!(
        "MetalRoughSpheresNoTextures: {} triangles in {} meshes, loaded in {:.1} ms",
        scene.triangle_count(),
        scene.meshes.len(),
        elapsed.as_secs_f64() * 1e3
    );
    assert_eq!(scene.triangle_count(), 1_040_409);
}

#[test]
fn simple_meshes_instances_its_mesh_twice() {
    let Some(scene) = sample("khronos/SimpleMeshes/glTF/SimpleMeshes.gltf") else {
        return;
    };
    // Stored once, drawn twice; flattened, the two copies are the same triangles moved apart.
    assert!(scene.meshes.is_empty());
    assert_eq!((scene.prototypes.len(), scene.instances.len()), (1, 2));
    let flat = scene.flattened();
    assert_eq!(flat.meshes.len(), 2);
    assert_eq!(flat.meshes[0].triangles, flat.meshes[1].triangles);
    assert_ne!(
        flat.meshes[0].positions, flat.meshes[1].positions,
        "the second is moved"
    );
}

#[test]
fn multiple_scenes_renders_the_default_one() {
    let Some(dir) = common::shared_scenes() else {
        return;
    };
    let path = dir.join("khronos/MultipleScenes/glTF/MultipleScenes.gltf");
    let scene = Scene::load(&path).unwrap();
    // "scene": 1 holds only node 1.
    assert_eq!(scene.meshes.len(), 1);
}

#[test]
fn mesh_primitive_modes_skips_points_and_lines_with_warnings() {
    let Some(scene) = sample("khronos/MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf") else {
        return;
    };
    for mode in ["POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"] {
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.starts_with("MeshPrimitiveModes.gltf: ")
                    && w.contains(&format!("{mode} skipped"))),
            "no warning for {mode}: {:?}",
            scene.warnings
        );
    }
    // TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN render.
    assert_eq!(scene.meshes.len(), 3);
    assert_eq!(scene.triangle_count(), 16);
}

#[test]
fn lights_punctual_lamp_has_its_five_point_lights() {
    let Some(scene) = sample("khronos/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf") else {
        return;
    };
    assert_eq!(scene.lights.len(), 5);
    assert!(
        scene
            .lights
            .iter()
            .all(|l| l.kind == LightKind::Point && l.casts_shadows)
    );
    assert!(!scene.warnings.iter().any(|w| w.contains("no lights")));
    let first = scene.lights.iter().find(|l| l.name == "Point").unwrap();
    // 15 cd of that colour, in the lecture's units (I/π).
    assert!(
        (first.intensity * std::f32::consts::PI - Vec3::new(1.0, 0.631_875, 0.239_1) * 15.0)
            .abs()
            .max_element()
            < 1e-3
    );
}

#[test]
fn cameras_file_has_a_perspective_and_an_orthographic_camera() {
    let Some(scene) = sample("khronos/Cameras/glTF/Cameras.gltf") else {
        return;
    };
    assert_eq!(scene.cameras.len(), 2);
    let (p, o) = (&scene.cameras[0], &scene.cameras[1]);
    assert_eq!(p.projection, Projection::Perspective { yfov: 0.7 });
    assert_eq!(p.aspect, Some(1.0));
    assert_eq!(p.zfar, Some(100.0));
    assert!((p.znear - 0.01).abs() < 1e-7);
    assert_eq!(o.projection, Projection::Orthographic { height: 2.0 });
    let eye = p.world_from_camera.w_axis.truncate();
    assert!((eye - Vec3::new(0.5, 0.5, 3.0)).length() < 1e-6);
    assert_ne!(p.name, o.name);
}

#[test]
fn negative_scale_keeps_triangles_facing_outwards() {
    let Some(scene) = sample("khronos/NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb") else {
        return;
    };
    for mesh in &scene.meshes {
        let normals = mesh.normals.as_ref().expect("the file has normals");
        let mut agree = 0;
        let mut total = 0;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| i as usize);
            let face = (mesh.positions[b] - mesh.positions[a])
                .cross(mesh.positions[c] - mesh.positions[a]);
            if face.length_squared() < 1e-20 {
                continue;
            }
            total += 1;
            if face.dot(normals[a] + normals[b] + normals[c]) > 0.0 {
                agree += 1;
            }
        }
        assert!(total > 0);
        assert!(
            agree as f64 >= 0.95 * total as f64,
            "mesh '{}': only {agree} of {total} triangles face their normals",
            mesh.name
        );
    }
}

#[test]
fn box_textured_has_a_texture_and_texcoords() {
    for file in [
        "khronos/BoxTextured/glTF/BoxTextured.gltf",
        "khronos/BoxTextured/glTF-Embedded/BoxTextured.gltf",
    ] {
        let Some(scene) = sample(file) else { return };
        assert_eq!(scene.textures.len(), 1, "{file}");
        let texture = &scene.textures[0];
        assert!(texture.width > 0 && texture.height > 0);
        assert_eq!(
            texture.texels.len(),
            (texture.width * texture.height) as usize
        );
        let mesh = &scene.meshes[0];
        assert_eq!(scene.materials[mesh.material].base_color_texture, Some(0));
        assert_eq!(
            mesh.texcoords.as_ref().map(Vec::len),
            Some(mesh.positions.len()),
            "{file}"
        );
    }
}

#[test]
fn vertex_color_test_has_colours() {
    let Some(scene) = sample("khronos/VertexColorTest/glTF-Binary/VertexColorTest.glb") else {
        return;
    };
    assert!(scene.meshes.iter().any(|m| m.colors.is_some()));
}

// ---------------------------------------------------------------------------------------------
// Malformed files, written to a temporary folder
// ---------------------------------------------------------------------------------------------

/// Writes `files` into a fresh folder and loads the first one.
fn load_files(files: &[(&str, &[u8])]) -> (tempfile::TempDir, raio::Result<Scene>) {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
    let result = Scene::load(&dir.path().join(files[0].0));
    (dir, result)
}

/// Asserts that loading fails with a message naming the file and containing every `words`.
#[track_caller]
fn assert_error(files: &[(&str, &[u8])], words: &[&str]) -> String {
    let (_dir, result) = load_files(files);
    let message = match result {
        Ok(_) => panic!("{} loaded, but should not have", files[0].0),
        Err(e) => e.to_string(),
    };
    let file_name = Path::new(files[0].0).file_name().unwrap().to_str().unwrap();
    assert!(
        message.contains(file_name),
        "'{message}' does not name {file_name}"
    );
    for word in words {
        assert!(
            message.to_lowercase().contains(&word.to_lowercase()),
            "'{message}' does not mention '{word}'"
        );
    }
    message
}

/// A file to write: its name in the temporary folder and its bytes.
type NamedFile = (&'static str, Vec<u8>);

#[test]
fn tiny_files_load_in_every_form() {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let forms: Vec<(&str, Vec<NamedFile>)> = vec![
        (
            "embedded",
            vec![("a.gltf", embedded(TRIANGLE, [0, 1, 2]).into_bytes())],
        ),
        (
            "external",
            vec![
                (
                    "a.gltf",
                    triangle_json(Some("data%20dir/tri.bin"), bin.len()).into_bytes(),
                ),
                ("data dir/tri.bin", bin.clone()),
            ],
        ),
        ("glb", vec![("a.glb", triangle_glb())]),
    ];
    for (form, files) in forms {
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (*n, b.as_slice())).collect();
        let (_dir, result) = load_files(&files);
        let scene = result.unwrap_or_else(|e| panic!("{form}: {e}"));
        assert_eq!(scene.triangle_count(), 1, "{form}");
        assert_eq!(scene.meshes[0].name, "tri");
        assert_eq!(scene.meshes[0].positions[1], Vec3::X);
    }
}

#[test]
fn malformed_json_is_an_error() {
    assert_error(
        &[("bad.gltf", b"{ \"asset\": { \"version\": \"2.0\" ")],
        &["JSON"],
    );
}

#[test]
fn empty_glb_is_an_error() {
    assert_error(&[("empty.glb", b"")], &["empty"]);
}

#[test]
fn truncated_glb_is_an_error() {
    let data = triangle_glb();
    let cut = &data[..data.len() - 10];
    assert_error(&[("cut.glb", cut)], &["truncated"]);
    // Every shorter cut fails too, and none panics.
    for len in 0..data.len() {
        let (_dir, result) = load_files(&[("cut.glb", &data[..len])]);
        assert!(result.is_err(), "cut at {len}");
    }
}

#[test]
fn glb_header_length_below_12_is_an_error() {
    let mut data = triangle_glb();
    data[8..12].copy_from_slice(&8u32.to_le_bytes());
    assert_error(&[("short.glb", &data)], &["length", "header"]);
}

#[test]
fn not_a_glb_is_an_error() {
    assert_error(&[("text.glb", b"hello, world")], &["GLB"]);
}

#[test]
fn missing_bin_file_is_an_error() {
    let json = triangle_json(Some("missing.bin"), 44);
    assert_error(
        &[("scene.gltf", json.as_bytes())],
        &["missing.bin", "cannot read"],
    );
}

#[test]
fn buffer_shorter_than_its_byte_length_is_an_error() {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let json = triangle_json(Some("short.bin"), 400);
    assert_error(
        &[("scene.gltf", json.as_bytes()), ("short.bin", &bin)],
        &["byteLength", "400"],
    );
}

#[test]
fn nan_position_is_an_error() {
    let positions = [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let json = embedded(positions, [0, 1, 2]);
    assert_error(
        &[("nan.gltf", json.as_bytes())],
        &["tri", "vertex 1", "not finite"],
    );
}

#[test]
fn index_out_of_range_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 7]);
    assert_error(
        &[("index.gltf", json.as_bytes())],
        &["triangle 0", "vertex 7", "has 3"],
    );
}

#[test]
fn accessor_beyond_its_buffer_view_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""count": 3, "type": "VEC3""#,
        r#""count": 300, "type": "VEC3""#,
    );
    assert_error(
        &[("count.gltf", json.as_bytes())],
        &["accessor 0", "buffer view"],
    );
}

/// Loads a one-triangle `.gltf` edited by `edit`, expecting success.
fn load_edited(name: &str, edit: impl Fn(String) -> String) -> Scene {
    let json = edit(embedded(TRIANGLE, [0, 1, 2]));
    let (_dir, result) = load_files(&[(name, json.as_bytes())]);
    result.unwrap_or_else(|e| panic!("{name}: {e}"))
}

// The Khronos validator's rules for valid files that a strict reader refuses, one test each.

#[test]
fn accessor_without_buffer_view_is_zeros() {
    let scene = load_edited("zeros.gltf", |json| {
        json.replace(
            r#""attributes": {"POSITION": 0}"#,
            r#""attributes": {"POSITION": 0, "COLOR_0": 2}"#,
        )
        .replace(
            r#""type": "SCALAR"}"#,
            r#""type": "SCALAR"}, {"componentType": 5126, "count": 3, "type": "VEC3"}"#,
        )
    });
    assert_eq!(scene.meshes[0].colors, Some(vec![Vec3::ZERO; 3]));
    assert_eq!(scene.meshes[0].positions[1], Vec3::X);
}

/// A one-triangle file whose POSITION accessor is sparse: vertex 2 becomes (0, 2, 0); `accessor`
/// edits its JSON.
fn sparse_triangle(edit: impl Fn(String) -> String) -> String {
    use base64::Engine as _;
    let mut bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    bin.extend_from_slice(&[2, 0, 0, 0]);
    for v in [0.0f32, 2.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    let json = triangle_json(
        Some(&format!("data:application/octet-stream;base64,{data}")),
        bin.len(),
    )
    .replace(
        r#"{"buffer": 0, "byteOffset": 36, "byteLength": 6}"#,
        r#"{"buffer": 0, "byteOffset": 36, "byteLength": 6}, {"buffer": 0, "byteOffset": 44, "byteLength": 2}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}"#,
    )
    .replace(
        r#""count": 3, "type": "VEC3","#,
        r#""count": 3, "type": "VEC3", "sparse": {"count": 1, "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 3}},"#,
    );
    edit(json)
}

#[test]
fn sparse_accessor_replaces_the_elements_it_names() {
    let json = sparse_triangle(|j| j);
    let (_dir, result) = load_files(&[("sparse.gltf", json.as_bytes())]);
    let scene = result.unwrap();
    assert_eq!(
        scene.meshes[0].positions,
        vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 0.0)]
    );
    // Without a bufferView, the elements it does not name are zeros.
    let json = sparse_triangle(|j| j.replacen(r#""bufferView": 0, "#, "", 1));
    let (_dir, result) = load_files(&[("sparse.gltf", json.as_bytes())]);
    assert_eq!(
        result.unwrap().meshes[0].positions,
        vec![Vec3::ZERO, Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)]
    );
    // A sparse index past the accessor's end is an error, not a panic.
    let json =
        sparse_triangle(|j| j.replace(r#""count": 1, "indices""#, r#""count": 2, "indices""#));
    assert_error(&[("far.gltf", json.as_bytes())], &["accessor 0", "sparse"]);
}

#[test]
fn texture_without_source_is_skipped_with_a_warning() {
    let scene = load_edited("nosource.gltf", |json| {
        json.replace(
            r#""indices": 1}"#,
            r#""indices": 1, "material": 0}"#,
        )
        .replace(
            r#""asset": {"version": "2.0"},"#,
            r#""asset": {"version": "2.0"}, "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 0}}}], "textures": [{}],"#,
        )
    });
    assert!(scene.textures.is_empty());
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("texture 0 has no image")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn integers_written_as_floats_load() {
    let scene = load_edited("floats.gltf", |json| {
        json.replace(r#""componentType": 5126"#, r#""componentType": 5126.0"#)
            .replace(r#""count": 3"#, r#""count": 3.0"#)
            .replace(r#""mesh": 0"#, r#""mesh": 0e0"#)
            .replace(r#""indices": 1"#, r#""indices": 1.0"#)
    });
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(scene.meshes[0].positions[1], Vec3::X);
}

#[test]
fn extras_that_are_not_objects_load() {
    let scene = load_edited("extras.gltf", |json| {
        json.replace(
            r#""asset": {"version": "2.0"}"#,
            r#""asset": {"version": "2.0", "extras": "a note"}"#,
        )
        .replace(r#""name": "tri"}]"#, r#""name": "tri", "extras": [1, 2]}]"#)
        .replace(
            r#""scenes": [{"nodes": [0]}]"#,
            r#""scenes": [{"nodes": [0], "extras": 7}]"#,
        )
    });
    assert_eq!(scene.triangle_count(), 1);
}

#[test]
fn scene_without_nodes_is_empty() {
    let scene = load_edited("empty.gltf", |json| {
        json.replace(r#""scenes": [{"nodes": [0]}]"#, r#""scenes": [{}]"#)
    });
    assert_eq!(scene.triangle_count(), 0);
}

#[test]
fn animation_channel_without_a_node_is_skipped() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "animations": [{"channels": [{"sampler": 0, "target": {"path": "translation"}}], "samplers": [{"input": 1, "output": 0}]}],"#,
    );
    let path_dir = tempfile::tempdir().unwrap();
    let path = path_dir.path().join("anim.gltf");
    std::fs::write(&path, json).unwrap();
    let scene = Scene::load_at(&path, Some(0.5)).unwrap();
    assert_eq!(scene.triangle_count(), 1);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("animation 0: 1 channel(s) target no node")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn node_cycle_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""nodes": [{"mesh": 0, "name": "tri"}]"#,
        r#""nodes": [{"mesh": 0, "children": [1]}, {"children": [0]}]"#,
    );
    assert_error(&[("cycle.gltf", json.as_bytes())], &["cycle", "node 0"]);
}

#[test]
fn node_with_two_parents_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 2])
        .replace(
            r#""scenes": [{"nodes": [0]}]"#,
            r#""scenes": [{"nodes": [0, 1]}]"#,
        )
        .replace(
            r#""nodes": [{"mesh": 0, "name": "tri"}]"#,
            r#""nodes": [{"children": [2]}, {"children": [2]}, {"mesh": 0}]"#,
        );
    assert_error(&[("dag.gltf", json.as_bytes())], &["node 2", "two parents"]);
}

#[test]
fn deep_node_chain_loads_without_overflowing_the_stack() {
    let depth = 20_000;
    let nodes: Vec<String> = (0..depth)
        .map(|i| {
            if i + 1 < depth {
                format!(
                    r#"{{"children": [{}], "translation": [0.001, 0, 0]}}"#,
                    i + 1
                )
            } else {
                r#"{"mesh": 0}"#.to_string()
            }
        })
        .collect();
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""nodes": [{"mesh": 0, "name": "tri"}]"#,
        &format!(r#""nodes": [{}]"#, nodes.join(",")),
    );
    let (_dir, result) = load_files(&[("deep.gltf", json.as_bytes())]);
    let scene = result.unwrap();
    assert!((scene.meshes[0].positions[0].x - 0.001 * (depth - 1) as f32).abs() < 0.01);
}

#[test]
fn unsupported_required_extension_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["EXT_texture_avif"], "extensionsRequired": ["EXT_texture_avif"],"#,
    );
    assert_error(
        &[("avif.gltf", json.as_bytes())],
        &["requires extension EXT_texture_avif", "does not support"],
    );
}

#[test]
fn compressed_primitive_without_a_fallback_names_its_extension() {
    // Draco listed only as used, its accessors without data: the error names the extension,
    // not an accessor.
    let json = embedded(TRIANGLE, [0, 1, 2])
        .replace(
            r#""asset": {"version": "2.0"},"#,
            r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],"#,
        )
        .replace(
            r#""indices": 1}"#,
            r#""indices": 1, "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}"#,
        )
        .replace(r#""bufferView": 0, "componentType": 5126"#, r#""componentType": 5126"#);
    let message = assert_error(
        &[("draco.gltf", json.as_bytes())],
        &["KHR_draco_mesh_compression"],
    );
    assert!(!message.contains("bufferView"), "{message}");
}

#[test]
fn ignorable_required_extensions_load() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_texture_transform", "KHR_lights_punctual", "EXT_unknown"], "extensionsRequired": ["KHR_texture_transform", "KHR_lights_punctual"],"#,
    );
    let (_dir, result) = load_files(&[("ok.gltf", json.as_bytes())]);
    assert_eq!(result.unwrap().triangle_count(), 1);
}

#[test]
fn buffer_uri_with_dot_dot_is_refused() {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let json = triangle_json(Some("../outside.bin"), bin.len());
    // The file exists beside the folder, so only the check can refuse it.
    assert_error(
        &[("inner/scene.gltf", json.as_bytes()), ("outside.bin", &bin)],
        &["../outside.bin", "leaves the scene's folder"],
    );
}

#[test]
fn absolute_buffer_uri_is_refused() {
    let json = triangle_json(Some("/etc/passwd"), 44);
    assert_error(
        &[("abs.gltf", json.as_bytes())],
        &["/etc/passwd", "absolute"],
    );
}

#[test]
fn buffer_uri_with_another_scheme_is_refused() {
    let json = triangle_json(Some("https://example.com/tri.bin"), 44);
    assert_error(&[("web.gltf", json.as_bytes())], &["scheme", "https"]);
}

#[test]
fn image_uri_escaping_the_folder_is_refused() {
    let json = embedded(TRIANGLE, [0, 1, 2])
        .replace(
            r#""attributes": {"POSITION": 0}, "indices": 1"#,
            r#""attributes": {"POSITION": 0}, "indices": 1, "material": 0"#,
        )
        .replace(
            r#""buffers":"#,
            r#""materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "..%2F..%2Fsecret.png"}],
  "buffers":"#,
        );
    assert_error(
        &[("img.gltf", json.as_bytes())],
        &["image 0", "leaves the scene's folder"],
    );
}

#[test]
fn undecodable_image_is_an_error_naming_it() {
    let json = embedded(TRIANGLE, [0, 1, 2])
        .replace(
            r#""attributes": {"POSITION": 0}, "indices": 1"#,
            r#""attributes": {"POSITION": 0, "TEXCOORD_0": 2}, "indices": 1, "material": 0"#,
        )
        .replace(
            r#""buffers":"#,
            r#""materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "broken.png"}],
  "buffers":"#,
        )
        .replace(
            r#"{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}"#,
            r#"{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC2"}"#,
        );
    assert_error(
        &[
            ("img.gltf", json.as_bytes()),
            ("broken.png", b"\x89PNG\r\n\x1a\nnot really"),
        ],
        &["broken.png"],
    );
}

#[test]
fn primitive_without_position_is_skipped_with_a_warning() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]"#,
        r#""primitives": [{"attributes": {"POSITION": 0}, "indices": 1}, {"attributes": {}}]"#,
    );
    let (_dir, result) = load_files(&[("nopos.gltf", json.as_bytes())]);
    let scene = result.unwrap();
    assert_eq!(scene.triangle_count(), 1);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("primitive 1: no POSITION"))
    );
}

#[test]
fn bad_position_accessor_index_is_an_error() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(r#""POSITION": 0"#, r#""POSITION": 99"#);
    assert_error(&[("idx.gltf", json.as_bytes())], &["accessor", "99"]);
}

/// A small xorshift generator, so that the mutation test is the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Replaces a random number of a JSON text by an awkward one, or inserts an awkward property.
fn mutate_json(text: &str, rng: &mut Rng) -> String {
    const NUMBERS: &[&str] = &[
        "-1",
        "0",
        "1",
        "2",
        "3",
        "5",
        "6",
        "7",
        "255",
        "65535",
        "4294967295",
        "18446744073709551615",
        "1e40",
        "-0.0",
        "0.5",
        "5121",
        "5125",
        "5126",
    ];
    const PROPERTIES: &[&str] = &[
        r#""mode": 0, "#,
        r#""byteStride": 4, "#,
        r#""normalized": true, "#,
        r#""children": [0], "#,
        r#""scale": [-1, 1, 1], "#,
        r#""matrix": [0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0], "#,
        r#""byteOffset": 3, "#,
    ];
    let mut text = text.to_string();
    for _ in 0..1 + rng.below(3) {
        let numbers: Vec<(usize, usize)> = {
            let bytes = text.as_bytes();
            let mut spans = Vec::new();
            let mut i = 0;
            while i < bytes.len() {
                if bytes[i].is_ascii_digit() {
                    let start = i;
                    while i < bytes.len()
                        && (bytes[i].is_ascii_alphanumeric() || b".-+".contains(&bytes[i]))
                    {
                        i += 1;
                    }
                    spans.push((start, i));
                }
                i += 1;
            }
            spans
        };
        if rng.below(3) < 2 && !numbers.is_empty() {
            let (start, end) = numbers[rng.below(numbers.len())];
            text.replace_range(start..end, NUMBERS[rng.below(NUMBERS.len())]);
        } else if let Some(at) = text.match_indices('{').map(|(i, _)| i).nth(rng.below(12)) {
            text.insert_str(at + 1, PROPERTIES[rng.below(PROPERTIES.len())]);
        }
    }
    text
}

#[test]
fn mutated_files_never_panic() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let dir = tempfile::tempdir().unwrap();
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let gltf_path = dir.path().join("m.gltf");
    let glb_path = dir.path().join("m.glb");
    let json = embedded(TRIANGLE, [0, 1, 2]);
    let glb_json = triangle_json(None, bin.len());
    let valid_glb = triangle_glb();
    for round in 0..600 {
        std::fs::write(&gltf_path, mutate_json(&json, &mut rng)).unwrap();
        let _ = Scene::load(&gltf_path);
        let data = if round % 2 == 0 {
            glb(&mutate_json(&glb_json, &mut rng), &bin)
        } else {
            let mut data = valid_glb.clone();
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(data.len());
                data[at] = rng.next() as u8;
            }
            data
        };
        std::fs::write(&glb_path, data).unwrap();
        let _ = Scene::load(&glb_path);
    }
}

#[test]
fn validator_files_with_an_unknown_type_load_and_name_it() {
    let Some(validator) = common::shared_folder("gltf-corpus/khronos-validator/test") else {
        return;
    };
    for (file, warning) in [
        (
            "base/data/accessor/unknown_type.gltf",
            "accessor 1 has the unknown type \"NotaVEC3\": skipped",
        ),
        (
            "ext/KHR_lights_punctual/data/light/unknown_type.gltf",
            "light 0 has the unknown type \"spherical\": skipped",
        ),
    ] {
        let scene = Scene::load(&validator.join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            scene.warnings.iter().any(|w| w.contains(warning)),
            "{file}: {:?}",
            scene.warnings
        );
    }
}

#[test]
fn a_node_using_a_light_of_unknown_type_gets_no_light() {
    let scene = load_edited("Box.gltf", |text| {
        text.replacen(
            "\"scene\": 0,",
            "\"extensionsUsed\": [\"KHR_lights_punctual\"], \"extensions\": \
             {\"KHR_lights_punctual\": {\"lights\": [{\"type\": \"area\"}, {\"type\": \"point\"}]}}, \
             \"scene\": 0,",
            1,
        )
        .replacen(
            "\"mesh\"",
            "\"extensions\": {\"KHR_lights_punctual\": {\"light\": 0}}, \"mesh\"",
            1,
        )
    });
    let said = |words: &str| scene.warnings.iter().any(|w| w.contains(words));
    assert!(
        said("light 0 has the unknown type \"area\""),
        "{:?}",
        scene.warnings
    );
    assert!(
        said("uses light 0, whose type raio does not know: skipped"),
        "{:?}",
        scene.warnings
    );
    // No light was made from it: the file gets the default light.
    assert!(scene.settings.default_light);
    // An accessor of unknown type that something reads is still an error.
    let message = match load_files(&[(
        "bad.gltf",
        br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
            "accessors":[{"componentType":5126,"count":3,"type":"VEC7"}]}"#,
    )])
    .1
    {
        Ok(_) => panic!("an accessor of unknown type was read"),
        Err(e) => e.to_string(),
    };
    assert!(
        message.contains("invalid component type or type"),
        "{message}"
    );
}
