//! The `raio` command line: `raio render [SCENE] …` (pbrt-style options), `raio raster`,
//! `raio compare`, `raio project`, `raio merge`, `raio farm` and `raio bench`. With no arguments it renders the built-in
//! default scene to `raio.png`.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::compare::CompareArgs;
use cli::merge::MergeArgs;
use cli::project::ProjectArgs;
use cli::raster::RasterArgs;
use cli::render::RenderArgs;

#[derive(Parser)]
#[command(
    name = "raio",
    version,
    about = "An offline ray tracer: the lecture's Phong model, hard shadows and mirrors on a BVH",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Ray trace a scene (.gltf, .glb or .toml) to a PNG or EXR image.
    Render(RenderArgs),
    /// Measure: `raio bench rays` (ray casting on a ray file), `images` (FLIP between two
    /// images), `error` (speed against error).
    Bench(cli::bench::BenchArgs),
    /// Render a scene with the z-buffer rasterizer (same options as render, same shading code).
    Raster(RasterArgs),
    /// Render both ways and measure the difference: trace.png, raster.png, diff.png (FLIP).
    Compare(CompareArgs),
    /// The lecture's wireframe exercise: project points and edges, print CSV, draw SVG.
    Project(ProjectArgs),
    /// Put the parts of a sharded render (`render --shard K/N`) back together into one image.
    Merge(MergeArgs),
    /// Render on a cluster: `raio farm slurm` submits shards or frames as a Slurm job array.
    Farm(cli::farm::FarmArgs),
}

/// On SIGINT, SIGTERM or SIGHUP: remove the temporary files being written, say so, and exit
/// with 128 + the signal's number, leaving no output and no temporary file behind.
#[cfg(unix)]
fn stop_cleanly_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            eprintln!("raio: stopped by signal {signal}; unfinished output removed");
            raio::film::atomic_write::remove_partial_files();
            std::process::exit(128 + signal);
        }
    });
}

#[cfg(not(unix))]
fn stop_cleanly_on_signals() {}

fn main() -> ExitCode {
    cli::huge_pages::rerun_with_huge_pages();
    stop_cleanly_on_signals();
    let parsed = Cli::parse();
    if let Err(e) = raio::simd::Kernels::check_env() {
        eprintln!("raio: error: {e}");
        return ExitCode::FAILURE;
    }
    let result = match parsed.command {
        Some(Command::Render(args)) => cli::render::run(&args),
        Some(Command::Bench(args)) => cli::bench::run(&args),
        Some(Command::Raster(args)) => cli::raster::run(&args),
        Some(Command::Compare(args)) => cli::compare::run(&args),
        Some(Command::Project(args)) => cli::project::run(&args),
        Some(Command::Merge(args)) => cli::merge::run(&args),
        Some(Command::Farm(args)) => cli::farm::run(&args),
        None => cli::render::run(&RenderArgs::defaults()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("raio: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
