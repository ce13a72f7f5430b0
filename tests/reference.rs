//! The f64 reference path: its answers against closed forms, its primitive numbering against
//! the BVH's, and the f32 BVH's error against it on the built-in default scene (rays and image).

mod common;

use common::{icosphere, lambert, quad};
use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::integrator::visibility::Visibility;
use raio::job::options::RenderOptions;
use raio::job::render::{render, render_with};
use raio::measure::image_metrics::compare;
use raio::measure::precision::measure;
use raio::measure::reference::Reference;
use raio::scene::{Plane, Scene, Sphere, builtin};

fn mixed_scene() -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(lambert(Vec3::splat(0.5)));
    scene
        .meshes
        .push(icosphere(1, 1.0, Vec3::new(-3.0, 0.0, 0.0)));
    scene.meshes.push(quad(
        Vec3::new(-1.0, -1.0, -4.0),
        Vec3::new(1.0, -1.0, -4.0),
        Vec3::new(1.0, 1.0, -4.0),
        Vec3::new(-1.0, 1.0, -4.0),
        0,
    ));
    scene.spheres.push(Sphere {
        center: Vec3::new(3.0, 0.0, 0.0),
        radius: 0.5,
        material: 0,
    });
    scene.planes.push(Plane {
        point: Vec3::new(0.0, -2.0, 0.0),
        normal: Vec3::Y,
        material: 0,
    });
    scene.prepare();
    scene
}

/// Closed forms to 1e-12 relative: the sphere's near root, the quad at z = −4, the plane.
#[test]
fn the_reference_matches_closed_forms() {
    let scene = mixed_scene();
    let reference = Reference::new(&scene);
    let sphere_ray = Ray::new(Vec3::new(3.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -2.0));
    let hit = reference.closest(&sphere_ray).expect("sphere");
    // Units of |V| = 2: the near side at z = 0.5 is 4.5 away, t = 2.25.
    assert!((hit.t - 2.25).abs() <= 1e-12 * 2.25, "t = {}", hit.t);
    assert_eq!(
        reference.prim_ref(hit.prim),
        raio::scene::PrimRef::Sphere(0)
    );

    let quad_ray = Ray::new(Vec3::new(0.25, 0.5, 0.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = reference.closest(&quad_ray).expect("quad");
    assert!((hit.t - 4.0).abs() <= 1e-12 * 4.0);
    let bary_sum: f64 = hit.bary.iter().sum();
    assert!((bary_sum - 1.0).abs() <= 1e-12 && hit.bary.iter().all(|&b| b >= 0.0));

    let plane_ray = Ray::new(Vec3::new(0.0, 3.0, 10.0), Vec3::new(0.0, -1.0, 0.0));
    let hit = reference.closest(&plane_ray).expect("plane");
    assert!((hit.t - 5.0).abs() <= 1e-12 * 5.0);

    // The interval is honoured, and shadow queries agree with closest hits.
    let short = Ray {
        t_max: 3.9,
        ..quad_ray
    };
    assert!(reference.closest(&short).is_none() && !reference.any_hit(&short));
    assert!(reference.any_hit(&quad_ray));
    let invalid = Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Z);
    assert!(reference.closest(&invalid).is_none() && !reference.any_hit(&invalid));
}

/// Every primitive id names the same primitive in the BVH and in the reference, and both find
/// the same primitive for rays aimed at the middle of each triangle.
#[test]
fn the_reference_numbers_primitives_as_the_bvh_does() {
    let scene = mixed_scene();
    let accel = Accel::build(&scene, BuildPreset::default());
    let reference = Reference::new(&scene);
    let count = (scene.triangle_count() + scene.spheres.len() + scene.planes.len()) as u32;
    for prim in 0..count {
        assert_eq!(accel.prim_ref(prim), Visibility::prim_ref(&reference, prim));
    }
    let origin = Vec3::new(0.0, 0.0, 6.0);
    let (mut agreed, mut ties) = (0, 0);
    for mesh in &scene.meshes {
        for t in &mesh.triangles {
            let centre = t.iter().map(|&i| mesh.positions[i as usize]).sum::<Vec3>() / 3.0;
            let ray = Ray::new(origin, centre - origin);
            let (fast, exact) = (accel.intersect(&ray), reference.closest(&ray));
            assert_eq!(fast.is_some(), exact.is_some());
            if let (Some(f), Some(e)) = (fast, exact) {
                // Either triangle of a shared edge is right for a ray through that edge: the two
                // may only differ where the BVH's hit is an exact tie at the same f32 t.
                if f.prim != e.prim {
                    assert_eq!(f64::from(f.t), f64::from(e.t as f32), "{f:?} vs {e:?}");
                    assert!(f.bary.contains(&0.0), "{f:?} is not on an edge");
                    ties += 1;
                }
                assert!((f64::from(f.t) - e.t).abs() <= 1e-6 * e.t);
                agreed += 1;
            }
        }
    }
    assert!(agreed > 20, "only {agreed} rays compared");
    assert!(ties * 10 <= agreed, "{ties} edge ties of {agreed}");
}

/// The default scene at 480×270, every pixel centre: no hit/miss disagreement, |Δt|/t at most
/// 1e-6 at the 99.9th percentile and 1e-5 at worst, at most 0.1% of shadow rays disagreeing;
/// the 1-spp image through the reference within mean FLIP 1e-3 of the BVH's.
#[test]
fn the_f32_bvh_agrees_with_the_f64_reference_on_the_default_scene() {
    let scene = builtin::default_scene();
    let accel = Accel::build(&scene, BuildPreset::default());
    let reference = Reference::new(&scene);
    let camera = Camera::new(&scene.cameras[0], 480, 270);
    let report = measure(&scene, &accel, &reference, &camera, 480 * 270);
    println!("{report:#?}");
    assert_eq!(report.camera_rays, 480 * 270);
    assert_eq!(report.hit_mismatch, 0);
    assert!(report.relative_t_error.p999 <= 1e-6);
    assert!(report.relative_t_error.max <= 1e-5);
    assert!(report.shadow_mismatch * 1000 <= report.shadow_rays);

    let options = RenderOptions::default();
    let (fast, _) = render(&scene, &accel, &camera, &options).unwrap();
    let (exact, _) = render_with(&scene, &reference, &camera, &options).unwrap();
    let error = compare(&fast, &exact).unwrap();
    println!("image: {error:?}");
    assert!(error.mean_flip <= 1e-3, "mean FLIP {}", error.mean_flip);
}
