//! The z-buffer rasterizer: the top-left fill rule, the depth buffer's far initialisation and
//! reversed-Z precision, perspective-correct interpolation, back-face removal, near-plane
//! clipping, the tracer's sample pattern, the spheres' level of detail, and flat / Gouraud /
//! Phong shading of a specular tessellated sphere against the tracer's analytic one.

mod common;

use glam::{DVec3, Mat4, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::camera::CameraSpec;
use raio::film::Film;
use raio::film::sample_buffer::{NO_PRIM, SampleBuffer};
use raio::film::window::PixelWindow;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::{Attenuation, Light, LightKind};
use raio::material::{Material, Shading};
use raio::measure::compare::{coverage, raster_ids, trace_ids};
use raio::measure::image_metrics::image_difference;
use raio::raster::{RasterOptions, raster, visibility};
use raio::sampler::SamplePattern;
use raio::sampler::Samples;
use raio::scene::{Mesh, Scene, Sphere};

use common::{icosphere, lambert, orthographic_camera, perspective_camera, point_light, quad};

fn scene(meshes: Vec<Mesh>, spheres: Vec<Sphere>, materials: Vec<Material>) -> Scene {
    let mut scene = Scene {
        meshes,
        spheres,
        materials,
        lights: vec![point_light(Vec3::new(2.0, 4.0, 6.0), Vec3::splat(8.0))],
        ..Scene::default()
    };
    scene.settings.background = Vec3::new(0.2, 0.3, 0.4);
    scene.validate().unwrap();
    scene.prepare();
    scene
}

fn whole(camera: &Camera) -> PixelWindow {
    PixelWindow {
        x0: 0,
        x1: camera.width,
        y0: 0,
        y1: camera.height,
    }
}

fn centres() -> Samples {
    Samples::CENTRES
}

/// A mesh of one triangle given in raster coordinates of the 8×8 test image below.
fn pixel_triangle(corners: [(f32, f32); 3]) -> Mesh {
    Mesh {
        name: "triangle".into(),
        positions: corners
            .iter()
            .map(|&(x, y)| Vec3::new(x - 4.0, 4.0 - y, 0.0))
            .collect(),
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    }
}

#[test]
fn two_triangles_sharing_an_edge_cover_each_pixel_exactly_once() {
    // An 8×8 image 8 units tall: world (x, y) is raster (x + 4, 4 − y), exactly.
    let spec = orthographic_camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 8.0);
    let camera = Camera::new(&spec, 8, 8);
    let a = pixel_triangle([(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]);
    let b = pixel_triangle([(0.0, 5.0), (0.0, 0.0), (5.0, 5.0)]);
    let options = RasterOptions::default();
    let covered = |meshes: Vec<Mesh>| {
        let s = scene(meshes, vec![], vec![lambert(Vec3::ONE)]);
        visibility(&s, &camera, whole(&camera), &centres(), &options).0
    };
    let alone_a = covered(vec![a.clone()]);
    let alone_b = covered(vec![b.clone()]);
    let both = covered(vec![a, b]);
    let count = |v: &SampleBuffer, p: u32| (0..v.len()).filter(|&i| v.prim(i) == p).count();
    println!(
        "triangle A covers {}, B covers {}",
        count(&both, 0),
        count(&both, 1)
    );
    assert_eq!(count(&both, 0), 15, "A owns its left (diagonal) edge");
    assert_eq!(
        count(&both, 1),
        10,
        "B does not own its right (diagonal) edge"
    );
    for i in 0..64 {
        let in_a = alone_a.prim(i) != NO_PRIM;
        let in_b = alone_b.prim(i) != NO_PRIM;
        assert!(!(in_a && in_b), "pixel {i} is covered twice");
        assert_eq!(in_a || in_b, both.prim(i) != NO_PRIM);
    }
    // The rest keeps the far depth (nothing drawn: no hit, at infinity) and the background colour.
    let s = scene(
        vec![pixel_triangle([(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)])],
        vec![],
        vec![lambert(Vec3::ONE)],
    );
    let accel = Accel::build(&s, BuildPreset::Medium);
    let (film, _) = raster(
        &s,
        &accel,
        &camera,
        &RenderOptions::default(),
        &RasterOptions::default(),
    )
    .unwrap();
    for i in 0..64 {
        if both.prim(i) == NO_PRIM {
            assert_eq!(both.depth(i), f32::INFINITY);
            assert_eq!(film.color[i], s.settings.background);
        }
    }
}

#[test]
fn reversed_z_separates_faces_that_conventional_float_depth_merges() {
    // Two walls 100 units away, 1e-4 apart (the stability suite's z-fighting case), near plane
    // at 0.01.
    let near = 0.01f64;
    let (z_far_wall, z_near_wall) = (100.0001f64, 100.0f64);
    let conventional = |z: f64| (1.0 - near / z) as f32;
    assert_eq!(
        conventional(z_far_wall),
        conventional(z_near_wall),
        "in [0, 1] float depth the walls would z-fight"
    );
    let wall = |z: f32, material| {
        let s = 200.0;
        quad(
            Vec3::new(-s, -s, -z),
            Vec3::new(s, -s, -z),
            Vec3::new(s, s, -z),
            Vec3::new(-s, s, -z),
            material,
        )
    };
    // The far wall gets the lower id, so a depth tie would hand it the pixel.
    let s = scene(
        vec![wall(z_far_wall as f32, 0), wall(z_near_wall as f32, 1)],
        vec![],
        vec![lambert(Vec3::X), lambert(Vec3::Y)],
    );
    let mut spec = perspective_camera(Vec3::ZERO, Vec3::NEG_Z, 60.0);
    spec.znear = near as f32;
    let camera = Camera::new(&spec, 64, 48);
    let (vis, _) = visibility(
        &s,
        &camera,
        whole(&camera),
        &centres(),
        &RasterOptions::default(),
    );
    let near_wall: Vec<u32> = (0..vis.len()).map(|i| vis.prim(i) / 2).collect();
    assert!(
        near_wall.iter().all(|&m| m == 1),
        "{} pixels show the far wall",
        near_wall.iter().filter(|&&m| m == 0).count()
    );
}

#[test]
fn interpolation_is_perspective_correct() {
    // A long floor seen at a grazing angle: every rasterized point must lie on its pixel's ray
    // (screen-space affine interpolation would slide points along the floor).
    let floor = quad(
        Vec3::new(-3.0, 0.0, 2.0),
        Vec3::new(3.0, 0.0, 2.0),
        Vec3::new(3.0, 0.0, -60.0),
        Vec3::new(-3.0, 0.0, -60.0),
        0,
    );
    let s = scene(vec![floor], vec![], vec![lambert(Vec3::ONE)]);
    let accel = Accel::build(&s, BuildPreset::Medium);
    let spec = perspective_camera(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 0.0, -10.0), 50.0);
    let camera = Camera::new(&spec, 96, 64);
    let (vis, _) = visibility(
        &s,
        &camera,
        whole(&camera),
        &centres(),
        &RasterOptions::default(),
    );
    let mut worst = 0.0f64;
    let mut checked = 0;
    for i in 0..vis.len() {
        let (ray, Some(hit)) = (vis.rays[i], vis.hits[i]) else {
            continue;
        };
        let m = &s.meshes[0];
        let tri = m.triangles[hit.prim as usize];
        let p = tri
            .iter()
            .zip(hit.bary)
            .map(|(&k, b)| m.positions[k as usize].as_dvec3() * f64::from(b))
            .sum::<DVec3>();
        let to_p = p - ray.origin.as_dvec3();
        let off_ray = to_p.cross(ray.dir.as_dvec3().normalize()).length() / to_p.length();
        worst = worst.max(off_ray);
        checked += 1;
    }
    println!("{checked} samples, worst angular distance from the ray {worst:.2e}");
    assert!(checked > 1000);
    assert!(worst < 1e-5, "a rasterized point is {worst} off its ray");
    let t = trace_ids(&accel, &camera, whole(&camera));
    let r = raster_ids(&s, &camera, whole(&camera), &RasterOptions::default());
    let c = coverage(&s, &accel, whole(&camera), &t, &r);
    assert!(c.depth_rel_err_p99.unwrap() < 1e-5, "{c:?}");
}

