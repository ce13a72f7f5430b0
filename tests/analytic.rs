//! Rendered pixels against closed-form answers: a Lambert sphere under a point light, a point in
//! the shadow of an occluder, a mirror image, and the lecture's perspective example.

mod common;

use common::*;
use glam::{DVec3, Vec3, Vec4};
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::camera::projection::onto_plane_z;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::Attenuation;
use raio::material::Material;
use raio::scene::{Plane, Scene, Sphere};

fn render_scene(scene: &Scene, camera: &Camera) -> raio::film::Film {
    let accel = Accel::build(scene, BuildPreset::default());
    render(scene, &accel, camera, &RenderOptions::default())
        .expect("render")
        .0
}

/// f64 ray/sphere: the nearest t > 0.
fn sphere_hit(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    let f = o - c;
    let b = f.dot(d);
    let disc = b * b - d.dot(d) * (f.dot(f) - r * r);
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / d.dot(d);
    (t > 0.0).then_some(t)
}

#[test]
fn lambert_sphere_matches_the_formula() {
    let kd = Vec3::new(0.8, 0.6, 0.4) / std::f32::consts::PI;
    let light_pos = Vec3::new(2.0, 3.0, 4.0);
    let intensity = Vec3::splat(10.0);
    let mut scene = Scene::default();
    scene.materials.push(lambert(kd));
    scene.spheres.push(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
        material: 0,
    });
    scene.lights.push(point_light(light_pos, intensity));
    scene.settings.attenuation = Attenuation::InverseSquare;
    scene.settings.ambient = Vec3::ZERO;
    let spec = perspective_camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0);
    let camera = Camera::new(&spec, 96, 96);
    let film = render_scene(&scene, &camera);

    let (mut lit, mut checked, mut worst) = (0, 0, 0.0f64);
    for j in 0..96 {
        for i in 0..96 {
            let ray = camera.ray(i as f64 + 0.5, j as f64 + 0.5);
            let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
            let got = film.pixel(i, j).as_dvec3();
            let Some(t) = sphere_hit(o, d, DVec3::ZERO, 1.0) else {
                assert_eq!(got, DVec3::ZERO, "pixel ({i},{j}) should miss");
                continue;
            };
            let p = o + t * d;
            let n = p.normalize();
            let to_light = light_pos.as_dvec3() - p;
            let l = to_light.normalize();
            let expected = kd.as_dvec3() * intensity.as_dvec3() * n.dot(l).max(0.0)
                / to_light.length_squared();
            checked += 1;
            if expected.max_element() < 1e-3 {
                // Near the terminator a relative error means nothing; the absolute one is tiny.
                assert!((got - expected).abs().max_element() < 1e-5, "({i},{j})");
                continue;
            }
            lit += 1;
            let rel = ((got - expected).abs() / expected).max_element();
            worst = worst.max(rel);
        }
    }
    println!("checked {checked} sphere pixels, {lit} lit; worst relative error {worst:.2e}");
    assert!(lit > 1500, "too few lit pixels: {lit}");
    assert!(worst <= 1e-4, "worst relative error {worst}");
}

#[test]
fn a_point_behind_an_occluder_gets_only_ambient() {
    let mut scene = Scene::default();
    let mut floor = lambert(Vec3::splat(0.5));
    floor.ambient = Vec3::splat(0.3);
    scene.materials.push(floor);
    scene.materials.push(lambert(Vec3::splat(0.5)));
    scene.meshes.push(quad(
        Vec3::new(-10.0, 0.0, 10.0),
        Vec3::new(10.0, 0.0, 10.0),
        Vec3::new(10.0, 0.0, -10.0),
        Vec3::new(-10.0, 0.0, -10.0),
        0,
    ));
    // A sphere hanging straight between the light and the floor's centre.
    scene.spheres.push(Sphere {
        center: Vec3::new(0.0, 2.0, 0.0),
        radius: 0.5,
        material: 1,
    });
    scene
        .lights
        .push(point_light(Vec3::new(0.0, 4.0, 0.0), Vec3::splat(8.0)));
    scene.settings.ambient = Vec3::splat(0.2);
    scene.settings.attenuation = Attenuation::Lecture { k: 1.0 };
    scene.prepare();
    // Orthographic, straight down: pixel centres map to floor points exactly.
    let spec = orthographic_camera(Vec3::new(0.0, 10.0, 0.0), Vec3::ZERO, 8.0);
    let mut spec = spec;
    spec.world_from_camera = raio::camera::look_at(Vec3::new(0.0, 10.0, 0.0), Vec3::ZERO, Vec3::Z);
    let camera = Camera::new(&spec, 64, 64);
    let film = render_scene(&scene, &camera);
    let ambient_only = 0.2 * 0.3;
    // The floor just outside the sphere's silhouette but inside its shadow: the shadow of a
    // radius-0.5 sphere at height 2 from a light at height 4 has radius 0.5·4/√(2²−0.5²) ≈ 1.03.
    let shadowed = [(0.8f32, 0.0f32), (-0.7, 0.5), (0.0, -0.9)];
    for (x, z) in shadowed {
        let ray_hits_floor_at = |i: u32, j: u32| {
            let r = camera.ray(i as f64 + 0.5, j as f64 + 0.5);
            r.at((r.origin.y) / -r.dir.y)
        };
        let (i, j) = (0..64u32)
            .flat_map(|j| (0..64u32).map(move |i| (i, j)))
            .min_by(|a, b| {
                let pa = ray_hits_floor_at(a.0, a.1);
                let pb = ray_hits_floor_at(b.0, b.1);
                let da = (pa.x - x).hypot(pa.z - z);
                let db = (pb.x - x).hypot(pb.z - z);
                da.total_cmp(&db)
            })
            .unwrap();
        let got = film.pixel(i, j);
        assert!(
            (got - Vec3::splat(ambient_only)).abs().max_element() < 1e-6,
            "floor point ({x},{z}) at pixel ({i},{j}) should be ambient only, got {got}"
        );
    }
    // A lit point far from the shadow is brighter than ambient by exactly the lecture's term.
    let corner = camera.ray(2.5, 2.5);
    let p = corner.at(corner.origin.y / -corner.dir.y);
    let to_light = Vec3::new(0.0, 4.0, 0.0) - p;
    let viewer_distance = (p - corner.origin).length();
    let expected = ambient_only + 8.0 / (viewer_distance + 1.0) * 0.5 * to_light.normalize().y;
    let got = film.pixel(2, 2).x;
    assert!(
        (got - expected).abs() / expected < 1e-4,
        "lit {got} vs {expected}"
    );
}

