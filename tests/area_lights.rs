//! Area lights against analytic answers: a disk light's irradiance on and off its axis (the point
//! light of the same power does not give it), a sphere light's, a light given by power, POV-Ray's
//! regular grid equal to its point lights exactly, the penumbra of a straight edge against an
//! independent quadrature, and the TOML and command-line settings with their errors.

mod common;

use std::f64::consts::PI;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::light::area::{AreaLight, AreaSampling, AreaShape, Emission};
use raio::light::{Attenuation, Light, LightKind};
use raio::scene::{Plane, Scene};

use common::{assert_refused, lambert, point_light, quad, raio, rendered, write};

/// A white Lambert floor at y = 0 lit by `lights` with inverse-square falloff and no ambient,
/// plus `meshes` (occluders, material 0).
fn floor_scene(lights: Vec<Light>, meshes: Vec<raio::scene::Mesh>) -> Scene {
    let mut scene = Scene {
        planes: vec![Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: 0,
        }],
        meshes,
        materials: vec![lambert(Vec3::ONE)],
        lights,
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.attenuation = Attenuation::InverseSquare;
    scene.validate().unwrap();
    scene
}

/// What the floor point (x, 0, z) is shaded, seen from straight above at height 0.5.
fn floor_value(scene: &Scene, x: f32, z: f32) -> f32 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let tracer = Tracer::new(scene, &accel, 0).with_seed(7);
    let ray = Ray::new(Vec3::new(x, 0.5, z), Vec3::NEG_Y);
    tracer.trace(&ray, &mut RayCounts::default()).color.x
}

fn area(shape: AreaShape, emission: Emission, sampling: AreaSampling, at: Vec3, i: f32) -> Light {
    Light {
        name: "area".into(),
        kind: LightKind::Area(AreaLight {
            shape,
            emission,
            sampling,
        }),
        position: at,
        direction: Vec3::NEG_Y,
        intensity: Vec3::splat(i),
        casts_shadows: true,
    }
}

/// E/π under a Lambertian disk of radiance `l` and radius `r`, `h` above a parallel receiver,
/// at distance `rho` from the axis (the configuration factor of a disk to a parallel element).
fn disk_irradiance_over_pi(l: f64, r: f64, h: f64, rho: f64) -> f64 {
    let s = h * h + rho * rho + r * r;
    l / 2.0 * (1.0 - (h * h + rho * rho - r * r) / (s * s - 4.0 * r * r * rho * rho).sqrt())
}

#[test]
fn a_disk_light_gives_the_analytic_irradiance_on_and_off_its_axis() {
    let (l, r, h) = (2.0f32, 1.0f32, 2.0f32);
    let disk = |count| {
        area(
            AreaShape::Disk {
                normal: Vec3::NEG_Y,
                radius: r,
            },
            Emission::Radiance,
            AreaSampling::Stratified { count },
            Vec3::new(0.0, h, 0.0),
            l,
        )
    };
    let scene = floor_scene(vec![disk(4096)], vec![]);
    for rho in [0.0f32, 0.5, 1.0, 1.5, 3.0] {
        let expected = disk_irradiance_over_pi(l.into(), r.into(), h.into(), rho.into());
        let got = f64::from(floor_value(&scene, rho, 0.0));
        assert!(
            (got - expected).abs() < 1e-3 * expected,
            "ρ = {rho}: {got} against {expected}"
        );
    }
    // The naive stand-in, a point light of the disk's intensity L·πR²/π at its centre, is wrong
    // by (R² + h²)/h² = 25 % under the centre.
    let point = floor_scene(
        vec![point_light(Vec3::new(0.0, h, 0.0), Vec3::splat(l * r * r))],
        vec![],
    );
    let naive = f64::from(floor_value(&point, 0.0, 0.0));
    let exact = disk_irradiance_over_pi(l.into(), r.into(), h.into(), 0.0);
    assert!((naive / exact - 1.25).abs() < 1e-5, "{naive} / {exact}");
    // Four samples: still stratified over the disk, so near, but visibly not exact.
    let coarse = floor_scene(vec![disk(4)], vec![]);
    let got = f64::from(floor_value(&coarse, 1.0, 0.0));
    let expected = disk_irradiance_over_pi(l.into(), r.into(), h.into(), 1.0);
    let error = (got / expected - 1.0).abs();
    assert!(error < 0.2 && error > 1e-3, "{got} against {expected}");
}

