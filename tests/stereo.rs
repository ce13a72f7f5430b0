//! Stereo pairs: the off-axis perspective gives a point at the convergence distance zero
//! parallax, and a point at distance d the parallax P₀₀·e·(1/C − 1/d) of the formula — checked
//! on the matrices, and on images from both render paths (the centroid of a small sphere in the
//! left and right views). A toed-in pair (each eye rotated to look at the convergence point, the
//! naive rig) is shown failing the zero-parallax test. Also the `--stereo` command line.

mod common;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::stereo::StereoRig;
use raio::camera::{Camera, CameraSpec, look_at};
use raio::film::Film;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::raster::{RasterOptions, raster};
use raio::scene::{Scene, Sphere};

use common::{assert_refused, assert_success, lambert, perspective_camera, point_light, raio};

const W: u32 = 320;
const H: u32 = 200;

fn camera() -> CameraSpec {
    perspective_camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 40.0)
}

fn rig() -> StereoRig {
    StereoRig {
        eye_separation: 0.4,
        convergence: 10.0,
    }
}

/// Normalised device x of a world point through a camera.
fn ndc_x(camera: &Camera, p: Vec3) -> f32 {
    let clip = camera.clip_from_world().as_dmat4() * p.as_dvec3().extend(1.0);
    (clip.x / clip.w) as f32
}

/// The formula's parallax x_right − x_left (normalised device units) of a point at distance d.
fn predicted(camera: &Camera, rig: &StereoRig, d: f32) -> f32 {
    camera.clip_from_camera.x_axis.x * rig.eye_separation * (1.0 / rig.convergence - 1.0 / d)
}

#[test]
fn the_convergence_plane_has_zero_parallax_and_other_depths_follow_the_formula() {
    let spec = camera();
    let centre = Camera::new(&spec, W, H);
    let [left, right] = rig().eyes(&spec, W, H).unwrap();
    for p in [
        Vec3::ZERO,
        Vec3::new(1.5, -0.7, 0.0),
        Vec3::new(-2.0, 1.0, 0.0),
    ] {
        let parallax = ndc_x(&right, p) - ndc_x(&left, p);
        assert!(parallax.abs() < 1e-5, "{p}: {parallax}");
    }
    for d in [3.0f32, 6.0, 15.0, 40.0, 400.0] {
        for x in [-1.0f32, 0.0, 0.8] {
            let p = Vec3::new(x, 0.3, 10.0 - d);
            let parallax = ndc_x(&right, p) - ndc_x(&left, p);
            let expected = predicted(&centre, &rig(), d);
            assert!(
                (parallax - expected).abs() < 1e-5 * expected.abs().max(1.0),
                "d = {d}, x = {x}: parallax {parallax}, formula {expected}"
            );
        }
    }
    // Nearer than the convergence plane: crossed (negative) parallax; farther: uncrossed.
    assert!(predicted(&centre, &rig(), 5.0) < 0.0 && predicted(&centre, &rig(), 20.0) > 0.0);
    // The naive rig: both eyes toed in to look at the convergence point. Its frusta are not
    // parallel, so points on the convergence plane away from the axis show parallax.
    let toed = |offset: f32| {
        let eye = Vec3::new(offset, 0.0, 10.0);
        let spec = CameraSpec {
            world_from_camera: look_at(eye, Vec3::ZERO, Vec3::Y),
            ..camera()
        };
        Camera::new(&spec, W, H)
    };
    let (tl, tr) = (toed(-0.2), toed(0.2));
    let off_axis_point = Vec3::new(2.0, 1.0, 0.0);
    let naive = ndc_x(&tr, off_axis_point) - ndc_x(&tl, off_axis_point);
    assert!(naive.abs() > 1e-3, "toed-in parallax {naive}");
}

