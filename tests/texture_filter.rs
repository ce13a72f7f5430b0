//! Texture filtering over the pixel footprint: a checkerboard plane at a grazing angle at 1 spp
//! against a 256-spp bilinear reference (the filtered image close by FLIP, the unfiltered one
//! far off); the pyramid level a known footprint picks, with pbrt-v4's sample-count scaling; and
//! the differentials of a ray mirrored by a flat mirror against the plane seen directly at the
//! unfolded distance.

use glam::{Vec2, Vec3, Vec4};
use raio::accel::{Accel, BuildPreset};
use raio::camera::projection::Projection;
use raio::camera::{Camera, look_at};
use raio::geometry::ray::Ray;
use raio::integrator::surface::surface_point;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::material::Material;
use raio::measure::image_metrics::compare;
use raio::scene::{Plane, Scene};
use raio::texture::differential::{SurfaceFootprint, spp_scale};
use raio::texture::footprint::surface_footprint;
use raio::texture::{Texture, TextureFilter};

/// A `side` × `side` texture of `checks` × `checks` black and white checks (`checks` even, a
/// divisor of `side`).
fn checkerboard(side: u32, checks: u32) -> Texture {
    let check = side / checks;
    let texels = (0..side * side)
        .map(|i| {
            let (x, y) = (i % side / check, i / side / check);
            Vec4::splat(if (x + y) % 2 == 0 { 1.0 } else { 0.0 })
        })
        .collect();
    Texture::new("checks".into(), side, side, texels)
}

