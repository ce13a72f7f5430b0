//! Bézier patches, curves, isosurfaces, blobs and CSG solids under instancing (`array`): stored
//! once in their own space as a prototype and drawn by instances, they answer rays as the same
//! surfaces placed in the world do (scenes/surfaces.toml with every such table given a
//! one-copy `array`), as the f64 reference does, and shade the same in both integrators. An
//! isosurface sphere under a non-uniform scale is the analytic ellipsoid, with the gradient's
//! normals (which the naive move of the object normal by the linear map misses), and the ids of
//! instanced primitives round-trip.

mod common;

use std::path::Path;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::integrator::IntegratorKind;
use raio::integrator::surface::surface_point;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::measure::reference::Reference;
use raio::sampler::PixelRng;
use raio::scene::{PrimNumbering, PrimRef, Scene};

const SURFACES: &str = "scenes/surfaces.toml";

/// The TOML `text` with `array = { count = COUNT }` added to every top-level
/// `[[bezier_patch]]`, `[[curve]]`, `[[csg]]`, `[[isosurface]]` and `[[blob]]`.
fn with_arrays(text: &str, count: &str) -> String {
    let tables = [
        "[[bezier_patch]]",
        "[[curve]]",
        "[[csg]]",
        "[[isosurface]]",
        "[[blob]]",
    ];
    let mut out = String::new();
    for line in text.lines() {
        out.push_str(line);
        out.push('\n');
        if tables.contains(&line.trim()) {
            out.push_str(&format!("array = {{ count = {count} }}\n"));
        }
    }
    out
}

fn parsed(text: &str) -> Scene {
    let mut scene = raio::scene::toml::parse(text, Path::new(SURFACES)).unwrap();
    scene.prepare();
    scene
}

/// The world scene and its twin with every new surface instanced once.
fn twins() -> (Scene, Scene) {
    let text = std::fs::read_to_string(SURFACES).unwrap();
    (parsed(&text), parsed(&with_arrays(&text, "[1, 1, 1]")))
}

/// `n` rays from the scene camera's eye through seeded points of its view.
fn camera_rays(scene: &Scene, n: usize) -> Vec<Ray> {
    let camera = Camera::new(&scene.cameras[0], 320, 180);
    let mut rng = PixelRng::new(5, 7, 9);
    (0..n)
        .map(|_| {
            camera.ray(
                320.0 * f64::from(rng.next_f32()),
                180.0 * f64::from(rng.next_f32()),
            )
        })
        .collect()
}

/// Tolerances: hit points within 1e-4 (the scene is ~6 units across, so 1.7e-5 relative) of the
/// world twin's, on the same kind of surface; at most 0.1 % of rays may disagree on what they
/// hit first (grazing rays at silhouettes and the seams of a surface's pieces, where the
/// rounding of the object-space ray decides). The instanced scene's BVH hits what its f64
/// reference hits, at t to 1e-5 relative.
#[test]
fn instanced_surfaces_are_hit_where_their_world_twins_are() {
    let (world, instanced) = twins();
    assert!(world.instances.is_empty());
    assert_eq!(instanced.prototypes.len(), 7, "one prototype per table");
    assert_eq!(instanced.primitive_count(), world.primitive_count());
    let (wa, ia) = (
        Accel::build(&world, BuildPreset::default()),
        Accel::build(&instanced, BuildPreset::default()),
    );
    let reference = Reference::new(&instanced);
    let rays = camera_rays(&world, 20_000);
    let (mut both, mut disagree, mut worst, mut on_instances) = (0, 0, 0.0f32, 0);
    let mut worst_reference = 0.0f64;
    for ray in &rays {
        let (w, i) = (wa.intersect(ray), ia.intersect(ray));
        let r = reference.closest(ray);
        assert_eq!(i.map(|h| h.prim), r.map(|h| h.prim), "BVH vs f64 reference");
        if let (Some(i), Some(r)) = (i, r) {
            worst_reference = worst_reference.max((f64::from(i.t) - r.t).abs() / r.t);
        }
        match (w, i) {
            (Some(w), Some(i)) => {
                let kind = |a: &Accel, prim| std::mem::discriminant(&as_world(a.prim_ref(prim)));
                if kind(&wa, w.prim) != kind(&ia, i.prim) {
                    disagree += 1;
                    continue;
                }
                on_instances += matches!(
                    ia.prim_ref(i.prim),
                    PrimRef::InstancedCurved { .. } | PrimRef::InstancedCsg { .. }
                ) as usize;
                both += 1;
                worst = worst.max((ray.at(w.t) - ray.at(i.t)).length());
            }
            (None, None) => {}
            _ => disagree += 1,
        }
    }
    println!(
        "{} camera rays: {both} hit both ({on_instances} on instanced surfaces), {disagree} \
         disagree; worst |p_world - p_instanced| {worst:.2e}; worst |t - t_f64|/t \
         {worst_reference:.2e}",
        rays.len()
    );
    assert!(on_instances > 2_000, "{on_instances}");
    assert!(worst < 1e-4, "{worst}");
    assert!(disagree as f64 <= 1e-3 * rays.len() as f64, "{disagree}");
    assert!(worst_reference < 1e-5, "{worst_reference}");
}

