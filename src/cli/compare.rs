//! `raio compare`: render a scene through the ray tracer and the rasterizer at the same
//! settings, write trace.png, raster.png and diff.png (the FLIP heat-map), and report coverage
//! agreement, depth error, mean FLIP and PSNR (as one JSON object with `--json`).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use raio::film::atomic_write::write_atomically;
use raio::measure::compare::compare;

use super::raster::{RasterFlags, sphere_lines, summary};
use super::render::{JobArgs, prepare};

/// `raio compare`'s arguments.
#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub job: JobArgs,
    #[command(flatten)]
    pub raster: RasterFlags,
    /// Folder for trace.png, raster.png and diff.png (created if missing).
    #[arg(long, default_value = "compare")]
    pub out_dir: PathBuf,
    /// Print the metrics as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Writes 8-bit RGB bytes as a PNG under its name only once complete.
fn write_rgb8(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    Ok(write_atomically(path, |temp| {
        image::save_buffer_with_format(
            temp,
            rgb,
            width,
            height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())
    })?)
}

/// Runs `raio compare`.
pub fn run(args: &CompareArgs) -> Result<()> {
    let raster_options = args.raster.options()?;
    let mut job = prepare(&args.job.spec(false)?, args.job.quiet)?;
    if job.pinhole() && !args.job.quiet {
        eprintln!(
            "raio: warning: depth of field is a ray-tracing effect; the rasterizer draws through \
             the pinhole"
        );
    }
    if job.every_pixel() && !args.job.quiet {
        eprintln!(
            "raio: warning: adaptive anti-aliasing is the ray tracer's; the rasterizer gives \
             every pixel its samples"
        );
    }
    let comparison = compare(
        &job.scene,
        &job.accel,
        &job.camera,
        &job.options,
        &raster_options,
    )?;
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("{}: cannot create the folder", args.out_dir.display()))?;
    comparison.trace.write(&args.out_dir.join("trace.png"))?;
    comparison.raster.write(&args.out_dir.join("raster.png"))?;
    write_rgb8(
        &args.out_dir.join("diff.png"),
        comparison.trace.width,
        comparison.trace.height,
        &comparison.difference.heat_map,
    )?;
    let report = comparison.metrics(
        &job.source,
        job.options.spp,
        !args.job.no_secondary,
        args.raster.cull_back_faces,
    );
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{report}")?;
    } else {
        let cov = &comparison.coverage;
        let fmt =
            |v: Option<f64>, unit: &str| v.map_or("n/a".to_string(), |v| format!("{v:.4e}{unit}"));
        writeln!(
            out,
            "pixels {}, coverage agreement {:.6} ({} disagree: {} on silhouettes, {} on shared edges, {} elsewhere)",
            cov.pixels,
            cov.agreement(),
            cov.pixels - cov.agreeing,
            cov.silhouette,
            cov.edge_ties,
            cov.interior_disagreements()
        )?;
        writeln!(
            out,
            "depth relative error p99 {}, max {}; mean FLIP {:.5}; PSNR {}",
            fmt(cov.depth_rel_err_p99, ""),
            fmt(cov.depth_rel_err_max, ""),
            comparison.difference.mean_flip,
            comparison
                .difference
                .psnr_db
                .map_or("inf (identical)".to_string(), |p| format!("{p:.2} dB"))
        )?;
    }
    if !args.job.quiet {
        eprintln!("raio: raster: {}", summary(&comparison.raster_stats));
        for line in sphere_lines(&comparison.raster_stats) {
            eprintln!("raio: {line}");
        }
        eprintln!(
            "raio: wrote trace.png, raster.png and diff.png to {}",
            args.out_dir.display()
        );
    }
    Ok(())
}