#[test]
fn a_mirror_shows_an_object_at_its_mirrored_position() {
    let mut scene = Scene::default();
    // Material 0: a perfect mirror with no colour of its own.
    scene.materials.push(Material {
        name: "mirror".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        reflectivity: Vec3::ONE,
        ..Material::default()
    });
    // Material 1: a constant red (ambient only).
    scene.materials.push(Material {
        name: "red".into(),
        ambient: Vec3::new(1.0, 0.0, 0.0),
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        ..Material::default()
    });
    scene.planes.push(Plane {
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: 0,
    });
    let center = Vec3::new(0.3, 1.0, -0.5);
    scene.spheres.push(Sphere {
        center,
        radius: 0.6,
        material: 1,
    });
    scene.settings.ambient = Vec3::ONE;
    scene.settings.background = Vec3::new(0.0, 0.0, 0.25);
    let spec = perspective_camera(Vec3::new(0.0, 1.5, 6.0), Vec3::new(0.0, 0.0, 0.0), 45.0);
    let camera = Camera::new(&spec, 80, 80);
    let film = render_scene(&scene, &camera);
    let mirrored = DVec3::new(center.x as f64, -(center.y as f64), center.z as f64);
    let (mut reflected_pixels, mut wrong) = (0, Vec::new());
    for j in 0..80 {
        for i in 0..80 {
            let ray = camera.ray(i as f64 + 0.5, j as f64 + 0.5);
            let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
            let direct = sphere_hit(o, d, center.as_dvec3(), 0.6);
            let plane_t = (d.y < 0.0).then(|| -o.y / d.y);
            // The mirror image: the ray continued through the plane sees the mirrored sphere.
            let via_mirror =
                sphere_hit(o, d, mirrored, 0.6).filter(|&t| plane_t.is_some_and(|pt| t > pt));
            let expected = if direct.is_some() || via_mirror.is_some() {
                Vec3::new(1.0, 0.0, 0.0)
            } else {
                Vec3::new(0.0, 0.0, 0.25)
            };
            if direct.is_none() && via_mirror.is_some() {
                reflected_pixels += 1;
            }
            if (film.pixel(i, j) - expected).abs().max_element() > 1e-6 {
                wrong.push((i, j));
            }
        }
    }
    println!(
        "{reflected_pixels} pixels show the reflection; {} disagree",
        wrong.len()
    );
    assert!(reflected_pixels > 100, "the reflection should be visible");
    assert!(
        wrong.is_empty(),
        "pixels that disagree with the mirror image: {wrong:?}"
    );
}

#[test]
fn the_lectures_perspective_example() {
    // SPEC §2: plane z = 20, eye at the origin.
    let m = onto_plane_z(20.0);
    let points = [
        (40.0, 60.0, 40.0, 20.0, 30.0),
        (20.0, 20.0, 10.0, 40.0, 40.0),
        (60.0, 30.0, 15.0, 80.0, 40.0),
        (20.0, 40.0, 60.0, 6.67, 13.33),
        (70.0, 40.0, 70.0, 20.0, 11.43),
    ];
    for (x, y, z, xp, yp) in points {
        let clip = m * Vec4::new(x, y, z, 1.0);
        let projected = clip.truncate() / clip.w;
        // The lecture rounds to two decimals; the definition x' = x·d/z holds to f32 precision.
        assert!(
            (projected.x - xp).abs() < 0.005 + 1e-4,
            "{x},{y},{z}: x' = {}",
            projected.x
        );
        assert!(
            (projected.y - yp).abs() < 0.005 + 1e-4,
            "{x},{y},{z}: y' = {}",
            projected.y
        );
        assert!((projected.x - x * 20.0 / z).abs() < 1e-5 * projected.x.abs());
        assert!(
            (projected.z - 20.0).abs() < 1e-4,
            "the projected point lies on z = 20"
        );
    }
}
