//! Path mode's shadow rays through alpha BLEND surfaces, filtered in one walk of the tree
//! (`Tracer::blend_transmittance`), on scenes/blend_shade.gltf (a BLEND icosphere of alpha 0.5
//! and a BLEND pane of alpha 0.3 between a point light and a floor), on both tree widths and
//! every kernel set: the walk's light equals the closest-hit loop's on thousands of shadow rays
//! from the floor and the wall, to the light and along a direction; rays aimed through the
//! icosphere's shared vertices and edges and the pane's shared diagonal meet several triangles
//! at once, and are attenuated once for each surface (which counting every triangle met fails);
//! 63 BLEND surfaces pass light and 64 stop it, both ways; a BLEND Bézier patch, whose crossings
//! the walk cannot list, is filtered by the closest-hit loop it falls back to, its rays counted;
//! and a path render of the scene has the same bytes on one and two threads.

mod common;

use std::path::Path;

use common::{accels, relative};
use glam::Vec3;
use raio::geometry::ray::Ray;
use raio::integrator::shade::LightTarget;
use raio::integrator::{RayCounts, Tracer};
use raio::material::{AlphaMode, Material, MetallicRoughness, Model};
use raio::scene::{Mesh, Scene};

/// The scene's alphas (scenes/make_blend.py): the sphere's and the pane's.
const SPHERE_ALPHA: f32 = 0.5;
const PANE_ALPHA: f32 = 0.3;

/// The walk and the loop multiply the same factors in the same order wherever they meet the
/// same surfaces, so they agree to rounding; this bound leaves room for a product of up to a
/// few f32 roundings in another order, and none for a surface counted once more or less (a
/// factor of 0.5 or 0.7).
const BOUND: f32 = 1e-5;

fn scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/blend_shade.gltf");
    Scene::load(&path).expect("scenes/blend_shade.gltf loads")
}

/// The mesh whose material is named `name`.
fn mesh<'a>(scene: &'a Scene, name: &str) -> &'a Mesh {
    let found = scene
        .meshes
        .iter()
        .find(|m| scene.materials[m.material].name == name);
    found.expect("the scene's meshes")
}

/// Shadow rays as path mode makes them: from a grid of points on the floor (y = 0) and on the
/// back wall (z = −2.5), to `light` and, for every seventh, along a fixed direction instead.
fn scene_rays(light: Vec3) -> Vec<(Ray, LightTarget)> {
    let direction = Vec3::new(0.1, 1.0, 0.05).normalize();
    let mut out = Vec::new();
    for (i, j) in (0..72).flat_map(|i| (0..72).map(move |j| (i, j))) {
        let (u, v) = ((i as f32 + 0.5) / 72.0, (j as f32 + 0.5) / 72.0);
        for (p, n) in [
            (Vec3::new(8.0 * u - 4.0, 0.0, 8.0 * v - 4.0), Vec3::Y),
            (Vec3::new(8.0 * u - 4.0, 4.0 * v, -2.5), Vec3::Z),
        ] {
            let (ray, target) = if (i + j) % 7 == 0 {
                let d = if n == Vec3::Y { direction } else { Vec3::Z };
                (Ray::spawn(p, Vec3::ZERO, n, d), LightTarget::Direction(d))
            } else {
                (
                    Ray::spawn_to(p, Vec3::ZERO, n, light),
                    LightTarget::Point(light),
                )
            };
            out.push((ray, target));
        }
    }
    out
}

