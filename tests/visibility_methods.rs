//! The three image-space hidden-surface methods — z-buffer, scan-line, Warnock — on hard cases
//! of their own: interpenetrating triangles (where a painter's order by polygon depth, the naive
//! answer, is shown failing), a polygon surrounding the whole view, coplanar neighbours sharing
//! edges, slivers, and a triangle crossing the near plane. Each must agree with the ray caster
//! (coverage ≥ 0.995, every disagreement on a silhouette), and the scan-line and Warnock methods
//! must see, sample for sample, what the z-buffer sees wherever no two surfaces are at one depth.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::{Camera, CameraSpec};
use raio::film::sample_buffer::{NO_PRIM, SampleBuffer};
use raio::film::window::PixelWindow;
use raio::measure::compare::{coverage, raster_ids, trace_ids};
use raio::raster::{Method, RasterOptions, RasterStats, visibility};
use raio::sampler::{PixelFilter, SamplePattern, Samples};
use raio::scene::{Mesh, Scene};

use common::{lambert, perspective_camera, point_light};

const W: u32 = 96;
const H: u32 = 72;

fn scene(meshes: Vec<Mesh>) -> Scene {
    let materials = (0..4)
        .map(|i| lambert(Vec3::splat(0.2 + 0.1 * i as f32)))
        .collect();
    let mut scene = Scene {
        meshes,
        materials,
        lights: vec![point_light(Vec3::new(2.0, 4.0, 6.0), Vec3::splat(8.0))],
        ..Scene::default()
    };
    scene.validate().unwrap();
    scene.prepare();
    scene
}

fn triangle(name: &str, corners: [Vec3; 3], material: usize) -> Mesh {
    Mesh {
        name: name.into(),
        positions: corners.to_vec(),
        triangles: vec![[0, 1, 2]],
        material,
        ..Mesh::default()
    }
}

fn with_method(method: Method) -> RasterOptions {
    RasterOptions {
        method,
        ..RasterOptions::default()
    }
}

fn whole() -> PixelWindow {
    PixelWindow::whole(W, H)
}

/// Checks every method against the ray caster and against the z-buffer; returns each method's
/// buffer and counters.
fn check_case(
    name: &str,
    s: &Scene,
    spec: &CameraSpec,
) -> Vec<(Method, SampleBuffer, RasterStats)> {
    let accel = Accel::build(s, BuildPreset::Medium);
    let camera = Camera::new(spec, W, H);
    let traced = trace_ids(&accel, &camera, whole());
    let mut out = Vec::new();
    for method in Method::ALL {
        let raster = raster_ids(s, &camera, whole(), &with_method(method));
        let c = coverage(s, &accel, whole(), &traced, &raster);
        println!(
            "{name:<28} {:<9} agreement {:.5} silhouette {:>3} edge ties {:>3} interior {:>3}",
            method.name(),
            c.agreement(),
            c.silhouette,
            c.edge_ties,
            c.interior.len()
        );
        assert!(
            c.agreement() >= 0.995 && c.interior.is_empty(),
            "{name} ({}): {c:?}",
            method.name()
        );
        let (buffer, stats) =
            visibility(s, &camera, whole(), &Samples::CENTRES, &with_method(method));
        out.push((method, buffer, stats));
    }
    out
}

/// Fraction of samples where two buffers see different primitives.
fn differing(a: &SampleBuffer, b: &SampleBuffer) -> usize {
    (0..a.len()).filter(|&i| a.prim(i) != b.prim(i)).count()
}

