//! A sphere and a plane under one point light of 40 cd, traced by the Whitted tracer with no
//! bounces, each pixel against an f64 reference BRDF at the pixel's exact hit (computed here
//! in f64): the relative errors, sphere and plane apart.

use glam::{DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::light::{Attenuation, Light};
use raio::material::Material;
use raio::scene::{Plane, Scene, Sphere};

/// The light's intensity (cd) and position.
pub const CANDELA: f64 = 40.0;
const LIGHT_AT: DVec3 = DVec3::new(2.0, 4.0, 3.0);

/// The relative error (largest over the channels) of every checked pixel of a 96² view of a
/// unit sphere at (0, 1, 0) (material 0) on the plane y = 0 (material 1), against
/// `reference(which, n, v, l)` (f of the surface `which`, 0 the sphere, at unit normal `n`,
/// viewer `v` and light `l`). Grazing pixels and the plane's shadow (with a margin) are
/// skipped.
pub fn relative_errors(
    materials: [Material; 2],
    reference: impl Fn(usize, DVec3, DVec3, DVec3) -> DVec3,
) -> [Vec<f64>; 2] {
    let scene = lit_scene(
        vec![Sphere {
            center: Vec3::new(0.0, 1.0, 0.0),
            radius: 1.0,
            material: 0,
        }],
        materials.to_vec(),
        LIGHT_AT,
    );
    let accel = Accel::build(&scene, BuildPreset::Medium);
    // No reflection rays: the test is about the BRDF under the light.
    let tracer = Tracer::new(&scene, &accel, 0);
    let eye = DVec3::new(0.5, 2.5, 6.0);
    let center = DVec3::new(0.0, 0.8, 0.0);
    let centre = DVec3::new(0.0, 1.0, 0.0);
    let forward = (center - eye).normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let mut errors = [Vec::new(), Vec::new()];
    let n_px = 96;
    for j in 0..n_px {
        for i in 0..n_px {
            let sx = (i as f64 + 0.5) / n_px as f64 * 2.0 - 1.0;
            let sy = (j as f64 + 0.5) / n_px as f64 * 2.0 - 1.0;
            let dir = (forward + 0.5 * (sx * right - sy * up)).normalize();
            // The hit, in f64: the sphere, else the plane.
            let oc = eye - centre;
            let b = oc.dot(dir);
            let disc = b * b - (oc.length_squared() - 1.0);
            let (p, n, which) = if disc > 0.0 && -b - disc.sqrt() > 0.0 {
                let p = eye + (-b - disc.sqrt()) * dir;
                (p, (p - centre).normalize(), 0)
            } else if dir.y < 0.0 {
                (eye + (-eye.y / dir.y) * dir, DVec3::Y, 1)
            } else {
                continue;
            };
            let l = (LIGHT_AT - p).normalize();
            let v = -dir;
            // Skip grazing angles and shadowed plane points (and their penumbra of rounding).
            if n.dot(l) < 0.05 || n.dot(v) < 0.05 {
                continue;
            }
            if which == 1 {
                let oc = p - centre;
                let b = oc.dot(l);
                if b * b - (oc.length_squared() - 1.0) > -0.05 && b < 0.0 {
                    continue;
                }
            }
            let d2 = (LIGHT_AT - p).length_squared();
            let expected = reference(which, n, v, l) * (CANDELA * n.dot(l) / d2);
            let ray = Ray::new(eye.as_vec3(), dir.as_vec3());
            let got = tracer
                .trace(&ray, &mut RayCounts::default())
                .color
                .as_dvec3();
            errors[which].push(((got - expected).abs() / expected).max_element());
        }
    }
    errors
}

/// `spheres` on the plane y = 0 (of the second of `materials`, or of the only one) under one point light of
/// [`CANDELA`] at `light_at`, without ambient light, the light falling off as 1/d², validated.
pub fn lit_scene(spheres: Vec<Sphere>, materials: Vec<Material>, light_at: DVec3) -> Scene {
    let plane_material = materials.len().min(2) - 1;
    let mut scene = Scene {
        spheres,
        planes: vec![Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: plane_material,
        }],
        materials,
        lights: vec![Light {
            intensity: Light::from_photometric(Vec3::splat(CANDELA as f32)),
            ..super::point_light(light_at.as_vec3(), Vec3::ONE)
        }],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.attenuation = Attenuation::InverseSquare;
    scene.validate().unwrap();
    scene
}

/// The median and the largest of `errors`.
pub fn median_and_worst(errors: &[f64]) -> (f64, f64) {
    let mut sorted = errors.to_vec();
    sorted.sort_by(f64::total_cmp);
    (sorted[sorted.len() / 2], sorted[sorted.len() - 1])
}
