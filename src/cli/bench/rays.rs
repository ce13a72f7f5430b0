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
    /// Timed repetitions of the build and of the ray pass; the medians are reported.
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
    let build_once = || {
        let start = Instant::now();
        let accel = pool.install(|| Accel::build(&scene, preset));
        (accel, start.elapsed())
    };
    let (accel, first_build) = build_once();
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
    let simd = accel.kernels().name();
    // The peak is that of one tree and the ray passes, measured before the rebuilds below, whose
    // freed memory the allocator may keep.
    let peak = peak_rss_mb();
    drop(accel);
    // The build is timed `reps` times as the peers' Embree benchmark times `rtcCommitScene`, each
    // after the last tree is freed; the median is reported and the first (cold) one beside it.
    let mut builds = vec![first_build];
    builds.extend((1..args.reps).map(|_| build_once().1));
    let build = median(builds);
    if args.json {
        let peak = peak.map_or("null".to_string(), |mb| format!("{mb:.1}"));
        println!(
            "{{\"mesh\": {:?}, \"rays_file\": {:?}, \"mode\": \"{mode}\", \"threads\": {threads}, \"bvh\": \"{}\", \"simd\": \"{simd}\", \"triangles\": {}, \"rays\": {}, \"hits\": {}, \"hit_fraction\": {:.6}, \"build_ms\": {:.3}, \"first_build_ms\": {:.3}, \"trace_ms\": {:.3}, \"mrays_per_s\": {:.4}, \"bvh_bytes\": {bvh_bytes}, \"peak_rss_mb\": {peak}, \"huge_pages\": {}}}",
            args.mesh.display().to_string(),
            args.rays.display().to_string(),
            preset.name(),
            scene.triangle_count(),
            rays.len(),
            warm.hits,
            warm.hits as f64 / rays.len().max(1) as f64,
            build.as_secs_f64() * 1e3,
            first_build.as_secs_f64() * 1e3,
            time.as_secs_f64() * 1e3,
            mrays,
            crate::cli::huge_pages::asked()
        );
    } else {
        println!(
            "{}: {} triangles, BVH ({}) median of {} builds {:.1} ms (first {:.1}), {:.1} MiB ({:.1} B per triangle); {}: {} {mode} rays, {} hits ({:.2}%), median of {} {:.1} ms, {mrays:.2} Mrays/s on {threads} threads{}",
            args.mesh.display(),
            scene.triangle_count(),
            preset.name(),
            args.reps,
            build.as_secs_f64() * 1e3,
            first_build.as_secs_f64() * 1e3,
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