#[test]
fn back_face_removal_changes_nothing_on_a_closed_mesh_and_opens_an_open_one() {
    let s = scene(
        vec![icosphere(2, 1.0, Vec3::ZERO)],
        vec![],
        vec![lambert(Vec3::new(0.8, 0.5, 0.3))],
    );
    let accel = Accel::build(&s, BuildPreset::Medium);
    let spec = perspective_camera(Vec3::new(0.5, 0.8, 4.0), Vec3::ZERO, 40.0);
    let camera = Camera::new(&spec, 80, 60);
    let options = RenderOptions {
        spp: 4,
        ..RenderOptions::default()
    };
    let run = |cull: bool| {
        let r = RasterOptions {
            cull_back_faces: cull,
            ..RasterOptions::default()
        };
        raster(&s, &accel, &camera, &options, &r).unwrap()
    };
    let (off, off_stats) = run(false);
    let (on, on_stats) = run(true);
    println!(
        "closed mesh: {} fragments without removal, {} with ({} back faces removed)",
        off_stats.fragments, on_stats.fragments, on_stats.back_faces
    );
    assert!(off == on, "the image changed");
    assert!(on_stats.back_faces > 100);
    assert!(on_stats.fragments * 10 < off_stats.fragments * 7);

    // A single square facing +Z, seen from −Z: only its back is visible.
    let open = scene(
        vec![quad(
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
            0,
        )],
        vec![],
        vec![lambert(Vec3::ONE)],
    );
    let behind = Camera::new(
        &perspective_camera(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO, 40.0),
        40,
        30,
    );
    let seen = |cull: bool| {
        let r = RasterOptions {
            cull_back_faces: cull,
            ..RasterOptions::default()
        };
        let (vis, _) = visibility(&open, &behind, whole(&behind), &centres(), &r);
        (0..vis.len()).filter(|&i| vis.prim(i) != NO_PRIM).count()
    };
    println!(
        "open mesh from behind: {} pixels, {} with removal",
        seen(false),
        seen(true)
    );
    assert!(seen(false) > 100);
    assert_eq!(seen(true), 0);
}