/// A small sphere of uniform colour (ambient only, so its image is its silhouette) at distance
/// `d` in front of a black background.
fn sphere_at(d: f32, x: f32) -> Scene {
    let mut scene = Scene {
        spheres: vec![Sphere {
            center: Vec3::new(x, 0.0, 10.0 - d),
            radius: 0.04 * d,
            material: 0,
        }],
        materials: vec![lambert(Vec3::ONE)],
        lights: vec![point_light(Vec3::new(0.0, 0.0, 12.0), Vec3::splat(400.0))],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ONE;
    let material = &mut scene.materials[0];
    (material.ambient, material.diffuse, material.specular) = (Vec3::ONE, Vec3::ZERO, Vec3::ZERO);
    scene.validate().unwrap();
    scene.prepare();
    scene
}

/// The x of the centroid of the lit pixels, in pixels.
fn centroid_x(film: &Film) -> f64 {
    let (mut sum, mut weight) = (0.0f64, 0.0f64);
    for y in 0..film.height {
        for x in 0..film.width {
            let v = f64::from(film.pixel(x, y).element_sum());
            sum += v * (f64::from(x) + 0.5);
            weight += v;
        }
    }
    assert!(weight > 0.0, "nothing visible");
    sum / weight
}

#[test]
fn both_render_paths_show_the_parallax_of_the_formula() {
    let spec = camera();
    let centre = Camera::new(&spec, W, H);
    let [left, right] = rig().eyes(&spec, W, H).unwrap();
    let options = RenderOptions {
        spp: 16,
        max_depth: 0,
        ..RenderOptions::default()
    };
    for d in [5.0f32, 10.0, 25.0] {
        let scene = sphere_at(d, 0.2 * d / 10.0);
        let accel = Accel::build(&scene, BuildPreset::Medium);
        let expected_px = f64::from(predicted(&centre, &rig(), d)) * f64::from(W) / 2.0;
        let traced = |c: &Camera| render(&scene, &accel, c, &options).unwrap().0;
        let rasterized = |c: &Camera| {
            raster(&scene, &accel, c, &options, &RasterOptions::default())
                .unwrap()
                .0
        };
        for (path, shot) in [
            ("ray traced", &traced as &dyn Fn(&Camera) -> Film),
            ("rasterized", &rasterized),
        ] {
            let parallax = centroid_x(&shot(&right)) - centroid_x(&shot(&left));
            println!("d = {d}: {path} parallax {parallax:.3} px, formula {expected_px:.3} px");
            // The silhouette's centroid is not quite the centre's projection (perspective shifts
            // it, differently for each eye), and the samples are finite: 0.1 px of slack.
            assert!(
                (parallax - expected_px).abs() < 0.1,
                "d = {d}, {path}: {parallax} px against {expected_px} px"
            );
        }
    }
}

#[test]
fn a_parallel_camera_cannot_be_stereo() {
    let spec = common::orthographic_camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 4.0);
    let err = rig().eyes(&spec, W, H).unwrap_err().to_string();
    assert!(err.contains("perspective"), "{err}");
    let bad = StereoRig {
        eye_separation: -1.0,
        convergence: 5.0,
    };
    assert!(bad.eyes(&camera(), W, H).is_err());
    // The pair is centred on the camera.
    let [left, right] = rig().eyes(&camera(), W, H).unwrap();
    let mid = 0.5 * (left.position() + right.position());
    assert!(mid.abs_diff_eq(Vec3::new(0.0, 0.0, 10.0), 1e-6), "{mid}");
}

#[test]
fn the_command_line_writes_each_layout_and_refuses_a_bad_one() {
    let dir = tempfile::tempdir().unwrap();
    let size = ["--width", "96", "--height", "54", "--quiet"];
    for (command, layout, file) in [
        ("render", "side-by-side", "sbs.png"),
        ("raster", "anaglyph", "ana.png"),
        ("render", "views", "pair.exr"),
        ("raster", "views", "pair-raster.exr"),
    ] {
        let mut args = vec![command, "--stereo", layout, "-o", file];
        args.extend(size);
        assert_success(&raio(&args, dir.path()), &format!("{args:?}"));
        let path = dir.path().join(file);
        if file.ends_with(".png") {
            let image = image::open(&path).unwrap();
            let width = if layout == "side-by-side" { 192 } else { 96 };
            assert_eq!((image.width(), image.height()), (width, 54), "{file}");
        } else {
            let bytes = std::fs::read(&path).unwrap();
            let text = String::from_utf8_lossy(&bytes);
            assert!(
                text.contains("left") && text.contains("right"),
                "{file}: no views"
            );
        }
    }
    for (args, message) in [
        (
            vec!["render", "--stereo", "views", "-o", "pair.png"],
            ".exr",
        ),
        (
            vec!["render", "--stereo", "anaglyph", "--aov", "-o", "a.exr"],
            "anaglyph",
        ),
        (
            vec!["render", "--convergence", "3", "-o", "x.png"],
            "--stereo",
        ),
        (
            vec![
                "render",
                "--stereo",
                "anaglyph",
                "--projection",
                "isometric",
                "-o",
                "iso.png",
            ],
            "perspective",
        ),
    ] {
        assert_refused(&raio(&args, dir.path()), &[message], &format!("{args:?}"));
    }
    assert!(!dir.path().join("pair.png").exists() && !dir.path().join("iso.png").exists());
}
