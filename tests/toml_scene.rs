//! The TOML scene format through the public API: the shipped scenes, defaults, procedural meshes,
//! and the errors a scene file can provoke.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};
use raio::camera::projection::Projection;
use raio::light::{Attenuation, LightKind};
use raio::material::{Material, Shading};
use raio::scene::{Scene, toml::parse};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// Scenes that place glTF files, which need the glTF loader.
fn ok(text: &str) -> Scene {
    parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Writes `text` as scene.toml into `dir` and loads it through `Scene::load`.
fn load_in(dir: &Path, text: &str) -> raio::Result<Scene> {
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    Scene::load(&path)
}

/// The error of loading `text`; it must name the scene file and contain every word of `words`.
fn error(text: &str, words: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    error_in(dir.path(), text, words)
}

fn error_in(dir: &Path, text: &str, words: &[&str]) -> String {
    let message = match load_in(dir, text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    };
    assert!(message.contains("scene.toml"), "no file name in: {message}");
    for word in words {
        assert!(message.contains(word), "'{word}' missing from: {message}");
    }
    message
}

#[test]
fn every_shipped_scene_loads() {
    let mut seen = 0;
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        // spheres_mesh.toml places the generated benchmark knot, which is not in the repository.
        let knot_dir = tempfile::tempdir().unwrap();
        let path = if name == "spheres_mesh.toml" {
            match common::knot::with_generated_knot(&path, knot_dir.path()) {
                Some(copy) => copy,
                None => continue,
            }
        } else {
            path
        };
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        // A path-traced scene may be lit by its emitting materials alone.
        let emits = scene.materials.iter().any(|m| m.emits());
        assert!(!scene.lights.is_empty() || emits, "{name} has no light");
        assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
        seen += 1;
    }
    assert!(seen >= 4, "only {seen} scenes found");
}

