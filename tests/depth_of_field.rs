//! Depth of field through the thin lens: an edge on the plane in focus renders exactly as through
//! the pinhole, an edge twice as far blurs into the profile of a disk of the thin-lens circle of
//! confusion A·|z − F|/z, and the lens follows the scene file, the command line and the seed.

mod common;

use std::f64::consts::PI;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::{Camera, ThinLens};
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::material::Material;
use raio::sampler::PixelFilter;
use raio::scene::Scene;

use common::{assert_refused, assert_success, perspective_camera, quad, raio, rendered, write};

const SIZE: u32 = 100;
const FOV_DEG: f32 = 40.0;
const FOCUS: f32 = 5.0;
const APERTURE: f32 = 0.4;

/// A white half-plane (x > 0) beside a black one (x < 0), facing the camera at depth `z`, shaded
/// by ambient light alone so a pixel's value is the share of its samples that see white.
fn edge_scene(z: f32) -> Scene {
    let glow = |c: f32| Material {
        name: "glow".into(),
        ambient: Vec3::splat(c),
        diffuse: Vec3::ZERO,
        ..Material::default()
    };
    let half = |x0: f32, x1: f32, m| {
        quad(
            Vec3::new(x0, -50.0, -z),
            Vec3::new(x1, -50.0, -z),
            Vec3::new(x1, 50.0, -z),
            Vec3::new(x0, 50.0, -z),
            m,
        )
    };
    let mut scene = Scene {
        meshes: vec![half(-50.0, 0.0, 0), half(0.0, 50.0, 1)],
        materials: vec![glow(0.0), glow(1.0)],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ONE;
    scene.settings.shadows = false;
    scene.validate().unwrap();
    scene
}

/// The middle row of the edge at depth `z`, through the lens or the pinhole, at 256 spp with
/// the box filter (a pixel averages its own square).
fn middle_row(z: f32, lens: Option<ThinLens>, threads: usize) -> Vec<f32> {
    let scene = edge_scene(z);
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let mut spec = perspective_camera(Vec3::ZERO, Vec3::NEG_Z, FOV_DEG);
    spec.lens = lens;
    let camera = Camera::new(&spec, SIZE, SIZE);
    let options = RenderOptions {
        spp: 256,
        filter: PixelFilter::Box,
        threads,
        seed: 11,
        ..RenderOptions::default()
    };
    let (film, _) = render(&scene, &accel, &camera, &options).unwrap();
    (0..SIZE).map(|x| film.get(x, SIZE / 2).color.x).collect()
}

/// The share of a disk of radius `r` beyond a line at signed distance `s` from its centre: the
/// profile a straight edge blurs into.
fn disk_edge(s: f64, r: f64) -> f64 {
    if s <= -r {
        return 0.0;
    }
    if s >= r {
        return 1.0;
    }
    0.5 + (s * (r * r - s * s).sqrt() + r * r * (s / r).asin()) / (PI * r * r)
}

const LENS: ThinLens = ThinLens {
    aperture: APERTURE,
    focus_distance: FOCUS,
};

#[test]
fn an_edge_in_focus_is_as_sharp_as_through_the_pinhole() {
    let pinhole = middle_row(FOCUS, None, 0);
    let lens = middle_row(FOCUS, Some(LENS), 0);
    // Every lens ray through a sample meets the plane in focus where the pinhole ray does.
    let worst = pinhole
        .iter()
        .zip(&lens)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(worst <= 1.0 / 256.0, "differs by {worst}");
    let partial = lens.iter().filter(|&&v| v > 0.0 && v < 1.0).count();
    assert!(partial <= 1, "{partial} grey pixels at a sharp edge");
}

#[test]
fn an_edge_off_the_focus_plane_blurs_to_the_thin_lens_circle_of_confusion() {
    let z = 2.0 * FOCUS;
    let row = middle_row(z, Some(LENS), 0);
    // On the plane in focus the circle is A·|z − F|/z across; in pixels, over the plane's height.
    let circle = f64::from(APERTURE * (z - FOCUS) / z);
    let plane_height = 2.0 * f64::from(FOCUS) * f64::from(FOV_DEG / 2.0).to_radians().tan();
    let radius_px = 0.5 * circle / plane_height * f64::from(SIZE);
    let centre = f64::from(SIZE) / 2.0;
    let mut grey = 0;
    for (x, &v) in row.iter().enumerate() {
        // The disk's edge profile averaged over the pixel's square.
        let n = 64;
        let expected: f64 = (0..n)
            .map(|k| disk_edge(x as f64 + (k as f64 + 0.5) / n as f64 - centre, radius_px))
            .sum::<f64>()
            / n as f64;
        assert!(
            (f64::from(v) - expected).abs() < 0.03,
            "x = {x}: {v} against {expected} (radius {radius_px:.2} px)"
        );
        grey += usize::from(v > 0.0 && v < 1.0);
    }
    assert!(grey >= 5, "the blur spans the circle: {grey} grey pixels");
    // The pinhole leaves it sharp, so the blur is the lens's.
    let pinhole = middle_row(z, None, 0);
    assert!(pinhole.iter().filter(|&&v| v > 0.0 && v < 1.0).count() <= 1);
    // Stratified lens samples seeded per pixel: the thread count does not matter.
    assert_eq!(row, middle_row(z, Some(LENS), 1));
}

const DOF_SCENE: &str = r#"
[render]
width = 40
height = 30

[camera]
eye = [0, 1, 6]
target = [0, 0.5, 0]
aperture = 0.3

[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]

[[sphere]]
center = [0, 0.5, 0]
radius = 0.5

[[sphere]]
center = [1.5, 0.5, -3]
radius = 0.5

[[light]]
position = [2, 5, 4]
intensity = 8
"#;

#[test]
fn the_lens_comes_from_the_scene_or_the_command_line_and_bad_lenses_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "lens.toml", DOF_SCENE);
    write(d, "pinhole.toml", DOF_SCENE.replace("aperture = 0.3\n", ""));
    write(
        d,
        "focal.toml",
        DOF_SCENE.replace(
            "aperture = 0.3",
            "aperture = 0.3\nfocal_point = [1.5, 0.5, -3]",
        ),
    );
    let render = |args: &[&str]| rendered(args, dir.path());
    let spp = ["--spp", "4"];
    let scene_lens = render(&["render", "lens.toml", "-o", "a.png", spp[0], spp[1]]);
    // The target is √36.25 from the eye along the view: the default focus.
    let focus = 36.25f32.sqrt().to_string();
    let flags = render(&[
        "render",
        "pinhole.toml",
        "-o",
        "b.png",
        "--aperture",
        "0.3",
        "--focus-distance",
        &focus,
        spp[0],
        spp[1],
    ]);
    assert_eq!(scene_lens, flags);
    let pinhole = render(&["render", "pinhole.toml", "-o", "c.png", spp[0], spp[1]]);
    assert_ne!(scene_lens, pinhole);
    let focal = render(&["render", "focal.toml", "-o", "d.png", spp[0], spp[1]]);
    assert_ne!(scene_lens, focal, "focused on the far sphere");
    // The rasterizer has no lens: it says so and draws the pinhole image's visibility.
    let out = raio(&["raster", "lens.toml", "-o", "r.png"], dir.path());
    assert_success(&out, "raster lens.toml");
    assert!(common::stderr(&out).contains("pinhole"));

    for (text, message) in [
        (
            DOF_SCENE.replace("aperture = 0.3", "aperture = -1"),
            "`aperture` must be > 0",
        ),
        (
            DOF_SCENE.replace("aperture = 0.3", "aperture = 0.3\nfocal_point = [0, 0, 9]"),
            "`focal_point` must lie in front of the eye",
        ),
        (
            DOF_SCENE.replace("aperture = 0.3", "focus_distance = 3"),
            "`focus_distance` has no effect here",
        ),
        (
            DOF_SCENE.replace(
                "aperture = 0.3",
                "aperture = 0.3\nprojection = \"isometric\"",
            ),
            "`aperture` has no effect here",
        ),
    ] {
        write(d, "bad.toml", text);
        let out = raio(&["render", "bad.toml", "-o", "x.png"], dir.path());
        assert_refused(&out, &["bad.toml", message], message);
    }
    let out = raio(
        &[
            "render",
            "pinhole.toml",
            "-o",
            "x.png",
            "--focus-distance",
            "3",
        ],
        dir.path(),
    );
    assert_refused(&out, &["give --aperture too"], "--focus-distance alone");
    let out = raio(
        &[
            "render",
            "pinhole.toml",
            "-o",
            "x.png",
            "--aperture",
            "0.2",
            "--projection",
            "top",
        ],
        dir.path(),
    );
    assert_refused(&out, &["needs a perspective camera"], "--aperture on top");
    assert!(!dir.path().join("x.png").exists());
}