/// The world kind of an instanced primitive's reference.
fn as_world(prim: PrimRef) -> PrimRef {
    match prim {
        PrimRef::InstancedCurved { .. } => PrimRef::Curved(0),
        PrimRef::InstancedCsg { .. } => PrimRef::Csg { csg: 0, leaf: 0 },
        other => other,
    }
}

/// The mean |a − b| per channel of two films, and the mean of `a`.
fn film_difference(a: &raio::film::Film, b: &raio::film::Film) -> (f32, f32) {
    let (w, h) = (a.width, a.height);
    let (mut diff, mut mean) = (0.0f64, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            let (p, q) = (a.get(x, y).color, b.get(x, y).color);
            diff += f64::from((p - q).abs().element_sum()) / 3.0;
            mean += f64::from(p.element_sum()) / 3.0;
        }
    }
    let n = f64::from(w * h);
    ((diff / n) as f32, (mean / n) as f32)
}

fn rendered(
    scene: &Scene,
    integrator: IntegratorKind,
    spp: u32,
    threads: usize,
) -> raio::film::Film {
    let accel = Accel::build(scene, BuildPreset::default());
    let camera = Camera::new(&scene.cameras[0], 160, 90);
    let options = RenderOptions {
        spp,
        seed: 3,
        integrator,
        ..RenderOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| render(scene, &accel, &camera, &options).unwrap().0)
}

/// Shadows, glass (the CSG lens and the blob), the area light, mirrors: the Whitted image of the
/// instanced twin differs from the world one by a mean of under 1e-3 of its mean (a scene whose
/// teapot moves by 1 % of its size differs by more: the bound can fail); the path-traced one has
/// the same mean to 1 % at 16 spp, and the same bytes on 1 and 2 threads.
#[test]
fn instanced_surfaces_shade_as_their_world_twins_in_both_integrators() {
    let (world, instanced) = twins();
    let (w, i) = (
        rendered(&world, IntegratorKind::Whitted, 2, 2),
        rendered(&instanced, IntegratorKind::Whitted, 2, 2),
    );
    let (diff, mean) = film_difference(&w, &i);
    let text = std::fs::read_to_string(SURFACES).unwrap();
    let moved = parsed(&text.replace("translate = [0, 0, -0.9]", "translate = [0.02, 0, -0.9]"));
    let (moved_diff, _) = film_difference(&w, &rendered(&moved, IntegratorKind::Whitted, 2, 2));
    println!(
        "Whitted, 160x90, 2 spp: mean |world - instanced| {diff:.2e} of a mean {mean:.4} (the teapot moved by 0.02: {moved_diff:.2e})"
    );
    assert!(diff < 1e-3 * mean, "{diff}");
    assert!(moved_diff > 1e-3 * mean, "{moved_diff}");
    let (pw, pi) = (
        rendered(&world, IntegratorKind::Path, 16, 2),
        rendered(&instanced, IntegratorKind::Path, 16, 2),
    );
    let (_, world_mean) = film_difference(&pw, &pi);
    let (_, instanced_mean) = film_difference(&pi, &pw);
    let one_thread = rendered(&instanced, IntegratorKind::Path, 16, 1);
    println!(
        "path, 160x90, 16 spp: mean {world_mean:.5} (world) vs {instanced_mean:.5} (instanced)"
    );
    assert!((world_mean - instanced_mean).abs() < 1e-2 * world_mean);
    assert!(one_thread.color == pi.color, "1 vs 2 threads");
}

