//! `raio render`: ray trace a scene file (or the built-in scene) to a PNG or EXR image. Its
//! scene, camera and sampling options ([`JobArgs`], turned into the library's
//! [`raio::job::JobSpec`]) are shared by `raio raster` and `raio compare`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;

use raio::accel::BuildPreset;
use raio::camera::Camera;
use raio::camera::stereo::{StereoLayout, StereoRig, anaglyph, side_by_side};
use raio::camera::view::ProjectionKind;
use raio::film::merge::{PartInfo, fingerprint, write_part};
use raio::film::shard::Shard;
use raio::film::{Film, ImageFormat, write_exr_views};
use raio::integrator::IntegratorKind;
use raio::integrator::path::Strategy;
use raio::integrator::path::light_choice::LightSampler;
use raio::job::farm::frame_path;
use raio::job::render::render;
use raio::job::{Job, JobSpec};
use raio::sampler::{PixelFilter, SamplePattern, SamplerKind};
use raio::scene::{Posed, Scene};
use raio::texture::TextureFilter;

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
    #[command(flatten)]
    pub stereo: StereoArgs,
    /// Render only shard K of N (K from 0, as SLURM_ARRAY_TASK_ID): every N-th tile, written as
    /// a linear float .exr part with the render's fingerprint, for `raio merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Render frames A to B (inclusive) of the scene's animation, frame f at time f / fps; -o
    /// names each with a run of # replaced by the zero-padded frame number (out/frame_####.png).
    /// Frames whose file exists are skipped, so a rerun renders only what is missing.
    #[arg(long, value_name = "A..B", value_parser = parse_frames)]
    pub frames: Option<(u32, u32)>,
    /// Frames per second of --frames.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
}

fn parse_time(text: &str) -> std::result::Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!("{text}: expected a finite number of seconds")),
    }
}

pub fn parse_frames(text: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("{text}: expected A..B with whole frame numbers A <= B");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let a: u32 = a.trim().parse().map_err(|_| bad())?;
    let b: u32 = b.trim().parse().map_err(|_| bad())?;
    if a > b || b - a >= 1_000_000 {
        return Err(bad());
    }
    Ok((a, b))
}

fn parse_shard(text: &str) -> std::result::Result<Shard, String> {
    Shard::parse(text).map_err(|e| e.to_string())
}

/// A stereo pair instead of one view.
#[derive(Args, Default)]
pub struct StereoArgs {
    /// Render a left/right pair with off-axis perspectives: side-by-side (one image twice as
    /// wide), anaglyph (red-cyan, Dubois' least-squares matrices) or views (a two-view .exr with
    /// layers "left" and "right").
    #[arg(long, value_name = "LAYOUT", value_parser = ["side-by-side", "anaglyph", "views"])]
    pub stereo: Option<String>,
    /// Distance between the eyes, scene units. Default: 1/30 of the convergence distance.
    #[arg(long, value_name = "UNITS")]
    pub eye_separation: Option<f32>,
    /// Distance of the plane of zero parallax. Default: the distance to the scene's centre along
    /// the view direction.
    #[arg(long, value_name = "UNITS")]
    pub convergence: Option<f32>,
}

impl StereoArgs {
    /// Checks the layout against the output before anything is loaded.
    pub fn check(&self, output: &Path, aov: bool) -> Result<()> {
        let Some(layout) = self.layout() else {
            if self.eye_separation.is_some() || self.convergence.is_some() {
                bail!("--eye-separation and --convergence need --stereo");
            }
            return Ok(());
        };
        let exr = ImageFormat::from_path(output)? == ImageFormat::Exr;
        if layout == StereoLayout::Views && !exr {
            bail!("--stereo views writes a two-view EXR: the output must end in .exr");
        }
        if layout == StereoLayout::Anaglyph && aov {
            bail!(
                "--stereo anaglyph mixes the two views into one colour image: it has no depth or normal layers (drop --aov)"
            );
        }
        Ok(())
    }

    fn layout(&self) -> Option<StereoLayout> {
        self.stereo.as_deref().and_then(StereoLayout::from_name)
    }

