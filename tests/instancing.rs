//! Instancing: a mesh stored once and drawn by many instances answers every query as the same
//! scene flattened into world-space triangles does (closest hits to the f64 reference,
//! occlusion, packets and batches, refit of animated instance transforms), renders a glTF file
//! whose mesh two nodes share as before, and costs the top level only per instance.

mod common;

use common::{icosphere, mixed_scene};
use glam::{Mat4, Quat, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::measure::reference::Reference;
use raio::scene::{Instance, PrimRef, Prototype, Scene};

/// `mixed_scene` plus a prototype of two icospheres drawn by `count` instances on a ring,
/// turned, scaled (one in three mirrored) and lifted by `lift`.
fn instanced_scene(count: usize, lift: f32) -> Scene {
    let mut scene = mixed_scene();
    scene.prototypes.push(Prototype {
        name: "pair".into(),
        meshes: vec![
            icosphere(2, 0.3, Vec3::ZERO),
            icosphere(1, 0.15, Vec3::new(0.35, 0.2, 0.0)),
        ],
        ..Default::default()
    });
    for k in 0..count {
        let angle = k as f32 * std::f32::consts::TAU / count as f32;
        let mirror = if k % 3 == 0 { -1.0 } else { 1.0 };
        scene.instances.push(Instance {
            prototype: 0,
            world_from_object: Mat4::from_scale_rotation_translation(
                Vec3::new(mirror, 1.0, 1.0) * (0.8 + 0.1 * (k % 4) as f32),
                Quat::from_rotation_y(angle + lift),
                Vec3::new(2.5 * angle.cos(), 0.8 + lift, 2.5 * angle.sin()),
            ),
        });
    }
    scene.prepare();
    scene
}

fn rays(n: usize) -> Vec<Ray> {
    common::random_rays(n, (3, 9, 27))
}

/// Tolerance: every ray hits what the f64 reference hits, at its t to 1e-5 relative plus
/// 1e-6·(|origin| + 1) absolute (the rounding of the origin moved into object space, which the
/// transformed ray's start absorbs); the flattened scene's BVH agrees too. Occlusion, batches
/// and packets answer as single rays do.
#[test]
fn instances_answer_as_the_f64_reference_and_the_flattened_scene() {
    let scene = instanced_scene(12, 0.0);
    let accel = Accel::build(&scene, BuildPreset::default());
    let flat = scene.flattened();
    let reference = Reference::new(&scene);
    let rays = rays(20_000);
    let (mut hits, mut instanced) = (0, 0);
    for ray in &rays {
        let (bvh, exact) = (accel.intersect(ray), reference.closest(ray));
        assert_eq!(
            bvh.is_some(),
            exact.is_some(),
            "{ray:?}: {bvh:?} against {exact:?}"
        );
        let (Some(bvh), Some(exact)) = (bvh, exact) else {
            continue;
        };
        hits += 1;
        let slack = 1e-5 * exact.t + 1e-6 * (f64::from(ray.origin.length()) + 1.0);
        let close = (f64::from(bvh.t) - exact.t).abs() <= slack;
        assert!(close, "{ray:?}: t {} against {}", bvh.t, exact.t);
        if matches!(accel.prim_ref(bvh.prim), PrimRef::Instanced { .. }) {
            instanced += 1;
        }
        assert!(accel.occluded(ray), "{ray:?} hits but is not occluded");
    }
    assert!(
        hits > 5000 && instanced > 300,
        "{hits} hits, {instanced} on instances"
    );
    // The flattened scene numbers its world-space copies first: compare t (same slack).
    let flat_accel = Accel::build(&flat, BuildPreset::default());
    for ray in &rays {
        let (a, b) = (accel.intersect(ray), flat_accel.intersect(ray));
        assert_eq!(a.is_some(), b.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            let slack = 1e-5 * b.t + 1e-6 * (ray.origin.length() + 1.0);
            assert!((a.t - b.t).abs() <= slack, "{ray:?}: {a:?} against {b:?}");
        }
    }
    // Batches and packets (camera-like runs of sixteen rays from one origin).
    let mut coherent = Vec::new();
    for k in 0..4096 {
        let (x, y) = ((k % 64) as f32 / 64.0 - 0.5, (k / 64) as f32 / 64.0 - 0.5);
        coherent.push(Ray::new(
            Vec3::new(0.0, 1.0, 6.0),
            Vec3::new(x, y - 0.1, -1.0),
        ));
    }
    for batch in [&rays, &coherent] {
        let mut found = vec![None; batch.len()];
        accel.intersect_batch(batch, &mut found);
        let mut blocked = vec![false; batch.len()];
        accel.occluded_batch(batch, &mut blocked);
        for ((ray, hit), blocked) in batch.iter().zip(&found).zip(&blocked) {
            assert_eq!(*hit, accel.intersect(ray), "{ray:?}");
            assert_eq!(*blocked, accel.occluded(ray), "{ray:?}");
        }
    }
}

/// Moving the instances (an animation of their transforms) and refitting answers as a BVH
/// built on the moved scene; the old tree alone would miss. A different instance count is
/// refused.
#[test]
fn refitting_moved_instances_answers_as_a_rebuild() {
    let rest = instanced_scene(12, 0.0);
    let moved = instanced_scene(12, 0.7);
    let mut refitted = Accel::build(&rest, BuildPreset::default());
    let stale = Accel::build(&rest, BuildPreset::default());
    assert!(refitted.refit(&moved));
    let rebuilt = Accel::build(&moved, BuildPreset::default());
    let mut differs_from_stale = 0;
    for ray in &rays(20_000) {
        let (a, b) = (refitted.intersect(ray), rebuilt.intersect(ray));
        assert_eq!(
            a.map(|h| (h.t, h.prim)),
            b.map(|h| (h.t, h.prim)),
            "{ray:?}"
        );
        assert_eq!(refitted.occluded(ray), rebuilt.occluded(ray));
        differs_from_stale += usize::from(stale.intersect(ray) != a);
    }
    assert!(
        differs_from_stale > 100,
        "the instances moved: {differs_from_stale}"
    );
    assert!(!refitted.refit(&instanced_scene(11, 0.0)));
}

/// Tolerance: exact byte counts. N instances of one prototype cost one prototype BVH plus a top
/// level that grows with N; the flattened scene's BVH grows with N triangles' worth (the naive
/// way, shown growing about N times).
#[test]
fn bvh_bytes_grow_by_the_top_level_only() {
    let bytes = |n: usize| {
        let mut scene = Scene::default();
        scene.materials.push(Default::default());
        scene.prototypes.push(Prototype {
            name: "ball".into(),
            meshes: vec![icosphere(5, 1.0, Vec3::ZERO)],
            ..Default::default()
        });
        for k in 0..n {
            scene.instances.push(Instance {
                prototype: 0,
                world_from_object: Mat4::from_translation(Vec3::new(3.0 * k as f32, 0.0, 0.0)),
            });
        }
        let accel = Accel::build(&scene, BuildPreset::default());
        let flat = Accel::build(&scene.flattened(), BuildPreset::default());
        (accel.bvh_bytes(), accel.top_level_bytes(), flat.bvh_bytes())
    };
    let (one, top_one, flat_one) = bytes(1);
    let (many, top_many, flat_many) = bytes(200);
    let ratio = many as f64 / one as f64;
    let flat_ratio = flat_many as f64 / flat_one as f64;
    println!(
        "1 instance: {one} B (top level {top_one}); 200: {many} B (top level {top_many}), \
         {ratio:.3}x; flattened: {flat_one} B and {flat_many} B, {flat_ratio:.1}x"
    );
    assert_eq!(many - one, top_many - top_one, "only the top level grows");
    assert!(
        ratio < 1.2,
        "200 instances of a 20k-triangle mesh cost {ratio}x one"
    );
    assert!(
        (top_many - top_one) / 199 < 256,
        "per instance: {} B",
        (top_many - top_one) / 199
    );
    assert!(
        flat_ratio > 150.0,
        "the flattened scene grows with its triangles"
    );
}

/// SimpleMeshes.gltf draws one mesh from two nodes: it now loads as one prototype and two
/// instances, and renders as its flattened scene (what raio drew before) but for the last bits:
/// the instanced hit is computed in object space, so t, the barycentrics and the shading
/// point differ by rounding. Tolerance: at most 0.5% of the pixels differ, by at most 1e-3 in
/// any channel (linear).
#[test]
fn a_mesh_shared_by_two_nodes_renders_as_before() {
    let Some(shared) = common::shared_scenes() else {
        return;
    };
    let path = shared.join("khronos/SimpleMeshes/glTF/SimpleMeshes.gltf");
    let scene = Scene::load(&path).expect("SimpleMeshes loads");
    assert_eq!((scene.prototypes.len(), scene.instances.len()), (1, 2));
    assert!(scene.meshes.is_empty());
    let flat = scene.flattened();
    let spec = raio::camera::view::framing_camera_along(
        &scene.bounds(),
        16.0 / 9.0,
        scene.settings.framing_direction,
    );
    let camera = Camera::new(&spec, 320, 180);
    let options = RenderOptions {
        spp: 4,
        ..RenderOptions::default()
    };
    let image = |s: &Scene| {
        let accel = Accel::build(s, BuildPreset::default());
        render(s, &accel, &camera, &options)
            .expect("renders")
            .0
            .color
    };
    let (instanced, flattened) = (image(&scene), image(&flat));
    let differing = instanced
        .iter()
        .zip(&flattened)
        .filter(|(a, b)| a != b)
        .count();
    let largest = instanced
        .iter()
        .zip(&flattened)
        .map(|(a, b)| (*a - *b).abs().max_element())
        .fold(0.0f32, f32::max);
    println!(
        "{differing} of {} pixels differ from the flattened render, by at most {largest:e}",
        instanced.len()
    );
    let lit = instanced.iter().filter(|c| c.max_element() > 0.06).count();
    assert!(lit > 1000, "the meshes are in view: {lit} lit pixels");
    assert!(
        differing * 200 <= instanced.len() && largest <= 1e-3,
        "{differing} pixels differ from the flattened render, by up to {largest}"
    );
}

/// A ray that leaves a triangle (`Ray::leaving`, as rays spawned off a triangle do) skips that
/// one triangle and nothing else: its closest hit is the nearest of every other hit on the ray,
/// and it is occluded exactly when another hit exists, whether the triangle is the world's or
/// an instance's. (An instance walk given the world id unmapped would find the triangle itself;
/// one that mapped it wrongly would skip another triangle of the prototype: both fail here.)
#[test]
fn a_ray_leaving_a_triangle_skips_that_triangle_alone() {
    let scene = instanced_scene(12, 0.0);
    let accel = Accel::build(&scene, BuildPreset::default());
    let (mut checked, mut instanced) = (0, 0);
    let mut every = Vec::new();
    for ray in &rays(20_000) {
        accel.intersect_all(ray, &mut every);
        let Some(first) = every.first().copied() else {
            continue;
        };
        match accel.prim_ref(first.prim) {
            PrimRef::Instanced { .. } => instanced += 1,
            PrimRef::Triangle { .. } => {}
            _ => continue,
        }
        let leaving = ray.leaving(first.prim);
        let rest: Vec<_> = every.iter().filter(|h| h.prim != first.prim).collect();
        let got = accel.intersect(&leaving);
        assert_eq!(
            got.map(|h| h.t),
            rest.first().map(|h| h.t),
            "{ray:?} leaving {first:?}"
        );
        assert_eq!(accel.occluded(&leaving), !rest.is_empty(), "{ray:?}");
        checked += 1;
    }
    assert!(
        checked > 1_000 && instanced > 300,
        "{checked} rays, {instanced} instanced"
    );
}
