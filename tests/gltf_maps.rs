//! glTF's per-hit maps: a normal map tilts the Lambert term to its texel's normal, through the
//! file's TANGENT and through MikkTSpace alike (and both agree on Avocado, which has TANGENT); an
//! occlusion map darkens the ambient term and nothing else; a checkerboard metallic-roughness
//! texture gives each square the Appendix B value of its own parameters.

mod common;

use std::f64::consts::PI;

use base64::Engine as _;
use glam::{DVec3, Vec2, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::scene::Scene;

use common::appendix_b::spec_brdf;

/// The PNG file of an image.
fn png(image: impl Into<image::DynamicImage>) -> Vec<u8> {
    let mut bytes = Vec::new();
    image
        .into()
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

/// A PNG of 8-bit RGBA texels, row-major from the top row.
fn png_rgba8(width: u32, height: u32, texels: &[[u8; 4]]) -> Vec<u8> {
    let texels = texels.iter().flatten().copied().collect();
    png(image::RgbaImage::from_raw(width, height, texels).unwrap())
}

/// A one-texel 16-bit grey PNG.
fn png_grey16(value: u16) -> Vec<u8> {
    png(image::ImageBuffer::<image::Luma<u16>, _>::from_raw(1, 1, vec![value]).unwrap())
}

/// A 10 × 10 quad at z = 0 facing +Z (NORMAL +Z), u growing with x and v with −y (so the
/// image's up is +y), TANGENT (1, 0, 0, 1) when `tangents`; texture i shows `images[i]`
/// through a nearest, clamped sampler; one point light when `light` is given.
fn quad_scene(
    dir: &std::path::Path,
    material: serde_json::Value,
    images: &[Vec<u8>],
    tangents: bool,
    light: Option<([f32; 3], f32)>,
) -> Scene {
    let corners = [[-5.0f32, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]];
    let mut bin = Vec::new();
    let mut put = |values: &[f32]| {
        for v in values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    };
    for [x, y] in corners {
        put(&[x, y, 0.0]);
    }
    for _ in corners {
        put(&[0.0, 0.0, 1.0]);
    }
    for [x, y] in corners {
        put(&[(x + 5.0) / 10.0, 1.0 - (y + 5.0) / 10.0]);
    }
    for _ in corners {
        put(&[1.0, 0.0, 0.0, 1.0]);
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    let mut attributes = serde_json::json!({"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2});
    if tangents {
        attributes["TANGENT"] = 3.into();
    }
    let png = |bytes: &Vec<u8>| {
        serde_json::json!({"uri": format!("data:image/png;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bytes))})
    };
    let mut json = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_specular", "KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "materials": [material],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 4, "material": 0}]}],
        "images": images.iter().map(png).collect::<Vec<_>>(),
        "samplers": [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}],
        "textures": (0..images.len()).map(|i| serde_json::json!({"source": i, "sampler": 0}))
            .collect::<Vec<_>>(),
        "buffers": [{"uri": format!("data:application/octet-stream;base64,{data}"),
            "byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 64},
            {"buffer": 0, "byteOffset": 192, "byteLength": 12}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-5, -5, 0], "max": [5, 5, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ]
    });
    if let Some((at, candela)) = light {
        common::gltf_files::add_point_light(&mut json, at, candela);
    }
    let path = dir.join("quad.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    Scene::load(&path).unwrap()
}

/// What a ray straight down −Z onto the quad at (x, y) sees, direct light only.
fn seen(scene: &Scene, at: Vec2) -> DVec3 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 0);
    let ray = Ray::new(at.extend(3.0), Vec3::NEG_Z);
    tracer
        .trace(&ray, &mut RayCounts::default())
        .color
        .as_dvec3()
}

/// The largest relative difference of `got` from `expected` over the channels.
fn relative(got: DVec3, expected: DVec3) -> f64 {
    ((got - expected).abs() / expected.abs()).max_element()
}

const POINTS: [[f32; 2]; 5] = [
    [-3.0, -2.0],
    [-1.0, 3.5],
    [0.5, 0.5],
    [2.0, -3.5],
    [3.5, 2.5],
];

#[test]
fn a_normal_map_gives_the_lambert_value_of_the_tilted_normal_through_tangent_and_mikktspace() {
    let dir = tempfile::tempdir().unwrap();
    let (light, candela) = (DVec3::new(3.0, 2.0, 4.0), 50.0);
    let base = DVec3::splat(0.8);
    // 35° towards +x (the tangent) and towards +y (the bitangent, the image's up).
    let tilt = 35f64.to_radians();
    for local in [
        DVec3::new(tilt.sin(), 0.0, tilt.cos()),
        DVec3::new(0.0, tilt.sin(), tilt.cos()),
    ] {
        let texel = ((local + 1.0) / 2.0 * 255.0).round();
        // The normal the 8-bit texel stores: the frame is T = +x, B = +y, N = +z.
        let normal = (texel / 255.0 * 2.0 - 1.0).normalize();
        let angle = normal.z.acos().to_degrees();
        let [r, g, b] = texel.to_array().map(|c| c as u8);
        let map = png_rgba8(1, 1, &[[r, g, b, 255]]);
        let material = |with_map: bool| {
            let mut m = serde_json::json!({
                "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0],
                    "metallicFactor": 0.0, "roughnessFactor": 0.5},
                "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}});
            if with_map {
                m["normalTexture"] = serde_json::json!({"index": 0});
            }
            m
        };
        let light_at = Some((light.as_vec3().to_array(), candela as f32));
        let with_tangent = quad_scene(
            dir.path(),
            material(true),
            std::slice::from_ref(&map),
            true,
            light_at,
        );
        let mikktspace = quad_scene(
            dir.path(),
            material(true),
            std::slice::from_ref(&map),
            false,
            light_at,
        );
        let naive = quad_scene(dir.path(), material(false), &[map], true, light_at);
        assert!(
            with_tangent.meshes[0].tangents.is_some() && mikktspace.meshes[0].tangents.is_some()
        );
        let (mut worst, mut naive_best) = ([0.0f64; 2], f64::INFINITY);
        for [x, y] in POINTS {
            let p = DVec3::new(f64::from(x), f64::from(y), 0.0);
            let to_light = light - p;
            let l = to_light.normalize();
            let expected = base / PI * candela * normal.dot(l) / to_light.length_squared();
            let at = Vec2::new(x, y);
            worst[0] = worst[0].max(relative(seen(&with_tangent, at), expected));
            worst[1] = worst[1].max(relative(seen(&mikktspace, at), expected));
            naive_best = naive_best.min(relative(seen(&naive, at), expected));
        }
        println!(
            "tilt {angle:.2}° (texel {texel}): worst relative error TANGENT {:.1e}, \
             MikkTSpace {:.1e}; the map ignored is at least {naive_best:.2} off",
            worst[0], worst[1]
        );
        assert!(worst[0] < 1e-4 && worst[1] < 1e-4, "{worst:?}");
        assert!(naive_best > 1e-2, "the naive render passes: {naive_best}");
    }
}

#[test]
fn a_mapped_normal_facing_away_from_the_viewer_is_turned_towards_it_instead_of_shading_black() {
    let dir = tempfile::tempdir().unwrap();
    // 80° towards +x, seen from the −x side at 63° from the face's normal: n·v < 0.
    let tilt = 80f64.to_radians();
    let local = DVec3::new(tilt.sin(), 0.0, tilt.cos());
    let texel = ((local + 1.0) / 2.0 * 255.0).round();
    let mapped = (texel / 255.0 * 2.0 - 1.0).normalize();
    let [r, g, b] = texel.to_array().map(|c| c as u8);
    let material = serde_json::json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 0.5},
        "normalTexture": {"index": 0},
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}});
    let (light, candela) = (DVec3::new(4.0, 0.0, 3.0), 50.0);
    let map = png_rgba8(1, 1, &[[r, g, b, 255]]);
    let scene = quad_scene(
        dir.path(),
        material,
        &[map],
        true,
        Some((light.as_vec3().to_array(), candela as f32)),
    );
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let tracer = Tracer::new(&scene, &accel, 0);
    let v = DVec3::new(-1.0, 0.0, 0.5).normalize();
    let p = DVec3::new(0.5, 0.5, 0.0);
    let ray = Ray::new((p + 4.0 * v).as_vec3(), (-v).as_vec3());
    let got = tracer
        .trace(&ray, &mut RayCounts::default())
        .color
        .as_dvec3();
    // The naive shading normal faces away: the BRDF is zero there, a black texel.
    assert!(mapped.dot(v) < 0.0);
    let l = (light - p).normalize();
    let m = raio::material::MetallicRoughness {
        base_color: Vec3::splat(0.8),
        metallic: 0.0,
        specular: 0.0,
        ..Default::default()
    };
    let naive = raio::material::brdf::evaluate(
        &m,
        m.base_color,
        mapped.as_vec3(),
        v.as_vec3(),
        l.as_vec3(),
    );
    assert_eq!(naive, Vec3::ZERO);
    // Turned in the plane of n and v until n·v = MAPPED_NORMAL_MIN_COS.
    let cos = f64::from(raio::integrator::surface::MAPPED_NORMAL_MIN_COS);
    let across = (mapped - mapped.dot(v) * v).normalize();
    let turned = (1.0 - cos * cos).sqrt() * across + cos * v;
    let to_light = light - p;
    let expected = DVec3::splat(0.8) / PI * candela * turned.dot(l) / to_light.length_squared();
    println!("got {got}, expected {expected}, the naive BRDF {naive}");
    assert!(
        relative(got, expected) < 1e-4,
        "got {got}, expected {expected}"
    );
}

