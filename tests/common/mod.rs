//! What the integration tests share: small scene builders and ray sets here, the `raio` binary's
//! runs in `cli` (re-exported), and beside them the Appendix B reference (with the material
//! layers'), the point-lit sphere and plane it is checked on, tiny glTF files and the benchmark
//! knot.
#![allow(dead_code)]

pub mod appendix_b;
pub mod cli;
pub mod gltf_files;
pub mod knot;
pub mod point_lit;

use glam::{Mat4, Vec3};
use raio::accel::{Accel, BuildPreset, TreeWidth};
use raio::camera::CameraSpec;
use raio::camera::look_at;
use raio::camera::projection::Projection;
use raio::geometry::ray::Ray;
use raio::light::{Light, LightKind};
use raio::material::Material;
use raio::sampler::PixelRng;
use raio::scene::{Mesh, Plane, Scene, Sphere};
use raio::simd::Kernels;

// Each test file uses some of them.
#[allow(unused_imports)]
pub use cli::{assert_refused, assert_success, file_names, raio, rendered, stderr, words, write};

/// An icosphere with shared, bit-identical vertices: a closed, watertight mesh.
pub fn icosphere(subdivisions: u32, radius: f32, center: Vec3) -> Mesh {
    let g = raio::scene::shapes::icosphere(subdivisions);
    Mesh {
        name: "icosphere".into(),
        positions: g.positions.iter().map(|&p| p * radius + center).collect(),
        triangles: g.triangles,
        material: 0,
        ..Mesh::default()
    }
}

/// A two-triangle quad with corners a, b, c, d (counter-clockwise from the front).
pub fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3, material: usize) -> Mesh {
    Mesh {
        name: "quad".into(),
        positions: vec![a, b, c, d],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Mesh::default()
    }
}

/// A pure Lambert material with k_d = `kd` and nothing else.
pub fn lambert(kd: Vec3) -> Material {
    Material {
        name: "lambert".into(),
        ambient: Vec3::ZERO,
        diffuse: kd,
        specular: Vec3::ZERO,
        reflectivity: Vec3::ZERO,
        ..Material::default()
    }
}

/// A point light.
pub fn point_light(position: Vec3, intensity: Vec3) -> Light {
    Light {
        name: "point".into(),
        kind: LightKind::Point,
        position,
        direction: Vec3::NEG_Z,
        intensity,
        casts_shadows: true,
    }
}

/// A perspective camera looking from `eye` at `target`.
pub fn perspective_camera(eye: Vec3, target: Vec3, yfov_deg: f32) -> CameraSpec {
    CameraSpec {
        name: "test".into(),
        world_from_camera: look_at(eye, target, Vec3::Y),
        projection: Projection::Perspective {
            yfov: yfov_deg.to_radians(),
        },
        aspect: None,
        znear: 0.01,
        zfar: None,
        lens: None,
    }
}

/// An orthographic camera looking from `eye` at `target` with a view `height` tall.
pub fn orthographic_camera(eye: Vec3, target: Vec3, height: f32) -> CameraSpec {
    CameraSpec {
        name: "ortho".into(),
        world_from_camera: look_at(eye, target, Vec3::Y),
        projection: Projection::Orthographic { height },
        aspect: None,
        znear: 0.01,
        zfar: Some(100.0),
        lens: None,
    }
}

/// The identity transform, for readability.
pub const IDENTITY: Mat4 = Mat4::IDENTITY;

/// `../shared/scenes`, or `None` (outside CI) when it is absent. In CI (CI=true) a missing folder
/// fails the test.
pub fn shared_scenes() -> Option<std::path::PathBuf> {
    shared_folder("scenes")
}

/// `../shared/NAME`, or `None` (outside CI) when it is absent. In CI (CI=true) a missing folder
/// fails the test.
pub fn shared_folder(name: &str) -> Option<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(name);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{} is missing, and CI needs it", dir.display());
    }
    eprintln!("note: {} not found; skipping", dir.display());
    None
}