#[test]
fn the_walk_filters_the_light_as_the_closest_hit_loop_on_every_shadow_ray() {
    let scene = scene();
    let light = scene.lights[0].position;
    let rays = scene_rays(light);
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let (mut worst, mut attenuated, mut blocked) = (0.0f32, 0, 0);
        let (mut walks, mut loops) = (RayCounts::default(), RayCounts::default());
        for (ray, target) in &rays {
            let walk = tracer.blend_transmittance(ray, *target, &mut walks);
            let closest = tracer.blend_transmittance_closest(ray, *target, &mut loops);
            if walk == Vec3::ZERO || closest == Vec3::ZERO {
                assert_eq!(walk, closest, "{name}: one of them blocked {ray:?}");
                blocked += 1;
                continue;
            }
            attenuated += usize::from(closest.x < 1.0);
            worst = worst.max(relative(walk, closest));
        }
        println!(
            "{name}: {} shadow rays, {attenuated} through BLEND surfaces, {blocked} blocked; \
             worst relative difference from the closest-hit loop {worst:.2e} (bound {BOUND:.0e}); \
             rays traced: {} by the walk, {} by the loop",
            rays.len(),
            walks.shadow,
            loops.shadow
        );
        assert!(worst <= BOUND, "{name}: {worst}");
        assert!(
            attenuated > 1000,
            "{name}: too few rays cross a BLEND surface"
        );
        assert_eq!(walks.shadow, rays.len() as u64, "one walk a shadow ray");
        assert!(loops.shadow >= rays.len() as u64 + attenuated as u64);
    }
}

/// Shadow rays that cross surfaces where triangles meet: through the icosphere's centre and each
/// of its vertices and edge midpoints (each edge twice), from 1.5 radii out on one side to 1.5
/// on the other (the icosphere is centrally symmetric, so the ray leaves it at a vertex or edge
/// too), and from the floor to the light through points of the pane's shared diagonal (those
/// that pass nothing else); each with the light it should keep, the sphere's (1 − α)² or the
/// pane's 1 − α.
fn rays_through_shared_edges(scene: &Scene, light: Vec3) -> Vec<(Ray, LightTarget, Vec3)> {
    let sphere = mesh(scene, "sphere");
    let count = sphere.positions.len() as f32;
    let center = sphere.positions.iter().copied().sum::<Vec3>() / count;
    let radius = sphere.positions[0].distance(center);
    let corner = |t: &[u32; 3], k: usize| sphere.positions[t[k % 3] as usize];
    let mut aims = sphere.positions.clone();
    aims.extend(
        (sphere.triangles.iter())
            .flat_map(|t| (0..3).map(move |k| 0.5 * (corner(t, k) + corner(t, k + 1)))),
    );
    let mut out = Vec::new();
    for m in aims {
        let d = (m - center).normalize();
        let (from, to) = (center + 1.5 * radius * d, center - 1.5 * radius * d);
        let ray = Ray::spawn_to(from, Vec3::ZERO, d, to);
        out.push((
            ray,
            LightTarget::Point(to),
            Vec3::splat((1.0 - SPHERE_ALPHA).powi(2)),
        ));
    }
    let pane = mesh(scene, "pane");
    let (a, c) = (pane.positions[0], pane.positions[2]);
    for k in 1..200 {
        let on_diagonal = a.lerp(c, k as f32 / 200.0);
        let floor = light + (on_diagonal - light) * (light.y / (light.y - on_diagonal.y));
        // Only the pane: not behind the wall (z = −2.5), not through the sphere.
        let past_sphere = (center - floor).cross((light - floor).normalize()).length();
        if floor.z < -2.4 || past_sphere < 1.1 * radius {
            continue;
        }
        let ray = Ray::spawn_to(floor, Vec3::ZERO, Vec3::Y, light);
        out.push((
            ray,
            LightTarget::Point(light),
            Vec3::splat(1.0 - PANE_ALPHA),
        ));
    }
    out
}