#[test]
fn a_sphere_light_by_radiance_or_by_power_gives_its_analytic_irradiance() {
    // A Lambertian sphere of radiance L subtending θ_max gives a facing point E = πL·sin²θ_max,
    // whatever the sampling (the cone's directions are stratified); with power Φ it is
    // Φ/(4πd²) exactly at any distance d > R.
    let (r, d) = (0.5f32, 3.0f32);
    for count in [1u32, 16, 256] {
        let sphere = |emission, i| {
            area(
                AreaShape::Sphere { radius: r },
                emission,
                AreaSampling::Stratified { count },
                Vec3::new(0.0, d, 0.0),
                i,
            )
        };
        let by_radiance = floor_scene(vec![sphere(Emission::Radiance, 3.0)], vec![]);
        let expected = 3.0 * f64::from(r / d).powi(2);
        let got = f64::from(floor_value(&by_radiance, 0.0, 0.0));
        // One direction is exact only up to the cosine's spread over the cone.
        let tolerance = if count == 1 { 1e-2 } else { 1e-3 };
        assert!(
            (got / expected - 1.0).abs() < tolerance,
            "{count} samples: {got} against {expected}"
        );
        let power = 100.0f32;
        let light = sphere(Emission::Radiance, 0.0);
        let LightKind::Area(a) = light.kind else {
            unreachable!()
        };
        let radiance = a.radiance_of_power(Vec3::splat(power)).x;
        let by_power = floor_scene(vec![sphere(Emission::Radiance, radiance)], vec![]);
        let expected = f64::from(power) / (4.0 * PI * f64::from(d * d)) / PI;
        let got = f64::from(floor_value(&by_power, 0.0, 0.0));
        assert!(
            (got / expected - 1.0).abs() < tolerance,
            "{count} samples by power: {got} against {expected}"
        );
    }
}

#[test]
fn the_regular_grid_is_exactly_its_point_lights_corners_included() {
    let (n1, n2) = (3u32, 4u32);
    let (axis1, axis2) = (Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.5));
    let centre = Vec3::new(0.3, 3.0, -0.2);
    let grid = area(
        AreaShape::Rect { axis1, axis2 },
        Emission::Spread,
        AreaSampling::Grid { n1, n2 },
        centre,
        6.0,
    );
    // POV-Ray's sub-light (i, j) sits at centre + (i/(n1−1) − ½)·axis1 + (j/(n2−1) − ½)·axis2
    // and shines 1/(n1·n2) of the light.
    let mut points = Vec::new();
    for j in 0..n2 {
        for i in 0..n1 {
            let u = i as f32 / (n1 - 1) as f32 - 0.5;
            let v = j as f32 / (n2 - 1) as f32 - 0.5;
            let share = Vec3::splat(6.0) * (1.0 / (n1 * n2) as f32);
            points.push(point_light(centre + u * axis1 + v * axis2, share));
        }
    }
    // An occluder that shadows some of the sub-lights from some floor points.
    let blocker = quad(
        Vec3::new(-0.4, 1.0, -0.4),
        Vec3::new(-0.4, 1.0, 0.4),
        Vec3::new(0.4, 1.0, 0.4),
        Vec3::new(0.4, 1.0, -0.4),
        0,
    );
    let as_grid = floor_scene(vec![grid], vec![blocker.clone()]);
    let as_points = floor_scene(points, vec![blocker]);
    let mut distinct = std::collections::BTreeSet::new();
    for k in 0..40 {
        let x = -1.5 + 0.075 * k as f32;
        let a = floor_value(&as_grid, x, 0.1);
        assert_eq!(a, floor_value(&as_points, x, 0.1), "x = {x}");
        distinct.insert(a.to_bits());
    }
    assert!(distinct.len() > 10, "the shadow has steps");
}

/// E/π at floor point (x, 0, 0) from the part of a square Lambertian light (side `a`, radiance
/// `l`, height `h_light`, facing down) that the opaque half-plane x < 0 at height `h_edge` leaves
/// visible, by midpoint quadrature in f64.
fn penumbra_reference(l: f64, a: f64, h_light: f64, h_edge: f64, x: f64) -> f64 {
    // Rays from the point to light points with x_L < x·(1 − h_light/h_edge) cross the blocker.
    let cut = x * (1.0 - h_light / h_edge);
    let lo = cut.max(-a / 2.0);
    if lo >= a / 2.0 {
        return 0.0;
    }
    let n = 1000;
    let (dx, dz) = ((a / 2.0 - lo) / n as f64, a / n as f64);
    let mut sum = 0.0;
    for i in 0..n {
        for k in 0..n {
            let xl = lo + (i as f64 + 0.5) * dx;
            let zl = -a / 2.0 + (k as f64 + 0.5) * dz;
            let d2 = (xl - x).powi(2) + zl * zl + h_light * h_light;
            // cos at the light times cos at the floor (both h/d), over d², over π.
            sum += l * h_light * h_light / (d2 * d2) / PI;
        }
    }
    sum * dx * dz
}