/// Every .gltf and .glb file below `root`, sorted.
pub fn gltf_files(root: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if matches!(
                path.extension().and_then(|e| e.to_str()),
                Some("gltf" | "glb")
            ) {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// Two icosphere meshes, five spheres and a ground plane.
pub fn mixed_scene() -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(Default::default());
    scene
        .meshes
        .push(icosphere(4, 1.0, Vec3::new(-0.6, 0.0, 0.0)));
    scene
        .meshes
        .push(icosphere(2, 0.5, Vec3::new(1.0, 0.3, -0.5)));
    for k in 0..5 {
        scene.spheres.push(Sphere {
            center: Vec3::new(-2.0 + k as f32, -0.6, 1.2),
            radius: 0.3,
            material: 0,
        });
    }
    scene.planes.push(Plane {
        point: Vec3::new(0.0, -1.0, 0.0),
        normal: Vec3::Y,
        material: 0,
    });
    scene
}

/// `n` seeded rays from points in the box ±(4, 3, 4) in uniformly spread directions.
pub fn random_rays(n: usize, seed: (u64, u32, u32)) -> Vec<Ray> {
    let mut rng = PixelRng::new(seed.0, seed.1, seed.2);
    (0..n)
        .map(|_| {
            let mut r = || 2.0 * rng.next_f32() - 1.0;
            let origin = Vec3::new(4.0 * r(), 3.0 * r(), 4.0 * r());
            let dir = Vec3::new(r(), r(), r()).normalize_or(Vec3::X);
            Ray::new(origin, dir)
        })
        .collect()
}

/// A linear RGB OpenEXR image: (width, height, pixels row by row from the top).
pub fn read_rgb(path: &std::path::Path) -> (usize, usize, Vec<Vec3>) {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |size, _| (size.width(), vec![Vec3::ZERO; size.width() * size.height()]),
        |(w, pixels): &mut (usize, Vec<Vec3>), at, (r, g, b, _): (f32, f32, f32, f32)| {
            pixels[at.y() * *w + at.x()] = Vec3::new(r, g, b);
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (w, pixels) = image.layer_data.channel_data.pixels;
    let h = pixels.len() / w;
    (w, h, pixels)
}

/// Draws `n`² directions from `bsdf` for a viewer at `wo` (u jittered on an n × n grid, the
/// lobe number uniform, both from a xorshift generator seeded with `seed`): the sum of the
/// sampled weights, the sum of those below the surface, and how many were drawn.
pub fn sample_sums(
    bsdf: &raio::material::bsdf::Bsdf,
    wo: Vec3,
    n: u32,
    seed: u64,
) -> (glam::DVec3, glam::DVec3, u32) {
    let mut state = seed;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let (mut sum, mut below, mut drawn) = (glam::DVec3::ZERO, glam::DVec3::ZERO, 0u32);
    for k in 0..n * n {
        let u = glam::Vec2::new(
            ((k / n) as f32 + next()) / n as f32,
            ((k % n) as f32 + next()) / n as f32,
        );
        if let Some(s) = bsdf.sample(wo, u, next()) {
            sum += s.weight.as_dvec3();
            if s.wi.z < 0.0 {
                below += s.weight.as_dvec3();
            }
            drawn += 1;
        }
    }
    (sum, below, drawn)
}

/// The pixels (row by row) of a `size`² path-traced view of `scene` from `eye` towards the
/// origin (60° field of view, seed 11, `spp` samples, paths of at most `max_depth` bounces).
pub fn path_traced(scene: &Scene, eye: Vec3, size: u32, spp: u32, max_depth: u32) -> Vec<Vec3> {
    use raio::accel::{Accel, BuildPreset};
    let accel = Accel::build(scene, BuildPreset::Medium);
    let camera = raio::camera::Camera::new(&perspective_camera(eye, Vec3::ZERO, 60.0), size, size);
    let options = raio::job::options::RenderOptions {
        spp,
        seed: 11,
        max_depth,
        integrator: raio::integrator::IntegratorKind::Path,
        ..raio::job::options::RenderOptions::default()
    };
    let (film, _) = raio::job::render::render(scene, &accel, &camera, &options).unwrap();
    (0..size * size)
        .map(|i| film.get(i % size, i / size).color)
        .collect()
}

/// The accelerators a visibility check runs on: both tree widths, every kernel set the CPU runs, each named.
pub fn accels(scene: &Scene) -> Vec<(String, Accel)> {
    let mut out = Vec::new();
    for width in [TreeWidth::Four, TreeWidth::Eight] {
        for kernels in Kernels::available() {
            let mut accel = Accel::build_width(scene, BuildPreset::Medium, width);
            accel.set_kernels(kernels);
            out.push((format!("{width:?}/{kernels:?}"), accel));
        }
    }
    out
}

/// The largest relative difference of `a` from `b` over the channels.
pub fn relative(a: Vec3, b: Vec3) -> f32 {
    ((a - b).abs() / b.abs().max(Vec3::splat(1e-12))).max_element()
}