#[test]
fn a_triangle_crossing_the_eye_plane_is_clipped_not_inverted() {
    // A floor triangle with two corners behind the eye and one far ahead.
    let tri = Mesh {
        name: "floor".into(),
        positions: vec![
            Vec3::new(-6.0, -1.0, 5.0),
            Vec3::new(6.0, -1.0, 5.0),
            Vec3::new(0.0, -1.0, -30.0),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    let s = scene(vec![tri], vec![], vec![lambert(Vec3::ONE)]);
    let accel = Accel::build(&s, BuildPreset::Medium);
    let camera = Camera::new(&perspective_camera(Vec3::ZERO, Vec3::NEG_Z, 60.0), 64, 48);
    let (vis, stats) = visibility(
        &s,
        &camera,
        whole(&camera),
        &centres(),
        &RasterOptions::default(),
    );
    assert_eq!(stats.clipped, 1);
    // The floor lies below the eye: nothing may appear in the upper half.
    for y in 0..24 {
        for x in 0..64 {
            assert_eq!(
                vis.prim(y * 64 + x),
                NO_PRIM,
                "pixel ({x}, {y}) above the horizon"
            );
        }
    }
    let t = trace_ids(&accel, &camera, whole(&camera));
    let r = raster_ids(&s, &camera, whole(&camera), &RasterOptions::default());
    let c = coverage(&s, &accel, whole(&camera), &t, &r);
    println!("{c:?}");
    assert!(c.agreeing > 64 * 48 - 10 && c.interior.is_empty(), "{c:?}");
    assert!((0..t.len()).filter(|&i| t.prim(i) == 0).count() > 500);
}

fn mean_abs_difference(a: &Film, b: &Film) -> f32 {
    a.color
        .iter()
        .zip(&b.color)
        .map(|(p, q)| (*p - *q).abs().element_sum())
        .sum::<f32>()
        / a.color.len() as f32
}

#[test]
fn anti_aliasing_uses_the_tracers_sample_pattern() {
    let ground = quad(
        Vec3::new(-3.0, -1.0, 3.0),
        Vec3::new(3.0, -1.0, 3.0),
        Vec3::new(3.0, -1.0, -3.0),
        Vec3::new(-3.0, -1.0, -3.0),
        1,
    );
    let mut ball = icosphere(2, 1.0, Vec3::ZERO);
    ball.material = 0;
    let s = scene(
        vec![ball, ground],
        vec![],
        vec![lambert(Vec3::new(0.9, 0.3, 0.2)), lambert(Vec3::splat(0.6))],
    );
    let accel = Accel::build(&s, BuildPreset::Medium);
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, 40.0),
        96,
        64,
    );
    let options = RenderOptions {
        spp: 16,
        seed: 3,
        ..RenderOptions::default()
    };
    let (traced, _) = render(&s, &accel, &camera, &options).unwrap();
    let (rastered, _) = raster(&s, &accel, &camera, &options, &RasterOptions::default()).unwrap();
    let other_seed = RenderOptions { seed: 4, ..options };
    let (shifted, _) = raster(&s, &accel, &camera, &other_seed, &RasterOptions::default()).unwrap();
    let same = mean_abs_difference(&traced, &rastered);
    let different = mean_abs_difference(&traced, &shifted);
    let diff = image_difference(&traced, &rastered).unwrap();
    println!(
        "same pattern: mean |Δ| {same:.2e}, FLIP {:.2e}; another seed: mean |Δ| {different:.2e}",
        diff.mean_flip
    );
    assert!(same * 20.0 < different, "the patterns do not match");
    assert!(diff.mean_flip < 1e-3);
    // POV-Ray's centre-and-grid pattern too.
    let grid = RenderOptions {
        spp: 5,
        pattern: SamplePattern::CenterGrid,
        ..options
    };
    let (traced, _) = render(&s, &accel, &camera, &grid).unwrap();
    let (rastered, _) = raster(&s, &accel, &camera, &grid, &RasterOptions::default()).unwrap();
    let grid_same = mean_abs_difference(&traced, &rastered);
    println!("center-grid pattern: mean |Δ| {grid_same:.2e}");
    assert!(grid_same * 20.0 < different);
}

