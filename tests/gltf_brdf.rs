//! glTF materials mean what glTF 2.0 says: a sphere and a plane under a point light against
//! Appendix B's BRDF computed here in f64; specularFactor 0 is Lambert exactly; an emissive-only
//! material shows its emission; a cube without normals has one shade per face; without lights
//! every visible face of a cube is lit, and the framed view looks from the front.

mod common;

use std::f64::consts::PI;

use base64::Engine as _;
use glam::{DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::camera::view::framing_camera_along;
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::material::{Material, MetallicRoughness};
use raio::scene::Scene;
use raio::texture::linear_to_srgb;

use common::appendix_b::spec_brdf;
use common::point_lit;

fn gltf_material(base: Vec3, metallic: f32, roughness: f32) -> Material {
    Material::metallic_roughness(
        "m".into(),
        MetallicRoughness {
            base_color: base,
            metallic,
            roughness,
            ..MetallicRoughness::default()
        },
    )
}

#[test]
fn sphere_and_plane_under_a_point_light_match_appendix_b() {
    let sphere_base = Vec3::new(0.8, 0.5, 0.3);
    let plane_base = Vec3::new(0.6, 0.7, 0.5);
    let (sphere_m, sphere_r) = (0.3, 0.4);
    let (plane_m, plane_r) = (0.0, 0.7);
    let materials = [
        gltf_material(sphere_base, sphere_m, sphere_r),
        gltf_material(plane_base, plane_m, plane_r),
    ];
    let errors = point_lit::relative_errors(materials, |which, n, v, l| {
        let (base, m, r) = if which == 0 {
            (sphere_base, sphere_m, sphere_r)
        } else {
            (plane_base, plane_m, plane_r)
        };
        spec_brdf(base.as_dvec3(), f64::from(m), f64::from(r), n, v, l)
    });
    let worst = errors.each_ref().map(|e| point_lit::median_and_worst(e).1);
    let checked = errors.each_ref().map(Vec::len);
    println!(
        "worst relative error: sphere {:.2e} ({} px), plane {:.2e} ({} px)",
        worst[0], checked[0], worst[1], checked[1]
    );
    assert!(checked[0] > 500 && checked[1] > 500, "{checked:?}");
    assert!(worst[0] < 1e-4 && worst[1] < 1e-4, "{worst:?}");
}

/// A glTF file: a 10 × 10 square at z = 0 facing +Z, material `material` (JSON), and
/// `lights` (JSON list of KHR_lights_punctual lights, each on its own node at `light_at`).
fn square_gltf(dir: &std::path::Path, material: &str, light: Option<([f32; 3], f32)>) -> Scene {
    let mut json: serde_json::Value = serde_json::from_str(&common::gltf_files::embedded(
        [[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [0.0, 5.0, 0.0]],
        [0, 1, 2],
    ))
    .unwrap();
    json["materials"] = serde_json::from_str(&format!("[{material}]")).unwrap();
    json["meshes"][0]["primitives"][0]["material"] = 0.into();
    json["extensionsUsed"] = serde_json::json!([
        "KHR_materials_specular",
        "KHR_materials_emissive_strength",
        "KHR_lights_punctual"
    ]);
    if let Some((at, candela)) = light {
        common::gltf_files::add_point_light(&mut json, at, candela);
    }
    let path = dir.join("square.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    Scene::load(&path).unwrap()
}

/// What a ray from `from` straight down −Z sees on the square.
fn seen(scene: &Scene, from: Vec3) -> Vec3 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 5);
    tracer
        .trace(&Ray::new(from, Vec3::NEG_Z), &mut RayCounts::default())
        .color
}

#[test]
fn specular_factor_zero_with_metallic_zero_is_albedo_over_pi() {
    let dir = tempfile::tempdir().unwrap();
    let (light, candela) = ([0.5_f32, -0.25, 2.0], 30.0_f32);
    let scene = square_gltf(
        dir.path(),
        r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 0.75, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 0.5},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}"#,
        Some((light, candela)),
    );
    let p = DVec3::new(-0.5, 0.5, 0.0);
    let to_light = DVec3::from_array(light.map(f64::from)) - p;
    let r2 = to_light.length_squared();
    let cos = to_light.z / r2.sqrt();
    let expected = DVec3::new(0.5, 0.25, 0.75) / PI * f64::from(candela) * cos / r2;
    let got = seen(&scene, Vec3::new(-0.5, 0.5, 3.0)).as_dvec3();
    let rel = ((got - expected).abs() / expected).max_element();
    println!("got {got}, expected {expected}, relative {rel:.1e}");
    assert!(rel < 1e-6, "got {got}, expected {expected}");
}

#[test]
fn an_emissive_only_material_shows_exactly_its_emission() {
    let dir = tempfile::tempdir().unwrap();
    let scene = square_gltf(
        dir.path(),
        r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0],
            "metallicFactor": 0.0},
            "emissiveFactor": [0.2, 0.5, 0.9],
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0},
                           "KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}}"#,
        Some(([0.0, 0.0, 2.0], 100.0)),
    );
    let got = seen(&scene, Vec3::new(0.3, -0.2, 3.0));
    assert_eq!(got, Vec3::new(0.2, 0.5, 0.9) * 4.0);
}

