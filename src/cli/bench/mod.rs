//! `raio bench`: measurements of raio itself, one mode per file: `rays`, `images`, `error`,
//! `pose`.

pub mod error;
pub mod images;
pub mod pose;
pub mod rays;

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
    /// Cast the rays of a ray file against a mesh: BVH build time, hits, Mrays/s.
    Rays(rays::RaysArgs),
    /// Mean FLIP and PSNR between two images of the same size (e.g. raio's and a peer's).
    Images(images::ImagesArgs),
    /// Speed against error: samples per pixel, BVH presets and shading methods against a
    /// high-quality reference render, and the f32 path against the f64 reference.
    Error(error::ErrorArgs),
    /// A scene's vertices in world space as posed at a time (animations, morph targets and
    /// skins applied), one `x y z` line a vertex.
    Pose(pose::PoseArgs),
}

/// Runs `raio bench MODE`.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.mode {
        BenchMode::Rays(a) => rays::run(a),
        BenchMode::Images(a) => images::run(a),
        BenchMode::Error(a) => error::run(a),
        BenchMode::Pose(a) => pose::run(a),
    }
}