#[test]
fn sphere_tessellation_follows_the_projected_size() {
    let spheres = vec![
        Sphere {
            center: Vec3::new(-1.2, 0.0, 0.0),
            radius: 1.0,
            material: 0,
        },
        Sphere {
            center: Vec3::new(6.0, 0.0, -30.0),
            radius: 1.0,
            material: 0,
        },
    ];
    let s = scene(vec![], spheres, vec![lambert(Vec3::ONE)]);
    let accel = Accel::build(&s, BuildPreset::Medium);
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 0.0, 6.0), Vec3::new(0.0, 0.0, -5.0), 50.0),
        160,
        120,
    );
    let lods = |tolerance: f64| {
        let r = RasterOptions {
            sphere_tolerance_px: tolerance,
            ..RasterOptions::default()
        };
        visibility(&s, &camera, whole(&camera), &centres(), &r)
            .1
            .spheres
            .into_iter()
            .map(|lod| lod.level)
            .collect::<Vec<_>>()
    };
    let coarse = lods(0.2);
    for lod in &coarse {
        println!("{lod:?}");
        assert!(lod.error_px.unwrap() <= 0.2);
    }
    let (near, far) = (&coarse[0], &coarse[1]);
    assert!(near.projected_radius_px.unwrap() > 4.0 * far.projected_radius_px.unwrap());
    assert!(near.segments > 2 * far.segments, "{near:?} vs {far:?}");
    let fine = lods(0.05);
    assert!(fine[0].segments > near.segments && fine[0].error_px.unwrap() <= 0.05);
    // The tessellation is inscribed: coverage differs from the exact spheres only on silhouettes.
    let t = trace_ids(&accel, &camera, whole(&camera));
    let r = raster_ids(&s, &camera, whole(&camera), &RasterOptions::default());
    let c = coverage(&s, &accel, whole(&camera), &t, &r);
    println!("{c:?}");
    assert!(c.interior.is_empty() && c.agreement() > 0.995);
    assert!(c.depth_rel_err_max.unwrap() < 1e-5);
}

/// One render of the specular-sphere experiment: mean colour's peak and highlight area.
struct Highlight {
    peak: f32,
    area: usize,
}

fn highlight(film: &Film, threshold: f32) -> Highlight {
    let values: Vec<f32> = film.color.iter().map(|c| c.y).collect();
    Highlight {
        peak: values.iter().copied().fold(0.0, f32::max),
        area: values.iter().filter(|&&v| v > threshold).count(),
    }
}

