//! Glossy reflection against an independent quadrature of the GGX lobe: a rough reflective plane
//! under an environment that is bright on one side reflects, by sampled rays, what the f64
//! integral of D·G1(v)·G1(l)/(4 cos v cos l) over the hemisphere gives; the dimmed mirror that
//! used to stand in for roughness does not; at the mirror threshold the lobe is a mirror.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::{RayCounts, Tracer};
use raio::light::environment::{Environment, EnvironmentRadiance, RadianceMap};
use raio::material::glossy::MIRROR_ROUGHNESS;
use raio::material::{Material, MetallicRoughness};
use raio::scene::{Plane, Scene};

const BRIGHT: f32 = 2.0;
const DIM: f32 = 0.5;
/// The viewer's angle from the plane's normal.
const VIEW_DEG: f64 = 60.0;

/// Radiance from direction `l`: bright where x > 0, dim elsewhere.
fn sky(l: [f64; 3]) -> f64 {
    if l[0] > 0.0 {
        f64::from(BRIGHT)
    } else {
        f64::from(DIM)
    }
}

/// A reflective plane (k_r = 1, nothing else) of `roughness` under the half-bright sky.
fn scene(roughness: f32, glossy_samples: u32) -> Scene {
    let material = Material {
        name: "rough".into(),
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        reflectivity: Vec3::ONE,
        roughness,
        ..Material::default()
    };
    scene_of(material, glossy_samples)
}

/// The plane of `material` under the half-bright sky.
fn scene_of(material: Material, glossy_samples: u32) -> Scene {
    // An equirectangular map whose right half (u > 0.5) is the +X half of the sphere.
    let texels = (0..8)
        .map(|i| Vec3::splat(if i % 4 >= 2 { BRIGHT } else { DIM }))
        .collect();
    let mut scene = Scene {
        planes: vec![Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: 0,
        }],
        materials: vec![material],
        ..Scene::default()
    };
    scene.settings.ambient = Vec3::ZERO;
    scene.settings.glossy_samples = glossy_samples;
    scene.settings.environment = Some(Environment {
        radiance: EnvironmentRadiance::Map(Arc::new(RadianceMap::new(4, 2, texels, 0.0).unwrap())),
        samples: 1,
    });
    scene.validate().unwrap();
    scene
}

/// What the plane reflects towards a viewer on the −X side at [`VIEW_DEG`], averaged over seeds.
fn reflected(scene: &Scene, seeds: u64) -> f64 {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let theta = VIEW_DEG.to_radians() as f32;
    let to_viewer = Vec3::new(-theta.sin(), theta.cos(), 0.0);
    let ray = Ray::new(to_viewer * 2.0, -to_viewer);
    let mut sum = 0.0;
    for seed in 0..seeds {
        let tracer = Tracer::new(scene, &accel, 1).with_seed(seed);
        sum += f64::from(tracer.trace(&ray, &mut RayCounts::default()).color.x);
    }
    sum / seeds as f64
}

/// ∫ L(l)·F(v·h)·D(h)·G1(v)·G1(l)/(4 cos θv cos θl)·cos θl dω over the upper hemisphere, in f64.
fn quadrature(roughness: f64, fresnel: impl Fn(f64) -> f64) -> f64 {
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    let d = |c: f64| a2 / (PI * (c * c * (a2 - 1.0) + 1.0).powi(2));
    let g1 = |c: f64| 2.0 * c / (c + (a2 + (1.0 - a2) * c * c).sqrt());
    let tv = VIEW_DEG.to_radians();
    let v = [-tv.sin(), tv.cos(), 0.0];
    let (nt, np) = (1500, 3000);
    let mut sum = 0.0;
    for i in 0..nt {
        let theta = (i as f64 + 0.5) / nt as f64 * PI / 2.0;
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
            let l = [
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ];
            let h = [v[0] + l[0], v[1] + l[1], v[2] + l[2]];
            let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let cos_h = h[1] / len;
            let v_dot_h = (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]) / len;
            let f = fresnel(v_dot_h) * d(cos_h) * g1(v[1]) * g1(l[1]) / (4.0 * v[1] * l[1]);
            let solid = theta.sin() * (PI / 2.0 / nt as f64) * (2.0 * PI / np as f64);
            sum += sky(l) * f * l[1] * solid;
        }
    }
    sum
}

#[test]
fn a_rough_plane_reflects_what_the_ggx_integral_gives() {
    for roughness in [0.2f32, 0.5, 0.8] {
        let expected = quadrature(roughness.into(), |_| 1.0);
        let got = reflected(&scene(roughness, 1024), 8);
        assert!(
            (got / expected - 1.0).abs() < 0.01,
            "roughness {roughness}: {got} against {expected}"
        );
        // The mapping that stood in for roughness before: a mirror dimmed by (1 − r)², seeing
        // the bright side.
        let dimmed = f64::from(BRIGHT) * (1.0 - f64::from(roughness)).powi(2);
        assert!(
            (dimmed / expected - 1.0).abs() > 0.1,
            "roughness {roughness}: the dimmed mirror {dimmed} is not far from {expected}"
        );
    }
}

#[test]
fn at_the_mirror_threshold_the_lobe_is_a_mirror() {
    // One ray, to the bright side, exactly.
    let mirror = reflected(&scene(MIRROR_ROUGHNESS, 64), 1);
    assert_eq!(mirror, f64::from(BRIGHT));
    let mut counts = RayCounts::default();
    let s = scene(MIRROR_ROUGHNESS * 1.2, 64);
    let accel = Accel::build(&s, BuildPreset::Medium);
    let ray = Ray::new(
        Vec3::new(-1.0, 1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0).normalize(),
    );
    Tracer::new(&s, &accel, 1).trace(&ray, &mut counts);
    assert_eq!(counts.reflection, 64, "just above it, the sampled lobe");
    // Nearly smooth: nearly the mirror (some of the lobe is masked).
    let near = reflected(&s, 4);
    assert!((near / f64::from(BRIGHT) - 1.0).abs() < 0.01, "{near}");
}

#[test]
fn a_rough_gltf_dielectric_reflects_its_specular_layer_of_the_scene() {
    // Black base colour: nothing but the dielectric's specular layer, F = Schlick with
    // f0 = ((1.5 − 1)/(1.5 + 1))² = 0.04, one glossy ray per hit.
    let material = Material::metallic_roughness(
        "rough plastic".into(),
        MetallicRoughness {
            base_color: Vec3::ZERO,
            metallic: 0.0,
            roughness: 0.5,
            ..MetallicRoughness::default()
        },
    );
    let schlick = |c: f64| 0.04 + 0.96 * (1.0 - c).powi(5);
    let expected = quadrature(0.5, schlick);
    let got = reflected(&scene_of(material, 64), 8192);
    assert!(
        (got / expected - 1.0).abs() < 0.02,
        "{got} against {expected}"
    );
    // Without the lobe (what rough dielectrics did before), the sky is not reflected at all.
    assert!(expected > 0.05, "{expected}");
}
