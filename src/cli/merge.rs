//! `raio merge`: put the parts of a sharded render (`raio render --shard K/N`) back together
//! into the image one unsharded render would have written, byte for byte.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use raio::film::ImageFormat;
use raio::film::merge::merge;

/// `raio merge`'s arguments.
#[derive(Args)]
pub struct MergeArgs {
    /// The part files, one per shard, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output image; the extension chooses the format (.png: 8-bit sRGB, .exr: linear float).
    #[arg(short, long)]
    pub output: PathBuf,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `raio merge`.
pub fn run(args: &MergeArgs) -> Result<()> {
    ImageFormat::from_path(&args.output)?;
    let mut film = merge(&args.parts)?;
    if ImageFormat::from_path(&args.output)? == ImageFormat::Png {
        film.depth = None;
        film.normal = None;
    }
    film.write(&args.output)?;
    if !args.quiet {
        eprintln!(
            "raio: merged {} parts into {}x{} px -> {}",
            args.parts.len(),
            film.width,
            film.height,
            args.output.display()
        );
    }
    Ok(())
}