/// A unit cube of 8 shared vertices and 12 triangles, no NORMAL, one grey material.
fn cube_without_normals(dir: &std::path::Path) -> Scene {
    let positions: Vec<[f32; 3]> = (0..8)
        .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
        .collect();
    // Each face as two counter-clockwise triangles seen from outside.
    let faces: [[u16; 4]; 6] = [
        [0, 2, 3, 1], // −Z
        [4, 5, 7, 6], // +Z
        [0, 1, 5, 4], // −Y
        [2, 6, 7, 3], // +Y
        [0, 4, 6, 2], // −X
        [1, 3, 7, 5], // +X
    ];
    let mut bin = Vec::new();
    for p in positions.iter().flatten() {
        bin.extend_from_slice(&p.to_le_bytes());
    }
    for [a, b, c, d] in faces {
        for i in [a, b, c, a, c, d] {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.6, 0.5, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 0.6}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "buffers": [{"uri": format!("data:application/octet-stream;base64,{data}"),
            "byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 96},
            {"buffer": 0, "byteOffset": 96, "byteLength": 72}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}
        ]
    });
    let path = dir.join("cube.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    Scene::load(&path).unwrap()
}

/// The 8-bit sRGB values an orthographic view of the cube from direction `toward_eye` shows,
/// grouped by the face (outward axis) each pixel's ray hit.
fn faces_seen(scene: &Scene, toward_eye: Vec3) -> Vec<(Vec3, Vec<[u8; 3]>)> {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 5);
    let w = toward_eye.normalize();
    let (u, v) = w.any_orthonormal_pair();
    let mut faces: Vec<(Vec3, Vec<[u8; 3]>)> = Vec::new();
    let n = 48;
    for j in 0..n {
        for i in 0..n {
            let s = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let t = (j as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let origin = Vec3::splat(0.5) + 4.0 * w + 0.9 * (s * u + t * v);
            let sample = tracer.trace(&Ray::new(origin, -w), &mut RayCounts::default());
            if !sample.depth.is_finite() {
                continue;
            }
            let axis = sample.normal.round();
            let rgb = sample
                .color
                .to_array()
                .map(|c| (linear_to_srgb(c).clamp(0.0, 1.0) * 255.0).round() as u8);
            match faces.iter_mut().find(|(a, _)| *a == axis) {
                Some((_, values)) => values.push(rgb),
                None => faces.push((axis, vec![rgb])),
            }
        }
    }
    faces
}

#[test]
fn a_cube_without_normals_has_one_shade_per_face() {
    let dir = tempfile::tempdir().unwrap();
    let scene = cube_without_normals(dir.path());
    assert!(
        scene.meshes[0].normals.is_none(),
        "glTF without NORMAL is flat"
    );
    let faces = faces_seen(&scene, Vec3::new(0.6, 0.8, 1.0));
    assert_eq!(faces.len(), 3, "three faces in view");
    for (axis, values) in &faces {
        let mut distinct = values.clone();
        distinct.sort();
        distinct.dedup();
        println!(
            "face {axis}: {} px, {} shade(s)",
            values.len(),
            distinct.len()
        );
        assert!(values.len() > 100);
        assert_eq!(distinct.len(), 1, "face {axis}: {distinct:?}");
    }
}

#[test]
fn without_lights_every_visible_face_of_a_cube_is_lit_and_the_view_is_from_the_front() {
    let dir = tempfile::tempdir().unwrap();
    let scene = cube_without_normals(dir.path());
    // The framed view's eye lies in front (+Z) of the centre, slightly above it.
    let bounds = scene.bounds();
    let framed = framing_camera_along(&bounds, 1.0, scene.settings.framing_direction);
    let to_eye = (framed.world_from_camera.w_axis.truncate() - bounds.center()).normalize();
    let elevation = to_eye.y.asin().to_degrees();
    println!("framed from {to_eye}, {elevation:.1}° above");
    assert!(to_eye.x.abs() < 1e-6 && to_eye.z > 0.0, "{to_eye}");
    assert!((5.0..30.0).contains(&elevation), "{elevation}");
    let mut seen_axes = Vec::new();
    for toward_eye in [
        Vec3::new(0.6, 0.8, 1.0),
        Vec3::new(-0.7, -0.6, -1.0),
        Vec3::new(1.0, -0.5, -0.3),
        Vec3::new(-1.0, 0.4, 0.6),
    ] {
        for (axis, values) in faces_seen(&scene, toward_eye) {
            let darkest = values
                .iter()
                .map(|c| *c.iter().max().unwrap())
                .min()
                .unwrap();
            println!("view {toward_eye}, face {axis}: darkest channel max {darkest}");
            assert!(
                darkest >= 64,
                "face {axis} from {toward_eye} is dark ({darkest})"
            );
            seen_axes.push(axis);
        }
    }
    seen_axes.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
    seen_axes.dedup();
    assert_eq!(seen_axes.len(), 6, "every face was seen");
}
