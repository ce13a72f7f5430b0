//! CSG through the public API: the lens (intersection) and crescent (difference) of two spheres
//! traced through the scene's BVH on a grid of rays against the closed-form answer (which
//! surface, where), beside a naive combination that takes the first surface of either operand,
//! which the same test shows failing; a glass difference whose rays start inside the solid; the rasterizer's A-buffer
//! against the tracer (`raio compare`); and the TOML tables' errors.

mod common;

use std::sync::Arc;

use common::lambert;
use glam::{DAffine3, DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::csg::{Csg, Node, Op, Solid, SolidKind};
use raio::geometry::ray::Ray;
use raio::scene::{CsgObject, PrimRef, Scene};

/// The two spheres: radius 1 at x = ∓0.5.
const CENTERS: [f64; 2] = [-0.5, 0.5];

fn ball(x: f64) -> Solid {
    Solid::new(
        SolidKind::Sphere {
            center: DVec3::new(x, 0.0, 0.0),
            radius: 1.0,
        },
        DAffine3::IDENTITY,
    )
}

fn pair(op: Op) -> Csg {
    let root = Node::Op(op, Box::new(Node::Leaf(0)), Box::new(Node::Leaf(1)));
    Csg::new(root, vec![ball(CENTERS[0]), ball(CENTERS[1])])
}

fn scene_of(csg: Csg) -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(lambert(Vec3::splat(0.8)));
    let leaves = csg.solids.len();
    scene.csg.push(CsgObject {
        name: "test".into(),
        csg: Arc::new(csg),
        materials: vec![0; leaves],
    });
    scene.validate().expect("valid scene");
    scene
}

/// The height of the two balls' common profile over the line at distance² `r2` from both
/// centres' axis: their surfaces lie at ±√(1 − r2) about each centre.
fn half_chord(r2: f64) -> Option<f64> {
    (r2 < 1.0).then(|| (1.0 - r2).sqrt())
}

/// The closed-form first hit (t, leaf) of the grid ray at (u, v) from distance 5: the lens seen
/// down −z (it shows both balls' surfaces), the crescent seen down −x (it shows the first
/// ball's surface and, inside the bite, the second's).
fn analytic(op: Op, u: f64, v: f64) -> Option<(f64, u32)> {
    if op == Op::Intersection {
        // Ray (u, v, 5 − t): inside both discs; it enters the lens through the lower front.
        let za = half_chord((u - CENTERS[0]).powi(2) + v * v)?;
        let zb = half_chord((u - CENTERS[1]).powi(2) + v * v)?;
        return Some(if za < zb {
            (5.0 - za, 0)
        } else {
            (5.0 - zb, 1)
        });
    }
    // Ray (5 − t, u, v): both balls span ±s about their centres. The first ball's front
    // (−0.5 + s) lies inside the second (which reaches down to 0.5 − s) when s ≥ 0.5: then the
    // bite's floor, the second ball's back at 0.5 − s, is what the ray meets.
    let s = half_chord(u * u + v * v)?;
    Some(if s >= 0.5 {
        (5.0 - (CENTERS[1] - s), 1)
    } else {
        (5.0 - (CENTERS[0] + s), 0)
    })
}

/// The grid ray at (u, v) for `op`'s view.
fn grid_ray(op: Op, u: f32, v: f32) -> Ray {
    if op == Op::Intersection {
        Ray::new(Vec3::new(u, v, 5.0), Vec3::NEG_Z)
    } else {
        Ray::new(Vec3::new(5.0, u, v), Vec3::NEG_X)
    }
}

/// The naive combination: the first surface of either operand, as if they were a group.
fn naive(csg: &Csg, ray: &Ray) -> Option<(f64, u32)> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let mut first: Option<(f64, u32)> = None;
    for (k, s) in csg.solids.iter().enumerate() {
        s.spans(o, d, &mut |t0, _| {
            if t0 > 0.0 && first.is_none_or(|(t, _)| t0 < t) {
                first = Some((t0, k as u32));
            }
        });
    }
    first
}

