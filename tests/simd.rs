//! Both kernel sets (`RAIO_SIMD=portable` and the CPU's best, `auto`) in one process: the same
//! hits, bit for bit, on the 100k knot's camera rays (packets), incoherent rays (the interleaved
//! stream with prefetch) and shadow rays; renders whose bytes equal between 1 and 2 threads on
//! each path, and whose mean FLIP between the paths is at most 1e-5.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::film::Film;
use raio::geometry::ray::Ray;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::measure::image_metrics::image_difference;
use raio::sampler::PixelRng;
use raio::scene::{Hit, Scene, builtin};
use raio::simd::Kernels;

/// Both kernel sets; on a CPU without AVX2 both are the portable ones (said on stderr).
fn both() -> [Kernels; 2] {
    let best = Kernels::detect();
    if best == Kernels::Portable {
        eprintln!("note: this CPU has no AVX2; both paths are the portable kernels");
    }
    [Kernels::Portable, best]
}

/// Rays with origins uniform in a box and directions uniform on the sphere.
fn incoherent_rays(lo: Vec3, hi: Vec3, n: usize) -> Vec<Ray> {
    let mut rng = PixelRng::new(11, 12, 13);
    let mut unit = || rng.next_f32();
    (0..n)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(unit(), unit(), unit());
            let z = 2.0 * unit() - 1.0;
            let phi = std::f32::consts::TAU * unit();
            let r = (1.0 - z * z).max(0.0).sqrt();
            Ray::new(o, Vec3::new(r * phi.cos(), r * phi.sin(), z))
        })
        .collect()
}

/// Closest hits of `rays` through the batch query, and their any-hit answers.
fn cast(accel: &Accel, rays: &[Ray]) -> (Vec<Option<Hit>>, Vec<bool>) {
    let mut hits = vec![None; rays.len()];
    let mut blocked = vec![false; rays.len()];
    for ((r, h), b) in rays
        .chunks(4096)
        .zip(hits.chunks_mut(4096))
        .zip(blocked.chunks_mut(4096))
    {
        accel.intersect_batch(r, h);
        accel.occluded_batch(r, b);
    }
    (hits, blocked)
}

/// Rays whose answers differ between two casts, bit for bit (t, primitive, barycentrics).
fn differing(a: &(Vec<Option<Hit>>, Vec<bool>), b: &(Vec<Option<Hit>>, Vec<bool>)) -> usize {
    let closest = a.0.iter().zip(&b.0).filter(|(x, y)| {
        x.map(|h| (h.t.to_bits(), h.prim, h.bary.map(f32::to_bits)))
            != y.map(|h| (h.t.to_bits(), h.prim, h.bary.map(f32::to_bits)))
    });
    closest.count() + a.1.iter().zip(&b.1).filter(|(x, y)| x != y).count()
}

#[test]
fn both_kernels_find_the_same_hits_on_the_knot() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = common::knot::generate_knot(dir.path(), "100k") else {
        return;
    };
    let scene = Scene::load(&path).expect("the knot loads");
    let mut accel = Accel::build(&scene, BuildPreset::default());
    let camera = Camera::new(scene.cameras.first().expect("its camera"), 640, 360);
    let primary: Vec<Ray> = (0..360u32)
        .flat_map(|y| (0..640u32).map(move |x| (x, y)))
        .map(|(x, y)| camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5))
        .collect();
    let bounds = scene.bounds();
    let incoherent = incoherent_rays(bounds.min, bounds.max, 200_000);
    for (what, rays) in [("camera", &primary), ("incoherent", &incoherent)] {
        let answers = both().map(|kernels| {
            accel.set_kernels(kernels);
            cast(&accel, rays)
        });
        let hit = answers[0].0.iter().filter(|h| h.is_some()).count();
        let diff = differing(&answers[0], &answers[1]);
        println!("{what}: {hit} of {} rays hit, {diff} differ", rays.len());
        assert!(
            hit > rays.len() / 5,
            "{what} rays hit the knot: {hit} of {}",
            rays.len()
        );
        // The kernels compute the same operations in the same order: not even a shared-edge
        // tie may go the other way.
        assert_eq!(diff, 0, "{what} rays answered differently");
    }
    // The comparison itself sees a single changed answer.
    let mut changed = cast(&accel, &incoherent);
    let first = changed.0.iter().position(Option::is_some).unwrap();
    changed.0[first].as_mut().unwrap().t =
        f32::from_bits(changed.0[first].unwrap().t.to_bits() + 1);
    assert_eq!(differing(&cast(&accel, &incoherent), &changed), 1);
}

/// A render of `scene` with `kernels` on `threads` threads.
fn render_with(scene: &Scene, kernels: Kernels, threads: usize, spp: u32) -> Film {
    let mut accel = Accel::build(scene, BuildPreset::default());
    accel.set_kernels(kernels);
    let camera = Camera::new(scene.cameras.first().expect("a camera"), 320, 180);
    let options = RenderOptions {
        threads,
        spp,
        ..RenderOptions::default()
    };
    render(scene, &accel, &camera, &options)
        .expect("it renders")
        .0
}

#[test]
fn renders_do_not_depend_on_the_threads_or_the_kernels() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenes = vec![("default", builtin::default_scene(), 4)];
    let spheres = Scene::load(std::path::Path::new("scenes/spheres.toml")).expect("spheres");
    scenes.push(("spheres", spheres, 2));
    if let Some(path) = common::knot::generate_knot(dir.path(), "100k") {
        scenes.push(("knot", Scene::load(&path).expect("the knot loads"), 1));
    }
    for (name, scene, spp) in &scenes {
        let films = both().map(|kernels| {
            let one = render_with(scene, kernels, 1, *spp);
            let two = render_with(scene, kernels, 2, *spp);
            assert_eq!(
                one.to_srgb8(),
                two.to_srgb8(),
                "{name}, {}: 1 and 2 threads",
                kernels.name()
            );
            one
        });
        let flip = image_difference(&films[0], &films[1]).unwrap().mean_flip;
        println!("{name}: mean FLIP between the kernels {flip:e}");
        assert!(flip <= 1e-5, "{name}: mean FLIP {flip}");
        assert_eq!(films[0].color, films[1].color, "{name}: the same colours");
    }
}
