//! `raio bench error`: speed against error. The sweeps themselves are the library's
//! ([`raio::measure::error_sweep`]); this subcommand chooses them, prints the table, writes CSV
//! and draws the time-against-error curves as SVG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use raio::film::atomic_write::write_atomically;
use raio::integrator::IntegratorKind;
use raio::job::JobSpec;
use raio::measure::error_sweep::{Bench, Row, SweepSettings, csv, precision_lines, table};
use raio::measure::plot;
use raio::measure::precision::PrecisionReport;

use super::super::render::{ViewArgs, prepare};

/// The parts of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Section {
    /// Samples per pixel 1, 2, 4, … against the reference render.
    Spp,
    /// Adaptive anti-aliasing thresholds 0.3 … 0 (refined pixels at --adaptive-spp) against the
    /// reference render.
    Adaptive,
    /// Area-light samples 1, 4, 16, 64 at --row-spp against the reference render (a scene with
    /// an area light, e.g. scenes/soft_shadows.toml).
    Lights,
    /// Environment rays 1, 4, 16, 64 per shading point at --row-spp against the reference render
    /// (a scene with an environment light, or --environment).
    Environment,
    /// Every BVH build preset: build time, render time, same image?
    Bvh,
    /// Flat, Gouraud and Phong shading against the Phong-shaded render.
    Shading,
    /// The f32 path against the f64 reference: |Δt|/t, hit disagreements, image error.
    F64,
    /// The rasterizer's sphere tessellation level against the tracer's exact spheres.
    Raster,
    /// With --integrator path: spp 1, 4, 16, … of the path integrator with Sobol' or
    /// independent numbers, MIS or one strategy alone, Russian roulette on or off.
    Path,
}

/// The arguments of `raio bench error`.
#[derive(Args)]
pub struct ErrorArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Samples per pixel of the reference render that the spp and BVH rows are measured against.
    #[arg(long, default_value_t = 1024)]
    pub reference_spp: u32,
    /// Largest samples per pixel of the sweep 1, 2, 4, … .
    #[arg(long, default_value_t = 256)]
    pub max_spp: u32,
    /// Samples per pixel of the BVH-preset, shading-method and light-sample rows.
    #[arg(long, default_value_t = 4)]
    pub row_spp: u32,
    /// Samples per pixel of the pixels the adaptive rows refine.
    #[arg(long, default_value_t = 16)]
    pub adaptive_spp: u32,
    /// Camera rays (through evenly spread pixel centres) compared with the f64 reference.
    #[arg(long, default_value_t = 100_000)]
    pub f64_rays: usize,
    /// The integrator every row renders with: `whitted` (default) or `path` (which the `path`
    /// section needs; its default --max-depth is 100).
    #[arg(long, value_parser = ["whitted", "path"], default_value = "whitted")]
    pub integrator: String,
    /// Light the scene with this environment (a map file or R,G,B), as `raio render
    /// --environment` does.
    #[arg(long, value_name = "FILE|COLOR")]
    pub environment: Option<String>,
    /// Sections to run, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "spp,adaptive,bvh,shading,f64,raster"
    )]
    pub sections: Vec<Section>,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Seed of the sample pattern (the reference render uses seed + 1).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Maximum number of mirror bounces. Default: the scene's, else 5.
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Renders per timed row (not the reference); the median time is reported.
    #[arg(long, default_value_t = 1)]
    pub reps: u32,
    /// Folder for error.csv, precision.csv, error.svg and reference.png.
    #[arg(long, default_value = "bench-error")]
    pub out_dir: PathBuf,
    /// No progress messages (the table is still printed).
    #[arg(short, long)]
    pub quiet: bool,
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    Ok(write_atomically(path, |temp| {
        std::fs::write(temp, text).map_err(|e| e.to_string())
    })?)
}

/// The sections measured against the reference render.
const AGAINST_REFERENCE: [Section; 6] = [
    Section::Spp,
    Section::Path,
    Section::Adaptive,
    Section::Lights,
    Section::Environment,
    Section::Bvh,
];

impl ErrorArgs {
    /// Whether section `s` was asked for.
    fn wants(&self, s: Section) -> bool {
        self.sections.contains(&s)
    }

    /// Whether any section asked for needs the reference render.
    fn wants_reference(&self) -> bool {
        AGAINST_REFERENCE.into_iter().any(|s| self.wants(s))
    }
}