/// Fails until `scene::gltf::load` is written: the scene places scenes/pyramid.gltf twice.
#[test]
fn the_gltf_placing_scene_loads() {
    let scene =
        Scene::load(&scenes_dir().join("gltf_placed.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.meshes.len(), 2);
    assert_eq!(scene.triangle_count(), 12);
    assert_eq!(scene.lights.len(), 2, "the TOML scene's lights only");
    assert_eq!(scene.cameras.len(), 1);
    assert_eq!(scene.settings.attenuation, Attenuation::Lecture { k: 1.0 });
    // The second copy is mirrored: its winding is reversed, so its faces still face outwards.
    for mesh in &scene.meshes {
        let centre = mesh.positions.iter().sum::<Vec3>() / mesh.positions.len() as f32;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            assert!((b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0);
        }
    }
}

#[test]
fn the_shipped_pyramid_gltf_is_valid() {
    let bytes = std::fs::read(scenes_dir().join("pyramid.gltf")).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let mesh = gltf.meshes().next().unwrap();
    let primitive = mesh.primitives().next().unwrap();
    assert_eq!(primitive.indices().unwrap().count(), 18);
    assert_eq!(
        primitive.get(&gltf::Semantic::Positions).unwrap().count(),
        5
    );
    assert_eq!(gltf.materials().count(), 1);
    let gltf::buffer::Source::Uri(uri) = gltf.buffers().next().unwrap().source() else {
        panic!("expected an embedded buffer")
    };
    let data = uri
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    use base64::Engine;
    let decoded = base64::engine::general_purpose::STANDARD
        .decode(data)
        .unwrap();
    assert_eq!(decoded.len(), 96);
}

#[test]
fn an_empty_file_is_an_empty_scene_with_the_documented_defaults() {
    let scene = ok("");
    assert!(scene.meshes.is_empty() && scene.spheres.is_empty() && scene.planes.is_empty());
    assert!(scene.materials.is_empty() && scene.textures.is_empty());
    assert!(scene.lights.is_empty() && scene.cameras.is_empty() && scene.warnings.is_empty());
    let s = &scene.settings;
    assert_eq!((s.width, s.height, s.spp), (None, None, None));
    assert_eq!(s.max_depth, 5);
    assert_eq!(s.background, Vec3::ZERO);
    assert_eq!(s.ambient, Vec3::splat(0.1));
    assert_eq!(s.attenuation, Attenuation::Lecture { k: 1.0 });
    assert_eq!(s.shading, Shading::Phong);
    assert!(s.shadows);
    // An empty [render] is the same.
    assert_eq!(ok("[render]\n").settings, scene.settings);
    // And so is a file of comments.
    assert_eq!(ok("# nothing\n\n").settings, scene.settings);
}

#[test]
fn render_settings_are_read() {
    let s = ok(r#"
        [render]
        width = 320
        height = 200
        spp = 16
        max_depth = 0
        background = [0.1, 0.2, 0.3]
        ambient = 0.25
        attenuation = "lecture"
        attenuation_k = 2.5
        shading = "gouraud"
        shadows = false
    "#)
    .settings;
    assert_eq!(
        (s.width, s.height, s.spp, s.max_depth),
        (Some(320), Some(200), Some(16), 0)
    );
    assert_eq!(s.background, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(s.ambient, Vec3::splat(0.25));
    assert_eq!(s.attenuation, Attenuation::Lecture { k: 2.5 });
    assert_eq!(s.shading, Shading::Gouraud);
    assert!(!s.shadows);
    let a = |name: &str| {
        ok(&format!("[render]\nattenuation = \"{name}\""))
            .settings
            .attenuation
    };
    assert_eq!(a("inverse-square"), Attenuation::InverseSquare);
    assert_eq!(a("none"), Attenuation::None);
}

#[test]
fn camera_defaults_and_projections() {
    let scene = ok("[camera]\n");
    assert_eq!(scene.cameras.len(), 1);
    let c = &scene.cameras[0];
    assert_eq!(c.name, "camera");
    assert_eq!(
        c.world_from_camera.w_axis.truncate(),
        Vec3::new(0.0, 0.0, 5.0)
    );
    // Looking from +Z at the origin: camera −Z is world −Z.
    assert!(
        c.world_from_camera
            .z_axis
            .truncate()
            .abs_diff_eq(Vec3::Z, 1e-6)
    );
    assert_eq!(
        c.projection,
        Projection::Perspective {
            // One default field of view for every path (it was 45° here and 40° elsewhere).
            yfov: 40f32.to_radians()
        }
    );
    assert_eq!((c.znear, c.zfar), (0.01, None));

    let c = &ok("[camera]\nplane_distance = 2\nwindow_height = 1.5\n").cameras[0];
    assert_eq!(
        c.projection,
        Projection::PerspectivePlane {
            distance: 2.0,
            window_height: 1.5
        }
    );
    let c = &ok("[camera]\nprojection = \"orthographic\"\nfar = 50\n").cameras[0];
    assert_eq!(c.projection, Projection::Orthographic { height: 2.0 });
    assert_eq!(c.zfar, Some(50.0));
}

#[test]
fn several_cameras_keep_their_order_and_names() {
    let scene = ok(r#"
        [[camera]]
        name = "front"
        [[camera]]
        eye = [5, 0, 0]
        projection = "orthographic"
        height = 4
    "#);
    let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["front", "camera 2"]);
    assert_eq!(
        scene.cameras[1].projection,
        Projection::Orthographic { height: 4.0 }
    );
}

#[test]
fn material_defaults_and_colours() {
    let scene = ok("[[material]]\nname = \"m\"\n[[sphere]]\nmaterial = \"m\"\n");
    assert_eq!(
        scene.materials,
        vec![Material {
            name: "m".into(),
            ..Material::default()
        }]
    );
    let scene = ok(r#"
        [[material]]
        name = "grey"
        diffuse = 0.5
        [[material]]
        name = "rgb"
        diffuse = [0.1, 0.2, 0.3]
        ambient = 1
        specular = [1, 0.5, 0]
        shininess = 7
        reflectivity = 0.25
        shading = "flat"
    "#);
    assert_eq!(scene.materials[0].diffuse, Vec3::splat(0.5));
    let m = &scene.materials[1];
    assert_eq!(m.diffuse, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(m.ambient, Vec3::ONE);
    assert_eq!(m.specular, Vec3::new(1.0, 0.5, 0.0));
    assert_eq!(m.shininess, 7.0);
    assert_eq!(m.reflectivity, Vec3::splat(0.25));
    assert_eq!(m.shading, Some(Shading::Flat));
}

#[test]
fn primitive_defaults_and_the_implicit_material() {
    let scene = ok("[[sphere]]\n[[plane]]\n[[sphere]]\ncenter = [1, 2, 3]\nradius = 0.5\n");
    assert_eq!(
        scene.materials.len(),
        1,
        "one implicit default material, shared"
    );
    assert_eq!(scene.materials[0], Material::default());
    let s = &scene.spheres[0];
    assert_eq!((s.center, s.radius, s.material), (Vec3::ZERO, 1.0, 0));
    assert_eq!(
        (scene.spheres[1].center, scene.spheres[1].radius),
        (Vec3::new(1.0, 2.0, 3.0), 0.5)
    );
    let p = &scene.planes[0];
    assert_eq!((p.point, p.normal, p.material), (Vec3::ZERO, Vec3::Y, 0));
    let p = &ok("[[plane]]\nnormal = [0, 0, 3]\n").planes[0];
    assert_eq!(p.normal, Vec3::Z, "normalised");
}

#[test]
fn lights() {
    let scene = ok(r#"
        [[light]]
        [[light]]
        name = "warm"
        position = [1, 2, 3]
        color = [1, 0.5, 0.25]
        intensity = 4
        shadows = false
        [[light]]
        type = "spot"
        direction = [0, 0, -2]
        [[light]]
        type = "directional"
        direction = [1, -1, 0]
        inner_angle = 10
    "#
    .replace("        inner_angle = 10\n", "")
    .as_str());
    let l = &scene.lights[0];
    assert_eq!(
        (l.name.as_str(), l.kind, l.position),
        ("light 1", LightKind::Point, Vec3::ZERO)
    );
    assert_eq!((l.intensity, l.casts_shadows), (Vec3::ONE, true));
    let l = &scene.lights[1];
    assert_eq!(l.name, "warm");
    assert_eq!(l.intensity, Vec3::new(4.0, 2.0, 1.0), "colour × intensity");
    assert!(!l.casts_shadows);
    let l = &scene.lights[2];
    let LightKind::Spot {
        cos_inner,
        cos_outer,
    } = l.kind
    else {
        panic!("{:?}", l.kind)
    };
    assert_eq!(cos_inner, 1.0);
    assert!((cos_outer - 45f32.to_radians().cos()).abs() < 1e-6);
    assert_eq!(l.direction, Vec3::NEG_Z);
    let l = &scene.lights[3];
    assert_eq!(l.kind, LightKind::Directional);
    assert!(
        l.direction
            .abs_diff_eq(Vec3::new(1.0, -1.0, 0.0).normalize(), 1e-6)
    );
}

/// Every edge of the welded mesh (equal positions are one vertex) and how many triangles use it.
fn welded_edges(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
) -> HashMap<([u32; 3], [u32; 3]), usize> {
    let key = |i: u32| positions[i as usize].to_array().map(f32::to_bits);
    let mut edges = HashMap::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (a, b) = (key(a), key(b));
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges
}

#[test]
fn the_icosphere_is_watertight_and_has_no_normals() {
    let scene = ok(r#"
        [[mesh]]
        shape = "icosphere"
        subdivisions = 3
        translate = [0.1, 0.2, 0.3]
        rotate = [10, 20, 30]
        scale = [1, 2, 3]
    "#);
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.triangles.len(), 20 * 4usize.pow(3));
    assert!(mesh.normals.is_none(), "normals are left to Scene::prepare");
    // By index: every edge is shared by exactly two triangles.
    let mut by_index: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &mesh.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *by_index.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    assert!(by_index.values().all(|&n| n == 2));
    // No two vertices at the same position, and the welded mesh is the same closed surface.
    let welded = welded_edges(&mesh.positions, &mesh.triangles);
    assert_eq!(welded.len(), by_index.len());
    assert!(welded.values().all(|&n| n == 2));
    // Euler: V − E + F = 2.
    assert_eq!(
        mesh.positions.len() + mesh.triangles.len(),
        by_index.len() + 2
    );
}

#[test]
fn the_uv_sphere_is_closed_once_equal_positions_are_welded() {
    let scene =
        ok("[[mesh]]\nshape = \"uv_sphere\"\nsegments = 12\nrings = 7\nrotate = [0, 0, 33]\n");
    let mesh = &scene.meshes[0];
    assert!(mesh.normals.is_none());
    assert_eq!(
        mesh.texcoords.as_ref().map(Vec::len),
        Some(mesh.positions.len())
    );
    assert!(
        welded_edges(&mesh.positions, &mesh.triangles)
            .values()
            .all(|&n| n == 2)
    );
}

#[test]
fn loading_averages_normals_and_analytic_normals_are_exact() {
    let dir = tempfile::tempdir().unwrap();
    let scene = load_in(dir.path(), "[[mesh]]\nshape = \"icosphere\"\n").unwrap();
    let normals = scene.meshes[0]
        .normals
        .as_ref()
        .expect("Scene::prepare fills them");
    for (p, n) in scene.meshes[0].positions.iter().zip(normals) {
        assert!(p.normalize().dot(*n) > 0.99);
    }
    let scene = ok(r#"
        [[mesh]]
        shape = "icosphere"
        smooth_normals = "analytic"
        scale = [2, 1, 1]
    "#);
    let mesh = &scene.meshes[0];
    for (p, n) in mesh.positions.iter().zip(mesh.normals.as_ref().unwrap()) {
        // The ellipsoid x²/4 + y² + z² = 1 has the normal (x/4, y, z).
        let exact = Vec3::new(p.x / 4.0, p.y, p.z).normalize();
        assert!(exact.abs_diff_eq(*n, 1e-5), "{exact} vs {n}");
    }
}

#[test]
fn inline_meshes_and_transforms() {
    let scene = ok(r#"
        [[mesh]]
        name = "tri"
        positions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
        triangles = [[0, 1, 2]]
        normals = [[0, 0, 2], [0, 0, 1], [0, 0, 1]]
        uvs = [[0, 0], [1, 0], [0, 1]]
        translate = [10, 0, 0]
        rotate = [0, 0, 90]
        scale = 2
    "#);
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.name, "tri");
    // Scale 2, then 90° about z: (1, 0, 0) → (0, 2, 0), then move 10 along x.
    assert!(mesh.positions[1].abs_diff_eq(Vec3::new(10.0, 2.0, 0.0), 1e-5));
    assert!(mesh.normals.as_ref().unwrap()[0].abs_diff_eq(Vec3::Z, 1e-6));
    assert_eq!(mesh.texcoords.as_ref().unwrap().len(), 3);
    // A mirroring scale turns the winding around.
    let mirrored = ok(
        "[[mesh]]\npositions = [[0,0,0],[1,0,0],[0,1,0]]\ntriangles = [[0,1,2]]\nscale = [-1, 1, 1]\n",
    );
    assert_eq!(mirrored.meshes[0].triangles, vec![[0, 2, 1]]);
    // Cube and quad carry their face normals.
    let scene = ok("[[mesh]]\nshape = \"cube\"\n[[mesh]]\nshape = \"quad\"\n");
    assert_eq!(scene.meshes[0].triangles.len(), 12);
    assert_eq!(scene.meshes[1].normals.as_ref().unwrap(), &vec![Vec3::Z; 4]);
}

#[test]
fn textures_load_relative_to_the_scene_and_are_linearised() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("tex")).unwrap();
    let image = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 188, 188, 188, 128]).unwrap();
    image.save(dir.path().join("tex/t.png")).unwrap();
    let scene = load_in(
        dir.path(),
        r#"
        [[material]]
        name = "a"
        texture = "tex/t.png"
        [[material]]
        name = "b"
        texture = "./tex/t.png"
        [[mesh]]
        shape = "quad"
        material = "a"
    "#,
    )
    .unwrap();
    assert_eq!(scene.textures.len(), 1, "decoded once");
    assert_eq!(scene.materials[0].base_color_texture, Some(0));
    assert_eq!(scene.materials[1].base_color_texture, Some(0));
    let t = &scene.textures[0];
    assert_eq!((t.width, t.height), (2, 1));
    assert_eq!(t.texels.get(0), Vec4::new(1.0, 0.0, 0.0, 1.0));
    let grey = t.texels.get(1);
    assert!(
        (grey.x - 0.5).abs() < 0.01,
        "sRGB 188 is about linear 0.5: {grey}"
    );
    assert!((grey.w - 128.0 / 255.0).abs() < 1e-6, "alpha stays linear");
    assert!(scene.meshes[0].texcoords.is_some());
}

#[test]
fn a_textured_mesh_without_uvs_warns() {
    let dir = tempfile::tempdir().unwrap();
    image::RgbaImage::new(1, 1)
        .save(dir.path().join("t.png"))
        .unwrap();
    let text = "[[material]]\nname = \"t\"\ntexture = \"t.png\"\n[[mesh]]\nshape = \"icosphere\"\nmaterial = \"t\"\n";
    let scene = load_in(dir.path(), text).unwrap();
    assert_eq!(scene.warnings.len(), 1);
    assert!(
        scene.warnings[0].contains("texture coordinates"),
        "{:?}",
        scene.warnings
    );
}

// ---- errors ----

#[test]
fn malformed_toml_names_the_line() {
    error("[render]\nwidth = 10\n[[sphere]\nradius = 1\n", &["line 3"]);
    error("[render]\nwidth = \n", &["line 2"]);
}

#[test]
fn unknown_fields_are_errors() {
    error(
        "[[sphere]]\nradus = 1\n",
        &["unknown field", "radus", "line 2"],
    );
    error("[rendr]\nwidth = 10\n", &["unknown field", "rendr"]);
    error("[camera]\nfow = 30\n", &["unknown field", "fow"]);
    error("[[light]]\ntype = \"area\"\n", &["unknown variant", "area"]);
}

#[test]
fn unknown_material_names_are_errors() {
    error(
        "[[material]]\nname = \"gold\"\n[[sphere]]\nmaterial = \"glod\"\n",
        &["unknown material", "glod", "gold", "[[sphere]] #1"],
    );
    error(
        "[[mesh]]\nshape = \"cube\"\nmaterial = \"x\"\n",
        &["unknown material", "x"],
    );
    error(
        "[[material]]\nname = \"a\"\n[[material]]\nname = \"a\"\n",
        &["already named", "'a'"],
    );
}

#[test]
fn non_finite_numbers_are_errors() {
    error(
        "[[sphere]]\ncenter = [nan, 0, 0]\n",
        &["finite", "center", "line 2"],
    );
    error(
        "[[light]]\nintensity = inf\n",
        &["finite", "intensity", "line 2"],
    );
    error("[render]\nambient = -inf\n", &["finite", "ambient"]);
    error("[[material]]\nshininess = nan\n", &["finite", "shininess"]);
    error("[[sphere]]\nradius = 1e300\n", &["too large", "radius"]);
}

#[test]
fn out_of_range_values_are_errors() {
    error(
        "[[sphere]]\nradius = -1\n",
        &["radius", "> 0", "[[sphere]] #1 (line 1)"],
    );
    error("[render]\nwidth = 100000\n", &["width", "32768", "100000"]);
    error("[render]\nheight = 0\n", &["height"]);
    error("[render]\nspp = 70000\n", &["spp"]);
    error("[render]\nmax_depth = 65\n", &["max_depth"]);
    error("[render]\nwidth = -5\n", &["width", "line 2"]);
    error("[[plane]]\nnormal = [0, 0, 0]\n", &["normal", "zero"]);
    error("[[material]]\nshininess = -1\n", &["shininess"]);
    error(
        "[[material]]\ndiffuse = [0.5, -0.1, 0]\n",
        &["diffuse", "negative"],
    );
    error("[[light]]\nintensity = -2\n", &["intensity"]);
    error(
        "[[mesh]]\nshape = \"icosphere\"\nsubdivisions = 8\n",
        &["subdivisions", "7"],
    );
    error(
        "[[mesh]]\nshape = \"uv_sphere\"\nsegments = 5000\n",
        &["segments", "4096"],
    );
    error(
        "[[mesh]]\nshape = \"cube\"\nscale = [1, 0, 1]\n",
        &["scale", "zero"],
    );
    error("[camera]\nfov = 180\n", &["fov"]);
    error(
        "[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 0]\n",
        &["eye", "target"],
    );
    error("[camera]\nnear = 1\nfar = 0.5\n", &["far", "near"]);
    error(
        "[[light]]\ntype = \"spot\"\ninner_angle = 50\nouter_angle = 40\n",
        &["inner_angle"],
    );
}

#[test]
fn fields_without_effect_are_errors() {
    error(
        "[camera]\nprojection = \"orthographic\"\nfov = 30\n",
        &["fov", "no effect"],
    );
    error("[camera]\nheight = 3\n", &["height", "orthographic"]);
    error(
        "[camera]\nfov = 30\nplane_distance = 1\nwindow_height = 1\n",
        &["fov", "not both"],
    );
    error("[camera]\nplane_distance = 1\n", &["window_height"]);
    error("[[light]]\ninner_angle = 5\n", &["inner_angle", "spot"]);
    error(
        "[[light]]\ndirection = [0, -1, 0]\n",
        &["direction", "point light"],
    );
    error(
        "[[light]]\ntype = \"directional\"\nposition = [0, 1, 0]\n",
        &["position"],
    );
    error(
        "[render]\nattenuation = \"none\"\nattenuation_k = 2\n",
        &["attenuation_k"],
    );
    error(
        "[[mesh]]\nshape = \"cube\"\npositions = [[0, 0, 0]]\n",
        &["positions", "shape"],
    );
    error(
        "[[mesh]]\nshape = \"cube\"\nsubdivisions = 2\n",
        &["subdivisions", "icosphere"],
    );
    error(
        "[[mesh]]\nshape = \"quad\"\nsmooth_normals = \"analytic\"\n",
        &["smooth_normals"],
    );
}

#[test]
fn bad_inline_meshes_are_errors_naming_the_mesh() {
    error(
        "[[mesh]]\nname = \"wedge\"\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\ntriangles = [[0, 1, 3]]\n",
        &["'wedge'", "triangle 0", "vertex 3", "only 3"],
    );
    error(
        "[[mesh]]\nname = \"empty\"\n",
        &["'empty'", "positions", "shape"],
    );
    error(
        "[[mesh]]\nname = \"n\"\npositions = [[0, 0, 0]]\ntriangles = []\nnormals = []\n",
        &["'n'", "normals"],
    );
    error(
        "[[mesh]]\npositions = [[0, 0, nan]]\ntriangles = []\n",
        &["finite", "line 2"],
    );
    error(
        "[[mesh]]\npositions = [[0, 0]]\ntriangles = []\n",
        &["length 2"],
    );
}

#[test]
fn referenced_files_must_stay_inside_the_scene_folder_and_exist() {
    error("[[gltf]]\nfile = \"../x.glb\"\n", &["../x.glb", ".."]);
    error(
        "[[gltf]]\nfile = \"/etc/passwd\"\n",
        &["/etc/passwd", "absolute"],
    );
    error(
        "[[gltf]]\nfile = \"missing.glb\"\n",
        &["missing.glb", "does not exist"],
    );
    error("[[gltf]]\n", &["file", "missing"]);
    error(
        "[[material]]\ntexture = \"../../t.png\"\n",
        &["../../t.png", "..", "texture"],
    );
    error("[[material]]\ntexture = \"sub/../../t.png\"\n", &[".."]);
    error(
        "[[material]]\ntexture = \"none.png\"\n",
        &["none.png", "does not exist"],
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.png"), b"not a png").unwrap();
    error_in(
        dir.path(),
        "[[material]]\ntexture = \"bad.png\"\n",
        &["bad.png", "decode"],
    );
}

#[test]
fn a_missing_scene_file_is_an_error_naming_it() {
    let message = Scene::load(Path::new("no/such/scene.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("no/such/scene.toml") && message.contains("read"),
        "{message}"
    );
}
