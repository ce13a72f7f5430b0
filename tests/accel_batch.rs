//! The batch queries (packets of camera rays, interleaved incoherent rays) give exactly the
//! answers of the one-ray queries, hit for hit and bit for bit, whatever mix of rays they get.

mod common;

use common::{mixed_scene, orthographic_camera, perspective_camera};
use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::sampler::PixelRng;
use raio::scene::Hit;
use raio::scene::{Plane, Scene};

/// Camera rays row by row, from pixel `skip` on (as a chunk of a longer stream starts).
fn camera_rows(camera: &Camera, skip: usize) -> Vec<Ray> {
    let (w, h) = (camera.width, camera.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .skip(skip)
        .map(|(x, y)| camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5))
        .collect()
}

/// Camera rays in 4x4 pixel blocks (as the renderer orders them), then in rows.
fn camera_rays(camera: &Camera) -> Vec<Ray> {
    let (w, h) = (camera.width, camera.height);
    let mut rays = Vec::new();
    for by in (0..h).step_by(4) {
        for bx in (0..w).step_by(4) {
            for y in by..(by + 4).min(h) {
                for x in bx..(bx + 4).min(w) {
                    rays.push(camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5));
                }
            }
        }
    }
    for y in 0..h {
        for x in 0..w {
            rays.push(camera.ray(f64::from(x) + 0.25, f64::from(y) + 0.75));
        }
    }
    rays
}

/// Rays from seeded points in a box towards seeded directions, with some invalid ones.
fn incoherent_rays(count: usize) -> Vec<Ray> {
    let mut rng = PixelRng::new(11, 3, 4);
    let mut next = || rng.next_f32() * 2.0 - 1.0;
    let mut rays: Vec<Ray> = (0..count)
        .map(|_| {
            let origin = Vec3::new(next(), next(), next()) * 2.5;
            let dir = Vec3::new(next(), next(), next());
            let mut ray = Ray::new(origin, dir);
            ray.t_max = 1.0 + 4.0 * next().abs();
            ray
        })
        .collect();
    rays[7].dir = Vec3::ZERO;
    rays[100].origin.x = f32::NAN;
    rays[333].t_min = rays[333].t_max;
    rays
}

fn same(a: Option<Hit>, b: Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            a.prim == b.prim
                && a.t.to_bits() == b.t.to_bits()
                && a.bary.map(f32::to_bits) == b.bary.map(f32::to_bits)
        }
        _ => false,
    }
}

fn check(accel: &Accel, rays: &[Ray]) -> usize {
    let mut hits = vec![None; rays.len()];
    accel.intersect_batch(rays, &mut hits);
    let mut streamed = vec![None; rays.len()];
    accel.intersect_stream(rays, &mut streamed);
    let mut blocked = vec![false; rays.len()];
    accel.occluded_batch(rays, &mut blocked);
    for (i, ray) in rays.iter().enumerate() {
        let single = accel.intersect(ray);
        assert!(
            same(hits[i], single),
            "ray {i} {ray:?}: batch {:?}, single {single:?}",
            hits[i]
        );
        assert!(
            same(streamed[i], single),
            "ray {i} {ray:?}: stream {:?}, single {single:?}",
            streamed[i]
        );
        assert_eq!(blocked[i], accel.occluded(ray), "ray {i} {ray:?}: occluded");
    }
    hits.iter().filter(|h| h.is_some()).count()
}

#[test]
fn batches_answer_as_single_rays_do() {
    let scene = mixed_scene();
    for preset in BuildPreset::ALL {
        let accel = Accel::build(&scene, preset);
        // Straight down the axes too, so that packets straddle direction-sign boundaries.
        let cameras = [
            perspective_camera(Vec3::new(0.3, 0.8, 5.0), Vec3::ZERO, 50.0),
            perspective_camera(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, 90.0),
            perspective_camera(Vec3::new(4.0, 4.0, 0.0), Vec3::ZERO, 70.0),
            orthographic_camera(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, 4.0),
        ];
        for spec in &cameras {
            let camera = Camera::new(spec, 61, 47);
            let hits = check(&accel, &camera_rays(&camera));
            assert!(hits > 1000, "the camera sees the scene: {hits} hits");
            // Rows alone, 61 pixels long (four-pixel bundles leave a column out), the first
            // row partial: the stream query's bundles, and what it traces around them.
            let hits = check(&accel, &camera_rows(&camera, 25));
            assert!(hits > 500, "the camera sees the scene: {hits} hits");
            // One ray from elsewhere, past the rows the stream query reads to find the row
            // length: its bundle is traced ray by ray, and the others still as bundles.
            let mut moved = camera_rows(&camera, 25);
            let k = moved.len() / 2;
            moved[k].origin += Vec3::new(0.5, -0.25, 0.1);
            check(&accel, &moved);
        }
        let hits = check(&accel, &incoherent_rays(5000));
        assert!(hits > 1000, "the rays meet the scene: {hits} hits");
    }
}

#[test]
fn small_batches_answer_as_single_rays_do() {
    // Fewer rays on an axis than the stream keeps in flight are walked one after another by a
    // single traversal state; from 16 on they are interleaved. Both must give the single-ray hits.
    let scene = mixed_scene();
    let accel = Accel::build(&scene, BuildPreset::default());
    // Ray 7 has no direction, so the short batches hold an invalid ray too.
    let rays = incoherent_rays(400);
    let mut hits = 0;
    for n in 1..=60 {
        hits += check(&accel, &rays[..n]);
    }
    assert!(
        hits > 300,
        "the rays meet the scene: {hits} hits over all prefixes"
    );
}

#[test]
fn empty_scenes_and_empty_batches() {
    let mut scene = Scene::default();
    let accel = Accel::build(&scene, BuildPreset::default());
    let rays = incoherent_rays(400);
    assert_eq!(check(&accel, &rays), 0);
    check(&accel, &[]);
    // Only a plane: no BVH at all.
    scene.planes.push(Plane {
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: 0,
    });
    let accel = Accel::build(&scene, BuildPreset::default());
    assert!(check(&accel, &rays) > 0);
}
