//! `raio render`: ray trace a scene file (or the built-in scene) to a PNG or EXR image. Its
//! scene, camera and sampling options ([`JobArgs`]) are shared by `raio raster` and `raio compare`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use raio::accel::{Accel, BuildPreset};
use raio::camera::{Camera, framing_camera};
use raio::film::ImageFormat;
use raio::render::{PixelWindow, RenderOptions, check_size, render};
use raio::sampler::{PixelFilter, SamplePattern};
use raio::scene::{CameraSpec, Scene, builtin};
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

/// What to render and how: everything but the output.
#[derive(Args, Default)]
pub struct JobArgs {
    /// Scene file (.gltf, .glb or .toml); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Samples per pixel; 1 traces exactly through each pixel centre. Default: the scene's, else 1.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (0 = all cores). The image does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Image width in pixels. Default: the scene's, else 960.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels. Default: the scene's, else from the camera's aspect ratio, else 540.
    #[arg(long)]
    pub height: Option<u32>,
    /// Camera to render through, by name or index (default: the scene's first).
    #[arg(long)]
    pub camera: Option<String>,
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

/// Picks the camera a user asked for by name or index.
fn choose_camera<'a>(scene: &'a Scene, wanted: &str, source: &Path) -> Result<&'a CameraSpec> {
    let by_name = scene.cameras.iter().find(|c| c.name == wanted);
    let by_index = wanted
        .parse::<usize>()
        .ok()
        .and_then(|i| scene.cameras.get(i));
    by_name.or(by_index).with_context(|| {
        let names: Vec<String> = scene
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{i}: '{}'", c.name))
            .collect();
        format!(
            "{}: no camera '{wanted}' (cameras: {})",
            source.display(),
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        )
    })
}

/// Everything a render needs, resolved from the command line and the scene.
pub struct Job {
    /// The scene.
    pub scene: Scene,
    /// Its BVH.
    pub accel: Accel,
    /// The camera, sized to the image.
    pub camera: Camera,
    /// Render options.
    pub options: RenderOptions,
}

/// Checks an output path and the AOV switch before anything is loaded.
pub fn check_output(output: &Path, aov: bool) -> Result<()> {
    let format = ImageFormat::from_path(output)?;
    if aov && format != ImageFormat::Exr {
        bail!("--aov writes depth and normal layers, which only an .exr output can hold");
    }
    Ok(())
}

/// Loads the scene and resolves image size, camera and options (`aov`: keep depth and normal
/// layers).
pub fn prepare(args: &JobArgs, aov: bool) -> Result<Job> {
    let preset = BuildPreset::from_name(&args.bvh).with_context(|| {
        format!(
            "--bvh {}: expected fastest, very-fast, fast, medium, slow or very-slow",
            args.bvh
        )
    })?;
    let filter = if args.filter == "box" {
        PixelFilter::Box
    } else {
        PixelFilter::Tent
    };

    let (mut scene, source) = match &args.scene {
        Some(path) => (Scene::load(path)?, path.clone()),
        None => (
            builtin::default_scene(),
            PathBuf::from("built-in default scene"),
        ),
    };
    if !args.quiet {
        for warning in &scene.warnings {
            eprintln!("raio: warning: {warning}");
        }
    }

    let chosen = match &args.camera {
        Some(wanted) => Some(choose_camera(&scene, wanted, &source)?),
        None => scene.cameras.first(),
    };
    let settings = &scene.settings;
    let camera_aspect = chosen
        .and_then(|c| c.aspect)
        .filter(|a| a.is_finite() && *a > 0.0);
    let width = args.width.or(settings.width).unwrap_or(960);
    let height = match args.height.or(settings.height) {
        Some(h) => h,
        None => match (args.width.or(settings.width), camera_aspect) {
            (_, Some(aspect)) => ((width as f32 / aspect).round() as u32).max(1),
            (Some(w), None) => ((w as f32 * 9.0 / 16.0).round() as u32).max(1),
            (None, None) => 540,
        },
    };
    let spp = args.spp.or(settings.spp).unwrap_or(1);
    check_size(width, height, spp)?;
    let pattern = match &args.pattern {
        Some(name) => SamplePattern::from_name(name).unwrap_or_default(),
        None => settings.pattern.unwrap_or_default(),
    };
    pattern.check(spp).map_err(anyhow::Error::msg)?;
    let crop = match &args.crop {
        Some(c) => Some(PixelWindow::from_fractions(*c, width, height)?),
        None => None,
    };
    let aspect = width as f32 / height as f32;
    let camera = match (&args.projection, chosen) {
        (Some(kind), base) => Camera::new(
            &kind.framing_camera(&scene.bounds(), aspect, base),
            width,
            height,
        ),
        (None, Some(spec)) => Camera::new(spec, width, height),
        (None, None) => Camera::new(&framing_camera(&scene.bounds(), aspect), width, height),
    };
    let mut max_depth = args.max_depth.unwrap_or(settings.max_depth);
    if args.no_secondary {
        scene.settings.shadows = false;
        max_depth = 0;
    }
    let accel = Accel::build(&scene, preset);
    let options = RenderOptions {
        spp,
        seed: args.seed,
        threads: args.threads,
        crop,
        max_depth,
        aov,
        pattern,
        filter,
        progress: !args.quiet,
    };
    Ok(Job {
        scene,
        accel,
        camera,
        options,
    })
}

/// Runs `raio render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    check_output(&args.output, args.aov)?;
    let job = prepare(&args.job, args.aov)?;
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