/// Rays on an n×n grid over [−1.6, 1.6]², and how many disagree with the closed form (a
/// different surface, a hit or miss the other lacks, or t off by more than 1e-5 relative):
/// raio's through the BVH, and the naive combination's; and how many hit.
fn disagreements(op: Op, n: usize) -> (usize, usize, usize) {
    let scene = scene_of(pair(op));
    let accel = Accel::build(&scene, BuildPreset::default());
    let csg = &scene.csg[0].csg;
    let (mut ours, mut theirs, mut hits) = (0, 0, 0);
    for i in 0..n {
        for j in 0..n {
            let u = (-1.6 + 3.2 * (i as f64 + 0.5) / n as f64) as f32;
            let v = (-1.6 + 3.2 * (j as f64 + 0.5) / n as f64) as f32;
            let ray = grid_ray(op, u, v);
            let exact = analytic(op, f64::from(u), f64::from(v));
            hits += usize::from(exact.is_some());
            let got = accel.intersect(&ray).map(|h| {
                let leaf = match accel.prim_ref(h.prim) {
                    PrimRef::Csg { leaf, .. } => leaf as u32,
                    other => panic!("hit {other:?}"),
                };
                (f64::from(h.t), leaf)
            });
            let wrong = |answer: Option<(f64, u32)>| match (answer, exact) {
                (Some((t, k)), Some((te, ke))) => k != ke || (t - te).abs() > 1e-5 * te,
                (None, None) => false,
                _ => true,
            };
            ours += usize::from(wrong(got));
            theirs += usize::from(wrong(naive(csg, &ray)));
        }
    }
    (ours, theirs, hits)
}

#[test]
fn the_lens_and_the_crescent_match_their_closed_forms_where_a_naive_combination_fails() {
    for (op, name) in [(Op::Intersection, "lens"), (Op::Difference, "crescent")] {
        let (ours, naive, hits) = disagreements(op, 400);
        println!("{name}: {hits} of 160000 rays hit; raio disagrees on {ours}, naive on {naive}");
        assert_eq!(
            ours, 0,
            "{name}: raio disagrees with the closed form on {ours} rays"
        );
        assert!(
            naive > 1000,
            "{name}: the naive combination disagrees on only {naive} rays"
        );
    }
}

#[test]
fn rays_from_inside_a_difference_find_its_inner_surfaces() {
    let scene = scene_of(pair(Op::Difference));
    let accel = Accel::build(&scene, BuildPreset::default());
    // From inside the crescent's solid part, along +x: the cut (ball 1's surface) at x = −0.5.
    let ray = Ray::new(Vec3::new(-1.2, 0.0, 0.0), Vec3::X);
    let hit = accel.intersect(&ray).expect("the cut");
    assert!((hit.t - 0.7).abs() < 1e-6, "t {}", hit.t);
    assert_eq!(accel.prim_ref(hit.prim), PrimRef::Csg { csg: 0, leaf: 1 });
    // The cut's normal points out of the crescent, into the bite: +x.
    let sp = raio::integrator::surface::surface_point(&scene, &accel, &ray, &hit);
    assert!(sp.geometric_normal.abs_diff_eq(Vec3::NEG_X, 1e-5));
    assert!(
        !sp.front_face,
        "a ray from inside leaves through the back of the surface"
    );
    let csg = &scene.csg[0].csg;
    assert!(csg.contains(DVec3::new(-1.2, 0.0, 0.0)) && !csg.contains(DVec3::ZERO));
}

#[test]
fn the_rasterizers_a_buffer_sees_what_the_tracer_sees() {
    use raio::camera::Camera;
    use raio::job::options::RenderOptions;
    use raio::measure::compare::compare;
    use raio::raster::{Method, RasterOptions};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/csg.toml");
    let scene = Scene::load(&path).expect("scenes/csg.toml loads");
    let accel = Accel::build(&scene, BuildPreset::default());
    let camera = Camera::new(&scene.cameras[0], 320, 180);
    let options = RenderOptions {
        spp: 1,
        ..RenderOptions::default()
    };
    for method in Method::ALL {
        let raster = RasterOptions {
            method,
            ..RasterOptions::default()
        };
        let c = compare(&scene, &accel, &camera, &options, &raster).expect("compare");
        let cov = &c.coverage;
        println!(
            "{}: agreement {:.5}, silhouette {}, interior {:?}, FLIP {:.5}",
            method.name(),
            cov.agreement(),
            cov.silhouette,
            cov.interior,
            c.difference.mean_flip
        );
        assert!(
            cov.agreement() >= 0.999,
            "{}: {}",
            method.name(),
            cov.agreement()
        );
        assert!(
            cov.interior.is_empty(),
            "{}: {:?}",
            method.name(),
            cov.interior
        );
        assert!(c.difference.mean_flip <= 0.005);
    }
}