/// Runs `raio bench error`.
pub fn run(args: &ErrorArgs) -> Result<()> {
    if args.max_spp == 0 || args.row_spp == 0 || args.reference_spp == 0 || args.reps == 0 {
        bail!("--reference-spp, --max-spp, --row-spp and --reps must be at least 1");
    }
    if args.wants(Section::Path) && args.integrator != "path" {
        bail!("--sections path measures the path integrator: add --integrator path");
    }
    if args.adaptive_spp < 2 {
        bail!("--adaptive-spp must be at least 2: the refined pixels get that many samples");
    }
    let mut job = prepare(&job_spec(args), true)?;
    // The adaptive rows set their own thresholds; every other row samples every pixel.
    job.every_pixel();
    let settings = SweepSettings {
        reference_spp: args.reference_spp,
        max_spp: args.max_spp,
        row_spp: args.row_spp,
        adaptive_spp: args.adaptive_spp,
        f64_rays: args.f64_rays,
        reps: args.reps,
        threads: args.threads,
        quiet: args.quiet,
        out_dir: args.out_dir.clone(),
    };
    let bench = Bench {
        settings: &settings,
        scene: job.scene,
        accel: job.accel,
        camera: job.camera,
        options: job.options,
    };
    let (rows, precision) = measure_sections(&bench, args)?;
    let source = job.source.display().to_string();
    report(&bench, args, &source, &rows, precision.as_ref())
}

/// The job every row renders: the scene and view of `args`, at the most samples any row takes.
fn job_spec(args: &ErrorArgs) -> JobSpec {
    JobSpec {
        scene: args.view.scene.clone(),
        spp: Some(
            args.reference_spp
                .max(args.max_spp)
                .max(args.row_spp)
                .max(args.adaptive_spp),
        ),
        threads: args.threads,
        seed: args.seed,
        width: args.view.width,
        height: args.view.height,
        camera: args.view.camera.clone(),
        max_depth: args.max_depth,
        environment: args.environment.clone(),
        integrator: IntegratorKind::from_name(&args.integrator),
        ..JobSpec::default()
    }
}

/// The rows of every section asked for (the reference render first, if one needs it), and
/// the f32-against-f64 report if that section was asked for.
fn measure_sections(
    bench: &Bench,
    args: &ErrorArgs,
) -> Result<(Vec<Row>, Option<PrecisionReport>)> {
    let wants = |s: Section| args.wants(s);
    let mut rows = Vec::new();
    if wants(Section::Lights) {
        bench.check_light_rows()?;
    }
    if wants(Section::Environment) {
        bench.check_environment_rows()?;
    }
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("{}: cannot create the folder", args.out_dir.display()))?;
    if args.wants_reference() {
        let reference = bench.reference_render()?;
        if wants(Section::Spp) {
            bench.spp_rows(&reference, &mut rows)?;
        }
        if wants(Section::Adaptive) {
            bench.adaptive_rows(&reference, &mut rows)?;
        }
        if wants(Section::Lights) {
            bench.light_rows(&reference, &mut rows)?;
        }
        if wants(Section::Environment) {
            bench.environment_rows(&reference, &mut rows)?;
        }
        if wants(Section::Bvh) {
            bench.bvh_rows(&reference, &mut rows)?;
        }
        if wants(Section::Path) {
            bench.path_rows(&reference, &mut rows)?;
        }
    }
    if wants(Section::Shading) {
        bench.shading_rows(&mut rows)?;
    }
    if wants(Section::Raster) {
        bench.raster_rows(&mut rows)?;
    }
    let precision = if wants(Section::F64) {
        Some(bench.f64_rows(&mut rows)?)
    } else {
        None
    };
    Ok((rows, precision))
}

/// Prints the table (and the precision report) of scene `source` and writes error.csv,
/// precision.csv and error.svg into the output folder.
fn report(
    bench: &Bench,
    args: &ErrorArgs,
    source: &str,
    rows: &[Row],
    precision: Option<&PrecisionReport>,
) -> Result<()> {
    println!(
        "raio bench error: {source}, {}x{} px, reference {} spp, {} threads",
        bench.camera.width,
        bench.camera.height,
        args.reference_spp,
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build()
            .map_or(0, |p| p.current_num_threads())
    );
    print!("{}", table(rows));
    write_text(&args.out_dir.join("error.csv"), &csv(rows))?;
    if let Some(report) = precision {
        let lines = precision_lines(report);
        println!("f32 BVH against the f64 reference:");
        let mut text = String::from("metric,value\n");
        for (key, value) in &lines {
            println!("  {key:<20} {value}");
            let _ = writeln!(text, "{key},{value}");
        }
        write_text(&args.out_dir.join("precision.csv"), &text)?;
    }
    let mut written = vec!["error.csv"];
    if rows.iter().any(|r| r.section != "f64") {
        let title = format!("{source}, {}x{}", bench.camera.width, bench.camera.height);
        plot::draw(rows, &args.out_dir.join("error.svg"), &title)?;
        written.push("error.svg");
    }
    if args.wants_reference() {
        written.push("reference.png");
    }
    if precision.is_some() {
        written.extend(["precision.csv", "f64.png"]);
    }
    println!("wrote {}: {}", args.out_dir.display(), written.join(", "));
    Ok(())
}
