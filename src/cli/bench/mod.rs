//! `raio bench`: measurements of raio itself, one mode per file (`raio bench error` so far).

pub mod error;
mod plot;

use anyhow::Result;
use clap::{Args, Subcommand};

/// The arguments of `raio bench`.
#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    mode: BenchMode,
}

#[derive(Subcommand)]
enum BenchMode {
    /// Speed against error: samples per pixel, BVH presets and shading methods against a
    /// high-quality reference render, and the f32 path against the f64 reference.
    Error(error::ErrorArgs),
}

/// Runs `raio bench MODE`.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.mode {
        BenchMode::Error(a) => error::run(a),
    }
}