/// An isosurface sphere x² + y² + z² − 1 stretched by (2, 1, 0.5) through its instance is the
/// ellipsoid (x/2)² + y² + (2z)² = 1: every hit lies on it to 1e-5 and its normal is the
/// ellipsoid's gradient to 1e-5; the object normal moved by the linear map instead (the naive
/// way) is off by more than 0.1 somewhere.
#[test]
fn an_instanced_isosurface_under_a_non_uniform_scale_is_the_exact_ellipsoid() {
    let text = "[[material]]\nname = \"w\"\n[[isosurface]]\nfunction = \"x*x + y*y + z*z - 1\"\n\
                contained_by = { min = [-1.2, -1.2, -1.2], max = [1.2, 1.2, 1.2] }\n\
                scale = [2, 1, 0.5]\narray = { count = [1, 1, 1] }\nmaterial = \"w\"\n";
    let scene = parsed(text);
    assert_eq!(scene.instances.len(), 1);
    let accel = Accel::build(&scene, BuildPreset::default());
    let scale = Vec3::new(2.0, 1.0, 0.5);
    let (mut hits, mut worst_on, mut worst_normal, mut worst_naive) = (0, 0.0f32, 0.0f32, 0.0f32);
    for ray in common::random_rays(40_000, (1, 2, 3)) {
        let Some(hit) = accel.intersect(&ray) else {
            continue;
        };
        hits += 1;
        let sp = surface_point(&scene, &accel, &ray, &hit);
        let q = sp.p / scale;
        worst_on = worst_on.max((q.length_squared() - 1.0).abs());
        let gradient = (sp.p / (scale * scale)).normalize();
        let normal = if sp.front_face {
            sp.geometric_normal
        } else {
            -sp.geometric_normal
        };
        worst_normal = worst_normal.max((normal - gradient).length());
        let naive = (q.normalize() * scale).normalize();
        worst_naive = worst_naive.max((naive - gradient).length());
    }
    println!(
        "{hits} hits on the ellipsoid: worst |(x/a)^2 + (y/b)^2 + (z/c)^2 - 1| {worst_on:.2e}, \
         worst |n - gradient| {worst_normal:.2e} (the naive normal: {worst_naive:.2e})"
    );
    assert!(hits > 1000, "{hits}");
    assert!(worst_on < 1e-5, "{worst_on}");
    assert!(worst_normal < 1e-5, "{worst_normal}");
    assert!(worst_naive > 0.1, "{worst_naive}");
}

/// Four copies of each new surface (the torus stays in the world): the instances' primitives are
/// numbered after the world's, four prototypes' worth, and every id names a primitive that names it back.
#[test]
fn instanced_primitive_ids_round_trip() {
    let text = std::fs::read_to_string(SURFACES).unwrap();
    let (world, four) = (parsed(&text), parsed(&with_arrays(&text, "[2, 1, 2]")));
    let moved: u64 = (four.prototypes.iter())
        .map(|p| p.primitive_count() as u64)
        .sum();
    assert_eq!(four.primitive_count(), world.primitive_count() + 3 * moved);
    assert_eq!(four.instances.len(), 4 * four.prototypes.len());
    let numbering = PrimNumbering::new(&four);
    let mut instanced = 0;
    for id in 0..numbering.first_plane() {
        let prim = numbering.prim_ref(id);
        instanced += matches!(
            prim,
            PrimRef::InstancedCurved { .. } | PrimRef::InstancedCsg { .. }
        ) as u64;
        assert_eq!(numbering.id(prim), id, "{prim:?}");
    }
    println!("{instanced} instanced curved shapes and CSG leaves round-trip");
    assert_eq!(instanced, 4 * moved);
}
