//! Shadow rays filtered through glass by one walk of the tree (`Tracer::light_through`), on both
//! tree widths and every kernel set: a glass sphere's transmission² × Beer–Lambert over its
//! analytic chord (which counting only the sphere's nearest point fails); a tessellated glass
//! sphere through its vertices and edge midpoints against the polyhedron's exact chord and the
//! closest-hit loop (no crossing counted twice where triangles meet, though the walk meets them
//! all); a CSG lens and a hollow CSG shell against their chords and the closest-hit loop; an
//! instanced glass mesh; an opaque object behind glass; the limit of sixteen surfaces; and the
//! same bytes from one and two threads for a glass scene.

mod common;

use std::sync::Arc;

use common::{accels, icosphere, lambert, relative};
use glam::{DAffine3, DVec3, Mat4, Vec3};
use raio::geometry::csg::{Csg, Node, Op, Solid, SolidKind};
use raio::geometry::ray::Ray;
use raio::integrator::shade::Occlusion;
use raio::integrator::surface::surface_point;
use raio::integrator::{RayCounts, Tracer};
use raio::material::{Dielectric, Material};
use raio::scene::{CsgObject, Instance, Prototype, Scene, Sphere};

/// Transmission colour of the test glass, and its absorption coefficient (per unit).
const TRANSMISSION: Vec3 = Vec3::new(0.9, 0.8, 0.95);
const SIGMA: Vec3 = Vec3::new(0.7, 0.2, 1.1);

/// Black, but for its glass: only the filter colour and absorption matter here.
fn glass() -> Material {
    let dielectric = Dielectric {
        ior: 1.5,
        transmission: TRANSMISSION,
        absorption: SIGMA,
        thin_walled: false,
        dispersion: 0.0,
    };
    Material {
        dielectric: Some(dielectric),
        ..lambert(Vec3::ZERO)
    }
}

/// A scene of glass (material 0) and a grey Lambert (material 1).
fn scene_with(build: impl FnOnce(&mut Scene)) -> Scene {
    let mut scene = Scene {
        materials: vec![glass(), lambert(Vec3::splat(0.5))],
        ..Scene::default()
    };
    build(&mut scene);
    scene.validate().expect("valid scene");
    scene
}

/// A shadow ray from `from` to just short of `to`, as `Ray::spawn_to` makes them.
fn shadow(from: Vec3, to: Vec3) -> Ray {
    Ray {
        t_max: 1.0 - 1e-4,
        ..Ray::new(from, to - from)
    }
}

/// The walk's answer and the closest-hit loop's, for `ray`; checks one ray counted.
fn both(tracer: &Tracer<'_>, ray: &Ray) -> (Vec3, Vec3) {
    let mut counts = RayCounts::default();
    let walk = tracer.light_through(ray, Occlusion::Light, &mut counts);
    assert_eq!(counts.shadow, 1, "one shadow ray a query");
    (walk, tracer.light_through_closest(ray))
}

/// What a chord of `length` through the test glass leaves of the light: two surfaces' colour
/// and the absorption over it.
fn through_chord(length: f32) -> Vec3 {
    TRANSMISSION * TRANSMISSION * (-SIGMA * length).exp()
}

#[test]
fn a_glass_sphere_filters_its_transmission_squared_and_its_chord() {
    let r = 1.0f32;
    let scene = scene_with(|s| {
        s.spheres.push(Sphere {
            center: Vec3::ZERO,
            radius: r,
            material: 0,
        })
    });
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let mut worst = 0.0f32;
        for d in [0.0f32, 0.3, 0.6, 0.9, 0.99] {
            let ray = shadow(Vec3::new(d, 0.0, -3.0), Vec3::new(d, 0.0, 3.0));
            let (walk, closest) = both(&tracer, &ray);
            let expected = through_chord(2.0 * (r * r - d * d).sqrt());
            // Counting the sphere once, at its nearest point: one colour, no chord.
            let nearest_only = TRANSMISSION;
            let error = relative(walk, expected);
            worst = worst.max(error);
            assert!(error < 1e-4, "{name} d = {d}: {walk} against {expected}");
            assert!(relative(closest, expected) < 1e-4, "{name}: loop {closest}");
            assert!(
                relative(nearest_only, expected) > 1e-2,
                "the naive answer must fail at d = {d}"
            );
        }
        println!("{name}: worst relative error {worst:.2e} (bound 1e-4)");
    }
}

