//! `raio bench rays`: builds the BVH of a mesh and casts exactly the rays of a ray file (the
//! peers' format), reporting build time, BVH bytes, hits, Mrays/s and peak memory.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;

use raio::accel::{Accel, BuildPreset};
use raio::measure::benchmark::{Query, cast, median, peak_rss_mb, read_ray_file};
use raio::scene::Scene;

/// The arguments of `raio bench rays`.
#[derive(Args)]
pub struct RaysArgs {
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
    #[arg(long, default_value = "fastest")]
    bvh: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `raio bench rays`.
pub fn run(args: &RaysArgs) -> Result<()> {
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
    let bvh_bytes = accel.bvh_bytes();
    let peak = peak_rss_mb();
    let simd = accel.kernels().name();
    if args.json {
        let peak = peak.map_or("null".to_string(), |mb| format!("{mb:.1}"));
        println!(
            "{{\"mesh\": {:?}, \"rays_file\": {:?}, \"mode\": \"{mode}\", \"threads\": {threads}, \"bvh\": \"{}\", \"simd\": \"{simd}\", \"triangles\": {}, \"rays\": {}, \"hits\": {}, \"hit_fraction\": {:.6}, \"build_ms\": {:.3}, \"trace_ms\": {:.3}, \"mrays_per_s\": {:.4}, \"bvh_bytes\": {bvh_bytes}, \"peak_rss_mb\": {peak}}}",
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
            "{}: {} triangles, BVH ({}) {:.1} ms, {:.1} MiB ({:.1} B per triangle); {}: {} {mode} rays, {} hits ({:.2}%), median of {} {:.1} ms, {mrays:.2} Mrays/s on {threads} threads{}",
            args.mesh.display(),
            scene.triangle_count(),
            preset.name(),
            build.as_secs_f64() * 1e3,
            bvh_bytes as f64 / (1024.0 * 1024.0),
            bvh_bytes as f64 / scene.triangle_count().max(1) as f64,
            args.rays.display(),
            rays.len(),
            warm.hits,
            100.0 * warm.hits as f64 / rays.len().max(1) as f64,
            args.reps,
            time.as_secs_f64() * 1e3,
            peak.map_or(String::new(), |mb| format!("; peak RSS {mb:.0} MiB")),
        );
    }
    Ok(())
}