    /// Draws the job's view with `draw` — once, or for each eye of the pair — and writes the
    /// result to `output`. Returns the (left) view's image and what drawing it cost.
    pub fn draw_and_write<S>(
        &self,
        job: &Job,
        output: &Path,
        mut draw: impl FnMut(&Camera) -> raio::Result<(Film, S)>,
    ) -> Result<(Film, S)> {
        let Some(layout) = self.layout() else {
            let (film, stats) = draw(&job.camera)?;
            film.write(output)?;
            return Ok((film, stats));
        };
        let rig = StereoRig::for_view(
            &job.camera_spec,
            &job.scene.bounds(),
            self.eye_separation,
            self.convergence,
        );
        let [left_eye, right_eye] =
            rig.eyes(&job.camera_spec, job.camera.width, job.camera.height)?;
        let (left, stats) = draw(&left_eye)?;
        let (right, _) = draw(&right_eye)?;
        match layout {
            StereoLayout::SideBySide => side_by_side(&left, &right).write(output)?,
            StereoLayout::Anaglyph => anaglyph(&left, &right).write(output)?,
            StereoLayout::Views => write_exr_views(output, &left, &right)?,
        }
        Ok((left, stats))
    }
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
    /// Maximum number of bounces: mirror and glass rays (whitted; default the scene's, else 5),
    /// or the path length (path; default 100, Russian roulette ending most paths long before).
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// The integrator: `whitted` (the lecture's tree: direct light, mirrors, glass, glossy rays)
    /// or `path` (light that bounces: path tracing with next-event estimation and MIS).
    /// Default: the scene's `[render] integrator`, else whitted.
    #[arg(long, value_parser = ["whitted", "path"])]
    pub integrator: Option<String>,
    /// Path mode: how light sampling and BSDF sampling share the light both can find: `mis`
    /// (the power heuristic, default), `light` or `bsdf` alone (for measuring what MIS gives).
    #[arg(long, value_parser = ["mis", "light", "bsdf"])]
    pub strategy: Option<String>,
    /// Path mode: no Russian roulette (every path runs to --max-depth).
    #[arg(long)]
    pub no_roulette: bool,
    /// Path mode: where the paths' numbers come from: `sobol` (Owen-scrambled Sobol', padded
    /// per bounce; default: the scene's `[render] sampler`, else sobol) or `independent`.
    /// The Whitted tracer keeps its stratified patterns.
    #[arg(long, value_parser = ["sobol", "independent"])]
    pub sampler: Option<String>,
    /// Path mode: how each vertex chooses the one light it samples: `tree` (a light tree, by
    /// each emitter's importance at the point: its power, distance and orientation; default)
    /// or `power` (by power alone, the same everywhere).
    #[arg(long, value_parser = ["tree", "power"])]
    pub light_sampler: Option<String>,
    /// No secondary effects: no shadow and no reflection rays, only what the camera sees, shaded
    /// locally (for a pure visibility comparison).
    #[arg(long)]
    pub no_secondary: bool,
    /// Shadow rays per area light and camera sample, stratified over the light, for every area
    /// light the scene samples that way (a light on a regular `grid` keeps its grid).
    /// Default: each light's `samples`, else 16.
    #[arg(long, value_name = "N")]
    pub light_samples: Option<u32>,
    /// Depth of field: a thin lens of this diameter (scene units) in front of the perspective
    /// camera, replacing the scene camera's lens (default: the scene's, else a pinhole).
    #[arg(long, value_name = "DIAMETER")]
    pub aperture: Option<f32>,
    /// Distance along the view direction to the plane the lens keeps sharp (default: the
    /// scene camera's, else the centre of the scene).
    #[arg(long, value_name = "DISTANCE")]
    pub focus_distance: Option<f32>,
    /// Light from all around for any scene: a uniform colour (R,G,B, or one number for a grey)
    /// or an equirectangular radiance map (.hdr, .exr); it replaces the scene's environment and
    /// background, and lights diffuse surfaces through importance-sampled occlusion rays.
    #[arg(long, value_name = "FILE|COLOR")]
    pub environment: Option<String>,
    /// Environment rays per shading point and camera sample (default: the scene's, else 16).
    #[arg(long, value_name = "N")]
    pub environment_samples: Option<u32>,
    /// Glossy reflection rays per camera-ray hit on a rough reflective material (GGX lobe;
    /// one per hit deeper in the tree). Default: the scene's, else 8.
    #[arg(long, value_name = "N")]
    pub glossy_samples: Option<u32>,
    /// Pose the scene's glTF animations at this time, seconds (default: the rest pose).
    #[arg(long, value_name = "SECONDS", value_parser = parse_time)]
    pub time: Option<f32>,
    /// Play only this glTF animation (its name, or its index in the file) at --time or
    /// --frames; by default all of the file's animations play together, as they are stored.
    #[arg(long, value_name = "NAME|INDEX")]
    pub animation: Option<String>,
    /// Show this glTF material variant (KHR_materials_variants: its name, or its index in the
    /// file); by default each primitive keeps its own material, the file's default look.
    #[arg(long, value_name = "NAME|INDEX")]
    pub variant: Option<String>,
    /// Sample pattern: stratified (seeded), center-grid (the centre plus a k×k grid, spp = 1 + k²,
    /// POV-Ray's 5-ray pattern at spp 5) or sobol (Owen-scrambled Sobol' nets). Default: the
    /// scene's, else sobol for the path integrator with its Sobol' sampler, else stratified.
    #[arg(long, value_parser = ["stratified", "center-grid", "sobol"])]
    pub pattern: Option<String>,
    /// Adaptive anti-aliasing as POV-Ray's +AM1 +A<THRESHOLD>: trace each pixel centre, then
    /// give the full --spp (placed by --pattern) only to the pixels whose colour differs from a
    /// 4-neighbour's by more than THRESHOLD in |Δr|+|Δg|+|Δb| (0.3 is POV-Ray's default; 0
    /// refines every pixel). Default: the scene's `adaptive`, else off.
    #[arg(long, value_name = "THRESHOLD")]
    pub adaptive: Option<f32>,
    /// How textures are sampled: filtered over each ray's footprint (ray differentials and a
    /// mip pyramid), or bilinearly at the hit alone. Default: the scene's, else footprint.
    #[arg(long, value_parser = ["footprint", "bilinear"])]
    pub texture_filter: Option<String>,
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
            stereo: StereoArgs::default(),
            shard: None,
            frames: None,
            fps: 24.0,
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
            shard: None,
            time: self.time,
            animation: self.animation.clone(),
            variant: self.variant.clone(),
            light_samples: self.light_samples,
            aperture: self.aperture,
            focus_distance: self.focus_distance,
            environment: self.environment.clone(),
            environment_samples: self.environment_samples,
            glossy_samples: self.glossy_samples,
            adaptive: self.adaptive,
            texture_filter: self
                .texture_filter
                .as_deref()
                .and_then(TextureFilter::from_name),
            integrator: self
                .integrator
                .as_deref()
                .and_then(IntegratorKind::from_name),
            strategy: self.strategy.as_deref().and_then(Strategy::from_name),
            roulette: self.no_roulette.then_some(false),
            sampler: self.sampler.as_deref().and_then(SamplerKind::from_name),
            light_sampler: self
                .light_sampler
                .as_deref()
                .and_then(LightSampler::from_name),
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

/// Prints, unless `quiet`, the warnings the render left (isosurfaces steeper than their
/// `max_gradient`, as POV-Ray reports them after its render).
pub fn after_render(scene: &Scene, quiet: bool) {
    let mut print = printer(quiet);
    for warning in scene.gradient_warnings() {
        print(&warning);
    }
}

/// Resolves a job spec, printing the scene's warnings unless `quiet`.
pub fn prepare(spec: &JobSpec, quiet: bool) -> Result<Job> {
    Ok(Job::prepare(spec, &mut printer(quiet))?)
}

/// Prints a scene's warnings unless `quiet`.
fn printer(quiet: bool) -> impl FnMut(&str) {
    move |warning: &str| {
        if !quiet {
            eprintln!("raio: warning: {warning}");
        }
    }
}

/// The scenes of an animation's frames: its file opened once (on the first frame asked for) and
/// posed again for each frame, the previous frame's scene lending what does not move.
#[derive(Default)]
struct Frames {
    file: Option<Posed>,
    previous: Option<Scene>,
}

impl Frames {
    /// The job of the frame `spec` states (its time set), warnings printed unless `quiet`.
    fn job(&mut self, spec: &JobSpec, quiet: bool) -> Result<Job> {
        let Some(path) = &spec.scene else {
            return prepare(spec, quiet);
        };
        let file = match &mut self.file {
            Some(file) => file,
            None => {
                let mut opened = Posed::open(path)?;
                opened.choose(spec.animation.as_deref(), spec.variant.as_deref())?;
                self.file.insert(opened)
            }
        };
        let scene = file.scene_at(spec.time, self.previous.take())?;
        Ok(Job::prepare_scene(
            spec,
            scene,
            path.clone(),
            &mut printer(quiet),
        )?)
    }

