//! The shadow terminator: a coarse sphere mesh shaded with interpolated normals is lit where its
//! smooth normal faces the light, but a shadow ray from the flat facet itself is blocked by the
//! neighbouring facets, leaving facet-shaped dark steps. raio starts such shadow rays from
//! `SurfacePoint::terminator_safe_point`; the naive origin (the hit point) fails the same pixels.

mod common;

use common::{icosphere, perspective_camera, point_light};
use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::integrator::shade::{LightTarget, shadow_ray};
use raio::integrator::surface::surface_point;
use raio::scene::Scene;

#[test]
fn smooth_shaded_coarse_sphere_does_not_shadow_itself_where_its_normals_face_the_light() {
    let mut scene = Scene::default();
    scene.materials.push(common::lambert(Vec3::splat(0.5)));
    scene.meshes.push(icosphere(1, 1.0, Vec3::ZERO));
    // Light from the side, so the terminator runs down the middle of the image.
    let light = point_light(Vec3::new(6.0, 0.5, 0.0), Vec3::splat(30.0));
    scene.lights.push(light.clone());
    scene.prepare();
    assert!(
        scene.meshes[0].normals.is_some(),
        "Phong shading averaged the vertex normals"
    );
    let accel = Accel::build(&scene, BuildPreset::default());
    let camera = Camera::new(
        &perspective_camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0),
        200,
        200,
    );

    let (mut lit_by_normal, mut naive_dark, mut safe_dark) = (0, 0, 0);
    for j in 0..200 {
        for i in 0..200 {
            let ray = camera.ray(i as f64 + 0.5, j as f64 + 0.5);
            let Some(hit) = accel.intersect(&ray) else {
                continue;
            };
            let sp = surface_point(&scene, &accel, &ray, &hit);
            let to_light = (light.position - sp.p).normalize();
            // Only where the interpolated normal faces the light: there the smooth surface the
            // mesh stands for is lit (a lone sphere cannot shadow its own lit side).
            if sp.shading_normal.dot(to_light) <= 0.0 {
                continue;
            }
            lit_by_normal += 1;
            naive_dark +=
                usize::from(accel.occluded(&shadow_ray(LightTarget::of(&light), &sp, false)));
            safe_dark +=
                usize::from(accel.occluded(&shadow_ray(LightTarget::of(&light), &sp, true)));
        }
    }
    println!(
        "{lit_by_normal} pixels lit by their normal: {naive_dark} shadowed from the hit point, {safe_dark} from the terminator-safe point"
    );
    assert!(
        naive_dark > 50,
        "the naive origin shows the terminator steps ({naive_dark})"
    );
    assert_eq!(
        safe_dark, 0,
        "no self-shadowing where the normal faces the light"
    );
}
