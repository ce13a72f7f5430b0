//! `raio bench error`: speed against error. Against a high-quality reference render of the scene
//! it measures the time and error (RMSE, mean FLIP) of samples per pixel 1, 2, 4, …, of each BVH
//! build preset and of each shading method, and compares the f32 path with the f64 reference;
//! it prints a table, writes CSV and draws the time-against-error curves as SVG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::film::Film;
use raio::image_metrics::{ImageError, compare};
use raio::material::Shading;
use raio::precision::{PrecisionReport, measure};
use raio::raster::{RasterOptions, raster};
use raio::reference::Reference;
use raio::render::{RenderOptions, RenderStats, render, render_with};
use raio::scene::Scene;

use super::plot;
use crate::cli::render::{JobArgs, prepare};

/// The parts of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Section {
    /// Samples per pixel 1, 2, 4, … against the reference render.
    Spp,
    /// Every BVH build preset: build time, render time, same image?
    Bvh,
    /// Flat, Gouraud and Phong shading against the Phong-shaded render.
    Shading,
    /// The f32 path against the f64 reference: |Δt|/t, hit disagreements, image error.
    F64,
    /// The rasterizer's sphere tessellation level against the tracer's exact spheres.
    Raster,
}

/// The arguments of `raio bench error`.
#[derive(Args)]
pub struct ErrorArgs {
    /// Scene file (.gltf, .glb or .toml); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Image width in pixels. Default: the scene's, else 960.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels. Default: the scene's, else from the camera's aspect ratio.
    #[arg(long)]
    pub height: Option<u32>,
    /// Camera to render through, by name or index.
    #[arg(long)]
    pub camera: Option<String>,
    /// Samples per pixel of the reference render that the spp and BVH rows are measured against.
    #[arg(long, default_value_t = 1024)]
    pub reference_spp: u32,
    /// Largest samples per pixel of the sweep 1, 2, 4, … .
    #[arg(long, default_value_t = 256)]
    pub max_spp: u32,
    /// Samples per pixel of the BVH-preset and shading-method rows.
    #[arg(long, default_value_t = 4)]
    pub row_spp: u32,
    /// Camera rays (through evenly spread pixel centres) compared with the f64 reference.
    #[arg(long, default_value_t = 100_000)]
    pub f64_rays: usize,
    /// Sections to run, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "spp,bvh,shading,f64,raster"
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

/// One measured configuration.
pub(super) struct Row {
    /// "spp", "bvh", "shading", "raster" or "f64".
    pub section: &'static str,
    /// The value varied: the spp, the preset, the method, the path.
    pub setting: String,
    /// Samples per pixel of the render.
    pub spp: u32,
    /// BVH build seconds, where the row built one.
    pub build_s: Option<f64>,
    /// Render-loop seconds.
    pub render_s: f64,
    /// Rays cast.
    pub rays: u64,
    /// Error against the section's reference, where it has one.
    pub error: Option<ImageError>,
    /// Anything else worth saying.
    pub note: String,
}

struct Bench<'a> {
    args: &'a ErrorArgs,
    scene: Scene,
    accel: Accel,
    camera: Camera,
    options: RenderOptions,
}

