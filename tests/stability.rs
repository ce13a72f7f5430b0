//! Numerical stability on hard cases. Every case runs through the real BVH ([`Accel`]) and, where
//! it makes an image, the real integrator ([`render`]); every case also runs a naive method on
//! the same input in the same test — Möller–Trumbore (obvhs's own `Triangle::intersect` and
//! `intersect_embree`), the textbook plane-then-inside triangle test, a fixed 1e-4 offset, the
//! textbook quadratic, the textbook closed-form (Ferrari–Cardano) torus quartic on unshifted
//! coefficients, obvhs's own CWBVH traversal — and asserts that the naive method fails
//! there, so the suite has teeth. Exact answers come from the f64 reference ([`Reference`]).
//!
//! Not here: z-fighting in the rasterizer (faces 1e-4 apart at distance 100), which needs the
//! rasterizer of issue 3.

mod common;

use std::collections::HashSet;
use std::time::Duration;

use common::{icosphere, lambert, quad};
use glam::{DVec3, Vec3, Vec3A};
use raio::accel::{Accel, BuildPreset};
use raio::camera::CameraSpec;
use raio::camera::projection::Projection;
use raio::camera::{Camera, look_at};
use raio::geometry::curved::{CurvedKind, CurvedShape};
use raio::geometry::ray::{NO_PRIM, Ray, SHADOW_EPSILON};
use raio::integrator::surface::surface_point;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::{Attenuation, Light, LightKind};
use raio::material::Material;
use raio::measure::reference::Reference;
use raio::sampler::PixelRng;
use raio::scene::{Curved, Mesh, Plane, Scene, Sphere};
use raio::scene::{Hit, PrimRef};

/// The fixed offset of the naive spawn: 1e-4 along the normal.
const NAIVE_OFFSET: f32 = 1e-4;

// ---------------------------------------------------------------------------------------------
// Naive methods, the comparison every case must fail.

/// obvhs's Möller–Trumbore triangles of a mesh.
fn mt_triangles(mesh: &Mesh) -> Vec<obvhs::triangle::Triangle> {
    mesh.triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| Vec3A::from(mesh.positions[i as usize]));
            obvhs::triangle::Triangle {
                v0: p[0],
                v1: p[1],
                v2: p[2],
            }
        })
        .collect()
}

fn obvhs_ray(ray: &Ray) -> obvhs::ray::Ray {
    obvhs::ray::Ray::new(ray.origin.into(), ray.dir.into(), ray.t_min, ray.t_max)
}

/// The closest Möller–Trumbore hit over all triangles (brute force, no BVH to blame).
fn mt_closest(tris: &[obvhs::triangle::Triangle], ray: &Ray) -> Option<f32> {
    let r = obvhs_ray(ray);
    let t = tris
        .iter()
        .map(|tri| tri.intersect(&r))
        .fold(f32::INFINITY, f32::min);
    (t < f32::INFINITY).then_some(t)
}

/// The textbook plane-then-inside test: t from the plane equation, then the hit point against
/// each edge, rejecting what is provably outside.
fn textbook_triangle(ray: &Ray, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let n = (b - a).cross(c - a);
    let t = n.dot(a - ray.origin) / n.dot(ray.dir);
    if t < ray.t_min || t > ray.t_max {
        return None;
    }
    let q = ray.at(t);
    let outside = |p0: Vec3, p1: Vec3| n.dot((p1 - p0).cross(q - p0)) < 0.0;
    if outside(a, b) || outside(b, c) || outside(c, a) {
        return None;
    }
    Some(t)
}

fn triangle_positions(mesh: &Mesh) -> Vec<[Vec3; 3]> {
    mesh.triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect()
}

/// obvhs's own pipeline: its CWBVH, its node test and its Möller–Trumbore triangles.
struct ObvhsPipeline {
    bvh: obvhs::cwbvh::CwBvh,
    tris: Vec<obvhs::triangle::Triangle>,
}

impl ObvhsPipeline {
    fn new(mesh: &Mesh) -> ObvhsPipeline {
        let tris = mt_triangles(mesh);
        let mut core_time = Duration::ZERO;
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut core_time,
        );
        ObvhsPipeline { bvh, tris }
    }

    fn closest(&self, ray: &Ray) -> Option<f32> {
        let mut hit = obvhs::ray::RayHit::none();
        self.bvh
            .ray_traverse(obvhs_ray(ray), &mut hit, |r, id| {
                self.tris[self.bvh.primitive_indices[id] as usize].intersect(r)
            })
            .then_some(hit.t)
    }
}

/// The textbook quadratic: t = (−b ± √(b² − 4ac)) / 2a in f32, the nearer root above t_min.
fn textbook_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - center;
    let a = ray.dir.dot(ray.dir);
    let b = 2.0 * oc.dot(ray.dir);
    let c = oc.dot(oc) - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)]
        .into_iter()
        .find(|&t| t > ray.t_min && t < ray.t_max)
}

/// The naive spawn: the hit point pushed 1e-4 along the normal, to the side `dir` leaves on.
fn naive_origin(p: Vec3, n: Vec3, dir: Vec3) -> Vec3 {
    p + NAIVE_OFFSET * n * dir.dot(n).signum()
}

// ---------------------------------------------------------------------------------------------
// Scene builders.

fn scene_of(meshes: Vec<Mesh>, spheres: Vec<Sphere>, planes: Vec<Plane>) -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(lambert(Vec3::splat(0.8)));
    scene.meshes = meshes;
    scene.spheres = spheres;
    scene.planes = planes;
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.attenuation = Attenuation::None;
    scene.prepare();
    scene
}

fn accel_of(scene: &Scene) -> Accel {
    Accel::build(scene, BuildPreset::default())
}

fn camera(eye: Vec3, target: Vec3, up: Vec3, yfov_deg: f32, znear: f32, size: u32) -> Camera {
    let spec = CameraSpec {
        name: "test".into(),
        world_from_camera: look_at(eye, target, up),
        projection: Projection::Perspective {
            yfov: yfov_deg.to_radians(),
        },
        aspect: None,
        znear,
        zfar: None,
        lens: None,
    };
    Camera::new(&spec, size, size)
}

fn one_spp() -> RenderOptions {
    RenderOptions {
        max_depth: 0,
        ..RenderOptions::default()
    }
}

fn directional(direction: Vec3) -> Light {
    Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        position: Vec3::ZERO,
        direction: direction.normalize(),
        intensity: Vec3::ONE,
        casts_shadows: true,
    }
}

fn uniform_direction(rng: &mut PixelRng) -> Vec3 {
    let z = 1.0 - 2.0 * rng.next_f32();
    let phi = std::f32::consts::TAU * rng.next_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

fn random_bary(rng: &mut PixelRng) -> [f32; 3] {
    let (mut u, mut v) = (rng.next_f32(), rng.next_f32());
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    [1.0 - u - v, u, v]
}

// ---------------------------------------------------------------------------------------------
// Watertightness.

/// Rays from seeded points inside the sphere towards its vertices and edge midpoints.
fn rays_at_vertices_and_edges(mesh: &Mesh, center: Vec3, radius: f32, count: usize) -> Vec<Ray> {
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
            let origin = center + jitter * 0.2 * radius;
            Ray::new(origin, target - origin)
        })
        .collect()
}

/// Tolerance: 0 misses in 100k rays through the BVH; Möller–Trumbore must miss at least once.
#[test]
fn no_ray_leaks_through_a_closed_mesh_at_the_origin_or_far_from_it() {
    let centres = [
        Vec3::ZERO,
        Vec3::new(148376.0, 1234.0, -223423.0),
        Vec3::splat(1.0e6),
    ];
    for center in centres {
        let mesh = icosphere(3, 1.0, center);
        let rays = rays_at_vertices_and_edges(&mesh, center, 1.0, 100_000);
        let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
        let accel = accel_of(&scene);
        let misses = rays.iter().filter(|r| accel.intersect(r).is_none()).count();
        let tris = mt_triangles(&mesh);
        let naive = rays
            .iter()
            .filter(|r| mt_closest(&tris, r).is_none())
            .count();
        println!(
            "centre {center}: {} triangles; watertight BVH misses {misses} of {}, Möller–Trumbore {naive}",
            mesh.triangles.len(),
            rays.len()
        );
        assert_eq!(misses, 0, "rays leaked through the closed mesh at {center}");
        assert!(
            naive > 0,
            "Möller–Trumbore should leak at {center} (no teeth)"
        );
    }
}