#[test]
fn toml_trees_nest_inherit_materials_and_compose_transforms() {
    let text = r#"
[[material]]
name = "glass"
transmission = 1
[[material]]
name = "red"
diffuse = [0.8, 0.1, 0.1]

[[box]]
min = [-1, -1, -1]
max = [1, 1, 1]
translate = [0, 0, -10]
material = "red"

[[csg]]
operation = "merge"
material = "glass"
translate = [5, 0, 0]
[[csg.operand]]
csg = { operation = "difference", operand = [
    { box = { min = [-1, -1, -1], max = [1, 1, 1] } },
    { sphere = { radius = 1.2 }, material = "red" },
] }
[[csg.operand]]
torus = { major_radius = 2, minor_radius = 0.5 }
scale = 2
"#;
    let scene = raio::scene::toml::parse(text, std::path::Path::new("t.toml")).expect("parses");
    assert_eq!(scene.csg.len(), 2);
    let (glass, red) = (0, 1);
    assert_eq!(scene.csg[0].materials, vec![red]);
    assert_eq!(scene.csg[1].materials, vec![glass, red, glass]);
    let accel = Accel::build(&scene, BuildPreset::default());
    // The box moved to z = −10: its front face at z = −9 (the ray starts past the torus).
    let hit = accel
        .intersect(&Ray::new(Vec3::new(0.5, 0.2, -8.5), Vec3::NEG_Z))
        .unwrap();
    assert!((hit.t - 0.5).abs() < 1e-5, "t {}", hit.t);
    assert_eq!(accel.prim_ref(hit.prim), PrimRef::Csg { csg: 0, leaf: 0 });
    // The tree moved to x = 5; the torus scaled by 2 (tube 1 around a circle of radius 4): from
    // above at x = 5 + 4, the tube's top at y = 1; at x = 5.95 the cube's top face, which lies
    // outside the subtracted ball there (0.95² + 1² > 1.2²).
    let down = |x: f32| accel.intersect(&Ray::new(Vec3::new(x, 10.0, 0.0), Vec3::NEG_Y));
    let tube = down(9.0).unwrap();
    assert!((tube.t - 9.0).abs() < 1e-4, "t {}", tube.t);
    assert_eq!(accel.prim_ref(tube.prim), PrimRef::Csg { csg: 1, leaf: 2 });
    let top = down(5.95).unwrap();
    assert!((top.t - 9.0).abs() < 1e-5, "t {}", top.t);
    assert_eq!(accel.prim_ref(top.prim), PrimRef::Csg { csg: 1, leaf: 0 });
}

/// The tree's leaves under a union chain: what a z-buffer that draws every operand sees.
fn as_union(csg: &Csg) -> Csg {
    let n = csg.solids.len() as u32;
    let root = (1..n).fold(Node::Leaf(0), |left, k| {
        Node::Op(Op::Union, Box::new(left), Box::new(Node::Leaf(k)))
    });
    Csg::new(root, csg.solids.clone())
}

#[test]
fn the_a_buffer_agrees_with_the_tracer_where_a_plain_z_buffer_of_the_operands_does_not() {
    use raio::camera::Camera;
    use raio::job::options::RenderOptions;
    use raio::raster::{RasterOptions, visibility};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/csg.toml");
    let scene = Scene::load(&path).expect("scenes/csg.toml loads");
    let mut naive = scene.clone();
    for c in &mut naive.csg {
        c.csg = Arc::new(as_union(&c.csg));
    }
    let accel = Accel::build(&scene, BuildPreset::default());
    let camera = Camera::new(&scene.cameras[0], 320, 180);
    let options = RenderOptions {
        spp: 1,
        ..RenderOptions::default()
    };
    let (window, samples) = (options.window(&camera), options.samples());
    let raster = RasterOptions::default();
    let (ours, _) = visibility(&scene, &camera, window, &samples, &raster);
    let (plain, _) = visibility(&naive, &camera, window, &samples, &raster);
    let (mut off, mut naive_off) = (0, 0);
    for (k, ray) in ours.rays.iter().enumerate() {
        let traced = accel.intersect(ray).map(|h| h.prim);
        off += usize::from(ours.hits[k].map(|h| h.prim) != traced);
        naive_off += usize::from(plain.hits[k].map(|h| h.prim) != traced);
    }
    println!(
        "A-buffer: {off} of {} samples see another surface than the tracer; plain z-buffer of the operands: {naive_off}",
        ours.rays.len()
    );
    assert!(off < 100, "{off}");
    assert!(naive_off > 10 * off.max(100), "{naive_off}");
}
