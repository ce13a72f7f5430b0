//! Every kernel set the CPU runs (`RAIO_SIMD=portable`, `avx2`, `avx512`) in one process: the
//! same hits, bit for bit, on the 100k knot's camera rays (packets), incoherent rays (the interleaved
//! stream with prefetch) and shadow rays; renders whose bytes equal between 1 and 2 threads on
//! each path, and whose mean FLIP between the paths is at most 1e-5; and the eight-wide node
//! step's twins, the same bits on random and adversarial inputs, never culling a box the exact
//! ray enters.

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
use raio::simd::{Kernels, Planes8, SlabRay};

/// Every kernel set this CPU runs, the portable one first; on a CPU without AVX2 only the
/// portable kernels (said on stderr).
fn every() -> Vec<Kernels> {
    let all = Kernels::available();
    if all.len() == 1 {
        eprintln!("note: this CPU has no AVX2; only the portable kernels are checked");
    }
    println!(
        "kernels: {}",
        all.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
    );
    all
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
        let answers: Vec<_> = every()
            .into_iter()
            .map(|kernels| {
                accel.set_kernels(kernels);
                (kernels.name(), cast(&accel, rays))
            })
            .collect();
        let hit = answers[0].1.0.iter().filter(|h| h.is_some()).count();
        assert!(
            hit > rays.len() / 5,
            "{what} rays hit the knot: {hit} of {}",
            rays.len()
        );
        for (name, answer) in &answers[1..] {
            let diff = differing(&answers[0].1, answer);
            println!(
                "{what}, {name}: {hit} of {} rays hit, {diff} differ",
                rays.len()
            );
            // The kernels compute the same operations in the same order: not even a
            // shared-edge tie may go the other way.
            assert_eq!(diff, 0, "{what} rays answered differently by {name}");
        }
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
        let films: Vec<Film> = every()
            .into_iter()
            .map(|kernels| {
                let one = render_with(scene, kernels, 1, *spp);
                let two = render_with(scene, kernels, 2, *spp);
                assert_eq!(
                    one.to_srgb8(),
                    two.to_srgb8(),
                    "{name}, {}: 1 and 2 threads",
                    kernels.name()
                );
                one
            })
            .collect();
        for other in &films[1..] {
            let flip = image_difference(&films[0], other).unwrap().mean_flip;
            println!("{name}: mean FLIP between the kernels {flip:e}");
            assert!(flip <= 1e-5, "{name}: mean FLIP {flip}");
            assert_eq!(films[0].color, other.color, "{name}: the same colours");
        }
    }
}

/// Plane values that break naive slab tests: infinities, NaN, signed zeros, the origin itself.
const ODD: [f32; 8] = [
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    0.0,
    -0.0,
    1e30,
    -1e-30,
    0.5,
];

/// An eight-wide node test's inputs: planes, children, ray and far bound. With `odd`, most
/// values come from [`ODD`] or equal the ray's origin (rays on a slab plane), and directions
/// are zero, tiny, huge or infinite.
fn enter8_inputs(rng: &mut PixelRng, odd: bool) -> (Planes8, [u32; 8], SlabRay, f32) {
    let mut unit = || rng.next_f32();
    let origin: [f32; 3] = std::array::from_fn(|_| 4.0 * unit() - 2.0);
    let pick = |regular: f32, o: f32, u: f32| match (odd, (u * 10.0) as usize) {
        (true, 0..=3) => ODD[(u * 80.0) as usize % 8],
        (true, 4 | 5) => o,
        _ => regular,
    };
    let planes: Planes8 = std::array::from_fn(|row| {
        std::array::from_fn(|_| {
            let (regular, u) = (3.0 * unit() - 1.5, unit());
            pick(regular, origin[row / 2], u)
        })
    });
    let inv_dir: [f32; 3] = std::array::from_fn(|_| {
        let (d, u) = (2.0 * unit() - 1.0, unit());
        let d = if odd && u < 0.3 {
            [0.0, -0.0, 1e-38, f32::INFINITY, -f32::INFINITY, 1e30][(u * 20.0) as usize]
        } else {
            d
        };
        1.0 / d
    });
    let children = std::array::from_fn(|k| 100 + k as u32);
    let t_min = if odd && unit() < 0.2 { -0.0 } else { unit() };
    let t_far = if odd && unit() < 0.2 {
        ODD[(unit() * 8.0) as usize % 8]
    } else {
        0.5 + 4.0 * unit()
    };
    (
        planes,
        children,
        SlabRay::new(origin, inv_dir, t_min),
        t_far,
    )
}

