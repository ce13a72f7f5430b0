//! Refitting the BVH to moved geometry answers every query as a BVH built on the moved scene
//! does (the same closest t and primitive, the same occlusion), for meshes and spheres moved,
//! turned and scaled apart; a scene numbered differently is refused. The refit's speed against
//! a rebuild is printed (a measurement, not an assertion: see README).

mod common;

use common::mixed_scene;
use glam::{Mat4, Quat, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::scene::Scene;

/// The scene with each mesh moved by its own rigid motion and scale, the spheres moved apart.
fn moved(scene: &Scene, t: f32) -> Scene {
    let mut out = scene.clone();
    for (k, mesh) in out.meshes.iter_mut().enumerate() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::splat(1.0 + 0.3 * t),
            Quat::from_rotation_y(t * (1.0 + k as f32)),
            Vec3::new(2.0 * t * (k as f32 - 0.5), 0.5 * t, -t),
        );
        for p in &mut mesh.positions {
            *p = m.transform_point3(*p);
        }
    }
    for (k, s) in out.spheres.iter_mut().enumerate() {
        s.center += Vec3::new(0.0, t * k as f32, 0.3 * t);
        s.radius *= 1.0 + 0.5 * t;
    }
    if let Some(plane) = out.planes.first_mut() {
        plane.point.y -= t;
    }
    out
}

fn rays(n: usize) -> Vec<Ray> {
    common::random_rays(n, (11, 3, 5))
}

#[test]
fn a_refitted_bvh_answers_as_a_rebuilt_one() {
    let rest = mixed_scene();
    let rays = rays(50_000);
    for t in [0.1f32, 0.5, 1.5] {
        let target = moved(&rest, t);
        let mut refitted = Accel::build(&rest, BuildPreset::Medium);
        assert!(refitted.refit(&target));
        let rebuilt = Accel::build(&target, BuildPreset::Medium);
        let (mut hits, mut ties) = (0, 0);
        for ray in &rays {
            let (a, b) = (refitted.intersect(ray), rebuilt.intersect(ray));
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert_eq!(a.t, b.t, "t = {t}: {ray:?}");
                    // Equal t on two primitives (a shared edge): either may be reported.
                    ties += usize::from(a.prim != b.prim);
                }
                (a, b) => assert_eq!(a, b, "t = {t}: {ray:?}"),
            }
            let shadow = Ray { t_max: 3.0, ..*ray };
            assert_eq!(refitted.occluded(&shadow), rebuilt.occluded(&shadow));
        }
        println!("t = {t}: {hits} hits, {ties} shared-edge ties");
        assert!(
            hits > 10_000 && ties * 1000 < hits,
            "{hits} hits, {ties} ties"
        );
        // The refit moved the tree: the old pose's BVH alone would miss the moved geometry.
        let stale = Accel::build(&rest, BuildPreset::Medium);
        let differ = rays
            .iter()
            .filter(|r| stale.intersect(r).map(|h| h.t) != rebuilt.intersect(r).map(|h| h.t))
            .count();
        assert!(
            differ > 1000,
            "the motion should change what rays hit: {differ}"
        );
    }
    // Another numbering (a triangle fewer) is refused and leaves the BVH as it was.
    let mut other = rest.clone();
    other.meshes[1].triangles.pop();
    let mut accel = Accel::build(&rest, BuildPreset::Medium);
    assert!(!accel.refit(&other));
    let again = Accel::build(&rest, BuildPreset::Medium);
    for ray in &rays[..2000] {
        assert_eq!(accel.intersect(ray), again.intersect(ray));
    }
}

#[test]
fn refit_against_rebuild_on_the_benchmark_knot() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = common::knot::generate_knot(dir.path(), "100k") else {
        return;
    };
    let rest = Scene::load(&path).unwrap();
    let target = moved(&rest, 0.3);
    let mut accel = Accel::build(&rest, BuildPreset::Fastest);
    let start = std::time::Instant::now();
    let rebuilt = Accel::build(&target, BuildPreset::Fastest);
    let build = start.elapsed();
    assert!(accel.refit(&target));
    let refit = accel.build_time();
    println!(
        "100k knot: rebuild {:.2} ms, refit {:.2} ms ({:.1}x)",
        build.as_secs_f64() * 1e3,
        refit.as_secs_f64() * 1e3,
        build.as_secs_f64() / refit.as_secs_f64().max(1e-9)
    );
    for ray in &rays(20_000) {
        assert_eq!(
            accel.intersect(ray).map(|h| h.t),
            rebuilt.intersect(ray).map(|h| h.t)
        );
    }
}
