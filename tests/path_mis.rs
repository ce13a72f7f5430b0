//! Multiple importance sampling measured: a glossy plane (modified Phong, n = 200, with a little
//! diffuse) under a square area light of three sizes, each as bright in total. Light sampling
//! alone is noisy where the large light's glossy highlight needs BSDF rays, BSDF sampling alone
//! where the small light is hard to hit; MIS (the power heuristic) stays near the better of the
//! two at every size. The noise of each strategy is its mean squared error against a long MIS
//! render, over the image.

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::integrator::IntegratorKind;
use raio::integrator::path::Strategy;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::light::area::{AreaLight, AreaSampling, AreaShape, Emission};
use raio::light::{Light, LightKind};
use raio::material::Material;
use raio::scene::{Plane, Scene};

mod common;

use common::perspective_camera;

const SIZE: u32 = 40;

/// The plane under a square light of side `side` at height 1, total power fixed.
fn scene(side: f32) -> Scene {
    let mut scene = Scene::default();
    scene.planes.push(Plane {
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: 0,
    });
    scene.materials.push(Material {
        name: "glossy".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(0.1),
        specular: Vec3::splat(0.8),
        shininess: 200.0,
        reflectivity: Vec3::ZERO,
        ..Material::default()
    });
    scene.lights.push(Light {
        name: "square".into(),
        kind: LightKind::Area(AreaLight {
            shape: AreaShape::Rect {
                axis1: Vec3::new(side, 0.0, 0.0),
                axis2: Vec3::new(0.0, 0.0, side),
            },
            emission: Emission::Radiance,
            sampling: AreaSampling::Stratified { count: 1 },
        }),
        position: Vec3::new(0.0, 1.0, 0.0),
        direction: Vec3::NEG_Y,
        intensity: Vec3::splat(1.0 / (side * side)),
        casts_shadows: true,
    });
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.attenuation = raio::light::Attenuation::InverseSquare;
    scene.validate().unwrap();
    scene
}

/// The image of `scene` by `strategy` at `spp`, seen from where the light's reflection lies.
fn image(scene: &Scene, strategy: Strategy, spp: u32, seed: u64) -> Vec<Vec3> {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let spec = perspective_camera(Vec3::new(0.0, 0.6, 2.0), Vec3::new(0.0, 0.0, -0.3), 50.0);
    let camera = Camera::new(&spec, SIZE, SIZE);
    let options = RenderOptions {
        spp,
        seed,
        max_depth: 1,
        integrator: IntegratorKind::Path,
        strategy,
        ..RenderOptions::default()
    };
    let (film, _) = render(scene, &accel, &camera, &options).unwrap();
    (0..SIZE * SIZE)
        .map(|i| film.get(i % SIZE, i / SIZE).color)
        .collect()
}

fn mse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| f64::from((*x - *y).length_squared()))
        .sum();
    sum / a.len() as f64
}

#[test]
fn mis_stays_near_the_better_strategy_while_each_alone_fails_at_one_light_size() {
    let mut light_worst = 0.0f64;
    let mut bsdf_worst = 0.0f64;
    for side in [0.02f32, 0.3, 3.0] {
        let scene = scene(side);
        let reference = image(&scene, Strategy::Mis, 2048, 1);
        let noise = |strategy| mse(&image(&scene, strategy, 16, 2), &reference);
        let (mis, light, bsdf) = (
            noise(Strategy::Mis),
            noise(Strategy::LightOnly),
            noise(Strategy::BsdfOnly),
        );
        println!(
            "light side {side}: MSE at 16 spp: MIS {mis:.3e}, light sampling {light:.3e} ({:.1}x), BSDF sampling {bsdf:.3e} ({:.1}x)",
            light / mis,
            bsdf / mis
        );
        assert!(mis <= 1.5 * light.min(bsdf), "side {side}: MIS {mis:.3e}");
        light_worst = light_worst.max(light / mis);
        bsdf_worst = bsdf_worst.max(bsdf / mis);
    }
    assert!(
        light_worst >= 5.0,
        "light sampling is never 5x worse: {light_worst:.1}"
    );
    assert!(
        bsdf_worst >= 5.0,
        "BSDF sampling is never 5x worse: {bsdf_worst:.1}"
    );
}
