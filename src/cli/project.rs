//! `raio project`: the lecture's wireframe exercise — project a table of points and edges with
//! one of the lecture's projections, print the 2D coordinates as CSV and optionally draw the
//! wireframe as SVG.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use raio::camera::view::{PerspectiveSize, ProjectionKind};
use raio::camera::wireframe::{csv, load, project, svg};
use raio::film::atomic_write::write_atomically;

/// `raio project`'s arguments.
#[derive(Args)]
pub struct ProjectArgs {
    /// The wireframe: a `points` section of `ID X Y Z` lines and an `edges` section of
    /// `ID P Q` lines (the lecture's coordinates: z is the depth away from the eye).
    pub file: PathBuf,
    /// The projection (as for `render --projection`); `perspective:d=D` projects onto the plane
    /// z = D with the eye at the origin, plain `perspective` onto z = 1.
    #[arg(long, value_name = "KIND[:KEY=VALUE,...]", value_parser = ProjectionKind::parse)]
    pub projection: Option<ProjectionKind>,
    /// Also draw the projected wireframe to this SVG file.
    #[arg(long, value_name = "OUT")]
    pub svg: Option<PathBuf>,
    /// Decimals of the printed coordinates (trailing zeros are dropped).
    #[arg(long, default_value_t = 2)]
    pub decimals: usize,
}

/// Runs `raio project`.
pub fn run(args: &ProjectArgs) -> Result<()> {
    let kind = args
        .projection
        .unwrap_or(ProjectionKind::Perspective(PerspectiveSize::Plane {
            distance: 1.0,
            window_height: None,
        }));
    let wireframe = load(&args.file)?;
    let projected = project(&wireframe, &kind)
        .with_context(|| format!("{}: cannot project", args.file.display()))?;
    std::io::stdout()
        .lock()
        .write_all(csv(&projected, args.decimals.min(12)).as_bytes())?;
    if let Some(out) = &args.svg {
        let title = format!("{} — {} projection", args.file.display(), kind.name());
        let drawing = svg(&wireframe, &projected, &title);
        write_atomically(out, |temp| {
            std::fs::write(temp, drawing).map_err(|e| e.to_string())
        })?;
    }
    Ok(())
}