    /// Takes the scene of a rendered frame back, for the next.
    fn done(&mut self, job: Job) {
        self.previous = Some(job.scene);
    }
}

/// Renders `--frames A..B`: each missing frame's file, at its time.
fn run_frames(args: &RenderArgs, (first, last): (u32, u32)) -> Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!(
            "--fps {}: expected a number of frames per second > 0",
            args.fps
        );
    }
    if args.job.time.is_some() || args.shard.is_some() {
        bail!("--frames sets each frame's time: it does not combine with --time or --shard");
    }
    let Some(sample) = frame_path(&args.output, first) else {
        bail!(
            "--frames: -o {} needs a run of # for the frame number (out/frame_####.png)",
            args.output.display()
        );
    };
    check_output(&sample, args.aov)?;
    args.stereo.check(&sample, args.aov)?;
    if let Some(dir) = sample.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    }
    let start = std::time::Instant::now();
    let (mut rendered, mut skipped) = (0u32, 0u32);
    let mut frames = Frames::default();
    for frame in first..=last {
        let Some(path) = frame_path(&args.output, frame) else {
            bail!("--frames: cannot name frame {frame}");
        };
        if path.exists() {
            skipped += 1;
            continue;
        }
        let mut spec = args.job.spec(args.aov)?;
        spec.time = Some(frame as f32 / args.fps);
        // Warnings are the same for every frame: say them once.
        let job = frames.job(&spec, args.job.quiet || rendered > 0)?;
        let (film, stats) = args.stereo.draw_and_write(&job, &path, |camera| {
            render(&job.scene, &job.accel, camera, &job.options)
        })?;
        rendered += 1;
        if !args.job.quiet {
            eprintln!(
                "raio: frame {frame} (t = {:.4} s): {}x{} px, render {:.3} s, BVH {:.3} s -> {}",
                frame as f32 / args.fps,
                film.width,
                film.height,
                stats.time.as_secs_f64(),
                job.accel.build_time().as_secs_f64(),
                path.display()
            );
        }
        frames.done(job);
    }
    if !args.job.quiet {
        let seconds = start.elapsed().as_secs_f64();
        eprintln!(
            "raio: {rendered} frames in {seconds:.2} s ({:.2} frames/s), {skipped} already there",
            f64::from(rendered) / seconds.max(1e-9)
        );
    }
    Ok(())
}