impl Bench<'_> {
    fn say(&self, message: &str) {
        if !self.args.quiet {
            eprintln!("raio bench error: {message}");
        }
    }

    fn options(&self, spp: u32, seed: u64) -> RenderOptions {
        RenderOptions {
            spp,
            seed,
            ..self.options.clone()
        }
    }

    /// A render through the BVH, exactly as `raio render` makes it, `--reps` times: the image
    /// of the first, the median render time.
    fn render(
        &self,
        scene: &Scene,
        accel: &Accel,
        spp: u32,
        seed: u64,
    ) -> Result<(Film, RenderStats)> {
        let options = self.options(spp, seed);
        let (film, mut stats) = render(scene, accel, &self.camera, &options)?;
        let mut times = vec![stats.time];
        for _ in 1..self.args.reps {
            times.push(render(scene, accel, &self.camera, &options)?.1.time);
        }
        times.sort();
        stats.time = times[times.len() / 2];
        Ok((film, stats))
    }

    fn reference_render(&self) -> Result<Film> {
        let spp = self.args.reference_spp;
        self.say(&format!("reference render at {spp} spp"));
        let options = self.options(spp, self.options.seed + 1);
        let (film, stats) = render(&self.scene, &self.accel, &self.camera, &options)?;
        self.say(&format!("reference took {:.2} s", stats.time.as_secs_f64()));
        film.write(&self.args.out_dir.join("reference.png"))?;
        Ok(film)
    }

    fn spp_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        let mut spp = 1;
        while spp <= self.args.max_spp {
            let (film, stats) = self.render(&self.scene, &self.accel, spp, self.options.seed)?;
            rows.push(Row {
                section: "spp",
                setting: spp.to_string(),
                spp,
                build_s: None,
                render_s: stats.time.as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, reference)?),
                note: String::new(),
            });
            self.say(&format!("{spp} spp: {:.3} s", stats.time.as_secs_f64()));
            spp *= 2;
        }
        Ok(())
    }

    fn bvh_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.args.row_spp;
        let (baseline, _) = self.render(&self.scene, &self.accel, spp, self.options.seed)?;
        for preset in BuildPreset::ALL {
            let accel = Accel::build(&self.scene, preset);
            let (film, stats) = self.render(&self.scene, &accel, spp, self.options.seed)?;
            let same = film.to_srgb8() == baseline.to_srgb8();
            rows.push(Row {
                section: "bvh",
                setting: preset.name().to_string(),
                spp,
                build_s: Some(accel.build_time().as_secs_f64()),
                render_s: stats.time.as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, reference)?),
                note: format!(
                    "{} nodes; image {} the medium preset's",
                    accel.node_count(),
                    if same { "identical to" } else { "differs from" }
                ),
            });
            self.say(&format!("BVH preset {}", preset.name()));
        }
        Ok(())
    }

    fn shading_rows(&self, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.args.row_spp;
        let mut renders = Vec::new();
        for method in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            let mut scene = self.scene.clone();
            scene.settings.shading = method;
            for m in &mut scene.materials {
                m.shading = Some(method);
            }
            scene.prepare();
            let (film, stats) = self.render(&scene, &self.accel, spp, self.options.seed)?;
            renders.push((method, film, stats));
            self.say(&format!("shading {}", method.name()));
        }
        let Some((_, phong, _)) = renders.last() else {
            bail!("no shading method rendered");
        };
        for (method, film, stats) in &renders {
            rows.push(Row {
                section: "shading",
                setting: method.name().to_string(),
                spp,
                build_s: None,
                render_s: stats.time.as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(film, phong)?),
                note: "error against the Phong-shaded render, same samples".to_string(),
            });
        }
        Ok(())
    }

    /// The rasterizer at sphere tolerances from 2 px down to 0.05 px (finer tolerances choose
    /// finer tessellations): time, the tessellations' largest geometric error and the image
    /// error against the tracer's render with the same samples.
    fn raster_rows(&self, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.args.row_spp;
        let options = self.options(spp, self.options.seed);
        let (traced, _) = self.render(&self.scene, &self.accel, spp, self.options.seed)?;
        for tolerance in [2.0, 1.0, 0.5, 0.25, 0.1, 0.05] {
            let raster_options = RasterOptions {
                sphere_tolerance_px: tolerance,
                ..RasterOptions::default()
            };
            let (film, stats) = raster(
                &self.scene,
                &self.accel,
                &self.camera,
                &options,
                &raster_options,
            )?;
            let worst_px = stats
                .spheres
                .iter()
                .filter_map(|s| s.error_px)
                .fold(0.0f64, f64::max);
            let worst = stats.spheres.iter().map(|s| s.error).fold(0.0f64, f64::max);
            let triangles: usize = stats.spheres.iter().map(|s| s.triangles).sum();
            rows.push(Row {
                section: "raster",
                setting: format!("{tolerance} px"),
                spp,
                build_s: None,
                render_s: (stats.raster_time + stats.shade_time).as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, &traced)?),
                note: format!(
                    "{} spheres in {triangles} triangles; geometric error at most {worst:.2e} units, {worst_px:.3} px; error against the traced render, same samples",
                    stats.spheres.len()
                ),
            });
            self.say(&format!("raster at {tolerance} px"));
        }
        Ok(())
    }

    fn f64_rows(&self, rows: &mut Vec<Row>) -> Result<PrecisionReport> {
        let start = Instant::now();
        let reference = Reference::new(&self.scene);
        let build_s = start.elapsed().as_secs_f64();
        self.say(&format!(
            "f64 reference: comparing up to {} camera rays",
            self.args.f64_rays
        ));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.args.threads)
            .build()
            .context("cannot start the worker threads")?;
        let report = pool.install(|| {
            measure(
                &self.scene,
                &self.accel,
                &reference,
                &self.camera,
                self.args.f64_rays,
            )
        });
        self.say("f64 reference: rendering the image through it at 1 spp");
        let (fast, fast_stats) = self.render(&self.scene, &self.accel, 1, self.options.seed)?;
        let (exact, exact_stats) = render_with(
            &self.scene,
            &reference,
            &self.camera,
            &self.options(1, self.options.seed),
        )?;
        exact.write(&self.args.out_dir.join("f64.png"))?;
        let error = compare(&fast, &exact)?;
        rows.push(Row {
            section: "f64",
            setting: "f64 reference".to_string(),
            spp: 1,
            build_s: Some(build_s),
            render_s: exact_stats.time.as_secs_f64(),
            rays: exact_stats.rays.total(),
            error: None,
            note: "brute force in double precision".to_string(),
        });
        rows.push(Row {
            section: "f64",
            setting: "f32 BVH".to_string(),
            spp: 1,
            build_s: Some(self.accel.build_time().as_secs_f64()),
            render_s: fast_stats.time.as_secs_f64(),
            rays: fast_stats.rays.total(),
            error: Some(error),
            note: format!(
                "against the f64 image; {} of {} pixels differ",
                error.differing_pixels,
                fast.color.len()
            ),
        });
        Ok(report)
    }
}