#[test]
fn a_straight_edge_casts_the_penumbra_the_geometry_predicts() {
    let (l, a, h_light, h_edge) = (4.0f32, 1.0f32, 3.0f32, 1.0f32);
    let light = area(
        AreaShape::Rect {
            axis1: Vec3::new(a, 0.0, 0.0),
            axis2: Vec3::new(0.0, 0.0, a),
        },
        Emission::Radiance,
        AreaSampling::Stratified { count: 4096 },
        Vec3::new(0.0, h_light, 0.0),
        l,
    );
    let blocker = quad(
        Vec3::new(-20.0, h_edge, -20.0),
        Vec3::new(-20.0, h_edge, 20.0),
        Vec3::new(0.0, h_edge, 20.0),
        Vec3::new(0.0, h_edge, -20.0),
        0,
    );
    let scene = floor_scene(vec![light], vec![blocker]);
    // Fully lit beyond x = 0.25: the scale of the tolerance.
    let open = penumbra_reference(l.into(), a.into(), h_light.into(), h_edge.into(), 0.3);
    // The penumbra spans |x| ≤ (a/2)/(h_light/h_edge − 1) = 0.25 around the edge's foot.
    for x in [-0.4f32, -0.25, -0.2, -0.1, 0.0, 0.05, 0.1, 0.2, 0.3, 0.6] {
        let expected =
            penumbra_reference(l.into(), a.into(), h_light.into(), h_edge.into(), x.into());
        let got = f64::from(floor_value(&scene, x, 0.0));
        if x <= -0.25 {
            assert_eq!(got, 0.0, "umbra at x = {x}");
        }
        assert!(
            (got - expected).abs() < 3e-3 * open.max(expected),
            "x = {x}: {got} against {expected}"
        );
    }
    let lit = f64::from(floor_value(&scene, 0.3, 0.0));
    let half = f64::from(floor_value(&scene, 0.0, 0.0));
    assert!(half < 0.6 * lit && half > 0.4 * lit, "{half} of {lit}");
}

const AREA_SCENE: &str = r#"
[render]
width = 48
height = 32
ambient = [0, 0, 0]
attenuation = "inverse-square"

[camera]
eye = [0, 3, 5]
target = [0, 0, 0]

[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]

[[sphere]]
center = [0, 0.6, 0]
radius = 0.6

[[light]]
type = "rect"
position = [0, 3, 0]
axis1 = [1.5, 0, 0]
axis2 = [0, 0, 1.5]
radiance = 4
"#;

#[test]
fn light_samples_from_the_scene_or_the_command_line_and_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "default.toml", AREA_SCENE);
    write(
        dir.path(),
        "nine.toml",
        AREA_SCENE.replace("radiance = 4", "radiance = 4\nsamples = 9"),
    );
    let render = |args: &[&str]| rendered(args, dir.path());
    let stated = render(&["render", "nine.toml", "-o", "a.png", "--threads", "1"]);
    let flag = render(&[
        "render",
        "default.toml",
        "-o",
        "b.png",
        "--light-samples",
        "9",
        "--threads",
        "2",
    ]);
    assert_eq!(stated, flag, "--light-samples 9 is samples = 9");
    let sixteen = render(&["render", "default.toml", "-o", "c.png", "--threads", "2"]);
    assert_ne!(stated, sixteen, "16 samples by default");
    let other_seed = render(&["render", "nine.toml", "-o", "d.png", "--seed", "3"]);
    assert_ne!(stated, other_seed, "the light's points follow the seed");
}

#[test]
fn bad_area_lights_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 7] = [
        (
            "radiance = 4",
            "radiance = 4\nintensity = 2",
            "not `intensity` and `radiance`",
        ),
        (
            "radiance = 4",
            "radiance = 4\nsamples = 0",
            "`samples` must be 1 to 4096",
        ),
        (
            "radiance = 4",
            "radiance = 4\nsamples = 4\ngrid = [2, 2]",
            "not both",
        ),
        ("axis2 = [0, 0, 1.5]", "axis2 = [3, 0, 0]", "not parallel"),
        ("axis2 = [0, 0, 1.5]\n", "", "needs `axis1` and `axis2`"),
        (
            "type = \"rect\"",
            "type = \"disk\"",
            "only a rect light has edges",
        ),
        ("radiance = 4", "radiance = -1", "`radiance` must be ≥ 0"),
    ];
    for (from, to, message) in cases {
        write(dir.path(), "bad.toml", AREA_SCENE.replace(from, to));
        let out = raio(&["render", "bad.toml", "-o", "x.png"], dir.path());
        assert_refused(&out, &["bad.toml", message], to);
        assert!(!dir.path().join("x.png").exists());
    }
    let text = AREA_SCENE.replace("type = \"rect\"", "type = \"point\"");
    write(dir.path(), "bad.toml", text);
    let out = raio(&["render", "bad.toml", "-o", "x.png"], dir.path());
    assert_refused(&out, &["`axis1` has no effect here"], "point light");
    let out = raio(
        &["render", "--light-samples", "0", "-o", "x.png"],
        dir.path(),
    );
    assert_refused(&out, &["--light-samples 0"], "--light-samples 0");
}
