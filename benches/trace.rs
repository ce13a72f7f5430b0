//! Criterion benchmarks: BVH build (100k and 1M knot), primary, shadow and incoherent rays on the
//! 1M knot (with each SIMD kernel set: portable and the CPU's best), a full frame of the default
//! scene and of the Whitted spheres scene, thread scaling, and rays on the 100k knot flat against
//! through an instance. The knots and ray files are the peers' (`../shared/peers`); they are
//! generated with `gen_mesh.py` and `dump_rays.py` (Python 3 + numpy) into `$RAIO_BENCH_DATA` (default
//! `/tmp/peers-data`, where `../shared/peers/run-all.sh` leaves them) when missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::ray::{NO_PRIM, Ray};
use raio::job::options::RenderOptions;
use raio::job::render::render;
use raio::measure::benchmark::{Query, cast, read_ray_file};
use raio::scene::{Instance, Prototype, Scene, builtin};
use raio::simd::Kernels;

fn data_dir() -> PathBuf {
    std::env::var_os("RAIO_BENCH_DATA")
        .map_or_else(|| PathBuf::from("/tmp/peers-data"), PathBuf::from)
}

fn peers() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/peers")
}

/// The knot of `preset` and its ray files, generated when missing.
fn knot(preset: &str) -> PathBuf {
    let dir = data_dir();
    let mesh = dir.join(format!("knot_{preset}.glb"));
    let run = |script: &str, args: &[&str]| {
        let status = Command::new("python3")
            .arg(peers().join(script))
            .args(args)
            .status()
            .unwrap_or_else(|e| panic!("python3 {script}: {e}"));
        assert!(status.success(), "python3 {script} failed");
    };
    std::fs::create_dir_all(&dir).unwrap();
    if !mesh.exists() {
        run(
            "gen_mesh.py",
            &["--preset", preset, "-o", mesh.to_str().unwrap()],
        );
    }
    if !dir
        .join(format!("rays_incoherent_knot_{preset}.bin"))
        .exists()
    {
        run(
            "dump_rays.py",
            &[
                "--mesh",
                mesh.to_str().unwrap(),
                "--outdir",
                dir.to_str().unwrap(),
            ],
        );
    }
    mesh
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn bvh_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("bvh_build");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for preset in ["100k", "1m"] {
        let scene = Scene::load(&knot(preset)).unwrap();
        group.throughput(Throughput::Elements(scene.triangle_count() as u64));
        group.bench_function(BenchmarkId::new("default-preset", preset), |b| {
            b.iter(|| Accel::build(&scene, BuildPreset::default()))
        });
    }
    group.finish();
}

/// Shadow rays from the primary hits of the knot towards its point light.
fn shadow_rays(accel: &Accel, primary: &[Ray], light: Vec3) -> Vec<Ray> {
    primary
        .iter()
        .filter_map(|r| {
            let hit = accel.intersect(r)?;
            let p = r.at(hit.t * 0.9999);
            Some(Ray {
                origin: p,
                dir: light - p,
                t_min: 0.0,
                t_max: 1.0,
                leaving: NO_PRIM,
            })
        })
        .collect()
}

fn rays_on_the_1m_knot(c: &mut Criterion) {
    let mesh = knot("1m");
    let scene = Scene::load(&mesh).unwrap();
    let mut accel = Accel::build(&scene, BuildPreset::default());
    let dir = data_dir();
    let primary = read_ray_file(&dir.join("rays_primary.bin")).unwrap();
    let incoherent = read_ray_file(&dir.join("rays_incoherent_knot_1m.bin")).unwrap();
    let shadow = shadow_rays(&accel, &primary, scene.lights[0].position);
    let mut group = c.benchmark_group("rays_1m_knot");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(6));
    let cases: [(&str, &[Ray], Query); 3] = [
        ("primary", &primary, Query::Closest),
        ("shadow", &shadow, Query::Any),
        ("incoherent", &incoherent, Query::Closest),
    ];
    // Each kernel set the CPU runs (`RAIO_SIMD`): portable, AVX2, AVX-512.
    for kernels in Kernels::available() {
        accel.set_kernels(kernels);
        for threads in [1, 2] {
            let pool = pool(threads);
            for (name, rays, query) in cases {
                group.throughput(Throughput::Elements(rays.len() as u64));
                let id = BenchmarkId::new(name, format!("{}-{threads}T", kernels.name()));
                group.bench_function(id, |b| b.iter(|| cast(&accel, rays, query, &pool)));
            }
        }
    }
    group.finish();
}

fn frames(c: &mut Criterion) {
    let spheres =
        Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spheres.toml")).unwrap();
    let default = builtin::default_scene();
    let max_threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("frame");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (name, scene, size, spp) in [
        ("default", &default, (960, 540), 1),
        ("spheres", &spheres, (1280, 720), 5),
    ] {
        let accel = Accel::build(scene, BuildPreset::default());
        let camera = Camera::new(&scene.cameras[0], size.0, size.1);
        let pattern = scene.settings.pattern.unwrap_or_default();
        for threads in 1..=max_threads {
            let options = RenderOptions {
                spp,
                threads,
                pattern,
                max_depth: scene.settings.max_depth,
                ..RenderOptions::default()
            };
            group.bench_function(BenchmarkId::new(name, format!("{threads}T")), |b| {
                b.iter(|| render(scene, &accel, &camera, &options).unwrap())
            });
        }
    }
    group.finish();
}

/// The 100k knot's meshes as one prototype drawn by a single instance (under the identity), so
/// the same rays see the same triangles through the instance's ray transform and the two-level
/// walk.
fn as_one_instance(scene: &Scene) -> Scene {
    let mut instanced = scene.clone();
    instanced.prototypes.push(Prototype {
        name: "knot".into(),
        meshes: std::mem::take(&mut instanced.meshes),
        ..Default::default()
    });
    instanced.instances.push(Instance {
        prototype: 0,
        world_from_object: glam::Mat4::IDENTITY,
    });
    instanced
}

/// Primary and incoherent rays on the 100k knot, flat and through one instance (two threads).
fn instanced_rays(c: &mut Criterion) {
    let flat = Scene::load(&knot("100k")).unwrap();
    let instanced = as_one_instance(&flat);
    let dir = data_dir();
    let primary = read_ray_file(&dir.join("rays_primary.bin")).unwrap();
    let incoherent = read_ray_file(&dir.join("rays_incoherent_knot_100k.bin")).unwrap();
    let pool = pool(2);
    let mut group = c.benchmark_group("rays_100k_knot_instanced");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(6));
    for (layout, scene) in [("flat", &flat), ("one-instance", &instanced)] {
        let accel = Accel::build(scene, BuildPreset::default());
        for (name, rays) in [("primary", &primary), ("incoherent", &incoherent)] {
            group.throughput(Throughput::Elements(rays.len() as u64));
            group.bench_function(BenchmarkId::new(name, layout), |b| {
                b.iter(|| cast(&accel, rays, Query::Closest, &pool))
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    bvh_build,
    rays_on_the_1m_knot,
    frames,
    instanced_rays
);
criterion_main!(benches);