#[test]
fn a_surface_met_again_at_a_shared_edge_or_vertex_attenuates_once() {
    let scene = scene();
    let light = scene.lights[0].position;
    let rays = rays_through_shared_edges(&scene, light);
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let (mut worst, mut worst_loop, mut met_again, mut on_pane) = (0.0f32, 0.0f32, 0, 0);
        let mut hits = Vec::new();
        for (ray, target, expected) in &rays {
            let mut counts = RayCounts::default();
            let walk = tracer.blend_transmittance(ray, *target, &mut counts);
            assert_eq!(counts.shadow, 1, "{name}: one walk");
            let closest = tracer.blend_transmittance_closest(ray, *target, &mut counts);
            worst = worst.max(relative(walk, *expected));
            worst_loop = worst_loop.max(relative(closest, *expected));
            // The naive answer: one factor for every triangle the ray meets.
            accel.intersect_all(ray, &mut hits);
            let alpha = if expected.x > 0.5 {
                PANE_ALPHA
            } else {
                SPHERE_ALPHA
            };
            let naive = Vec3::splat((1.0 - alpha).powi(hits.len() as i32));
            let surfaces = if expected.x > 0.5 { 1 } else { 2 };
            if hits.len() > surfaces {
                met_again += 1;
                on_pane += usize::from(surfaces == 1);
                assert!(relative(naive, *expected) > 0.2, "{name}: naive passes");
            }
        }
        println!(
            "{name}: {} rays through shared edges and vertices, {met_again} meeting a surface \
             more than once ({on_pane} of them the pane); worst relative error {worst:.2e} for \
             the walk, {worst_loop:.2e} for the closest-hit loop (bound {BOUND:.0e}); counting \
             every triangle is off by more than 20 % on each of those {met_again}",
            rays.len()
        );
        assert!(met_again > 100, "{name}: the rays must meet shared edges");
        assert!(
            on_pane > 10,
            "{name}: the rays must meet the pane's diagonal"
        );
        assert!(worst <= BOUND && worst_loop <= BOUND, "{name}");
    }
}

#[test]
fn a_path_render_of_the_blend_scene_has_the_same_bytes_on_one_and_two_threads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    for (threads, seed) in [("1", "0"), ("2", "0"), ("2", "1")] {
        let out = dir.path().join(format!("blend_{threads}_{seed}.png"));
        let command = format!(
            "render scenes/blend_shade.gltf --integrator path --width 96 --spp 4 --seed {seed} \
             --threads {threads} -q -o {}",
            out.display()
        );
        let args: Vec<&str> = command.split_whitespace().collect();
        images.push(common::rendered(&args, root));
    }
    println!("{} bytes each", images[0].len());
    assert!(images[0] == images[1], "the thread count changed the image");
    // The comparison can fail: another seed draws other paths.
    assert!(images[1] != images[2], "the seed changed nothing");
}

/// A flat bicubic patch at y = 1 over x, z in [−1, 1] (its pieces report only their nearest hit,
/// so the walk cannot list a ray's crossings of it), of a TOML material made glTF BLEND of
/// alpha `alpha` after loading.
fn blend_patch(dir: &Path, alpha: f32) -> Scene {
    let points: Vec<String> = (0..16)
        .map(|k| {
            let (u, v) = ((k % 4) as f32 / 3.0, (k / 4) as f32 / 3.0);
            format!("[{}, 1, {}]", 2.0 * u - 1.0, 1.0 - 2.0 * v)
        })
        .collect();
    let toml = format!(
        "[[material]]\nname = \"shade\"\n\n[[bezier_patch]]\nmaterial = \"shade\"\npoints = [{}]\n",
        points.join(", ")
    );
    let path = dir.join("patch.toml");
    std::fs::write(&path, toml).unwrap();
    let mut scene = Scene::load(&path).expect("the patch scene loads");
    let blend = MetallicRoughness {
        base_alpha: alpha,
        alpha_mode: AlphaMode::Blend,
        double_sided: true,
        ..MetallicRoughness::default()
    };
    scene.materials[0].model = Model::MetallicRoughness(blend);
    scene
}

