//! `raio bench`: measurements. `rays` builds the BVH of a mesh and casts exactly the rays of a
//! ray file (the peers' format), reporting build time, hits and Mrays/s.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

use raio::accel::{Accel, BuildPreset};
use raio::benchmark::{Query, cast, median, read_ray_file};
use raio::compare::image_difference;
use raio::film::Film;
use raio::scene::Scene;
use raio::texture::srgb_to_linear;

/// `raio bench MODE …`.
#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    mode: BenchMode,
}

#[derive(Subcommand)]
enum BenchMode {
    /// Cast the rays of a ray file against a mesh: BVH build time, hits, Mrays/s.
    Rays(RaysArgs),
    /// Mean FLIP and PSNR between two images of the same size (e.g. raio's and a peer's).
    Images(ImagesArgs),
}

#[derive(Args)]
struct ImagesArgs {
    /// The reference image (PNG or JPEG, 8-bit sRGB).
    reference: PathBuf,
    /// The image compared with it.
    test: PathBuf,
    /// Also write the FLIP error map here (PNG).
    #[arg(long)]
    heat_map: Option<PathBuf>,
}

#[derive(Args)]
struct RaysArgs {
    /// The mesh (.glb, .gltf or .toml scene); all its triangles and spheres go into one BVH.
    #[arg(long)]
    mesh: PathBuf,
    /// Ray file: u32 n, f32 origins[n·3], f32 directions[n·3], little-endian
    /// (../shared/peers/dump_rays.py).
    #[arg(long)]
    rays: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Timed repetitions; the median is reported.
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// Any-hit (shadow-ray) queries instead of closest hit.
    #[arg(long)]
    any_hit: bool,
    /// BVH build preset.
    #[arg(long, default_value = "medium")]
    bvh: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `raio bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.mode {
        BenchMode::Rays(rays) => run_rays(rays),
        BenchMode::Images(images) => run_images(images),
    }
}

fn run_rays(args: &RaysArgs) -> Result<()> {
    if args.reps == 0 {
        bail!("--reps must be at least 1");
    }
    let preset = BuildPreset::from_name(&args.bvh)
        .with_context(|| format!("--bvh {}: unknown preset", args.bvh))?;
    let scene = Scene::load(&args.mesh)?;
    let rays = read_ray_file(&args.rays)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("cannot start the thread pool")?;
    let start = Instant::now();
    let accel = pool.install(|| Accel::build(&scene, preset));
    let build = start.elapsed();
    let query = if args.any_hit {
        Query::Any
    } else {
        Query::Closest
    };
    let warm = cast(&accel, &rays, query, &pool);
    let passes: Vec<_> = (0..args.reps)
        .map(|_| cast(&accel, &rays, query, &pool))
        .collect();
    if passes.iter().any(|p| p.hits != warm.hits) {
        bail!("the hit count changed between repetitions: a bug");
    }
    let time = median(passes.iter().map(|p| p.time).collect());
    let mrays = rays.len() as f64 / time.as_secs_f64().max(1e-9) / 1e6;
    let threads = pool.current_num_threads();
    let mode = if args.any_hit { "any-hit" } else { "closest" };
    if args.json {
        println!(
            "{{\"mesh\": {:?}, \"rays_file\": {:?}, \"mode\": \"{mode}\", \"threads\": {threads}, \"bvh\": \"{}\", \"triangles\": {}, \"rays\": {}, \"hits\": {}, \"hit_fraction\": {:.6}, \"build_ms\": {:.3}, \"trace_ms\": {:.3}, \"mrays_per_s\": {:.4}}}",
            args.mesh.display().to_string(),
            args.rays.display().to_string(),
            preset.name(),
            scene.triangle_count(),
            rays.len(),
            warm.hits,
            warm.hits as f64 / rays.len().max(1) as f64,
            build.as_secs_f64() * 1e3,
            time.as_secs_f64() * 1e3,
            mrays
        );
    } else {
        println!(
            "{}: {} triangles, BVH ({}) {:.1} ms; {}: {} {mode} rays, {} hits ({:.2}%), median of {} {:.1} ms, {mrays:.2} Mrays/s on {threads} threads",
            args.mesh.display(),
            scene.triangle_count(),
            preset.name(),
            build.as_secs_f64() * 1e3,
            args.rays.display(),
            rays.len(),
            warm.hits,
            100.0 * warm.hits as f64 / rays.len().max(1) as f64,
            args.reps,
            time.as_secs_f64() * 1e3,
        );
    }
    Ok(())
}

/// An 8-bit sRGB image file as a linear film.
fn read_image(path: &std::path::Path) -> Result<Film> {
    let image = image::open(path)
        .with_context(|| format!("{}: cannot read the image", path.display()))?
        .to_rgb8();
    let (width, height) = image.dimensions();
    let mut film = Film::new(width, height, false);
    for (pixel, rgb) in film.color.iter_mut().zip(image.pixels()) {
        *pixel = glam::Vec3::from_array(rgb.0.map(|c| srgb_to_linear(f32::from(c) / 255.0)));
    }
    Ok(film)
}

fn run_images(args: &ImagesArgs) -> Result<()> {
    let reference = read_image(&args.reference)?;
    let test = read_image(&args.test)?;
    let difference = image_difference(&reference, &test)?;
    if let Some(path) = &args.heat_map {
        let map = Film {
            color: difference
                .heat_map
                .chunks_exact(3)
                .map(|c| {
                    glam::Vec3::from_array(
                        [c[0], c[1], c[2]].map(|v| srgb_to_linear(f32::from(v) / 255.0)),
                    )
                })
                .collect(),
            ..Film::new(reference.width, reference.height, false)
        };
        map.write(path)?;
    }
    let psnr = difference
        .psnr_db
        .map_or("identical".to_string(), |p| format!("{p:.2} dB"));
    println!(
        "{} vs {}: {}x{} px, mean FLIP {:.5}, PSNR {psnr}",
        args.reference.display(),
        args.test.display(),
        reference.width,
        reference.height,
        difference.mean_flip
    );
    Ok(())
}
