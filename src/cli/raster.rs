//! `raio raster`: render a scene with the z-buffer rasterizer, with the same options as
//! `raio render` plus the rasterizer's own switches.

use anyhow::{Result, bail};
use clap::Args;

use raio::geometry::tessellate::Level;
use raio::raster::{Method, RasterOptions, RasterStats, raster};

use super::render::{RenderArgs, check_output, prepare};

/// `raio raster`'s arguments: render's, and the rasterizer's switches.
#[derive(Args)]
pub struct RasterArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    #[command(flatten)]
    pub raster: RasterFlags,
}

/// The rasterizer's switches, shared with `raio compare`.
#[derive(Args)]
pub struct RasterFlags {
    /// Hidden-surface method: the z-buffer, the scan-line method (edge table, active edge list,
    /// in/out flags) or Warnock's area subdivision. All three fill the same per-sample buffer
    /// that the shared shading pass shades.
    #[arg(long, value_parser = ["zbuffer", "scanline", "warnock"], default_value = "zbuffer")]
    pub method: String,
    /// Back-face removal: faces whose normal (N = v1 × v2, counter-clockwise) points away from
    /// the viewer are not drawn. Off by default: the tracer sees both sides of every face.
    #[arg(long)]
    pub cull_back_faces: bool,
    /// Largest geometric error, in pixels, of the tessellation of an analytic sphere: its level
    /// of detail follows its projected size.
    #[arg(long, default_value_t = 0.1, value_name = "PIXELS")]
    pub sphere_error: f64,
}

impl RasterFlags {
    /// The rasterizer options, checked.
    pub fn options(&self) -> Result<RasterOptions> {
        if !(self.sphere_error.is_finite() && self.sphere_error > 0.0) {
            bail!(
                "--sphere-error {}: expected a number of pixels > 0",
                self.sphere_error
            );
        }
        Ok(RasterOptions {
            method: Method::from_name(&self.method).unwrap_or_default(),
            cull_back_faces: self.cull_back_faces,
            sphere_tolerance_px: self.sphere_error,
        })
    }
}

/// Runs `raio raster`.
pub fn run(args: &RasterArgs) -> Result<()> {
    let options = args.raster.options()?;
    check_output(&args.render.output, args.render.aov)?;
    args.render
        .stereo
        .check(&args.render.output, args.render.aov)?;
    let spec = args.render.job.spec(args.render.aov)?;
    let mut job = prepare(&spec, args.render.job.quiet)?;
    if job.pinhole() && !args.render.job.quiet {
        eprintln!(
            "raio: warning: depth of field is a ray-tracing effect; the rasterizer draws through \
             the pinhole"
        );
    }
    if job.every_pixel() && !args.render.job.quiet {
        eprintln!(
            "raio: warning: adaptive anti-aliasing is the ray tracer's; the rasterizer gives \
             every pixel its samples"
        );
    }
    let (film, stats) = args
        .render
        .stereo
        .draw_and_write(&job, &args.render.output, |camera| {
            raster(&job.scene, &job.accel, camera, &job.options, &options)
        })?;
    if !args.render.job.quiet {
        eprintln!(
            "raio: raster {}x{} px, {} spp: {}; raster {:.3} s, shading {:.3} s ({} shadow, {} reflection rays) on {} threads -> {}",
            film.width,
            film.height,
            job.options.spp,
            summary(&stats),
            stats.raster_time.as_secs_f64(),
            stats.shade_time.as_secs_f64(),
            stats.rays.shadow,
            stats.rays.reflection,
            stats.threads,
            args.render.output.display()
        );
        for line in sphere_lines(&stats) {
            eprintln!("raio: {line}");
        }
    }
    Ok(())
}

/// The triangle counts and the method's own counters in words.
pub fn summary(stats: &RasterStats) -> String {
    let work = match stats.method {
        Method::ZBuffer => format!(
            "{} fragments, {} depth writes",
            stats.fragments, stats.depth_writes
        ),
        Method::ScanLine => format!(
            "{} edges, {} scan lines, {} spans",
            stats.scan.edges, stats.scan.scan_lines, stats.scan.spans
        ),
        Method::Warnock => format!(
            "{} areas, {} subdivided, {} down to the sample size",
            stats.areas.areas, stats.areas.subdivided, stats.areas.leaves
        ),
    };
    format!(
        "{}: {} triangles ({} back faces removed, {} outside, {} clipped), {work}",
        stats.method.name(),
        stats.triangles,
        stats.back_faces,
        stats.outside,
        stats.clipped,
    )
}

/// A level of detail in words: its size, its error and how big the shape looks.
fn level_text(level: &Level) -> String {
    let size = match (level.projected_radius_px, level.error_px) {
        (Some(r), Some(e)) => format!("projected radius {r:.1} px, error {e:.3} px"),
        _ => "reaches the eye plane: finest level".to_string(),
    };
    format!(
        "({} triangles), geometric error {:.3e}, {size}",
        level.triangles, level.error
    )
}

/// One line per tessellated sphere and curved shape (the first ten of each), with its level of
/// detail and error.
pub fn sphere_lines(stats: &RasterStats) -> Vec<String> {
    const SHOWN: usize = 10;
    let mut lines: Vec<String> = stats
        .spheres
        .iter()
        .take(SHOWN)
        .map(|lod| {
            format!(
                "sphere {}: {} segments x {} rings {}",
                lod.sphere,
                lod.level.segments,
                lod.level.rings,
                level_text(&lod.level)
            )
        })
        .collect();
    if stats.spheres.len() > SHOWN {
        let worst = stats
            .spheres
            .iter()
            .filter_map(|l| l.level.error_px)
            .fold(0.0f64, f64::max);
        lines.push(format!(
            "... and {} more spheres (largest error {worst:.3} px)",
            stats.spheres.len() - SHOWN
        ));
    }
    lines.extend(stats.curved.iter().take(SHOWN).map(|lod| {
        let (segments, rings) = (lod.level.segments, lod.level.rings);
        // What the two counts are depends on the shape (see `Level::rings`).
        let size = match lod.kind {
            "torus" => format!("{segments} segments x {rings} around the tube"),
            "curve" => format!("{rings} spans along x {segments} around"),
            "bezier_patch" => format!("{rings} x {rings} cells"),
            _ => format!("{segments} segments"),
        };
        format!(
            "{} (curved shape {}): {size} {}",
            lod.kind,
            lod.curved,
            level_text(&lod.level)
        )
    }));
    if stats.curved.len() > SHOWN {
        lines.push(format!(
            "... and {} more curved shapes",
            stats.curved.len() - SHOWN
        ));
    }
    lines
}
