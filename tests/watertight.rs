//! Watertightness through the BVH: rays from inside a closed mesh aimed exactly at its vertices
//! and edge midpoints must all hit. The same rays through Möller–Trumbore (obvhs's own
//! `Triangle::intersect`) leak, which shows the test has teeth.

mod common;

use std::collections::HashSet;

use common::icosphere;
use glam::{Vec3, Vec3A};
use raio::accel::{Accel, BuildPreset};
use raio::ray::Ray;
use raio::sampler::PixelRng;
use raio::scene::{Mesh, Scene};

/// 100k rays from seeded points inside the sphere towards vertices and edge midpoints.
fn rays_at_vertices_and_edges(mesh: &Mesh, center: Vec3, count: usize) -> Vec<Ray> {
    let mut targets: Vec<Vec3> = mesh.positions.clone();
    let mut edges = HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if edges.insert((a.min(b), a.max(b))) {
                targets.push((mesh.positions[a as usize] + mesh.positions[b as usize]) * 0.5);
            }
        }
    }
    let mut rng = PixelRng::new(7, 1, 2);
    (0..count)
        .map(|i| {
            let target = targets[i % targets.len()];
            // Origins within a tenth of the radius of the centre, so they are well inside.
            let jitter = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
            let origin = center + jitter * 0.2;
            Ray::new(origin, target - origin)
        })
        .collect()
}

fn scene_with(mesh: Mesh) -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(Default::default());
    scene.meshes.push(mesh);
    scene
}

fn moller_trumbore_misses(mesh: &Mesh, rays: &[Ray]) -> usize {
    let tris: Vec<obvhs::triangle::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| Vec3A::from(mesh.positions[i as usize]));
            obvhs::triangle::Triangle {
                v0: p[0],
                v1: p[1],
                v2: p[2],
            }
        })
        .collect();
    rays.iter()
        .filter(|r| {
            let ray = obvhs::ray::Ray::new_inf(r.origin.into(), r.dir.into());
            tris.iter().all(|t| t.intersect(&ray) == f32::INFINITY)
        })
        .count()
}

fn check(center: Vec3, radius: f32) {
    let mesh = icosphere(3, radius, center);
    let rays = rays_at_vertices_and_edges(&mesh, center, 100_000);
    let accel = Accel::build(&scene_with(mesh.clone()), BuildPreset::default());
    let misses = rays.iter().filter(|r| accel.intersect(r).is_none()).count();
    let naive = moller_trumbore_misses(&mesh, &rays);
    println!(
        "centre {center}: {} triangles, watertight BVH misses {misses} of {}, Möller–Trumbore misses {naive}",
        mesh.triangles.len(),
        rays.len()
    );
    assert_eq!(misses, 0, "rays leaked through the closed mesh");
    assert!(
        naive > 0,
        "the naive test should leak on these rays (else the test has no teeth)"
    );
}

#[test]
fn no_ray_leaks_through_shared_vertices_and_edges() {
    check(Vec3::ZERO, 1.0);
}