/// The quad's shared diagonal: one ray that must hit, and that obvhs's Embree-style
/// Möller–Trumbore (`Triangle::intersect_embree`) lets through between the two triangles.
#[test]
fn a_ray_at_the_shared_diagonal_of_a_quad_hits() {
    // (−5,−5,0),(5,−5,0),(5,5,0) + (−5,−5,0),(5,5,0),(−5,5,0).
    let mesh = quad(
        Vec3::new(-5.0, -5.0, 0.0),
        Vec3::new(5.0, -5.0, 0.0),
        Vec3::new(5.0, 5.0, 0.0),
        Vec3::new(-5.0, 5.0, 0.0),
        0,
    );
    let ray = Ray::new(
        Vec3::new(0.0, 0.0, 10.0),
        Vec3::new(0.30458447, 0.30458447, -0.9024725),
    );
    let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
    let hit = accel_of(&scene).intersect(&ray);
    let exact = Reference::new(&scene).closest(&ray);
    let moller = mt_closest(&mt_triangles(&mesh), &ray);
    let r = obvhs_ray(&ray);
    let embree_style = mt_triangles(&mesh)
        .iter()
        .map(|tri| tri.intersect_embree(&r))
        .fold(f32::INFINITY, f32::min);
    println!(
        "BVH {hit:?}, f64 {exact:?}; obvhs's Möller–Trumbore {moller:?}, its Embree-style \
         Möller–Trumbore {embree_style}"
    );
    let (hit, exact) = (hit.expect("the ray must hit"), exact.expect("f64 hits"));
    assert!((f64::from(hit.t) - exact.t).abs() <= 1e-6 * exact.t);
    assert_eq!(
        embree_style,
        f32::INFINITY,
        "obvhs's Embree-style Möller–Trumbore should let this ray through"
    );
}

/// Tolerance: 0 self-hits in 1000 triangles × (1000 spawned rays + 100 shadow rays to points on
/// the same triangle); the fixed 1e-4 offset must self-hit.
#[test]
fn spawned_rays_never_hit_their_own_triangle() {
    let mut rng = PixelRng::new(42, 4, 4);
    let coordinate = |rng: &mut PixelRng| 10f32.powf(-8.0 + 16.0 * rng.next_f32());
    let (mut self_hits, mut shadow_self_hits, mut naive_hits, mut naive_shadow_hits) = (0, 0, 0, 0);
    let mut rays = 0;
    for _ in 0..1000 {
        let positions: Vec<Vec3> = (0..3)
            .map(|_| {
                Vec3::new(
                    coordinate(&mut rng),
                    coordinate(&mut rng),
                    coordinate(&mut rng),
                )
            })
            .collect();
        let mesh = Mesh {
            name: "random".into(),
            positions,
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let scene = scene_of(vec![mesh], vec![], vec![]);
        let accel = accel_of(&scene);
        let point = |bary: [f32; 3]| {
            let hit = Hit {
                t: 1.0,
                prim: 0,
                bary,
            };
            surface_point(&scene, &accel, &Ray::new(Vec3::ZERO, Vec3::ONE), &hit)
        };
        let sp = point(random_bary(&mut rng));
        let n = sp.geometric_normal;
        for _ in 0..1000 {
            let w = uniform_direction(&mut rng);
            rays += 1;
            self_hits += usize::from(
                accel
                    .intersect(&Ray::spawn(sp.p, sp.p_error, n, w))
                    .is_some(),
            );
            let naive = Ray::new(naive_origin(sp.p, n, w), w);
            naive_hits += usize::from(accel.intersect(&naive).is_some());
        }
        for _ in 0..100 {
            let to = point(random_bary(&mut rng));
            let shadow = Ray::spawn_between((sp.p, sp.p_error, n), (to.p, to.p_error, n));
            let target = to.p;
            shadow_self_hits += usize::from(accel.occluded(&shadow));
            let origin = naive_origin(sp.p, n, target - sp.p);
            let naive = Ray {
                origin,
                dir: target - origin,
                t_min: 0.0,
                t_max: 1.0 - SHADOW_EPSILON,
                leaving: NO_PRIM,
            };
            naive_shadow_hits += usize::from(accel.occluded(&naive));
        }
    }
    println!(
        "{rays} spawned rays: {self_hits} self-hits (fixed 1e-4 offset: {naive_hits}); \
         100000 shadow rays to the same triangle: {shadow_self_hits} (fixed offset: {naive_shadow_hits})"
    );
    assert_eq!(self_hits, 0, "spawned rays hit their own triangle");
    assert_eq!(shadow_self_hits, 0, "shadow rays hit their own triangle");
    assert!(
        naive_hits > 0 && naive_shadow_hits > 0,
        "the fixed offset should self-hit"
    );
}

// ---------------------------------------------------------------------------------------------
// Shadow acne and light leaks.

/// A plane (analytic, then a two-triangle quad) 1e5 and 1e6 from the origin under a light 3°
/// above it. Tolerance: 0 unlit plane pixels of 64×64; the fixed offset must make acne.
#[test]
fn a_plane_far_from_the_origin_under_a_grazing_light_has_no_acne() {
    let normal = Vec3::new(0.3, 1.0, 0.2).normalize();
    let tangent = normal.any_orthonormal_vector();
    let bitangent = normal.cross(tangent);
    let grazing = 3f32.to_radians();
    let towards_light = normal * grazing.sin() + tangent * grazing.cos();
    let mut naive_acne_total = 0;
    for distance in [1.0e5f32, 1.0e6] {
        let center = Vec3::new(0.6, 0.3, -0.74).normalize() * distance;
        let plane = Plane {
            point: center,
            normal,
            material: 0,
        };
        let a = 100.0;
        let corner = |s: f32, t: f32| center + tangent * (s * a) + bitangent * (t * a);
        let mesh = quad(
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
            0,
        );
        for (what, mut scene) in [
            ("plane", scene_of(vec![], vec![], vec![plane])),
            ("quad", scene_of(vec![mesh], vec![], vec![])),
        ] {
            scene.lights.push(directional(-towards_light));
            let accel = accel_of(&scene);
            let eye = center + normal * 4.0 + bitangent * 3.0;
            let cam = camera(eye, center, normal, 40.0, 0.01, 64);
            let (film, _) = render(&scene, &accel, &cam, &one_spp()).unwrap();
            let (mut acne, mut naive_acne, mut seen) = (0, 0, 0);
            for j in 0..64 {
                for i in 0..64 {
                    let ray = cam.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
                    let Some(hit) = accel.intersect(&ray) else {
                        continue;
                    };
                    seen += 1;
                    acne += usize::from(film.pixel(i, j).max_element() <= 0.0);
                    let sp = surface_point(&scene, &accel, &ray, &hit);
                    let origin = naive_origin(sp.p, sp.geometric_normal, towards_light);
                    naive_acne += usize::from(accel.occluded(&Ray::new(origin, towards_light)));
                }
            }
            println!(
                "{what} at {distance:e}: {seen} pixels on it, {acne} acne (fixed offset: {naive_acne})"
            );
            assert_eq!(seen, 64 * 64, "{what} at {distance:e} fills the view");
            assert_eq!(acne, 0, "{what} at {distance:e} shows shadow acne");
            naive_acne_total += naive_acne;
        }
    }
    assert!(naive_acne_total > 0, "the fixed offset should make acne");
}

/// A sphere of radius s resting on the plane y = 0, lit from the upper right, seen from the
/// shadow side, at s = 1 and s = 1e-5. Every plane pixel whose f64 shadow ray meets the sphere
/// (more than 1e-4·s inside its silhouette) must be dark, every other one lit. Tolerance: 0
/// leaks and 0 false shadows of 96×96; the fixed 1e-4 offset must leak at s = 1e-5.
#[test]
fn a_sphere_resting_on_a_plane_leaks_no_light_under_it() {
    let mut naive_leaks_total = 0;
    for s in [1.0f32, 1.0e-5] {
        let center = Vec3::new(0.0, s, 0.0);
        let light = Vec3::new(3.0, 6.0, 1.0) * s;
        let plane = Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: 0,
        };
        let sphere = Sphere {
            center,
            radius: s,
            material: 0,
        };
        let mut scene = scene_of(vec![], vec![sphere], vec![plane]);
        scene
            .lights
            .push(common::point_light(light, Vec3::splat(1.0)));
        let accel = accel_of(&scene);
        let eye = Vec3::new(-2.5, 0.8, 1.5) * s;
        let cam = camera(
            eye,
            Vec3::new(-0.4, 0.0, 0.0) * s,
            Vec3::Y,
            50.0,
            0.01 * s,
            96,
        );
        let (film, _) = render(&scene, &accel, &cam, &one_spp()).unwrap();
        let (c64, r64, l64) = (center.as_dvec3(), f64::from(s), light.as_dvec3());
        let (mut shadowed, mut leaks, mut false_shadows, mut naive_leaks) = (0, 0, 0, 0);
        for j in 0..96 {
            for i in 0..96 {
                let ray = cam.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
                let Some(hit) = accel.intersect(&ray) else {
                    continue;
                };
                if !matches!(accel.prim_ref(hit.prim), PrimRef::Plane(_)) {
                    continue;
                }
                let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
                let q = o + d * (-o.y / d.y);
                // Distance from the centre to the segment q → light, against the radius.
                let seg = l64 - q;
                let along = ((c64 - q).dot(seg) / seg.length_squared()).clamp(0.0, 1.0);
                let gap = (q + seg * along - c64).length() - r64;
                if gap.abs() < 1e-4 * r64 {
                    continue;
                }
                let in_shadow = gap < 0.0;
                let lit = film.pixel(i, j).max_element() > 0.0;
                shadowed += usize::from(in_shadow);
                leaks += usize::from(in_shadow && lit);
                false_shadows += usize::from(!in_shadow && !lit);
                if in_shadow {
                    let sp = surface_point(&scene, &accel, &ray, &hit);
                    let origin = naive_origin(sp.p, sp.geometric_normal, light - sp.p);
                    let naive = Ray {
                        origin,
                        dir: light - origin,
                        t_min: 0.0,
                        t_max: 1.0 - SHADOW_EPSILON,
                        leaving: NO_PRIM,
                    };
                    naive_leaks += usize::from(!accel.occluded(&naive));
                }
            }
        }
        println!(
            "scale {s:e}: {shadowed} plane pixels in shadow, {leaks} leak, {false_shadows} false \
             shadows (fixed offset leaks: {naive_leaks})"
        );
        assert!(shadowed > 500, "the view should show the shadow");
        assert_eq!(leaks, 0, "light leaks under the sphere at scale {s:e}");
        assert_eq!(false_shadows, 0, "shadow acne at scale {s:e}");
        naive_leaks_total += naive_leaks;
    }
    assert!(
        naive_leaks_total > 0,
        "the fixed offset should leak at the small scale"
    );
}