/// Runs `raio render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    if let Some(frames) = args.frames {
        return run_frames(args, frames);
    }
    check_output(&args.output, args.aov)?;
    args.stereo.check(&args.output, args.aov)?;
    if args.shard.is_some() {
        if ImageFormat::from_path(&args.output)? != ImageFormat::Exr {
            bail!(
                "--shard writes a part as linear float EXR for `raio merge`: the output must end in .exr"
            );
        }
        if args.stereo.stereo.is_some() {
            bail!("--shard does not combine with --stereo: shard each eye's render instead");
        }
    }
    let mut spec = args.job.spec(args.aov)?;
    spec.shard = args.shard;
    let job = prepare(&spec, args.job.quiet)?;
    let (film, stats) = match args.shard {
        Some(shard) => {
            let (film, stats) = render(&job.scene, &job.accel, &job.camera, &job.options)?;
            let info = PartInfo {
                fingerprint: fingerprint(&job),
                shard,
            };
            write_part(&args.output, &film, &info)?;
            (film, stats)
        }
        None => args.stereo.draw_and_write(&job, &args.output, |camera| {
            render(&job.scene, &job.accel, camera, &job.options)
        })?,
    };
    after_render(&job.scene, args.job.quiet);
    if !args.job.quiet {
        let rays = stats.rays;
        eprintln!(
            "raio: {}x{} px, {} spp{}, {} rays (camera {}, shadow {}, reflection {}{}), {:.3} s on {} threads, {:.2} Mrays/s; BVH ({}, {} primitives) {:.3} s -> {}",
            film.width,
            film.height,
            job.options.spp,
            match (job.options.adaptive, stats.refined) {
                (Some(threshold), Some(refined)) => format!(
                    " in {refined} of {} pixels (adaptive, threshold {threshold}), 1 elsewhere",
                    film.color.len()
                ),
                _ => String::new(),
            },
            rays.total(),
            rays.camera,
            rays.shadow,
            rays.reflection,
            [
                ("refraction", rays.refraction),
                ("environment", rays.environment)
            ]
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(kind, n)| format!(", {kind} {n}"))
            .collect::<String>(),
            stats.time.as_secs_f64(),
            stats.threads,
            stats.mrays_per_s(),
            job.accel.preset().name(),
            job.scene.primitive_count(),
            job.accel.build_time().as_secs_f64(),
            args.output.display()
        );
    }
    Ok(())
}