#[test]
fn interpenetrating_triangles_come_out_right_where_a_painters_order_does_not() {
    // Two large triangles crossing each other along a line: each is in front on one side.
    let a = triangle(
        "a",
        [
            Vec3::new(-3.0, -2.0, -1.0),
            Vec3::new(3.0, -2.0, 1.0),
            Vec3::new(0.0, 2.5, 0.0),
        ],
        0,
    );
    let b = triangle(
        "b",
        [
            Vec3::new(-3.0, -2.0, 1.0),
            Vec3::new(3.0, -2.0, -1.0),
            Vec3::new(0.0, 2.5, 0.0),
        ],
        1,
    );
    let s = scene(vec![a.clone(), b.clone()]);
    let spec = perspective_camera(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 45.0);
    let results = check_case("interpenetrating", &s, &spec);
    // The naive answer: one depth per polygon (its centroid's), the nearer polygon drawn over
    // the farther wherever both cover — a painter's order. It gets half the overlap wrong.
    let camera = Camera::new(&spec, W, H);
    let accel = Accel::build(&s, BuildPreset::Medium);
    let traced = trace_ids(&accel, &camera, whole());
    let alone = |m: &Mesh| {
        raster_ids(
            &scene(vec![m.clone()]),
            &camera,
            whole(),
            &with_method(Method::ZBuffer),
        )
    };
    let (only_a, only_b) = (alone(&a), alone(&b));
    let centroid_distance = |m: &Mesh| {
        let c = m.positions.iter().copied().sum::<Vec3>() / 3.0;
        (c - Vec3::new(0.0, 0.0, 8.0)).length()
    };
    let a_first = centroid_distance(&a) <= centroid_distance(&b);
    let painter_wrong = (0..traced.len())
        .filter(|&i| {
            let (in_a, in_b) = (only_a.prim(i) != NO_PRIM, only_b.prim(i) != NO_PRIM);
            let painted = match (in_a, in_b) {
                (true, true) => u32::from(!a_first),
                (true, false) => 0,
                (false, true) => 1,
                (false, false) => NO_PRIM,
            };
            painted != traced.prim(i)
        })
        .count();
    println!("painter's order: {painter_wrong} samples wrong");
    assert!(
        painter_wrong > 500,
        "the naive answer should fail: {painter_wrong}"
    );
    // The methods decide per sample; against each other they differ at most along the
    // intersection line, where both triangles are at one depth.
    let z = &results[0].1;
    for (method, buffer, _) in &results[1..] {
        let d = differing(z, buffer);
        assert!(
            d <= W as usize,
            "{}: {d} samples differ from the z-buffer",
            method.name()
        );
    }
}

#[test]
fn a_polygon_surrounding_the_view_is_decided_without_subdivision() {
    // One huge triangle filling the whole view, and small triangles behind and in front of it.
    let wall = triangle(
        "wall",
        [
            Vec3::new(-60.0, -40.0, -5.0),
            Vec3::new(60.0, -40.0, -5.0),
            Vec3::new(0.0, 80.0, -5.0),
        ],
        0,
    );
    let small = |z: f32, material| {
        triangle(
            "small",
            [
                Vec3::new(-0.5, -0.5, z),
                Vec3::new(0.5, -0.5, z),
                Vec3::new(0.0, 0.6, z),
            ],
            material,
        )
    };
    let spec = perspective_camera(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 45.0);
    // Alone, or in front of everything else: each band's area is decided at once ("one
    // surrounding", then "surrounding and in front of all others").
    for (name, meshes) in [
        ("surrounding alone", vec![wall.clone()]),
        ("surrounding in front", vec![small(-8.0, 1), wall.clone()]),
    ] {
        let results = check_case(name, &scene(meshes), &spec);
        let (_, buffer, stats) = &results[2];
        assert!(
            (0..buffer.len()).all(|i| buffer.prim(i) == buffer.prim(0)),
            "{name}"
        );
        assert_eq!(
            (stats.areas.subdivided, stats.areas.leaves),
            (0, 0),
            "{name}: {:?}",
            stats.areas
        );
        assert_eq!(differing(&results[0].1, buffer), 0, "{name}");
    }
    // With a polygon in front of it, the areas around that polygon subdivide.
    let results = check_case(
        "surrounding behind",
        &scene(vec![wall, small(1.0, 1)]),
        &spec,
    );
    assert!(results[2].2.areas.subdivided > 0);
    for (method, buffer, _) in &results[1..] {
        assert_eq!(differing(&results[0].1, buffer), 0, "{}", method.name());
    }
}