// ---------------------------------------------------------------------------------------------
// Tiny, huge and degenerate triangles.

/// Right triangles of side 10^-3 … 10^-21 at the origin and beside it, hit along −z from a
/// distance equal to their size. Tolerance: every one hit, t and barycentrics within 1e-5
/// relative of the f64 answer; Möller–Trumbore must miss some.
#[test]
fn tiny_triangles_are_hit_exactly() {
    let mut naive_misses = 0;
    for k in 3..=21 {
        let s = 10f32.powi(-k);
        for corner in [Vec3::ZERO, Vec3::new(3.0 * s, -2.0 * s, 5.0 * s)] {
            let mesh = Mesh {
                name: "tiny".into(),
                positions: vec![corner, corner + Vec3::X * s, corner + Vec3::Y * s],
                triangles: vec![[0, 1, 2]],
                ..Mesh::default()
            };
            let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
            let accel = accel_of(&scene);
            let reference = Reference::new(&scene);
            let ray = Ray::new(
                corner + Vec3::new(0.25 * s, 0.3 * s, s),
                Vec3::new(0.01, -0.02, -1.0),
            );
            let exact = reference.closest(&ray).expect("f64 hits");
            let hit = accel.intersect(&ray);
            let naive = mt_closest(&mt_triangles(&mesh), &ray);
            let Some(hit) = hit else {
                panic!(
                    "side {s:e} at {corner}: the BVH misses (f64 t = {})",
                    exact.t
                );
            };
            let rel_t = (f64::from(hit.t) - exact.t).abs() / exact.t;
            let bary_err = (0..3)
                .map(|i| (f64::from(hit.bary[i]) - exact.bary[i]).abs())
                .fold(0.0, f64::max);
            let naive_ok = naive.is_some_and(|t| (f64::from(t) - exact.t).abs() <= 1e-5 * exact.t);
            naive_misses += usize::from(!naive_ok);
            println!("side {s:e}: |Δt|/t {rel_t:.1e}, bary error {bary_err:.1e}, MT {naive:?}");
            assert!(
                rel_t <= 1e-5 && bary_err <= 1e-5,
                "side {s:e}: t or bary off"
            );
        }
    }
    assert!(
        naive_misses > 0,
        "Möller–Trumbore should fail on the tiniest triangles"
    );
}

/// Triangles of size 1e4 … 1e12, tilted (so t comes out of a cancelling sum), hit from a point
/// one unit above them. Tolerance: every one hit, t within 1e-4 relative of f64; Möller–Trumbore
/// must be further off somewhere.
#[test]
fn huge_triangles_are_hit() {
    let mut naive_failures = 0;
    for k in [4, 6, 8, 10, 12] {
        let l = 10f32.powi(k);
        let tilt = 1e-3;
        let positions = vec![
            Vec3::new(-l, -l, -l * tilt),
            Vec3::new(l, -l, l * tilt),
            Vec3::new(0.0, l, 0.0),
        ];
        let mesh = Mesh {
            name: "huge".into(),
            positions,
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
        let accel = accel_of(&scene);
        let reference = Reference::new(&scene);
        let ray = Ray::new(Vec3::new(0.3, 0.2, 1.0), Vec3::new(0.3, 0.2, -1.0));
        let exact = reference.closest(&ray).expect("f64 hits");
        let hit = accel
            .intersect(&ray)
            .expect("the BVH hits the huge triangle");
        let rel = (f64::from(hit.t) - exact.t).abs() / exact.t;
        let naive = mt_closest(&mt_triangles(&mesh), &ray);
        let naive_rel = naive.map_or(f64::INFINITY, |t| (f64::from(t) - exact.t).abs() / exact.t);
        naive_failures += usize::from(naive_rel > 1e-4);
        println!(
            "size {l:e}: t {} (|Δt|/t {rel:.1e}) vs f64 {}, MT {naive:?}",
            hit.t, exact.t
        );
        assert!(rel <= 1e-4, "size {l:e}: |Δt|/t {rel:e}");
    }
    assert!(
        naive_failures > 0,
        "Möller–Trumbore should do worse on huge triangles"
    );
}

/// Zero-area and collinear triangles, with rays through their points and lines from many
/// directions, and a render of them. Tolerance: no hit, no NaN pixel; the textbook
/// plane-then-inside test must report a (NaN) hit.
#[test]
fn degenerate_triangles_are_never_hit_and_make_no_nan() {
    let a = Vec3::new(0.1, 0.2, 0.3);
    let b = Vec3::new(1.1, 0.7, -0.2);
    let mesh = Mesh {
        name: "degenerate".into(),
        positions: vec![
            a,
            b,
            Vec3::new(2.0, 2.0, 2.0),
            Vec3::new(4.0, 4.0, 4.0),
            Vec3::new(3.0, 3.0, 3.0),
        ],
        // A point, a doubled vertex, and three exactly collinear vertices.
        triangles: vec![[0, 0, 0], [0, 1, 1], [2, 3, 4], [2, 4, 3]],
        ..Mesh::default()
    };
    let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
    let accel = accel_of(&scene);
    let tris = triangle_positions(&mesh);
    let mut rng = PixelRng::new(5, 0, 0);
    let targets = [
        a,
        (a + b) * 0.5,
        b,
        Vec3::splat(2.5),
        Vec3::splat(3.0),
        Vec3::splat(3.7),
    ];
    let (mut hits, mut naive_bad) = (0, 0);
    for target in targets {
        for _ in 0..2000 {
            let dir = uniform_direction(&mut rng);
            let ray = Ray::new(target - dir * 2.0, dir);
            hits += usize::from(accel.intersect(&ray).is_some());
            naive_bad += usize::from(
                tris.iter()
                    .any(|&tri| textbook_triangle(&ray, tri).is_some()),
            );
        }
    }
    let cam = camera(
        Vec3::new(1.5, 1.5, 8.0),
        Vec3::splat(1.5),
        Vec3::Y,
        60.0,
        0.01,
        48,
    );
    let (film, _) = render(&scene, &accel, &cam, &one_spp()).unwrap();
    let nan = film.color.iter().filter(|c| !c.is_finite()).count();
    println!("degenerate: {hits} BVH hits, {nan} NaN pixels, the textbook test hits {naive_bad}");
    assert_eq!(hits, 0);
    assert_eq!(nan, 0);
    assert!(
        naive_bad > 0,
        "the textbook test should hit a degenerate triangle"
    );
}

// ---------------------------------------------------------------------------------------------
// Parallel and axis-aligned rays, tiny direction components, small t_min.

/// A grid mesh of 0.1-unit squares far from the origin: axis-aligned rays through every vertex
/// and edge midpoint must hit (Möller–Trumbore misses some), and rays lying in the grid's plane
/// must miss without a NaN. Tolerance: 0 misses, 0 in-plane hits.
#[test]
fn axis_aligned_and_parallel_rays_on_a_grid() {
    let n = 40;
    let base = Vec3::new(1000.3, -200.7, 3.1);
    let positions: Vec<Vec3> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| base + Vec3::new(i as f32 * 0.1, j as f32 * 0.1, 0.0)))
        .collect();
    let index = |i: u32, j: u32| j * (n + 1) + i;
    let triangles = (0..n)
        .flat_map(|j| {
            (0..n).flat_map(move |i| {
                let (a, b, c, d) = (
                    index(i, j),
                    index(i + 1, j),
                    index(i + 1, j + 1),
                    index(i, j + 1),
                );
                [[a, b, c], [a, c, d]]
            })
        })
        .collect();
    let mesh = Mesh {
        name: "grid".into(),
        positions,
        triangles,
        ..Mesh::default()
    };
    let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
    let accel = accel_of(&scene);
    let tris = mt_triangles(&mesh);
    let (mut rays, mut misses, mut naive_misses) = (0, 0, 0);
    for j in 1..2 * n {
        for i in 1..2 * n {
            // Vertices (even, even), edge midpoints (one odd) and diagonal midpoints (odd, odd).
            let p = |i: u32, j: u32| {
                let lo = mesh.positions[index(i / 2, j / 2) as usize];
                let hi = mesh.positions[index(i.div_ceil(2), j.div_ceil(2)) as usize];
                (lo + hi) * 0.5
            };
            let target = p(i, j);
            for dir in [Vec3::NEG_Z, Vec3::Z] {
                let ray = Ray::new(target - dir, dir);
                rays += 1;
                misses += usize::from(accel.intersect(&ray).is_none());
                naive_misses += usize::from(mt_closest(&tris, &ray).is_none());
            }
        }
    }
    let mut in_plane_hits = 0;
    for k in 0..200 {
        let y = base.y + 0.0137 * k as f32;
        for (origin, dir) in [
            (Vec3::new(base.x - 1.0, y, base.z), Vec3::X),
            (
                Vec3::new(base.x + 0.05 * k as f32 % 4.0, base.y - 1.0, base.z),
                Vec3::Y,
            ),
            (Vec3::new(base.x - 1.0, y, base.z), Vec3::new(1.0, 0.3, 0.0)),
        ] {
            let ray = Ray::new(origin, dir);
            in_plane_hits += usize::from(accel.intersect(&ray).is_some());
        }
    }
    println!(
        "grid: {rays} axis-aligned rays, {misses} misses (Möller–Trumbore {naive_misses}); \
         {in_plane_hits} in-plane hits"
    );
    assert_eq!(misses, 0);
    assert_eq!(in_plane_hits, 0);
    assert!(
        naive_misses > 0,
        "Möller–Trumbore should miss some grid vertex or edge"
    );
}