/// The infinite plane through `point` with `normal`, showing `texture` (its texture
/// coordinates are scene units) as exactly its texel colour: ambient 1, nothing else.
fn textured_plane(point: Vec3, normal: Vec3, texture: Texture) -> Scene {
    let mut scene = Scene {
        planes: vec![Plane {
            point,
            normal,
            material: 0,
        }],
        materials: vec![Material {
            ambient: Vec3::ONE,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            base_color_texture: Some(0),
            ..Material::default()
        }],
        textures: vec![texture],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ONE;
    scene.settings.shadows = false;
    scene.validate().unwrap();
    scene
}

fn perspective(eye: Vec3, target: Vec3, yfov: f32, (w, h): (u32, u32)) -> Camera {
    let clip = Projection::Perspective { yfov }.clip_from_camera(w as f32 / h as f32, 0.01, None);
    Camera::from_matrices(look_at(eye, target, Vec3::Y), clip, w, h)
}

/// The test. A checkerboard (eight checks per scene unit) seen from half a unit above it,
/// towards the horizon: at 1 spp the far checks alias into moiré unless the texture is
/// filtered over each pixel's footprint. Against 256 stratified samples per pixel, bilinear:
/// the footprint-filtered 1-spp image within a mean FLIP of 0.065 (measured 0.052), the
/// unfiltered one (measured 0.135) beyond 1.8 times that.
#[test]
fn grazing_checkerboard_at_one_sample_per_pixel() {
    let scene = textured_plane(Vec3::ZERO, Vec3::Y, checkerboard(64, 8));
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let camera = perspective(
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::new(0.3, 0.0, -2.0),
        50f32.to_radians(),
        (192, 108),
    );
    let options = |spp, texture_filter| RenderOptions {
        spp,
        texture_filter,
        ..RenderOptions::default()
    };
    let image = |spp, filter| {
        render(&scene, &accel, &camera, &options(spp, filter))
            .unwrap()
            .0
    };
    let reference = image(256, TextureFilter::Bilinear);
    let (f1, b1) = (
        image(1, TextureFilter::Footprint),
        image(1, TextureFilter::Bilinear),
    );
    if let Ok(dir) = std::env::var("TEXFILTER_DUMP") {
        let dir = std::path::Path::new(&dir);
        reference.write(&dir.join("ref.png")).unwrap();
        f1.write(&dir.join("footprint.png")).unwrap();
        b1.write(&dir.join("bilinear.png")).unwrap();
    }
    let filtered = compare(&f1, &reference).unwrap();
    let unfiltered = compare(&b1, &reference).unwrap();
    eprintln!(
        "mean FLIP against 256 spp: footprint {:.4}, bilinear {:.4}",
        filtered.mean_flip, unfiltered.mean_flip
    );
    const BOUND: f64 = 0.065;
    assert!(filtered.mean_flip < BOUND, "{filtered:?}");
    assert!(unfiltered.mean_flip > 1.8 * BOUND, "{unfiltered:?}");
}

/// The footprint at the hit of the ray through raster `(x, y)` of `camera` in `scene`, for a
/// pixel of `spp` samples.
fn footprint_at(scene: &Scene, camera: &Camera, (x, y): (f64, f64), spp: u32) -> SurfaceFootprint {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let ray = camera.ray(x, y);
    let hit = accel.intersect(&ray).expect("the plane is hit");
    let sp = surface_point(scene, &accel, &ray, &hit);
    let spans = camera
        .ray_differential(x, y, spp_scale(spp))
        .on_plane(&ray, sp.p, sp.geometric_normal)
        .expect("the differentials meet the plane");
    surface_footprint(scene, &accel, &hit, &sp, spans).expect("a footprint")
}

/// A plane 10 units in front of the eye, square-on, with a vertical field of view of
/// 2·atan(1/2) over 100 pixels: a pixel is 0.1 units there, and a texture of 40 texels per unit
/// gives it a footprint of exactly 4 texels: level 2 at 1 spp. At 16 spp the samples are a
/// quarter pixel apart (level 0); at 256 spp pbrt-v4's floor of 1/8 holds (level −1, not −2).
#[test]
fn a_four_texel_footprint_picks_level_two() {
    let texture = checkerboard(40, 2);
    let scene = textured_plane(Vec3::new(0.0, 0.0, -10.0), Vec3::Z, texture);
    let camera = perspective(Vec3::ZERO, Vec3::NEG_Z, 2.0 * 0.5f32.atan(), (100, 100));
    let texture = &scene.textures[0];
    for (spp, want) in [(1, 2.0), (16, 0.0), (256, -1.0)] {
        let f = footprint_at(&scene, &camera, (50.0, 50.0), spp);
        let level = texture.footprint_level(f.duv_dx, f.duv_dy);
        assert!(
            (level - want).abs() < 1e-3,
            "spp {spp}: level {level}, want {want}"
        );
    }
    // A trilinear sample there is level 2's bilinear texel: where every texel of level 2 is
    // the check's colour (inside a check, away from its edges), exactly that colour.
    let f = footprint_at(&scene, &camera, (50.0, 50.0), 1);
    let inside = Vec2::new(0.25, 0.25);
    assert_eq!(
        texture.sample_footprint(inside, f.duv_dx, f.duv_dy),
        Vec4::ONE
    );
}

/// A flat mirror 4 units in front of the eye turns the camera's rays back towards a plane 3
/// units in front of the mirror: its reflected differentials (pbrt-v4's formula) span there what
/// the direct view spans on a plane 4 + 3 units away, within 1e-4. The camera's approximation —
/// what a glossy bounce falls back to — sees the plane at its direct distance (1 unit) instead,
/// and misses by far.
#[test]
fn mirrored_differentials_see_the_unfolded_distance() {
    let camera = perspective(Vec3::ZERO, Vec3::NEG_Z, 1.0, (160, 90));
    let (mirror_z, back) = (-4.0, 3.0);
    for raster in [(80.0, 45.0), (20.5, 70.25), (150.0, 3.0)] {
        let scale = spp_scale(1);
        let ray = camera.ray(raster.0, raster.1);
        let differential = camera.ray_differential(raster.0, raster.1, scale);
        // The mirror z = −4, facing the eye.
        let n = Vec3::Z;
        let t = (mirror_z - ray.origin.z) / ray.dir.z;
        let p = ray.at(t);
        let (dpdx, dpdy) = differential.on_plane(&ray, p, n).unwrap();
        let at_mirror = SurfaceFootprint {
            dpdx,
            dpdy,
            ..SurfaceFootprint::default()
        };
        let d = ray.dir.normalize();
        let wi = d - 2.0 * d.dot(n) * n;
        let reflected = differential.reflected(d, n, &at_mirror, (Vec3::ZERO, Vec3::ZERO));
        let bounce = Ray::new(p, wi);
        let target = Vec3::new(0.0, 0.0, mirror_z + back);
        let t_back = back / wi.z;
        let q = bounce.at(t_back);
        let (mx, my) = reflected.on_plane(&bounce, q, -Vec3::Z).unwrap();

        // The same ray unfolded: straight on to z = −7.
        let unfolded = Vec3::new(0.0, 0.0, mirror_z - back);
        let (ux, uy) = differential
            .on_plane(
                &ray,
                ray.at((unfolded.z - ray.origin.z) / ray.dir.z),
                Vec3::Z,
            )
            .unwrap();
        // Mirroring flips z, which the plane's offsets do not have.
        let flip = Vec3::new(1.0, 1.0, -1.0);
        for (got, want) in [(mx, ux * flip), (my, uy * flip)] {
            assert!(
                (got - want).length() < 1e-4 * want.length(),
                "{raster:?}: {got} vs {want}"
            );
        }
        // The fallback from the camera sees the plane at z = −1 directly.
        let (ax, _) = camera.approximate_footprint(q, -Vec3::Z, scale).unwrap();
        assert!(ax.length() < 0.5 * ux.length(), "{ax} vs {ux}");
        assert!((q.z - target.z).abs() < 1e-4);
    }
}