#[test]
fn a_blend_patch_the_walk_cannot_list_falls_back_to_closest_hits() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blend_patch(dir.path(), 0.4);
    let light = Vec3::new(0.2, 3.0, 0.1);
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let (mut crossed, mut walks, mut loops) = (0, 0, 0);
        for k in 0..400 {
            let p = Vec3::new(
                (k % 20) as f32 / 5.0 - 2.0,
                0.0,
                (k / 20) as f32 / 5.0 - 2.0,
            );
            let ray = Ray::spawn_to(p, Vec3::ZERO, Vec3::Y, light);
            let target = LightTarget::Point(light);
            let (mut walk_counts, mut loop_counts) = (RayCounts::default(), RayCounts::default());
            let walk = tracer.blend_transmittance(&ray, target, &mut walk_counts);
            let closest = tracer.blend_transmittance_closest(&ray, target, &mut loop_counts);
            // Under the patch where the ray to the light meets it: 1 − α; elsewhere all of it.
            let at_patch = p + (light - p) * (1.0 / light.y);
            let under = at_patch.x.abs() < 0.999 && at_patch.z.abs() < 0.999;
            let beside = at_patch.x.abs() > 1.001 || at_patch.z.abs() > 1.001;
            if under {
                crossed += 1;
                assert!(relative(walk, Vec3::splat(0.6)) <= BOUND, "{name}: {walk}");
            } else if beside {
                assert_eq!(walk, Vec3::ONE, "{name}");
            }
            assert_eq!(walk, closest, "{name}");
            // The walk counts itself and, where it falls back, the loop's rays.
            let fell_back = walk_counts.shadow > 1;
            assert_eq!(fell_back, under || !beside && walk != Vec3::ONE, "{name}");
            assert_eq!(
                walk_counts.shadow,
                loop_counts.shadow + u64::from(fell_back)
            );
            (walks, loops) = (walks + walk_counts.shadow, loops + loop_counts.shadow);
        }
        println!(
            "{name}: 400 shadow rays, {crossed} through the BLEND patch (1 − α = 0.6, bound \
             {BOUND:.0e}); rays counted: {walks} with the walk and its fallback, {loops} by the \
             loop alone"
        );
        assert!(crossed > 50, "{name}: the rays must cross the patch");
    }
}

/// A stack of `count` BLEND quads of alpha `alpha`, at y = 1, 1.1, 1.2, … over x, z in [−1, 1].
fn blend_stack(count: usize, alpha: f32) -> Scene {
    let blend = MetallicRoughness {
        base_alpha: alpha,
        alpha_mode: AlphaMode::Blend,
        double_sided: true,
        ..MetallicRoughness::default()
    };
    let mut scene = Scene::default();
    scene.materials.push(Material {
        model: Model::MetallicRoughness(blend),
        ..common::lambert(Vec3::ONE)
    });
    for k in 0..count {
        let y = 1.0 + 0.1 * k as f32;
        let corner = |x: f32, z: f32| Vec3::new(x, y, z);
        let (a, b) = (corner(-1.0, 1.0), corner(1.0, 1.0));
        let (c, d) = (corner(1.0, -1.0), corner(-1.0, -1.0));
        scene.meshes.push(common::quad(a, b, c, d, 0));
    }
    scene.validate().expect("valid scene");
    scene
}

#[test]
fn a_shadow_ray_passes_at_most_sixty_three_blend_surfaces_both_ways() {
    let alpha = 0.01f32;
    for (count, passes) in [(63, true), (64, false)] {
        let scene = blend_stack(count, alpha);
        let light = Vec3::new(0.1, 20.0, 0.2);
        let ray = Ray::spawn_to(Vec3::new(0.0, 0.0, 0.3), Vec3::ZERO, Vec3::Y, light);
        let target = LightTarget::Point(light);
        // What multiplying through every surface would give, past the limit too.
        let product = Vec3::splat((1.0 - alpha).powi(count as i32));
        let expected = if passes { product } else { Vec3::ZERO };
        for (name, accel) in accels(&scene) {
            let tracer = Tracer::new(&scene, &accel, 4);
            let mut counts = RayCounts::default();
            let walk = tracer.blend_transmittance(&ray, target, &mut counts);
            let closest = tracer.blend_transmittance_closest(&ray, target, &mut counts);
            println!("{count} quads {name}: walk {walk}, loop {closest}, expected {expected}");
            assert!(
                walk == expected || relative(walk, expected) <= BOUND,
                "{name}"
            );
            assert!(closest == expected || relative(closest, expected) <= BOUND);
            assert!(
                passes || relative(walk, product) > 0.5,
                "the product passes"
            );
        }
    }
}