/// An orthographic view along −Z over the scene's bounds, `n`×`n` rays: the colour each sees
/// (`None`: nothing hit).
fn front_view(scene: &Scene, n: usize) -> Vec<Option<Vec3>> {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 0);
    let bounds = scene.bounds();
    let (lo, hi) = (bounds.min, bounds.max);
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let x = lo.x + (hi.x - lo.x) * (i as f32 + 0.5) / n as f32;
            let y = hi.y - (hi.y - lo.y) * (j as f32 + 0.5) / n as f32;
            let ray = Ray::new(Vec3::new(x, y, hi.z + 1.0), Vec3::NEG_Z);
            let sample = tracer.trace(&ray, &mut RayCounts::default());
            out.push(sample.depth.is_finite().then_some(sample.color));
        }
    }
    out
}

/// The median and 95th percentile of the relative per-pixel differences of two views.
fn differences(a: &[Option<Vec3>], b: &[Option<Vec3>]) -> (f32, f32) {
    let mut d: Vec<f32> = a
        .iter()
        .zip(b)
        .filter_map(|(a, b)| {
            let (a, b) = ((*a)?, (*b)?);
            Some((a - b).abs().max_element() / a.max_element().max(1e-3))
        })
        .collect();
    d.sort_by(f32::total_cmp);
    (d[d.len() / 2], d[d.len() * 95 / 100])
}

