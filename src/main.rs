//! The `raio` command line: `raio render [SCENE] …` (pbrt-style options). With no arguments it
//! renders the built-in default scene to `raio.png`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use raio::accel::{Accel, BuildPreset};
use raio::camera::{Camera, framing_camera};
use raio::film::ImageFormat;
use raio::render::{PixelWindow, RenderOptions, check_size, render};
use raio::sampler::PixelFilter;
use raio::scene::{CameraSpec, Scene, builtin};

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
}

#[derive(Args, Default)]
struct RenderArgs {
    /// Scene file (.gltf, .glb or .toml); the built-in default scene when omitted.
    scene: Option<PathBuf>,
    /// Output image; the extension chooses the format (.png: 8-bit sRGB, .exr: linear float).
    #[arg(short, long, default_value = "raio.png")]
    output: PathBuf,
    /// Samples per pixel; 1 traces exactly through each pixel centre. Default: the scene's, else 1.
    #[arg(long)]
    spp: Option<u32>,
    /// Worker threads (0 = all cores). The image does not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Image width in pixels. Default: the scene's, else 960.
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels. Default: the scene's, else from the camera's aspect ratio, else 540.
    #[arg(long)]
    height: Option<u32>,
    /// Camera to render through, by name or index (default: the scene's first).
    #[arg(long)]
    camera: Option<String>,
    /// Render only the window x0,x1,y0,y1 (fractions of the image, as pbrt's cropwindow).
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = parse_crop)]
    crop: Option<[f32; 4]>,
    /// Maximum number of mirror bounces. Default: the scene's, else 5.
    #[arg(long)]
    max_depth: Option<u32>,
    /// Also write depth ("Z", ray distance, +inf on a miss) and normal ("N.X/Y/Z") layers (EXR only).
    #[arg(long)]
    aov: bool,
    /// Pixel reconstruction filter when spp > 1.
    #[arg(long, value_parser = ["tent", "box"], default_value = "tent")]
    filter: String,
    /// BVH build preset: fastest, very-fast, fast, medium, slow, very-slow.
    #[arg(long, default_value = "medium")]
    bvh: String,
    /// No progress bar and no summary line.
    #[arg(short, long)]
    quiet: bool,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Render(args)) => run_render(&args),
        None => run_render(&RenderArgs {
            output: PathBuf::from("raio.png"),
            filter: "tent".into(),
            bvh: "medium".into(),
            ..RenderArgs::default()
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("raio: error: {e:#}");
            ExitCode::FAILURE
        }
    }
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

fn run_render(args: &RenderArgs) -> Result<()> {
    ImageFormat::from_path(&args.output)?;
    if args.aov && ImageFormat::from_path(&args.output)? != ImageFormat::Exr {
        bail!("--aov writes depth and normal layers, which only an .exr output can hold");
    }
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

    let (scene, source) = match &args.scene {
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
    let crop = match &args.crop {
        Some(c) => Some(PixelWindow::from_fractions(
            [c[0], c[1], c[2], c[3]],
            width,
            height,
        )?),
        None => None,
    };

    let framing;
    let spec = match chosen {
        Some(spec) => spec,
        None => {
            framing = framing_camera(&scene.bounds(), width as f32 / height as f32);
            &framing
        }
    };
    let camera = Camera::new(spec, width, height);
    let accel = Accel::build(&scene, preset);
    let options = RenderOptions {
        spp,
        seed: args.seed,
        threads: args.threads,
        crop,
        max_depth: args.max_depth.unwrap_or(settings.max_depth),
        aov: args.aov,
        filter,
        progress: !args.quiet,
    };
    let (film, stats) = render(&scene, &accel, &camera, &options)?;
    film.write(&args.output)?;
    if !args.quiet {
        let rays = stats.rays;
        eprintln!(
            "raio: {}x{} px, {} spp, {} rays (camera {}, shadow {}, reflection {}), {:.3} s on {} threads, {:.2} Mrays/s; BVH ({}, {} primitives) {:.3} s -> {}",
            film.width,
            film.height,
            spp,
            rays.total(),
            rays.camera,
            rays.shadow,
            rays.reflection,
            stats.time.as_secs_f64(),
            stats.threads,
            stats.mrays_per_s(),
            preset.name(),
            scene.triangle_count() + scene.spheres.len(),
            accel.build_time().as_secs_f64(),
            args.output.display()
        );
    }
    Ok(())
}
