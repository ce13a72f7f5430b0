//! `Accel::intersect_all`, every hit along a ray: against one-triangle BVHs tested one by one
//! (the traversal loses no triangle and invents none), against a stack of parallel quads whose
//! crossings are known in closed form, and against the closest-hit query on a scene of meshes,
//! spheres, a plane and instances (its first hit is the closest hit, bit for bit).

mod common;

use common::{icosphere, mixed_scene, quad, random_rays};
use glam::{Mat4, Quat, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::scene::{Hit, Instance, Mesh, Prototype, Scene};

fn scene_of(meshes: Vec<Mesh>) -> Scene {
    Scene {
        meshes,
        materials: vec![Default::default()],
        ..Scene::default()
    }
}

fn all_hits(accel: &Accel, ray: &Ray) -> Vec<Hit> {
    let mut hits = vec![Hit {
        t: -1.0,
        prim: 7,
        bary: [0.0; 3],
    }];
    accel.intersect_all(ray, &mut hits);
    hits
}

/// Tolerance: exact. Each triangle of an icosphere in a BVH of its own: the triangles a ray
/// meets there are the ones `intersect_all` lists over the whole mesh, at the same t bits.
#[test]
fn every_triangle_met_one_by_one_is_listed_and_nothing_else() {
    let mesh = icosphere(1, 1.0, Vec3::new(0.2, -0.1, 0.3));
    let accel = Accel::build(&scene_of(vec![mesh.clone()]), BuildPreset::default());
    let singles: Vec<Accel> = mesh
        .triangles
        .iter()
        .map(|&tri| {
            let one = Mesh {
                triangles: vec![tri],
                ..mesh.clone()
            };
            Accel::build(&scene_of(vec![one]), BuildPreset::default())
        })
        .collect();
    let (mut listed, mut rays_with_two) = (0, 0);
    for ray in random_rays(3000, (5, 6, 7)) {
        let hits = all_hits(&accel, &ray);
        let expected: Vec<(u32, u32)> = singles
            .iter()
            .enumerate()
            .filter_map(|(id, single)| single.intersect(&ray).map(|h| (id as u32, h.t.to_bits())))
            .collect();
        let mut got: Vec<(u32, u32)> = hits.iter().map(|h| (h.prim, h.t.to_bits())).collect();
        got.sort();
        assert_eq!(got, expected, "ray {ray:?}");
        assert!(hits.windows(2).all(|w| w[0].t <= w[1].t), "nearest first");
        listed += hits.len();
        rays_with_two += usize::from(hits.len() == 2);
    }
    println!("{listed} hits listed, {rays_with_two} rays cross the sphere twice");
    assert!(
        rays_with_two > 50,
        "rays through the sphere: {rays_with_two}"
    );
}

/// Tolerance: t within 1e-6 of the closed form. Ten parallel quads at z = 0..9 crossed by one
/// slanted ray: ten hits, nearest first, at t = (z0 − z) / −d_z; an interval keeps only those in it.
#[test]
fn a_ray_through_a_stack_of_quads_meets_each_once() {
    let meshes: Vec<Mesh> = (0..10)
        .map(|k| {
            let z = k as f32;
            quad(
                Vec3::new(-5.0, -5.0, z),
                Vec3::new(5.0, -5.0, z),
                Vec3::new(5.0, 5.0, z),
                Vec3::new(-5.0, 5.0, z),
                0,
            )
        })
        .collect();
    let accel = Accel::build(&scene_of(meshes), BuildPreset::default());
    let dir = Vec3::new(0.1, 0.05, -1.0);
    let mut ray = Ray::new(Vec3::new(0.3, 0.2, 20.0), dir);
    let hits = all_hits(&accel, &ray);
    assert_eq!(hits.len(), 10, "{hits:?}");
    for (k, hit) in hits.iter().enumerate() {
        let z = 9.0 - k as f32;
        assert!((hit.t - (20.0 - z)).abs() <= 1e-6 * hit.t, "{hit:?}");
        assert_eq!(hit.prim / 2, 9 - k as u32, "quad {k} from the top");
    }
    (ray.t_min, ray.t_max) = (12.5, 16.5);
    assert_eq!(all_hits(&accel, &ray).len(), 4, "z = 7, 6, 5, 4");
    ray.dir = Vec3::ZERO;
    assert!(
        all_hits(&accel, &ray).is_empty(),
        "an invalid ray meets nothing"
    );
}

/// The mixed scene with two instances of an icosphere added (one mirrored).
fn mixed_with_instances() -> Scene {
    let mut scene = mixed_scene();
    scene.prototypes.push(Prototype {
        name: "ball".into(),
        meshes: vec![icosphere(2, 0.4, Vec3::ZERO)],
        ..Default::default()
    });
    for (k, mirror) in [(0, 1.0), (1, -1.0)] {
        scene.instances.push(Instance {
            prototype: 0,
            world_from_object: Mat4::from_scale_rotation_translation(
                Vec3::new(mirror, 1.0, 1.0),
                Quat::from_rotation_y(0.3 * k as f32),
                Vec3::new(-1.5 + 3.0 * k as f32, 1.5, -1.0),
            ),
        });
    }
    scene
}

/// Tolerance: exact. Over meshes, spheres, a plane and instances: the first of every hit is
/// the closest hit (same primitive, same t bits), and the flattened scene (instances as world
/// meshes) lists as many hits per ray.
#[test]
fn the_first_of_every_hit_is_the_closest_hit() {
    let scene = mixed_with_instances();
    let accel = Accel::build(&scene, BuildPreset::default());
    let flat = Accel::build(&scene.flattened(), BuildPreset::default());
    let (mut hits, mut instanced) = (0, 0);
    let numbering = raio::scene::PrimNumbering::new(&scene);
    let instanced_ids = numbering.first_instanced()..numbering.first_plane();
    for ray in random_rays(4000, (9, 1, 2)) {
        let every = all_hits(&accel, &ray);
        let closest = accel.intersect(&ray);
        match (every.first(), closest) {
            (None, None) => {}
            (Some(first), Some(c)) => {
                assert_eq!((first.prim, first.t.to_bits()), (c.prim, c.t.to_bits()));
            }
            (first, c) => panic!("ray {ray:?}: every-hit first {first:?}, closest {c:?}"),
        }
        assert_eq!(every.len(), all_hits(&flat, &ray).len(), "ray {ray:?}");
        hits += every.len();
        instanced += every
            .iter()
            .filter(|h| instanced_ids.contains(&h.prim))
            .count();
    }
    println!("{hits} hits, {instanced} of them in instances");
    assert!(
        hits > 2000 && instanced > 50,
        "{hits} hits, {instanced} instanced"
    );
}