#[test]
fn tangent_and_mikktspace_agree_on_a_file_that_supplies_tangent() {
    let Some(scenes) = common::shared_scenes() else {
        return;
    };
    // Avocado supplies TANGENT; the same file without it has its tangents made by MikkTSpace.
    let folder = scenes.join("khronos/Avocado/glTF");
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(&folder).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(folder.join("Avocado.gltf")).unwrap()).unwrap();
    let write = |name: &str, json: &serde_json::Value| {
        let path = dir.path().join(name);
        std::fs::write(&path, json.to_string()).unwrap();
        Scene::load(&path).unwrap()
    };
    let mut stripped = json.clone();
    let mut had_tangents = 0;
    for mesh in stripped["meshes"].as_array_mut().unwrap() {
        for primitive in mesh["primitives"].as_array_mut().unwrap() {
            let attributes = primitive["attributes"].as_object_mut().unwrap();
            had_tangents += usize::from(attributes.remove("TANGENT").is_some());
        }
    }
    assert!(had_tangents > 0, "the file supplies TANGENT");
    let mut unmapped = json.clone();
    for material in unmapped["materials"].as_array_mut().unwrap() {
        material.as_object_mut().unwrap().remove("normalTexture");
    }
    let n = 96;
    let with_tangent = front_view(&write("tangent.gltf", &json), n);
    let mikktspace = front_view(&write("mikktspace.gltf", &stripped), n);
    let ignored = front_view(&write("unmapped.gltf", &unmapped), n);
    let (median, p95) = differences(&with_tangent, &mikktspace);
    let (naive_median, naive_p95) = differences(&with_tangent, &ignored);
    println!(
        "TANGENT vs MikkTSpace: median {median:.2e}, 95th percentile {p95:.2e}; \
         TANGENT vs the map ignored: median {naive_median:.2e}, 95th {naive_p95:.2e}"
    );
    assert!(median < 1e-3 && p95 < 5e-3, "{median} {p95}");
    assert!(
        naive_p95 > 10.0 * p95 && naive_median > 1e-2,
        "{naive_median} {naive_p95}"
    );
}