#[test]
fn coplanar_neighbours_cover_every_sample_exactly_once() {
    // A fan of 24 coplanar triangles around a centre, then a grid of 2×2 quads: shared edges
    // everywhere, many through sample positions.
    let mut fan = Mesh {
        name: "fan".into(),
        positions: vec![Vec3::ZERO],
        ..Mesh::default()
    };
    let n = 24;
    for k in 0..n {
        let a = k as f32 / n as f32 * std::f32::consts::TAU;
        fan.positions
            .push(Vec3::new(3.0 * a.cos(), 3.0 * a.sin(), 0.0));
        fan.triangles.push([0, 1 + k, 1 + (k + 1) % n]);
    }
    let mut grid = Mesh {
        name: "grid".into(),
        ..Mesh::default()
    };
    for j in 0..=8 {
        for i in 0..=8 {
            grid.positions
                .push(Vec3::new(i as f32 * 0.5 - 2.0, j as f32 * 0.5 - 2.0, -1.0));
        }
    }
    for j in 0..8u32 {
        for i in 0..8u32 {
            let v = j * 9 + i;
            grid.triangles.push([v, v + 1, v + 10]);
            grid.triangles.push([v, v + 10, v + 9]);
        }
    }
    grid.material = 1;
    let spec = perspective_camera(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 45.0);
    for (name, mesh) in [("coplanar fan", fan), ("coplanar grid", grid)] {
        let s = scene(vec![mesh]);
        let results = check_case(name, &s, &spec);
        for (method, buffer, _) in &results[1..] {
            assert_eq!(
                differing(&results[0].1, buffer),
                0,
                "{name}: {}",
                method.name()
            );
        }
    }
}

#[test]
fn slivers_and_a_triangle_crossing_the_near_plane_agree() {
    // Needle-thin triangles, a sliver fan, and a triangle reaching behind the eye.
    let mut slivers = Vec::new();
    for k in 0..12 {
        let x = -2.5 + k as f32 * 0.45;
        slivers.push(triangle(
            "sliver",
            [
                Vec3::new(x, -2.0, 0.0),
                Vec3::new(x + 0.01 + 0.002 * k as f32, -2.0, 0.0),
                Vec3::new(x + 0.3, 2.0, 0.3),
            ],
            0,
        ));
    }
    let spec = perspective_camera(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 45.0);
    let results = check_case("slivers", &scene(slivers), &spec);
    for (method, buffer, _) in &results[1..] {
        assert_eq!(
            differing(&results[0].1, buffer),
            0,
            "slivers: {}",
            method.name()
        );
    }
    let crossing = triangle(
        "crossing the near plane",
        [
            Vec3::new(-2.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 0.0),
            Vec3::new(0.0, -0.5, 20.0),
        ],
        0,
    );
    let floor = common::quad(
        Vec3::new(-4.0, -1.5, 4.0),
        Vec3::new(4.0, -1.5, 4.0),
        Vec3::new(4.0, -1.5, -4.0),
        Vec3::new(-4.0, -1.5, -4.0),
        1,
    );
    let results = check_case("near plane", &scene(vec![crossing, floor]), &spec);
    for (method, buffer, _) in &results[1..] {
        assert_eq!(
            differing(&results[0].1, buffer),
            0,
            "near plane: {}",
            method.name()
        );
    }
}

#[test]
fn every_method_places_and_resolves_jittered_samples_alike() {
    // 4 stratified samples per pixel: scan lines are then the samples' own rows, and Warnock
    // subdivides down to single sample positions.
    let a = common::icosphere(2, 1.2, Vec3::new(-0.6, 0.0, 0.0));
    let mut b = common::icosphere(2, 1.0, Vec3::new(0.7, 0.2, 0.4));
    b.material = 1;
    let s = scene(vec![a, b]);
    let spec = perspective_camera(Vec3::new(0.0, 0.5, 6.0), Vec3::ZERO, 40.0);
    let camera = Camera::new(&spec, W, H);
    let samples = Samples {
        spp: 4,
        seed: 3,
        pattern: SamplePattern::Stratified,
        filter: PixelFilter::Tent,
    };
    let z = visibility(
        &s,
        &camera,
        whole(),
        &samples,
        &with_method(Method::ZBuffer),
    )
    .0;
    for method in [Method::ScanLine, Method::Warnock] {
        let (buffer, stats) = visibility(&s, &camera, whole(), &samples, &with_method(method));
        let d = differing(&z, &buffer);
        println!(
            "jittered {}: {d} of {} samples differ; {stats:?}",
            method.name(),
            z.len()
        );
        // The two spheres interpenetrate: along their intersection both are at one depth.
        assert!(d * 1000 <= z.len(), "{}: {d} samples differ", method.name());
    }
}
