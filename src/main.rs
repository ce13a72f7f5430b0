//! The `raio` command line: `raio render [SCENE] …` (pbrt-style options) and `raio bench MODE`.
//! With no arguments it renders the built-in default scene to `raio.png`.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::bench::BenchArgs;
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
    /// Measure raio: `raio bench error SCENE` (speed against error).
    Bench(BenchArgs),
}

fn main() -> ExitCode {
    let parsed = Cli::parse();
    let result = match parsed.command {
        Some(Command::Render(args)) => cli::render::run(&args),
        Some(Command::Bench(args)) => cli::bench::run(&args),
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