#[test]
fn an_occlusion_texel_of_one_half_halves_the_ambient_term_and_leaves_the_light() {
    let dir = tempfile::tempdir().unwrap();
    let grey = 32768u16;
    let ao = f64::from(grey) / 65535.0;
    assert!((ao - 0.5).abs() < 1e-5);
    let material = |with_map: bool| {
        let mut m = serde_json::json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.5, 0.4, 1.0],
                "metallicFactor": 0.0, "roughnessFactor": 0.5}});
        if with_map {
            m["occlusionTexture"] = serde_json::json!({"index": 0, "strength": 1.0});
        }
        m
    };
    let light = Some(([2.0, 1.0, 4.0], 40.0));
    let scene = |with_map: bool, lit: bool| {
        let mut s = quad_scene(
            dir.path(),
            material(with_map),
            &[png_grey16(grey)],
            true,
            light,
        );
        s.settings.ambient = Vec3::splat(0.25);
        if !lit {
            s.lights.clear();
        }
        s
    };
    let (occluded, open) = (scene(true, true), scene(false, true));
    let (occluded_ambient, open_ambient) = (scene(true, false), scene(false, false));
    for [x, y] in POINTS {
        let at = Vec2::new(x, y);
        let ambient = seen(&open_ambient, at);
        let halved = seen(&occluded_ambient, at);
        let light_share = seen(&open, at) - ambient;
        let occluded_light_share = seen(&occluded, at) - halved;
        println!(
            "({x}, {y}): ambient {ambient} → {halved}, light {light_share} → {occluded_light_share}"
        );
        assert!(
            relative(halved, ao * ambient) < 1e-5,
            "{halved} vs {ambient}"
        );
        assert!(relative(occluded_light_share, light_share) < 1e-5);
        // The map ignored would leave the ambient term whole.
        assert!(relative(ambient, halved) > 0.5);
    }
}

#[test]
fn a_checkerboard_metallic_roughness_texture_gives_each_square_its_own_appendix_b_value() {
    let dir = tempfile::tempdir().unwrap();
    // Roughness in green, metallic in blue: a rough-ish metal and a rough plastic.
    let squares = [[0u8, 77, 255, 255], [0, 204, 0, 255]];
    let parameters = |t: [u8; 4]| (f64::from(t[2]) / 255.0, f64::from(t[1]) / 255.0);
    let checker = png_rgba8(2, 2, &[squares[0], squares[1], squares[1], squares[0]]);
    let material = serde_json::json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1.0],
            "metallicFactor": 1.0, "roughnessFactor": 1.0,
            "metallicRoughnessTexture": {"index": 0}}});
    let (light, candela) = (DVec3::new(1.0, 2.0, 6.0), 80.0);
    let scene = quad_scene(
        dir.path(),
        material,
        &[checker],
        true,
        Some((light.as_vec3().to_array(), candela as f32)),
    );
    let base = DVec3::new(0.8, 0.6, 0.4);
    let mean = {
        let (m0, r0) = parameters(squares[0]);
        let (m1, r1) = parameters(squares[1]);
        ((m0 + m1) / 2.0, (r0 + r1) / 2.0)
    };
    let (mut worst, mut mean_best) = (0.0f64, f64::INFINITY);
    for [x, y] in POINTS
        .iter()
        .flat_map(|&[x, y]| [[x, y], [-x, y]])
        .filter(|[x, y]| x.abs() > 0.2 && y.abs() > 0.2)
    {
        // The image's top-left texel covers x < 0, y > 0; the checker repeats diagonally.
        let square = usize::from((x < 0.0) != (y > 0.0));
        let (metallic, roughness) = parameters(squares[square]);
        let p = DVec3::new(f64::from(x), f64::from(y), 0.0);
        let to_light = light - p;
        let (n, v, l) = (DVec3::Z, DVec3::Z, to_light.normalize());
        let irradiance = candela * l.z / to_light.length_squared();
        let expected = spec_brdf(base, metallic, roughness, n, v, l) * irradiance;
        let from_mean = spec_brdf(base, mean.0, mean.1, n, v, l) * irradiance;
        let got = seen(&scene, Vec2::new(x, y));
        worst = worst.max(relative(got, expected));
        mean_best = mean_best.min(relative(from_mean, expected));
        println!(
            "({x}, {y}) square {square}: got {got}, expected {expected}, mean-based {from_mean}"
        );
    }
    println!(
        "worst relative error {worst:.1e}; the mean-based value is at least {mean_best:.2} off"
    );
    assert!(worst < 1e-4, "{worst}");
    assert!(
        mean_best > 1e-2,
        "the mean-based render passes: {mean_best}"
    );
}