fn milliseconds(s: Option<f64>) -> String {
    s.map_or_else(|| "-".to_string(), |s| format!("{:.3}", s * 1e3))
}

fn error_cells(e: &Option<ImageError>) -> (String, String) {
    match e {
        Some(e) => (format!("{:.3e}", e.rmse), format!("{:.3e}", e.mean_flip)),
        None => ("-".to_string(), "-".to_string()),
    }
}

fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<8} {:<14} {:>5} {:>9} {:>9} {:>11} {:>10} {:>10}  note\n",
        "section", "setting", "spp", "build_ms", "render_s", "rays", "rmse", "mean_flip"
    );
    for r in rows {
        let (rmse, flip) = error_cells(&r.error);
        let _ = writeln!(
            out,
            "{:<8} {:<14} {:>5} {:>9} {:>9.4} {:>11} {:>10} {:>10}  {}",
            r.section,
            r.setting,
            r.spp,
            milliseconds(r.build_s),
            r.render_s,
            r.rays,
            rmse,
            flip,
            r.note
        );
    }
    out
}

fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "section,setting,spp,build_s,render_s,rays,rmse,mean_flip,differing_pixels,note\n",
    );
    for r in rows {
        let (rmse, flip, differing) = match &r.error {
            Some(e) => (
                e.rmse.to_string(),
                e.mean_flip.to_string(),
                e.differing_pixels.to_string(),
            ),
            None => Default::default(),
        };
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{rmse},{flip},{differing},\"{}\"",
            r.section,
            r.setting,
            r.spp,
            r.build_s.map_or_else(String::new, |s| s.to_string()),
            r.render_s,
            r.rays,
            r.note.replace('"', "'")
        );
    }
    out
}

fn precision_lines(report: &PrecisionReport) -> Vec<(&'static str, String)> {
    let d = &report.relative_t_error;
    vec![
        ("camera_rays", report.camera_rays.to_string()),
        ("both_hit", report.both_hit.to_string()),
        ("hit_mismatch", report.hit_mismatch.to_string()),
        ("prim_mismatch", report.prim_mismatch.to_string()),
        ("rel_t_error_mean", format!("{:e}", d.mean)),
        ("rel_t_error_median", format!("{:e}", d.median)),
        ("rel_t_error_p99", format!("{:e}", d.p99)),
        ("rel_t_error_p999", format!("{:e}", d.p999)),
        ("rel_t_error_max", format!("{:e}", d.max)),
        ("shadow_rays", report.shadow_rays.to_string()),
        ("shadow_mismatch", report.shadow_mismatch.to_string()),
    ]
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("{}: cannot write", path.display()))
}

/// Runs `raio bench error`.
pub fn run(args: &ErrorArgs) -> Result<()> {
    if args.max_spp == 0 || args.row_spp == 0 || args.reference_spp == 0 || args.reps == 0 {
        bail!("--reference-spp, --max-spp, --row-spp and --reps must be at least 1");
    }
    let job_args = JobArgs {
        scene: args.scene.clone(),
        spp: Some(args.reference_spp.max(args.max_spp).max(args.row_spp)),
        threads: args.threads,
        seed: args.seed,
        width: args.width,
        height: args.height,
        camera: args.camera.clone(),
        max_depth: args.max_depth,
        filter: "tent".to_string(),
        bvh: BuildPreset::default().name().to_string(),
        quiet: true,
        ..JobArgs::default()
    };
    let job = prepare(&job_args, false)?;
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("{}: cannot create the folder", args.out_dir.display()))?;
    let bench = Bench {
        args,
        scene: job.scene,
        accel: job.accel,
        camera: job.camera,
        options: job.options,
    };
    let wants = |s: Section| args.sections.contains(&s);
    let mut rows = Vec::new();
    if wants(Section::Spp) || wants(Section::Bvh) {
        let reference = bench.reference_render()?;
        if wants(Section::Spp) {
            bench.spp_rows(&reference, &mut rows)?;
        }
        if wants(Section::Bvh) {
            bench.bvh_rows(&reference, &mut rows)?;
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

    let source = args.scene.as_ref().map_or_else(
        || "built-in default scene".to_string(),
        |p| p.display().to_string(),
    );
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
    print!("{}", table(&rows));
    write_text(&args.out_dir.join("error.csv"), &csv(&rows))?;
    if let Some(report) = &precision {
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
        plot::draw(&rows, &args.out_dir.join("error.svg"), &title)?;
        written.push("error.svg");
    }
    if wants(Section::Spp) || wants(Section::Bvh) {
        written.push("reference.png");
    }
    if precision.is_some() {
        written.extend(["precision.csv", "f64.png"]);
    }
    println!("wrote {}: {}", args.out_dir.display(), written.join(", "));
    Ok(())
}