/// A direction component of 1e-8 (obvhs clamps 1/d at ±1/ε) and t_min below 1e-4 (obvhs's
/// CWBVH floors t at 1e-4): the real BVH finds the hit, obvhs's own traversal loses it.
#[test]
fn tiny_direction_components_and_small_t_min_keep_their_hits() {
    let slow_drift = Mesh {
        name: "drift".into(),
        positions: vec![
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::new(1.0, 0.0, 10.0),
            Vec3::new(0.0, 1.0, 10.0),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    // At t = 10 the ray is at x = 1e-7, inside; it leaves the slab x ≥ 0 only at t = 20.
    let drift_ray = Ray::new(Vec3::new(2.0e-7, 0.25, 0.0), Vec3::new(-1.0e-8, 0.0, 1.0));
    let close = Mesh {
        name: "close".into(),
        positions: vec![
            Vec3::new(-1.0, -1.0, 5.0e-5),
            Vec3::new(1.0, -1.0, 5.0e-5),
            Vec3::new(0.0, 1.0, 5.0e-5),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    let close_ray = Ray {
        t_min: 1.0e-6,
        ..Ray::new(Vec3::ZERO, Vec3::Z)
    };
    for (mesh, ray, expected) in [(slow_drift, drift_ray, 10.0), (close, close_ray, 5.0e-5)] {
        let scene = scene_of(vec![mesh.clone()], vec![], vec![]);
        let hit = accel_of(&scene).intersect(&ray);
        let brute = mt_closest(&mt_triangles(&mesh), &ray);
        let obvhs = ObvhsPipeline::new(&mesh).closest(&ray);
        println!(
            "{}: BVH {hit:?}, brute-force MT {brute:?}, obvhs traversal {obvhs:?}",
            mesh.name
        );
        let hit = hit.expect("the real BVH must find the hit");
        assert!((hit.t - expected).abs() <= 1e-6 * expected, "t = {}", hit.t);
        assert!(brute.is_some(), "the triangle itself is hit");
        assert!(
            obvhs.is_none(),
            "obvhs's own node test should lose this hit (no teeth)"
        );
    }
}

/// Rays with NaN or infinite parts, a zero direction or an empty interval: every query misses,
/// none hangs, and a traced sample is the finite background. obvhs's pipeline must answer at
/// least one of them with a hit.
#[test]
fn nan_and_inf_rays_miss_without_hanging() {
    let sphere_mesh = icosphere(2, 1.0, Vec3::new(0.0, 0.0, -5.0));
    let mut scene = scene_of(
        vec![sphere_mesh.clone()],
        vec![Sphere {
            center: Vec3::new(3.0, 0.0, -5.0),
            radius: 1.0,
            material: 0,
        }],
        vec![Plane {
            point: Vec3::new(0.0, -2.0, 0.0),
            normal: Vec3::Y,
            material: 0,
        }],
    );
    scene.settings.background = Vec3::new(0.1, 0.2, 0.3);
    let accel = accel_of(&scene);
    let obvhs = ObvhsPipeline::new(&sphere_mesh);
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let o = Vec3::ZERO;
    let toward = Vec3::new(0.0, 0.0, -1.0);
    let rays = [
        Ray::new(Vec3::new(nan, 0.0, 0.0), toward),
        Ray::new(o, Vec3::new(0.0, nan, -1.0)),
        Ray::new(Vec3::new(0.0, 0.0, inf), toward),
        Ray::new(o, Vec3::new(0.0, 0.0, -inf)),
        Ray::new(o, Vec3::new(inf, -inf, -1.0)),
        Ray::new(o, Vec3::ZERO),
        Ray {
            t_min: nan,
            ..Ray::new(o, toward)
        },
        Ray {
            t_max: nan,
            ..Ray::new(o, toward)
        },
        Ray {
            t_min: 5.0,
            t_max: 1.0,
            ..Ray::new(o, toward)
        },
        // Pointing away from everything, with an interval reaching behind the origin.
        Ray {
            t_min: -inf,
            ..Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::Z)
        },
        Ray {
            t_min: -1.0e30,
            ..Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::Z)
        },
        // Inside the analytic sphere's box but outside the sphere, leaving it: the sphere lies
        // behind the origin only.
        Ray {
            t_min: -inf,
            ..Ray::new(Vec3::new(3.9, 0.9, -4.1), Vec3::ONE)
        },
    ];
    let tracer = raio::integrator::Tracer::new(&scene, &accel, 2);
    let mut naive_hits = 0;
    for ray in &rays {
        assert!(accel.intersect(ray).is_none(), "{ray:?} hit");
        assert!(!accel.occluded(ray), "{ray:?} occluded");
        let mut counts = Default::default();
        let sample = tracer.trace(ray, &mut counts);
        assert_eq!(sample.color, scene.settings.background, "{ray:?}");
        naive_hits +=
            usize::from(obvhs.closest(ray).is_some() || mt_closest(&obvhs.tris, ray).is_some());
    }
    println!(
        "{} bad rays: all miss; obvhs's pipeline hits {naive_hits}",
        rays.len()
    );
    assert!(
        naive_hits > 0,
        "obvhs's pipeline should hit one of these rays"
    );
}

// ---------------------------------------------------------------------------------------------
// Spheres far away and huge spheres close by.

/// A radius-1 sphere 1e4 away, and a radius-1e4 sphere seen from 1 above its surface: the
/// BVH's t within 1e-5 relative of the f64 answer on every ray (the sphere hit on at least 90%
/// of them); the textbook quadratic must be off by more, or miss.
#[test]
fn far_and_huge_spheres_match_f64() {
    let cases = [
        (
            "radius 1 at 1e4",
            Vec3::new(6.0e3, -2.0e3, -7.7e3),
            1.0f32,
            Vec3::ZERO,
        ),
        (
            "radius 1e4 from 1 above",
            Vec3::ZERO,
            1.0e4,
            Vec3::new(0.0, 0.0, 10001.0),
        ),
    ];
    for (what, center, radius, eye) in cases {
        let scene = scene_of(
            vec![],
            vec![Sphere {
                center,
                radius,
                material: 0,
            }],
            vec![],
        );
        let accel = accel_of(&scene);
        let reference = Reference::new(&scene);
        let forward = (center - eye).normalize();
        let side = forward.any_orthonormal_vector();
        let up = forward.cross(side);
        // Spread over the sphere's disc when it is small, over a 60° cone when it is close.
        let spread = if radius < 10.0 {
            0.97 * radius / (center - eye).length()
        } else {
            0.5
        };
        let (mut rays, mut hits, mut worst, mut naive_worst) = (0, 0, 0.0f64, 0.0f64);
        for j in 0..64 {
            for i in 0..64 {
                let (u, v) = ((i as f32 + 0.5) / 32.0 - 1.0, (j as f32 + 0.5) / 32.0 - 1.0);
                if u * u + v * v > 1.0 {
                    continue;
                }
                let ray = Ray::new(eye, forward + (side * u + up * v) * spread);
                rays += 1;
                let Some(exact) = reference.closest(&ray) else {
                    continue;
                };
                hits += 1;
                let rel = |t: Option<f32>| {
                    t.map_or(f64::INFINITY, |t| (f64::from(t) - exact.t).abs() / exact.t)
                };
                worst = worst.max(rel(accel.intersect(&ray).map(|h| h.t)));
                naive_worst = naive_worst.max(rel(textbook_sphere(&ray, center, radius)));
            }
        }
        println!(
            "{what}: {hits} of {rays} rays hit; worst |Δt|/t {worst:.2e}, textbook {naive_worst:.2e}"
        );
        assert!(hits * 10 >= rays * 9, "{what}: too few hits");
        assert!(worst <= 1e-5, "{what}: |Δt|/t {worst:e}");
        assert!(
            naive_worst > 1e-5,
            "{what}: the textbook quadratic should be worse"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Grazing reflections.

/// Perfect mirrors (a plane, a quad, a sphere) 1e5 from the origin, seen at grazing angles,
/// nothing else in the scene and no lights: a mirror pixel is the background unless its
/// reflection ray hits its own surface (then it is black). Tolerance: 0 black mirror pixels of
/// 64×64; the naive reflection (origin 1e-4 along the reflected ray) must self-hit.
#[test]
fn grazing_reflections_do_not_hit_their_own_surface() {
    let t = Vec3::new(0.6, 0.3, -0.74).normalize() * 1.0e5;
    let normal = Vec3::new(0.2, 1.0, -0.1).normalize();
    let tangent = normal.any_orthonormal_vector();
    let bitangent = normal.cross(tangent);
    let a = 1000.0;
    let corner = |s: f32, u: f32| t + tangent * (s * a) + bitangent * (u * a);
    let flat_cases = [
        (
            "plane",
            vec![],
            vec![],
            vec![Plane {
                point: t,
                normal,
                material: 0,
            }],
        ),
        (
            "quad",
            vec![quad(
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
                0,
            )],
            vec![],
            vec![],
        ),
    ];
    let mirror = Material {
        name: "mirror".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        reflectivity: Vec3::ONE,
        ..Material::default()
    };
    let background = Vec3::new(0.0, 0.0, 1.0);
    let mut naive_self_hits = 0;
    let mut check = |what: &str, mut scene: Scene, cam: Camera| {
        scene.materials[0] = mirror.clone();
        scene.settings.background = background;
        let accel = accel_of(&scene);
        let options = RenderOptions {
            max_depth: 1,
            ..RenderOptions::default()
        };
        let (film, _) = render(&scene, &accel, &cam, &options).unwrap();
        let (mut mirror_pixels, mut black) = (0, 0);
        for j in 0..64 {
            for i in 0..64 {
                let ray = cam.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
                let Some(hit) = accel.intersect(&ray) else {
                    continue;
                };
                mirror_pixels += 1;
                black += usize::from(film.pixel(i, j) != background);
                let sp = surface_point(&scene, &accel, &ray, &hit);
                let d = ray.dir.normalize();
                let n = sp.geometric_normal;
                let reflected = d - 2.0 * d.dot(n) * n;
                let naive = Ray::new(sp.p + NAIVE_OFFSET * reflected, reflected);
                naive_self_hits +=
                    usize::from(accel.intersect(&naive).is_some_and(|h| h.prim == hit.prim));
            }
        }
        println!("{what}: {mirror_pixels} mirror pixels, {black} not the background");
        assert!(
            mirror_pixels > 1000,
            "{what}: the mirror should fill much of the view"
        );
        assert_eq!(black, 0, "{what}: reflection rays hit their own surface");
    };
    for (what, meshes, spheres, planes) in flat_cases {
        for grazing_deg in [2.0f32, 0.5] {
            let g = grazing_deg.to_radians();
            let eye = t - tangent * 20.0 + normal * (20.0 * g.tan());
            let cam = camera(eye, t, normal, 10.0, 0.01, 64);
            check(
                &format!("{what} at {grazing_deg}°"),
                scene_of(meshes.clone(), spheres.clone(), planes.clone()),
                cam,
            );
        }
    }
    let sphere = Sphere {
        center: t,
        radius: 1.0,
        material: 0,
    };
    let cam = camera(t + Vec3::new(0.0, 0.0, 4.0), t, Vec3::Y, 32.0, 0.01, 64);
    check("sphere", scene_of(vec![], vec![sphere], vec![]), cam);
    println!("naive reflection self-hits: {naive_self_hits}");
    assert!(
        naive_self_hits > 0,
        "the naive reflection offset should self-hit"
    );
}

// ---------------------------------------------------------------------------------------------
// The torus's quartic.

/// The textbook torus test: the quartic in t formed from the ray as given (origin unshifted,
/// direction not normalised), solved in closed form — Ferrari's depressed quartic, its resolvent
/// cubic by Cardano, two quadratics — in f64. The nearest root above `t_min`.
fn textbook_torus(ray: &Ray, centre: Vec3, major: f64, minor: f64) -> Option<f64> {
    let o = (ray.origin - centre).as_dvec3();
    let d = ray.dir.as_dvec3();
    let (dd, od) = (d.dot(d), o.dot(d));
    let k = o.dot(o) + major * major - minor * minor;
    let big = 4.0 * major * major;
    let e = [
        k * k - big * (o.x * o.x + o.z * o.z),
        4.0 * od * k - 2.0 * big * (o.x * d.x + o.z * d.z),
        2.0 * dd * k + 4.0 * od * od - big * (d.x * d.x + d.z * d.z),
        4.0 * dd * od,
        dd * dd,
    ];
    let (a, b, c, dc) = (e[3] / e[4], e[2] / e[4], e[1] / e[4], e[0] / e[4]);
    // x = y − a/4: y⁴ + p y² + q y + r = 0.
    let p = b - 3.0 * a * a / 8.0;
    let q = c - a * b / 2.0 + a * a * a / 8.0;
    let r = dc - a * c / 4.0 + a * a * b / 16.0 - 3.0 * a.powi(4) / 256.0;
    // Resolvent m³ + p m² + (p²/4 − r) m − q²/8 = 0, its largest real root by Cardano.
    let (ca, cb, cc) = (p, p * p / 4.0 - r, -q * q / 8.0);
    let pp = cb - ca * ca / 3.0;
    let qq = 2.0 * ca.powi(3) / 27.0 - ca * cb / 3.0 + cc;
    let disc = (qq / 2.0).powi(2) + (pp / 3.0).powi(3);
    let z = if disc > 0.0 {
        (-qq / 2.0 + disc.sqrt()).cbrt() + (-qq / 2.0 - disc.sqrt()).cbrt()
    } else {
        let rr = (-pp / 3.0).sqrt();
        2.0 * rr * ((-qq / (2.0 * rr.powi(3))).clamp(-1.0, 1.0).acos() / 3.0).cos()
    };
    let m = z - ca / 3.0;
    let mut roots = Vec::new();
    let mut quadratic = |b: f64, c: f64| {
        let disc = b * b - 4.0 * c;
        if disc >= 0.0 {
            roots.push((-b - disc.sqrt()) / 2.0);
            roots.push((-b + disc.sqrt()) / 2.0);
        }
    };
    if m > 0.0 {
        // (y² + p/2 + m)² = 2m (y − q/(4m))².
        let s = (2.0 * m).sqrt();
        quadratic(-s, p / 2.0 + m + q / (2.0 * s));
        quadratic(s, p / 2.0 + m - q / (2.0 * s));
    } else {
        // Biquadratic: y² = (−p ± √(p² − 4r)) / 2.
        let disc = p * p - 4.0 * r;
        if disc >= 0.0 {
            for y2 in [(-p - disc.sqrt()) / 2.0, (-p + disc.sqrt()) / 2.0] {
                if y2 >= 0.0 {
                    roots.extend([-y2.sqrt(), y2.sqrt()]);
                }
            }
        }
    }
    roots
        .into_iter()
        .map(|y| y - a / 4.0)
        .filter(|&t| t > f64::from(ray.t_min))
        .min_by(f64::total_cmp)
}

/// How far a point lies from the torus (R, r) around the y axis through `centre`.
fn torus_distance(p: DVec3, centre: Vec3, major: f64, minor: f64) -> f64 {
    let q = p - centre.as_dvec3();
    ((q.x.hypot(q.z) - major).hypot(q.y) - minor).abs()
}

/// A torus (R = 1, r = 0.25) seen from 1e3 and 1e4 away, and rays grazing its tube from close by:
/// raio's hit points lie on the surface to 1e-9 of r (f64) and its f32 t within 1e-6 relative of
/// them, its hit/miss answer right on every grazing ray; the textbook closed form on the
/// unshifted quartic must put points off the surface by more than 1e-3·r or miss hits.
#[test]
fn the_torus_quartic_stays_exact_where_the_closed_form_fails() {
    let (major, minor) = (1.0f64, 0.25f64);
    let centre = Vec3::new(2.0, -1.0, 3.0);
    let shape = CurvedShape::new(
        CurvedKind::Torus {
            major: major as f32,
            minor: minor as f32,
        },
        centre,
        Vec3::Y,
    );
    let mut scene = scene_of(vec![], vec![], vec![]);
    scene.curved.push(Curved { shape, material: 0 });
    let accel = accel_of(&scene);
    for distance in [1.0e3f32, 1.0e4] {
        let eye = centre + Vec3::new(0.3, 0.5, 0.8).normalize() * distance;
        let forward = (centre - eye).normalize();
        let side = forward.any_orthonormal_vector();
        let up = forward.cross(side);
        let spread = 1.3 * (major + minor) as f32 / distance;
        let (mut hits, mut worst, mut worst_t) = (0, 0.0f64, 0.0f64);
        let (mut naive_worst, mut naive_missed) = (0.0f64, 0);
        for j in 0..48 {
            for i in 0..48 {
                let (u, v) = ((i as f32 + 0.5) / 24.0 - 1.0, (j as f32 + 0.5) / 24.0 - 1.0);
                let ray = Ray::new(eye, forward + (side * u + up * v) * spread);
                let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
                let Some(t) = shape.intersect_f64(o, d, 0.0, f64::INFINITY) else {
                    continue;
                };
                hits += 1;
                worst = worst.max(torus_distance(o + d * t, centre, major, minor) / minor);
                let fast = accel
                    .intersect(&ray)
                    .map_or(f64::INFINITY, |h| f64::from(h.t));
                worst_t = worst_t.max((fast - t).abs() / t);
                match textbook_torus(&ray, centre, major, minor) {
                    Some(tn) => {
                        let off = torus_distance(o + d * tn, centre, major, minor) / minor;
                        naive_worst = naive_worst.max(off);
                    }
                    None => naive_missed += 1,
                }
            }
        }
        println!(
            "torus from {distance:e}: {hits} hits; surface distance / r: raio {worst:.2e} (f32 t within {worst_t:.1e}), textbook {naive_worst:.2e} with {naive_missed} hits missed"
        );
        assert!(hits > 400, "{distance}: {hits} hits");
        assert!(
            worst <= 1e-9,
            "{distance}: raio's points are {worst:e} r off"
        );
        assert!(
            worst_t <= 1e-6,
            "{distance}: the BVH's t is {worst_t:e} off"
        );
        assert!(
            naive_worst > 1e-3 || naive_missed > 0,
            "{distance}: the closed form should fail"
        );
    }
    // Grazing the outer equator from 3 units away: the ray in the major plane at distance
    // R + r ∓ ε from the axis hits (just inside) or misses (just outside).
    let (mut wrong, mut naive_wrong, mut rays) = (0, 0, 0);
    for k in 1..=40 {
        let eps = 10f64.powf(-1.0 - 4.0 * f64::from(k) / 40.0);
        for (offset, inside) in [(major + minor - eps, true), (major + minor + eps, false)] {
            let ray = Ray::new(
                centre + Vec3::new(-3.0, 0.0, offset as f32),
                Vec3::new(1.0, 0.0, 0.0),
            );
            let truth = f64::from(ray.origin.z) - f64::from(centre.z) < major + minor;
            assert_eq!(
                truth, inside,
                "the offset {offset} rounds across the silhouette"
            );
            rays += 1;
            if accel.intersect(&ray).is_some() != truth {
                wrong += 1;
            }
            let naive = textbook_torus(&ray, centre, major, minor).filter(|&t| {
                let p = ray.origin.as_dvec3() + ray.dir.as_dvec3() * t;
                torus_distance(p, centre, major, minor) < 1e-6
            });
            if naive.is_some() != truth {
                naive_wrong += 1;
            }
        }
    }
    println!(
        "grazing the tube: {rays} rays, raio wrong on {wrong}, the closed form on {naive_wrong}"
    );
    assert_eq!(wrong, 0, "raio misjudges grazing rays");
    assert!(
        naive_wrong > 0,
        "the closed form should misjudge grazing rays"
    );
}

// ---------------------------------------------------------------------------------------------
// Instancing.

/// The icosphere at the origin drawn once, through an instance under `world_from_object`.
fn instanced_sphere(world_from_object: glam::Mat4) -> Scene {
    let mut scene = scene_of(vec![], vec![], vec![]);
    scene.prototypes.push(raio::scene::Prototype {
        name: "sphere".into(),
        meshes: vec![icosphere(3, 1.0, Vec3::ZERO)],
        ..Default::default()
    });
    scene.instances.push(raio::scene::Instance {
        prototype: 0,
        world_from_object,
    });
    scene.prepare();
    scene
}

/// The watertight sphere test through an instance 1e5 from the origin (translated; translated,
/// turned and scaled): rays from inside at its vertices and edge midpoints. Tolerance: 0 of 100k
/// rays leak, and of the shadow rays spawned from each hit back towards the ray's origin (inside
/// the convex sphere, so nothing lies between) 0 are blocked. The naive methods in the same
/// test: Möller–Trumbore on the triangles moved to world space in f32 must leak; the shadow
/// rays spawned with the fixed 1e-4 offset are counted and printed but not asserted: these
/// shadow rays leave the surface steeply, and neither the fixed offset nor the object-space
/// error bound left untransformed self-intersects on them (0 of 10,000 each, measured).
#[test]
fn an_instance_far_from_the_origin_stays_watertight_and_free_of_self_hits() {
    use glam::{Mat4, Quat};
    let transforms = [
        (
            "translated",
            Mat4::from_translation(Vec3::new(1.0e5, -1.0e5, 1.0e5)),
        ),
        (
            "translated, turned, scaled",
            Mat4::from_scale_rotation_translation(
                Vec3::new(1.5, 0.75, 1.25),
                Quat::from_euler(glam::EulerRot::XYZ, 0.4, 1.1, -0.7),
                Vec3::new(1.0e5, 3.0e4, -1.0e5),
            ),
        ),
    ];
    let mut naive_leaks_total = 0;
    for (what, world) in transforms {
        let scene = instanced_sphere(world);
        let accel = accel_of(&scene);
        let flat = scene.flattened();
        let world_mesh = &flat.meshes[0];
        let center = world.transform_point3(Vec3::ZERO);
        let rays = rays_at_vertices_and_edges(world_mesh, center, 0.75, 100_000);
        let mut misses = 0;
        let (mut self_hits, mut naive_self_hits, mut spawned) = (0, 0, 0);
        for (k, ray) in rays.iter().enumerate() {
            let Some(hit) = accel.intersect(ray) else {
                misses += 1;
                continue;
            };
            if k % 10 != 0 {
                continue;
            }
            let sp = surface_point(&scene, &accel, ray, &hit);
            let n = sp.geometric_normal;
            spawned += 1;
            let shadow = Ray::spawn_to(sp.p, sp.p_error, n, ray.origin);
            self_hits += usize::from(accel.occluded(&shadow));
            let origin = naive_origin(sp.p, n, ray.origin - sp.p);
            let naive = Ray {
                origin,
                dir: ray.origin - origin,
                t_min: 0.0,
                t_max: 1.0 - SHADOW_EPSILON,
                leaving: NO_PRIM,
            };
            naive_self_hits += usize::from(accel.occluded(&naive));
        }
        let tris = mt_triangles(world_mesh);
        let naive_leaks = rays
            .iter()
            .filter(|r| mt_closest(&tris, r).is_none())
            .count();
        println!(
            "{what}: {} rays, {misses} leak through the instance (Möller–Trumbore on the \
             world-space f32 triangles: {naive_leaks}); {spawned} shadow rays back inside: \
             {self_hits} blocked (fixed 1e-4 offset: {naive_self_hits})",
            rays.len()
        );
        assert_eq!(
            misses, 0,
            "{what}: rays leaked through the instanced sphere"
        );
        assert_eq!(
            self_hits, 0,
            "{what}: spawned shadow rays hit their own surface"
        );
        naive_leaks_total += naive_leaks;
    }
    assert!(
        naive_leaks_total > 0,
        "Möller–Trumbore should leak (no teeth)"
    );
}

// ---------------------------------------------------------------------------------------------
// CSG: coinciding faces.

/// The box [lo, hi] as a CSG solid.
fn csg_box(lo: DVec3, hi: DVec3) -> raio::geometry::csg::Solid {
    use raio::geometry::csg::{Solid, SolidKind};
    Solid::new(SolidKind::Box { lo, hi }, glam::DAffine3::IDENTITY)
}

/// A box minus a box that shares five of its faces' planes (the right half of the cube taken
/// away): seen from above and in front, no ray may meet a surface in the removed half (a speck),
/// where the naive difference — each operand's crossings kept by the other's inside test at the
/// f32 hit point — keeps the coinciding faces by the rounding of that point.
#[test]
fn a_box_minus_a_box_sharing_its_faces_leaves_no_specks() {
    use raio::geometry::csg::{Csg, Node, Op};
    use raio::scene::CsgObject;
    let (a, b) = (
        csg_box(DVec3::splat(-1.0), DVec3::ONE),
        csg_box(DVec3::new(0.0, -1.0, -1.0), DVec3::ONE),
    );
    let root = Node::Op(
        Op::Difference,
        Box::new(Node::Leaf(0)),
        Box::new(Node::Leaf(1)),
    );
    let csg = Csg::new(root, vec![a, b]);
    let mut scene = scene_of(vec![], vec![], vec![]);
    scene.csg.push(CsgObject {
        name: "cut cube".into(),
        csg: std::sync::Arc::new(csg),
        materials: vec![0, 0],
    });
    scene.validate().expect("valid");
    let accel = accel_of(&scene);
    let csg = &scene.csg[0].csg;
    let cam = camera(
        Vec3::new(2.5, 3.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        45.0,
        0.01,
        400,
    );
    let (mut specks, mut naive_specks, mut hits) = (0, 0, 0);
    for j in 0..400 {
        for i in 0..400 {
            let ray = cam.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
            if let Some(hit) = accel.intersect(&ray) {
                hits += 1;
                specks += usize::from(ray.at(hit.t).x > 1e-4);
            }
            let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
            let mut crossings = Vec::new();
            for (k, s) in csg.solids.iter().enumerate() {
                s.spans(o, d, &mut |t0, t1| crossings.extend([(t0, k), (t1, k)]));
            }
            crossings.sort_by(|x, y| x.0.total_cmp(&y.0));
            let first = crossings.into_iter().find(|&(t, k)| {
                let p = ray.at(t as f32).as_dvec3();
                t > 0.0 && (k == 0) != csg.solids[1 - k].contains(p)
            });
            naive_specks += usize::from(first.is_some_and(|(t, _)| ray.at(t as f32).x > 1e-4));
        }
    }
    println!("cut cube: {hits} hits, {specks} specks; naive difference {naive_specks} specks");
    assert!(hits > 10_000, "only {hits} rays hit the cut cube");
    assert_eq!(
        specks, 0,
        "{specks} rays meet a surface of the removed half"
    );
    assert!(
        naive_specks > 1000,
        "the naive difference shows only {naive_specks} specks"
    );
}

// ---------------------------------------------------------------------------------------------
// Implicit surfaces.

/// An isosurface (interval arithmetic, no gradient bound) and a blob, each a CSG tree of one.
fn implicit_scene() -> Scene {
    use raio::geometry::csg::{Csg, Node, Solid, SolidKind};
    use raio::geometry::implicit::{Blob, Component, Container, Implicit, Isosurface};
    use raio::scene::CsgObject;
    use std::sync::Arc;
    let container = Container::Box {
        lo: DVec3::splat(-1.5),
        hi: DVec3::splat(1.5),
    };
    let wobbly = "f_sphere(x, y, z, 1) + 0.05*sin(7*x)*sin(7*y)*sin(7*z)";
    let iso = Isosurface::new(wobbly, 0.0, container, None).unwrap();
    let at = |x: f64| Component {
        center: DVec3::new(x, 0.0, 0.0),
        radius: 1.0,
        strength: 1.0,
    };
    let blob = Blob::new(vec![at(4.0), at(4.7)], 0.4);
    let mut scene = scene_of(vec![], vec![], vec![]);
    for (name, shape) in [
        ("iso", Implicit::Isosurface(iso)),
        ("blob", Implicit::Blob(blob)),
    ] {
        let solid = Solid::new(
            SolidKind::Implicit(Arc::new(shape)),
            glam::DAffine3::IDENTITY,
        );
        scene.csg.push(CsgObject {
            name: name.into(),
            csg: Arc::new(Csg::new(Node::Leaf(0), vec![solid])),
            materials: vec![0],
        });
    }
    scene.prepare();
    scene
}

/// Tolerance: 0 self-hits of rays spawned from an isosurface's and a blob's hit points (32×32
/// camera rays on each, 24 directions in the normal's hemisphere from each hit; a self-hit is a
/// hit of the same surface within 1e-3); a ray from the rounded hit point itself, with no
/// offset, must self-hit. The camera rays also agree with the f64 reference (primitive, t to
/// 1e-5).
#[test]
fn spawned_rays_never_hit_their_own_implicit_surface() {
    let scene = implicit_scene();
    let accel = accel_of(&scene);
    let reference = Reference::new(&scene);
    let mut rng = PixelRng::new(9, 1, 2);
    let (mut rays, mut self_hits, mut naive_hits, mut reference_off) = (0, 0, 0, 0);
    for centre in [Vec3::ZERO, Vec3::new(4.35, 0.0, 0.0)] {
        for i in 0..32 {
            for j in 0..32 {
                let (u, v) = ((i as f32 + 0.5) / 16.0 - 1.0, (j as f32 + 0.5) / 16.0 - 1.0);
                let camera_ray = Ray::new(centre + Vec3::new(0.0, 0.0, 6.0), Vec3::new(u, v, -6.0));
                let exact = reference.closest(&camera_ray);
                let Some(hit) = accel.intersect(&camera_ray) else {
                    reference_off += usize::from(exact.is_some());
                    continue;
                };
                reference_off += usize::from(exact.is_none_or(|e| {
                    e.prim != hit.prim || (e.t - f64::from(hit.t)).abs() > 1e-5 * e.t
                }));
                let sp = surface_point(&scene, &accel, &camera_ray, &hit);
                let n = sp.geometric_normal;
                for _ in 0..24 {
                    let mut w = uniform_direction(&mut rng);
                    if w.dot(n) < 0.0 {
                        w = -w;
                    }
                    rays += 1;
                    // A hit of the same surface within 1e-3 is the spawn's own point (the surfaces'
                    // concave parts are met again legitimately further away).
                    let own = |h: Option<Hit>| {
                        usize::from(h.is_some_and(|h| h.prim == hit.prim && h.t < 1e-3))
                    };
                    self_hits += own(accel.intersect(&Ray::spawn(sp.p, sp.p_error, n, w)));
                    naive_hits += own(accel.intersect(&Ray::new(sp.p, w)));
                }
            }
        }
    }
    println!(
        "{rays} rays spawned from implicit surfaces: {self_hits} self-hits (no offset: \
         {naive_hits}); camera rays off the f64 reference: {reference_off}"
    );
    assert_eq!(reference_off, 0, "the BVH and the f64 reference disagree");
    assert!(rays > 20_000, "only {rays} rays");
    assert_eq!(self_hits, 0, "spawned rays hit their own implicit surface");
    assert!(naive_hits > 0, "the unoffset ray should self-hit");
}

/// The wave y = h(x, z) over [0, 3]²: a patch whose control points sit on a uniform grid in x
/// and z (so x = 3u, z = 3v exactly), a ridge (top 0.26 at z ≈ 0.63) then a trough along x.
fn bump_net() -> [Vec3; 16] {
    let heights = [0.0f32, 0.9, -0.9, 0.0];
    std::array::from_fn(|k| {
        let (i, j) = (k / 4, k % 4);
        Vec3::new(j as f32, heights[i], i as f32)
    })
}

#[test]
fn a_bezier_patch_seen_edge_on_is_hit_at_the_height_field() {
    use raio::geometry::bezier::{Piece, local};
    let net = bump_net();
    let wide = net.map(|p| p.as_dvec3());
    let mut scene = scene_of(vec![], vec![], vec![]);
    for piece in Piece::pieces(net) {
        let shape = CurvedShape {
            kind: CurvedKind::Patch(piece),
            origin: Vec3::ZERO,
            axes: [Vec3::X, Vec3::Y, Vec3::Z],
        };
        scene.curved.push(Curved { shape, material: 0 });
    }
    let accel = accel_of(&scene);
    let height = |p: DVec3| local(&wide, p.x / 3.0, p.z / 3.0).p.y;
    let (mut crossing, mut wrong, mut naive_wrong, mut worst) = (0, 0, 0, 0.0f64);
    for k in 0..400 {
        // Rays along +z through the ridge, up to just under its top, dipping by 1e-4 to 1e-2
        // radians: each enters the ridge, leaves it, and meets the patch again past the trough.
        let slope = 10f64.powf(-4.0 + 2.0 * f64::from(k % 7) / 6.0);
        let top = 0.259 - 0.15 * f64::from(k % 20) / 19.0;
        let o = DVec3::new(0.2 + 2.6 * f64::from(k / 20) / 19.0, top, -1.0);
        let d = DVec3::new(0.0, -slope, 1.0).normalize();
        // Truth: the first sign change of ray height minus surface height, by fine steps and
        // bisection in f64.
        let above = |t: f64| (o + d * t).y - height(o + d * t);
        let steps = 20_000;
        let t_end = 4.0 / d.z;
        let first = (1..=steps)
            .map(|s| t_end * f64::from(s) / f64::from(steps))
            .find(|&t| (o + d * t).z >= 0.0 && (o + d * t).z <= 3.0 && above(t) <= 0.0);
        let ray = Ray::new(o.as_vec3(), d.as_vec3());
        let fast = accel.intersect(&ray).map(|h| f64::from(h.t));
        let naive = whole_patch_newton(&wide, o, d);
        let Some(t_in) = first else {
            // No crossing the steps see: a hit must still lie on the surface (a tangent one).
            wrong += usize::from(fast.is_some_and(|t| above(t).abs() > 1e-6));
            continue;
        };
        let (mut lo, mut hi) = (t_in - t_end / f64::from(steps), t_in);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if above(mid) > 0.0 { lo = mid } else { hi = mid }
        }
        crossing += 1;
        match fast {
            Some(t) if (t - hi).abs() <= 1e-5 * t_end => {
                let p = o + d * t;
                worst = worst.max((p.y - height(p)).abs());
            }
            _ => wrong += 1,
        }
        if naive.is_none_or(|t| (t - hi).abs() > 1e-5 * t_end) {
            naive_wrong += 1;
        }
    }
    eprintln!(
        "edge-on patch: {crossing} rays cross it, {wrong} wrong (plain Newton on the whole \
         patch: {naive_wrong}); worst |y - h| {worst:.2e}"
    );
    // None wrong, rays all but tangent to the ridge's top included; the textbook method gets
    // most wrong (the test can fail).
    assert!(crossing > 100);
    assert_eq!(wrong, 0, "{wrong} of {crossing}");
    assert!(naive_wrong > 10);
    assert!(worst < 1e-6);
}

/// The textbook method: Newton on the whole patch from its centre, undamped, 16 steps.
fn whole_patch_newton(net: &[DVec3; 16], o: DVec3, d: DVec3) -> Option<f64> {
    let (n1, n2) = d.any_orthonormal_pair();
    let (mut u, mut v) = (0.5, 0.5);
    for _ in 0..16 {
        let l = raio::geometry::bezier::local(net, u, v);
        let r = l.p - o;
        let (f, g) = (n1.dot(r), n2.dot(r));
        let (a, b, c, e) = (n1.dot(l.pu), n1.dot(l.pv), n2.dot(l.pu), n2.dot(l.pv));
        let det = a * e - b * c;
        u -= (e * f - b * g) / det;
        v -= (a * g - c * f) / det;
    }
    let p = raio::geometry::bezier::local(net, u, v).p;
    let on_ray = (p - o).reject_from_normalized(d).length() < 1e-9;
    let inside = (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v);
    (on_ray && inside).then(|| (p - o).dot(d))
}

/// A straight round curve seen end-on: rays along its axis (exactly, and tilted by 1e-9) meet
/// the end sphere where the analytic sphere does, to 1e-9 of the distance; there the leaf's
/// tangent-cone quadratic has a zero leading and middle coefficient, and the textbook root
/// formula (−b − √disc) / a divides 0 by 0.
#[test]
fn a_round_curve_seen_end_on_is_hit_on_its_end_sphere() {
    use raio::geometry::curve::Segment;
    let r = 0.2f32;
    let points = [0.0f32, 1.0, 2.0, 3.0].map(|z| Vec3::new(0.0, 0.0, z));
    let pieces: Vec<CurvedShape> = Segment::pieces(points, [r; 4], false)
        .into_iter()
        .map(|piece| CurvedShape {
            kind: CurvedKind::Curve(piece),
            origin: Vec3::ZERO,
            axes: [Vec3::X, Vec3::Y, Vec3::Z],
        })
        .collect();
    let mut rng = PixelRng::new(7, 0, 0);
    let (mut worst, mut wrong, mut naive_nan) = (0.0f64, 0, 0);
    for i in 0..400 {
        let rho = if i == 0 {
            0.0
        } else {
            0.999 * f64::from(r) * f64::from(rng.next_f32()).sqrt()
        };
        let phi = std::f64::consts::TAU * f64::from(rng.next_f32());
        let tilt = if i % 2 == 0 { 0.0 } else { 1e-9 };
        let o = DVec3::new(rho * phi.cos(), rho * phi.sin(), 10.0);
        let d = DVec3::new(tilt, 0.0, -1.0).normalize();
        let hit = pieces
            .iter()
            .filter_map(|s| s.intersect_f64(o, d, 0.0, f64::INFINITY))
            .min_by(f64::total_cmp);
        // The end sphere at z = 3 (the ray's x drifts by at most 1e-8 over its length).
        let q = o - DVec3::new(0.0, 0.0, 3.0);
        let (b, c) = (q.dot(d), q.dot(q) - f64::from(r).powi(2));
        let expected = -b - (b * b - c).sqrt();
        match hit {
            Some(t) => worst = worst.max((t - expected).abs()),
            None => wrong += 1,
        }
        // The textbook cone-side quadratic of the straight piece (axis z, constant radius).
        let (a, bb) = (d.x * d.x + d.y * d.y, o.x * d.x + o.y * d.y);
        let disc = bb * bb - a * (o.x * o.x + o.y * o.y - f64::from(r).powi(2));
        if !((-bb - disc.sqrt()) / a).is_finite() {
            naive_nan += 1;
        }
    }
    println!(
        "end-on curve: worst |t - t_sphere| {worst:.1e}, {wrong} of 400 wrong; textbook quadratic non-finite in {naive_nan}"
    );
    assert_eq!(wrong, 0);
    assert!(worst <= 1e-8, "{worst}");
    assert!(naive_nan >= 100, "{naive_nan}");
}
