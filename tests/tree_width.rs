//! The eight-wide tree (`TreeWidth::Eight`, the default) answers every query as the
//! four-wide one does, bit for bit (the closest hit's t, primitive and barycentrics; every hit;
//! occlusion), one ray at a time, as interleaved streams and as packets, with every kernel set the CPU runs:
//! on meshes with spheres and a plane, on 400 instances, on the 100k knot, and after a refit;
//! and renders give the same bytes.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset, TreeWidth};
use raio::camera::Camera;
use raio::geometry::ray::Ray;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::scene::{Hit, Scene, builtin};
use raio::simd::Kernels;

/// Every answer for `rays`: batch, stream and single closest hits as bits, then every hit of
/// the first 2,000 rays (each ray's list ended by a `None`); batch and single occlusion.
type Answers = (Vec<Option<(u32, u32, [u32; 3])>>, Vec<bool>);

fn answers(accel: &Accel, rays: &[Ray]) -> Answers {
    let bits = |h: Option<Hit>| h.map(|h| (h.t.to_bits(), h.prim, h.bary.map(f32::to_bits)));
    let mut hits = vec![None; rays.len()];
    let mut blocked = vec![false; rays.len()];
    accel.intersect_batch(rays, &mut hits);
    accel.occluded_batch(rays, &mut blocked);
    let mut closest: Vec<_> = hits.iter().copied().map(bits).collect();
    accel.intersect_stream(rays, &mut hits);
    closest.extend(hits.into_iter().map(bits));
    closest.extend(rays.iter().map(|r| bits(accel.intersect(r))));
    let mut all = Vec::new();
    for ray in &rays[..rays.len().min(2_000)] {
        accel.intersect_all(ray, &mut all);
        closest.extend(all.iter().map(|&h| bits(Some(h))));
        closest.push(None);
    }
    blocked.extend(rays.iter().map(|r| accel.occluded(r)));
    (closest, blocked)
}

/// Asserts that both widths answer `rays` in `scene` alike with each kernel set; returns the
/// number of closest hits.
fn same_answers(name: &str, scene: &Scene, rays: &[Ray]) -> usize {
    let mut four = Accel::build_width(scene, BuildPreset::default(), TreeWidth::Four);
    let mut eight = Accel::build_width(scene, BuildPreset::default(), TreeWidth::Eight);
    let mut hit = 0;
    for kernels in Kernels::available() {
        four.set_kernels(kernels);
        eight.set_kernels(kernels);
        let (a, b) = (answers(&four, rays), answers(&eight, rays));
        let differ = a.0.iter().zip(&b.0).filter(|(x, y)| x != y).count()
            + a.1.iter().zip(&b.1).filter(|(x, y)| x != y).count();
        hit = a.0.iter().filter(|h| h.is_some()).count();
        let shadowed = a.1.iter().filter(|&&b| b).count();
        println!(
            "{name}, {}: {hit} hits, {shadowed} occluded, {differ} differ",
            kernels.name()
        );
        assert_eq!(differ, 0, "{name}, {}", kernels.name());
    }
    let (four_bytes, eight_bytes) = (four.bvh_bytes(), eight.bvh_bytes());
    println!("{name}: {four_bytes} B four-wide, {eight_bytes} B eight-wide");
    assert!(
        eight_bytes != four_bytes && eight_bytes < four_bytes * 3 / 2,
        "one eight-wide tree, not two"
    );
    hit
}

fn rays(n: usize) -> Vec<Ray> {
    common::random_rays(n, (8, 2, 4))
}

#[test]
fn both_widths_answer_alike_on_meshes_spheres_and_instances() {
    let mixed = common::mixed_scene();
    assert!(same_answers("mixed", &mixed, &rays(40_000)) > 10_000);
    let instanced = Scene::load(std::path::Path::new("scenes/instanced.toml")).expect("loads");
    assert!(!instanced.instances.is_empty());
    let mut shifted = rays(40_000);
    for ray in &mut shifted {
        ray.origin = ray.origin * 2.0 + Vec3::new(0.0, 2.0, 0.0);
    }
    assert!(same_answers("instanced", &instanced, &shifted) > 10_000);
}

#[test]
fn both_widths_answer_alike_on_the_knot() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = common::knot::generate_knot(dir.path(), "100k") else {
        return;
    };
    let scene = Scene::load(&path).expect("the knot loads");
    assert!(same_answers("knot", &scene, &rays(100_000)) > 20_000);
}

#[test]
fn both_widths_answer_alike_after_a_refit() {
    let rest = common::mixed_scene();
    let mut moved = rest.clone();
    for p in &mut moved.meshes[0].positions {
        *p = *p * 1.3 + Vec3::new(0.4, -0.2, 0.1);
    }
    moved.spheres[2].center.y += 0.7;
    let rays = rays(40_000);
    let mut four = Accel::build_width(&rest, BuildPreset::default(), TreeWidth::Four);
    let mut eight = Accel::build_width(&rest, BuildPreset::default(), TreeWidth::Eight);
    let before = answers(&eight, &rays);
    assert!(four.refit(&moved) && eight.refit(&moved));
    let (a, b) = (answers(&four, &rays), answers(&eight, &rays));
    assert!(a == b, "the refitted widths answer alike");
    assert!(b != before, "the refit moved what the rays meet");
}

#[test]
fn renders_are_the_same_bytes_at_both_widths() {
    let spheres = Scene::load(std::path::Path::new("scenes/spheres.toml")).expect("spheres");
    let instanced = Scene::load(std::path::Path::new("scenes/instanced.toml")).expect("loads");
    for (name, scene) in [
        ("default", builtin::default_scene()),
        ("spheres", spheres),
        ("instanced", instanced),
    ] {
        let camera = Camera::new(scene.cameras.first().expect("a camera"), 240, 135);
        let options = RenderOptions {
            spp: 2,
            ..RenderOptions::default()
        };
        let [four, eight] = [TreeWidth::Four, TreeWidth::Eight].map(|width| {
            let accel = Accel::build_width(&scene, BuildPreset::default(), width);
            render(&scene, &accel, &camera, &options)
                .expect("renders")
                .0
                .to_srgb8()
        });
        assert!(four == eight, "{name}: the same bytes");
    }
}
