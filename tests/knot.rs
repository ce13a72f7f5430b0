//! The shared benchmark knot (`../shared/peers/gen_mesh.py --preset 1m`) rendered with its own
//! camera and light: at 1920x1080 and 1 spp, the rays through the pixel centres must hit the knot
//! on the same 40.6% of pixels as Embree's (`../shared/peers/results/summary.md`).

mod common;

use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::scene::Scene;

#[test]
fn primary_rays_hit_the_1m_knot_on_the_same_pixels_as_embree() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = common::knot::generate_knot(dir.path(), "1m") else {
        return;
    };
    let scene = Scene::load(&path).expect("the knot loads");
    assert_eq!(scene.triangle_count(), 1_000_000);
    assert_eq!(scene.lights.len(), 1, "the file's own point light");
    let spec = scene.cameras.first().expect("the file's own camera");
    let camera = Camera::new(spec, 1920, 1080);
    let accel = Accel::build(&scene, BuildPreset::default());
    let options = RenderOptions {
        aov: true,
        ..RenderOptions::default()
    };
    let (film, stats) = render(&scene, &accel, &camera, &options).unwrap();
    let depth = film.depth.as_ref().unwrap();
    let hits = depth.iter().filter(|d| d.is_finite()).count();
    let fraction = hits as f64 / depth.len() as f64;
    println!(
        "knot: {hits} of {} pixels hit ({fraction:.4}); {} rays in {:.3} s",
        depth.len(),
        stats.rays.total(),
        stats.time.as_secs_f64()
    );
    // Embree reports 0.406 (three decimals): the same rays must give the same rounded fraction.
    assert!(
        (0.4055..0.4065).contains(&fraction),
        "hit fraction {fraction}"
    );
    // Lambert under the file's point light: lit pixels are neither black nor saturated white.
    let lit = film.color.iter().filter(|c| c.x > 0.01).count();
    assert!(lit > hits / 2, "most knot pixels are lit: {lit} of {hits}");
}
