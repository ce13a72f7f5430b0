//! `raio render`: ray trace a scene file (or the built-in scene) to a PNG or EXR image. Its
//! scene, camera and sampling options ([`JobArgs`], turned into the library's
//! [`raio::job::JobSpec`]) are shared by `raio raster` and `raio compare`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use raio::accel::BuildPreset;
use raio::film::ImageFormat;
use raio::job::{Job, JobSpec};
use raio::render::render;
use raio::sampler::{PixelFilter, SamplePattern};
use raio::view::ProjectionKind;

/// `raio render`'s arguments: what to render, and where to write it.
#[derive(Args, Default)]
pub struct RenderArgs {
    #[command(flatten)]
    pub job: JobArgs,
    /// Output image; the extension chooses the format (.png: 8-bit sRGB, .exr: linear float).
    #[arg(short, long, default_value = "raio.png")]
    pub output: PathBuf,
    /// Also write depth ("Z", ray distance, +inf on a miss) and normal ("N.X/Y/Z") layers (EXR only).
    #[arg(long)]
    pub aov: bool,
}

/// Which scene, through which camera, at what size: shared by every subcommand that renders.
#[derive(Args, Default, Clone)]
pub struct ViewArgs {
    /// Scene file (.gltf, .glb or .toml); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Image width in pixels. Default: the scene's, else 960.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels. Default: the scene's, else from the camera's aspect ratio, else 540.
    #[arg(long)]
    pub height: Option<u32>,
    /// Camera to render through, by name or index (default: the scene's first).
    #[arg(long)]
    pub camera: Option<String>,
}

/// What to render and how: everything but the output.
#[derive(Args, Default)]
pub struct JobArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Samples per pixel; 1 traces exactly through each pixel centre. Default: the scene's, else 1.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (0 = all cores). The image does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// View the scene in one of the lecture's projections, framed to fit: perspective[:fov=DEG |
    /// :d=D[,window=H]], one-point, two-point, three-point, orthographic, top, front, side,
    /// isometric, dimetric[:elevation=DEG], trimetric[:azimuth=DEG,elevation=DEG],
    /// oblique[:l=L,angle=DEG], cavalier, cabinet. Kinds without a fixed direction look the
    /// way the scene's camera does.
    #[arg(long, value_name = "KIND[:KEY=VALUE,...]", value_parser = ProjectionKind::parse)]
    pub projection: Option<ProjectionKind>,
    /// Render only the window x0,x1,y0,y1 (fractions of the image, as pbrt's cropwindow).
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = parse_crop)]
    pub crop: Option<[f32; 4]>,
    /// Maximum number of mirror bounces. Default: the scene's, else 5.
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// No secondary effects: no shadow and no reflection rays, only what the camera sees, shaded
    /// locally (for a pure visibility comparison).
    #[arg(long)]
    pub no_secondary: bool,
    /// Sample pattern: stratified (seeded) or center-grid (the centre plus a k×k grid, spp = 1 + k²,
    /// POV-Ray's 5-ray pattern at spp 5). Default: the scene's, else stratified.
    #[arg(long, value_parser = ["stratified", "center-grid"])]
    pub pattern: Option<String>,
    /// Pixel reconstruction filter when spp > 1.
    #[arg(long, value_parser = ["tent", "box"], default_value = "tent")]
    pub filter: String,
    /// BVH build preset: fastest, very-fast, fast, medium, slow, very-slow.
    #[arg(long, default_value = "fastest")]
    pub bvh: String,
    /// No progress bar and no summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

impl RenderArgs {
    /// The options of a bare `raio` (no subcommand): the built-in scene to `raio.png`.
    pub fn defaults() -> RenderArgs {
        RenderArgs {
            job: JobArgs {
                filter: "tent".into(),
                bvh: "fastest".into(),
                ..JobArgs::default()
            },
            output: PathBuf::from("raio.png"),
            aov: false,
        }
    }
}

/// Parses `x0,x1,y0,y1`.
fn parse_crop(text: &str) -> std::result::Result<[f32; 4], String> {
    let values: Vec<f32> = text
        .split(',')
        .map(|v| v.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| format!("{text}: {e}"))?;
    <[f32; 4]>::try_from(values).map_err(|_| format!("{text}: expected four numbers x0,x1,y0,y1"))
}

impl JobArgs {
    /// The library's job spec for these arguments (`aov`: keep depth and normal layers).
    pub fn spec(&self, aov: bool) -> Result<JobSpec> {
        let bvh = BuildPreset::from_name(&self.bvh).with_context(|| {
            format!(
                "--bvh {}: expected fastest, very-fast, fast, medium, slow or very-slow",
                self.bvh
            )
        })?;
        let filter = if self.filter == "box" {
            PixelFilter::Box
        } else {
            PixelFilter::Tent
        };
        Ok(JobSpec {
            scene: self.view.scene.clone(),
            spp: self.spp,
            threads: self.threads,
            seed: self.seed,
            width: self.view.width,
            height: self.view.height,
            camera: self.view.camera.clone(),
            projection: self.projection,
            crop: self.crop,
            max_depth: self.max_depth,
            no_secondary: self.no_secondary,
            pattern: self.pattern.as_deref().and_then(SamplePattern::from_name),
            filter,
            bvh,
            aov,
            progress: !self.quiet,
        })
    }
}

/// Checks an output path and the AOV switch before anything is loaded.
pub fn check_output(output: &Path, aov: bool) -> Result<()> {
    let format = ImageFormat::from_path(output)?;
    if aov && format != ImageFormat::Exr {
        bail!("--aov writes depth and normal layers, which only an .exr output can hold");
    }
    Ok(())
}

/// Resolves a job spec, printing the scene's warnings unless `quiet`.
pub fn prepare(spec: &JobSpec, quiet: bool) -> Result<Job> {
    let mut warn = |warning: &str| {
        if !quiet {
            eprintln!("raio: warning: {warning}");
        }
    };
    Ok(Job::prepare(spec, &mut warn)?)
}

/// Runs `raio render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    check_output(&args.output, args.aov)?;
    let job = prepare(&args.job.spec(args.aov)?, args.job.quiet)?;
    let (film, stats) = render(&job.scene, &job.accel, &job.camera, &job.options)?;
    film.write(&args.output)?;
    if !args.job.quiet {
        let rays = stats.rays;
        eprintln!(
            "raio: {}x{} px, {} spp, {} rays (camera {}, shadow {}, reflection {}), {:.3} s on {} threads, {:.2} Mrays/s; BVH ({}, {} primitives) {:.3} s -> {}",
            film.width,
            film.height,
            job.options.spp,
            rays.total(),
            rays.camera,
            rays.shadow,
            rays.reflection,
            stats.time.as_secs_f64(),
            stats.threads,
            stats.mrays_per_s(),
            job.accel.preset().name(),
            job.scene.triangle_count() + job.scene.spheres.len(),
            job.accel.build_time().as_secs_f64(),
            args.output.display()
        );
    }
    Ok(())
}