#[test]
fn a_tessellated_glass_sphere_counts_shared_edges_and_vertices_once() {
    let r = 1.0f32;
    let mesh = icosphere(4, r, Vec3::ZERO);
    let positions = mesh.positions.clone();
    let mut edges = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if a < b {
                edges.push((a, b));
            }
        }
    }
    let scene = scene_with(|s| s.meshes.push(mesh));
    // Through each of a sample of vertices (the chord to the opposite vertex is the diameter)
    // and of edge midpoints (2|m|: the icosphere is centrally symmetric).
    let mut aims: Vec<Vec3> = positions.iter().step_by(7).copied().collect();
    aims.extend(
        edges
            .iter()
            .step_by(11)
            .map(|&(a, b)| 0.5 * (positions[a] + positions[b])),
    );
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let (mut worst, mut worst_loop, mut met_twice, mut margin) = (0.0f32, 0.0f32, 0, 0.0f32);
        for &m in &aims {
            let dir = m.normalize();
            let ray = shadow(m + 3.0 * dir, m - 3.0 * dir);
            let (walk, closest) = both(&tracer, &ray);
            let expected = through_chord(2.0 * m.length());
            worst = worst.max(relative(walk, expected));
            worst_loop = worst_loop.max(relative(walk, closest));
            // What the walk meets: every triangle at a shared edge or vertex.
            let mut hits = Vec::new();
            accel.intersect_all(&ray, &mut hits);
            if hits.len() > 2 {
                met_twice += 1;
                // Counting each triangle met is the naive answer, and it fails.
                let naive =
                    TRANSMISSION.powf(hits.len() as f32) * (-SIGMA * 2.0 * m.length()).exp();
                assert!(relative(naive, expected) > 1e-2, "{name}: naive passes");
            }
            // How close duplicates come to the error bounds that merge them.
            for pair in hits.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                if (a.t - b.t).abs() < 1e-3 {
                    let pa = surface_point(&scene, &accel, &ray, &a);
                    let pb = surface_point(&scene, &accel, &ray, &b);
                    let ratio = pa.p.distance(pb.p) / (pa.p_error.length() + pb.p_error.length());
                    margin = margin.max(ratio);
                }
            }
        }
        println!(
            "{name}: {} rays, {met_twice} meeting more than two triangles; worst relative error \
             {worst:.2e} against the chord (bound 1e-4), {worst_loop:.2e} against the closest-hit \
             loop (bound 1e-4); duplicates' distance / error bound up to {margin:.3}",
            aims.len()
        );
        assert!(met_twice > 100, "the rays must meet shared edges");
        assert!(margin <= 1.0, "{name}: duplicates the bound does not merge");
        assert!(worst < 1e-4 && worst_loop < 1e-4, "{name}");
    }
}

/// A CSG object of glass leaves.
fn csg_scene(root: Node, solids: Vec<Solid>) -> Scene {
    scene_with(|s| {
        let leaves = solids.len();
        s.csg.push(CsgObject {
            name: "glass".into(),
            csg: Arc::new(Csg::new(root, solids)),
            materials: vec![0; leaves],
        })
    })
}

fn ball(z: f64, radius: f64) -> Solid {
    Solid::new(
        SolidKind::Sphere {
            center: DVec3::new(0.0, 0.0, z),
            radius,
        },
        DAffine3::IDENTITY,
    )
}

/// A solid to check: its name, scene, chord at offset d, and surfaces crossed.
type Case<'a> = (&'a str, &'a Scene, &'a dyn Fn(f32) -> f32, u32);

#[test]
fn csg_lens_and_shell_filter_over_their_chords() {
    let pair = |op| Node::Op(op, Box::new(Node::Leaf(0)), Box::new(Node::Leaf(1)));
    // The lens of two unit balls at z = ∓0.5: chord 2(√(1 − d²) − 0.5) at offset d. The shell
    // (a ball of radius 1 less one of 0.5): four surfaces, chord 2(√(1 − d²) − √(0.25 − d²)).
    let lens = csg_scene(
        pair(Op::Intersection),
        vec![ball(-0.5, 1.0), ball(0.5, 1.0)],
    );
    let shell = csg_scene(pair(Op::Difference), vec![ball(0.0, 1.0), ball(0.0, 0.5)]);
    let lens_chord = |d: f32| 2.0 * ((1.0 - d * d).sqrt() - 0.5);
    let shell_chord = |d: f32| 2.0 * ((1.0 - d * d).sqrt() - (0.25 - d * d).sqrt());
    let cases: [Case; 2] = [
        ("lens", &lens, &lens_chord, 2),
        ("shell", &shell, &shell_chord, 4),
    ];
    for (what, scene, chord, surfaces) in cases {
        for (name, accel) in accels(scene) {
            let tracer = Tracer::new(scene, &accel, 4);
            let (mut worst, mut worst_loop) = (0.0f32, 0.0f32);
            for d in [0.0f32, 0.1, 0.2, 0.4] {
                let ray = shadow(Vec3::new(d, 0.0, -3.0), Vec3::new(d, 0.0, 3.0));
                let (walk, closest) = both(&tracer, &ray);
                let expected = TRANSMISSION.powf(surfaces as f32) * (-SIGMA * chord(d)).exp();
                // The nearest event alone: one colour and no chord.
                assert!(relative(TRANSMISSION, expected) > 1e-2);
                worst = worst.max(relative(walk, expected));
                worst_loop = worst_loop.max(relative(walk, closest));
            }
            println!(
                "{what} {name}: worst relative error {worst:.2e} against the chord, \
                 {worst_loop:.2e} against the closest-hit loop (bounds 1e-4)"
            );
            assert!(worst < 1e-4 && worst_loop < 1e-4, "{what} {name}");
        }
    }
}