/// Whether the exact (f64) ray from `o` along 1/`inv` meets box `lane` over [t_min, t_far].
fn enters_exactly(planes: &Planes8, lane: usize, o: [f32; 3], inv: [f32; 3], t: [f32; 2]) -> bool {
    let (mut near, mut far) = (f64::from(t[0]), f64::from(t[1]));
    for axis in 0..3 {
        let (lo, hi) = (planes[2 * axis][lane], planes[2 * axis + 1][lane]);
        let (o, d) = (f64::from(o[axis]), 1.0 / f64::from(inv[axis]));
        // The t where lo ≤ o + t·d ≤ hi (none where lo > hi).
        let (a, b) = ((f64::from(lo) - o) / d, (f64::from(hi) - o) / d);
        let (enter, leave) = if d > 0.0 { (a, b) } else { (b, a) };
        near = near.max(enter);
        far = far.min(leave);
    }
    near <= far
}

#[test]
fn the_eight_wide_node_step_gives_the_same_bits_in_every_kernel() {
    let kernels = every();
    let portable = Kernels::Portable;
    let mut rng = PixelRng::new(3, 1, 4);
    let (mut entered, mut odd_nan) = (0, 0);
    for case in 0..200_000 {
        let odd = case % 2 == 1;
        let (planes, children, ray, t_far) = enter8_inputs(&mut rng, odd);
        let scale = 1.0 + 4.0 * raio::geometry::robust::gamma(3);
        let node = (&planes, &children);
        let enter = |kernels: Kernels, shortcut: bool| {
            let (mut keys, mut refs) = ([1; 8], [2; 8]);
            let out = (&mut keys, &mut refs);
            let mask = if shortcut {
                kernels.enter8::<true>(node, &ray, t_far, scale, out)
            } else {
                kernels.enter8::<false>(node, &ray, t_far, scale, out)
            };
            (mask, keys, refs)
        };
        let (a, short_a) = (enter(portable, false), enter(portable, true));
        for &other in &kernels[1..] {
            let name = other.name();
            let b = enter(other, false);
            assert_eq!(a, b, "case {case}, {name}: {planes:?} {ray:?} {t_far}");
            let short_b = enter(other, true);
            assert_eq!(
                short_a, short_b,
                "case {case}, {name}, shortcut: {planes:?} {ray:?} {t_far}"
            );
        }
        // The keys: descending, the entered lanes' first, each naming its own child.
        let (mask, keys, refs) = a;
        let n = mask.count_ones() as usize;
        entered += n;
        odd_nan += usize::from(odd && planes.iter().flatten().any(|p| p.is_nan()) && n > 0);
        // With the shortcut, one child or none is taken from the mask and nothing is written.
        let untouched = (mask, [1; 8], [2; 8]);
        assert_eq!(short_a, if n < 2 { untouched } else { a }, "{a:?}");
        assert!(keys.windows(2).all(|w| w[0] >= w[1]), "{a:?}");
        let mut lanes: Vec<u32> = keys[..n].iter().map(|k| k & 7).collect();
        lanes.sort_unstable();
        let wanted: Vec<u32> = (0..8).filter(|l| mask >> l & 1 != 0).collect();
        assert_eq!(lanes, wanted, "{a:?}");
        for (k, &key) in keys.iter().enumerate() {
            assert_eq!(refs[k], children[(key & 7) as usize]);
        }
    }
    println!("{entered} boxes entered, {odd_nan} entered with a NaN plane");
    assert!(entered > 100_000 && odd_nan > 1_000);
}

#[test]
fn the_eight_wide_node_test_never_culls_a_box_the_exact_ray_enters() {
    let mut rng = PixelRng::new(2, 7, 1);
    let mut checked = 0;
    let kernels = every();
    for _ in 0..100_000 {
        let (mut planes, children, _, t_far) = enter8_inputs(&mut rng, false);
        // Boxes, not inverted ones (which no ray enters).
        for pair in planes.chunks_exact_mut(2) {
            let [lo, hi] = pair else { unreachable!() };
            for (lo, hi) in lo.iter_mut().zip(hi.iter_mut()) {
                (*lo, *hi) = (lo.min(*hi), lo.max(*hi));
            }
        }
        // A ray the f64 test can follow: finite planes, origin and direction.
        let mut unit = || rng.next_f32();
        let origin: [f32; 3] = std::array::from_fn(|_| 4.0 * unit() - 2.0);
        let inv: [f32; 3] = std::array::from_fn(|_| 1.0 / (2.0 * unit() - 1.0));
        let ray = SlabRay::new(origin, inv, 0.0);
        let scale = 1.0 + 4.0 * raio::geometry::robust::gamma(3);
        for &kernels in &kernels {
            let out = (&mut [0; 8], &mut [0; 8]);
            let found = kernels.enter8::<false>((&planes, &children), &ray, t_far, scale, out);
            for lane in 0..8 {
                if enters_exactly(&planes, lane, origin, inv, [0.0, t_far]) {
                    checked += 1;
                    let name = kernels.name();
                    assert!(
                        found >> lane & 1 != 0,
                        "{name}: lane {lane} culled: {planes:?}"
                    );
                }
            }
        }
    }
    assert!(checked > 10_000, "{checked} entered boxes checked");
}