#[test]
fn gouraud_misses_the_highlight_that_phong_finds_and_flat_smears() {
    // A coarse icosphere (80 faces) under a directional light placed so that the mirror
    // highlight falls on the middle of a face turned to the viewer.
    let ball = icosphere(1, 1.0, Vec3::ZERO);
    let face = ball
        .triangles
        .iter()
        .map(|t| {
            t.iter()
                .map(|&i| ball.positions[i as usize])
                .sum::<Vec3>()
                .normalize()
        })
        .max_by(|a, b| a.z.total_cmp(&b.z))
        .unwrap();
    let view = Vec3::Z;
    let to_light = 2.0 * face.dot(view) * face - view;
    let material = |shading| Material {
        name: "shiny".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(0.2),
        specular: Vec3::splat(0.8),
        shininess: 60.0,
        shading: Some(shading),
        ..Material::default()
    };
    let lit = |meshes: Vec<Mesh>, spheres: Vec<Sphere>, shading| {
        let mut s = Scene {
            meshes,
            spheres,
            materials: vec![material(shading)],
            lights: vec![Light {
                name: "sun".into(),
                kind: LightKind::Directional,
                position: Vec3::ZERO,
                direction: -to_light,
                intensity: Vec3::ONE,
                casts_shadows: true,
            }],
            ..Scene::default()
        };
        s.settings.attenuation = Attenuation::None;
        s.prepare();
        s
    };
    let spec: CameraSpec = orthographic_camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 2.4);
    let camera = Camera::new(&spec, 200, 200);
    let options = RenderOptions::default();
    let exact = lit(
        vec![],
        vec![Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            material: 0,
        }],
        Shading::Phong,
    );
    let exact_accel = Accel::build(&exact, BuildPreset::Medium);
    let (reference, _) = render(&exact, &exact_accel, &camera, &options).unwrap();
    let reference_h = highlight(&reference, 0.5);
    let threshold = 0.5 * reference_h.peak;
    let reference_h = highlight(&reference, threshold);
    let mut results = Vec::new();
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = lit(vec![ball.clone()], vec![], shading);
        let accel = Accel::build(&s, BuildPreset::Medium);
        let (rastered, _) =
            raster(&s, &accel, &camera, &options, &RasterOptions::default()).unwrap();
        let (traced, _) = render(&s, &accel, &camera, &options).unwrap();
        // Both paths shade the mesh with the same code.
        assert!(image_difference(&traced, &rastered).unwrap().mean_flip < 1e-3);
        let h = highlight(&rastered, threshold);
        println!(
            "{}: highlight peak {:.3} (analytic sphere {:.3}), {} px above half the peak (analytic {})",
            shading.name(),
            h.peak,
            reference_h.peak,
            h.area,
            reference_h.area
        );
        results.push(h);
    }
    let [flat, gouraud, phong] = [&results[0], &results[1], &results[2]];
    assert!(
        (phong.peak - reference_h.peak).abs() < 0.05 * reference_h.peak,
        "Phong finds the highlight"
    );
    let ratio = phong.area as f32 / reference_h.area as f32;
    assert!(
        (0.6..1.6).contains(&ratio),
        "Phong's highlight is the sphere's size: {ratio}"
    );
    assert!(gouraud.peak < 0.5 * reference_h.peak, "Gouraud misses it");
    assert_eq!(gouraud.area, 0);
    assert!(
        flat.area > 4 * reference_h.area,
        "flat shading smears it over the face"
    );
}

#[test]
fn raster_and_tracer_agree_through_an_offset_camera_matrix() {
    // A camera given by explicit matrices (a sheared, off-centre window): nothing in either path
    // depends on how the matrix was made.
    let s = scene(
        vec![icosphere(2, 1.0, Vec3::ZERO)],
        vec![],
        vec![lambert(Vec3::ONE)],
    );
    let accel = Accel::build(&s, BuildPreset::Medium);
    let world_from_camera = Mat4::from_translation(Vec3::new(0.3, 0.2, 5.0));
    let clip_from_camera = Mat4::from_translation(Vec3::new(0.2, -0.1, 0.0))
        * raio::camera::projection::perspective(0.8, 1.5, 0.1, Some(50.0));
    let camera = Camera::from_matrices(world_from_camera, clip_from_camera, 90, 60);
    let t = trace_ids(&accel, &camera, whole(&camera));
    let r = raster_ids(&s, &camera, whole(&camera), &RasterOptions::default());
    let c = coverage(&s, &accel, whole(&camera), &t, &r);
    assert!(c.interior.is_empty() && c.agreement() > 0.995, "{c:?}");
}