#[test]
fn an_instanced_glass_mesh_filters_as_the_closest_hit_loop_does() {
    let scene = scene_with(|s| {
        s.prototypes.push(Prototype {
            name: "ball".into(),
            meshes: vec![icosphere(3, 1.0, Vec3::ZERO)],
            ..Default::default()
        });
        for x in [-1.5f32, 1.5] {
            s.instances.push(Instance {
                prototype: 0,
                world_from_object: Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                    * Mat4::from_scale(Vec3::new(1.0, 0.5, 0.8)),
            });
        }
        // A glass CSG sphere drawn through an instance, stretched: its two crossings come
        // from the prototype's analytic leaf.
        s.prototypes.push(Prototype {
            name: "csg ball".into(),
            csg: vec![CsgObject {
                name: "glass".into(),
                csg: Arc::new(Csg::new(Node::Leaf(0), vec![ball(0.0, 0.5)])),
                materials: vec![0],
            }],
            ..Default::default()
        });
        s.instances.push(Instance {
            prototype: 1,
            world_from_object: Mat4::from_scale(Vec3::new(1.0, 0.8, 1.2)),
        });
    });
    for (name, accel) in accels(&scene) {
        let tracer = Tracer::new(&scene, &accel, 4);
        let mut worst = 0.0f32;
        for k in 0..40 {
            let y = -0.45 + 0.9 * k as f32 / 39.0;
            let ray = shadow(Vec3::new(-4.0, y, 0.1), Vec3::new(4.0, 0.3 * y, -0.1));
            let (walk, closest) = both(&tracer, &ray);
            worst = worst.max(relative(walk, closest));
        }
        println!(
            "{name}: two instanced meshes and an instanced CSG sphere, worst relative \
             difference {worst:.2e} (bound 1e-4)"
        );
        assert!(worst < 1e-4, "{name}");
    }
}

#[test]
fn opaque_behind_glass_and_too_many_surfaces_block_the_light() {
    let ball = |z: f32, material: usize| Sphere {
        center: Vec3::new(0.0, 0.0, z),
        radius: 0.4,
        material,
    };
    let behind = scene_with(|s| s.spheres.extend([ball(0.0, 0), ball(2.0, 1)]));
    let ray = shadow(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 4.0));
    let in_front = shadow(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 1.0));
    for (name, accel) in accels(&behind) {
        let tracer = Tracer::new(&behind, &accel, 4);
        assert_eq!(both(&tracer, &ray), (Vec3::ZERO, Vec3::ZERO), "{name}");
        // Short of the opaque ball, the glass alone filters.
        let (glass_only, _) = both(&tracer, &in_front);
        assert!(relative(glass_only, through_chord(0.8)) < 1e-4, "{name}");
    }
    // Eight balls are sixteen surfaces, the most that pass; nine are eighteen.
    for (balls, passes) in [(8, true), (9, false)] {
        let scene = scene_with(|s| s.spheres.extend((0..balls).map(|k| ball(k as f32, 0))));
        let ray = shadow(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 12.0));
        for (name, accel) in accels(&scene) {
            let tracer = Tracer::new(&scene, &accel, 4);
            let (walk, closest) = both(&tracer, &ray);
            let expected = if passes {
                through_chord(0.8).powf(balls as f32)
            } else {
                Vec3::ZERO
            };
            println!("{balls} balls {name}: {walk} (loop {closest}), expected {expected}");
            assert!(
                relative(walk, expected) < 1e-4 || walk == expected,
                "{name}"
            );
            assert!(
                relative(closest, expected) < 1e-4 || closest == expected,
                "{name}"
            );
        }
    }
}

#[test]
fn a_glass_scene_renders_the_same_bytes_on_one_and_two_threads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("glass_{threads}.png"));
        let out = out.to_str().unwrap();
        let args = [
            "render",
            "scenes/glass_peers.toml",
            "--width",
            "96",
            "--threads",
            threads,
        ];
        images.push(common::rendered(
            &[&args[..], &["-q", "-o", out]].concat(),
            root,
        ));
    }
    println!("{} bytes each", images[0].len());
    assert!(images[0] == images[1], "the thread count changed the image");
}
