//! The speed-against-error sweeps of `raio bench error`: against a high-quality reference render
//! of the scene, the time and error (RMSE, mean FLIP) of samples per pixel 1, 2, 4, …, of adaptive
//! anti-aliasing thresholds, of area-light and environment sample counts, of each BVH build preset, of each shading
//! method and of the rasterizer's sphere tessellation, and the f32 path against the f64
//! reference; as rows for a table, CSV and the plot.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use crate::accel::{Accel, BuildPreset};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::film::Film;
use crate::job::options::RenderOptions;
use crate::job::render::{RenderStats, render, render_with};
use crate::job::set_light_samples;
use crate::light::LightKind;
use crate::light::area::AreaSampling;
use crate::material::Shading;
use crate::measure::image_metrics::{ImageError, compare};
use crate::measure::precision::{PrecisionReport, measure};
use crate::measure::reference::Reference;
use crate::raster::{RasterOptions, raster};
use crate::scene::Scene;

/// One measured configuration.
pub struct Row {
    /// "spp", "adaptive", "lights", "environment", "bvh", "shading", "raster" or "f64".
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

impl Row {
    /// The row of a render that built no BVH: its time and ray count from `stats`.
    pub fn of_render(
        (section, setting, spp): (&'static str, String, u32),
        stats: &RenderStats,
        error: Option<ImageError>,
        note: String,
    ) -> Row {
        Row {
            section,
            setting,
            spp,
            build_s: None,
            render_s: stats.time.as_secs_f64(),
            rays: stats.rays.total(),
            error,
            note,
        }
    }
}

/// How much of each sweep to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// Samples per pixel of the reference render the spp and BVH rows are measured against.
    pub reference_spp: u32,
    /// Largest samples per pixel of the sweep 1, 2, 4, … .
    pub max_spp: u32,
    /// Samples per pixel of the BVH-preset, shading-method, raster and light-sample rows.
    pub row_spp: u32,
    /// Samples per pixel of the pixels the adaptive rows refine.
    pub adaptive_spp: u32,
    /// Camera rays compared with the f64 reference.
    pub f64_rays: usize,
    /// Renders per timed row; the median time is reported.
    pub reps: u32,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// No progress messages.
    pub quiet: bool,
    /// Folder for reference.png and f64.png.
    pub out_dir: PathBuf,
}

/// One scene, camera and set of options under measurement.
pub struct Bench<'a> {
    /// How much to measure.
    pub settings: &'a SweepSettings,
    /// The scene.
    pub scene: Scene,
    /// Its BVH (default preset).
    pub accel: Accel,
    /// The camera.
    pub camera: Camera,
    /// The options every row starts from.
    pub options: RenderOptions,
}

impl Bench<'_> {
    pub(super) fn say(&self, message: &str) {
        if !self.settings.quiet {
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
        self.render_with_options(scene, accel, &self.options(spp, seed))
    }

    /// [`Bench::render`] with any options.
    pub(super) fn render_with_options(
        &self,
        scene: &Scene,
        accel: &Accel,
        options: &RenderOptions,
    ) -> Result<(Film, RenderStats)> {
        let (film, mut stats) = render(scene, accel, &self.camera, options)?;
        let mut times = vec![stats.time];
        for _ in 1..self.settings.reps {
            times.push(render(scene, accel, &self.camera, options)?.1.time);
        }
        times.sort();
        stats.time = times[times.len() / 2];
        Ok((film, stats))
    }

    pub fn reference_render(&self) -> Result<Film> {
        let spp = self.settings.reference_spp;
        self.say(&format!("reference render at {spp} spp"));
        let options = self.options(spp, self.options.seed + 1);
        let (film, stats) = render(&self.scene, &self.accel, &self.camera, &options)?;
        self.say(&format!("reference took {:.2} s", stats.time.as_secs_f64()));
        film.write(&self.settings.out_dir.join("reference.png"))?;
        Ok(film)
    }

    pub fn spp_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        let mut spp = 1;
        while spp <= self.settings.max_spp {
            let (film, stats) = self.render(&self.scene, &self.accel, spp, self.options.seed)?;
            rows.push(Row::of_render(
                ("spp", spp.to_string(), spp),
                &stats,
                Some(compare(&film, reference)?),
                String::new(),
            ));
            self.say(&format!("{spp} spp: {:.3} s", stats.time.as_secs_f64()));
            spp *= 2;
        }
        Ok(())
    }

    /// Adaptive anti-aliasing at thresholds from POV-Ray's default 0.3 down to 0 (every pixel
    /// refined: the full render plus the first pass), the refined pixels at `adaptive_spp`.
    pub fn adaptive_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.settings.adaptive_spp;
        for threshold in ADAPTIVE_THRESHOLDS {
            let options = RenderOptions {
                adaptive: Some(threshold),
                ..self.options(spp, self.options.seed)
            };
            let (film, stats) = self.render_with_options(&self.scene, &self.accel, &options)?;
            rows.push(Row {
                section: "adaptive",
                setting: format!("T {threshold}"),
                spp,
                build_s: None,
                render_s: stats.time.as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, reference)?),
                note: format!(
                    "{} of {} pixels refined",
                    stats.refined.unwrap_or(0),
                    film.color.len()
                ),
            });
            self.say(&format!("adaptive {threshold}"));
        }
        Ok(())
    }

    /// Shadow rays per area light and camera sample 1, 4, 16, 64 at `row_spp`, against the
    /// reference (which keeps the scene's own count); an error when the scene has no area light
    /// sampled that way.
    pub fn light_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        self.check_light_rows()?;
        self.count_rows(reference, "lights", &LIGHT_SAMPLES, rows, set_light_samples)
    }

    /// Environment rays per shading point 1, 4, 16, 64 at `row_spp`, against the reference
    /// (which keeps the scene's own count); an error when the scene has no environment light.
    pub fn environment_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        self.check_environment_rows()?;
        self.count_rows(
            reference,
            "environment",
            &ENVIRONMENT_SAMPLES,
            rows,
            |scene, count| {
                if let Some(environment) = &mut scene.settings.environment {
                    environment.samples = count;
                }
                Ok(())
            },
        )
    }

    /// Checks that the scene has an environment light whose samples the rows can vary.
    pub fn check_environment_rows(&self) -> Result<()> {
        if self.scene.settings.environment.is_none() {
            return Err(Error::invalid(
                "--sections environment varies environment-light samples, and this scene has no \
                 environment (give one with --environment, or try scenes/showcase.toml)",
            ));
        }
        Ok(())
    }

    /// Checks that the scene has an area light whose samples the light rows can vary.
    pub fn check_light_rows(&self) -> Result<()> {
        let area_lights = self
            .scene
            .lights
            .iter()
            .filter(|l| {
                matches!(&l.kind, LightKind::Area(a)
                    if matches!(a.sampling, AreaSampling::Stratified { .. }))
            })
            .count();
        if area_lights == 0 {
            return Err(Error::invalid(
                "--sections lights varies area-light samples, and this scene has no area light \
                 sampled that way (not on a `grid`; try scenes/soft_shadows.toml)",
            ));
        }
        Ok(())
    }

    /// Rows for a sample count other than the pixels': for each of `counts`, the scene with
    /// `set` applied, rendered at `row_spp` and measured against the reference. A new kind of
    /// sample (an environment light's rays, say) is one more caller with its own `set`.
    fn count_rows(
        &self,
        reference: &Film,
        section: &'static str,
        counts: &[u32],
        rows: &mut Vec<Row>,
        set: impl Fn(&mut Scene, u32) -> Result<()>,
    ) -> Result<()> {
        let spp = self.settings.row_spp;
        for &count in counts {
            let mut scene = self.scene.clone();
            set(&mut scene, count)?;
            let (film, stats) = self.render(&scene, &self.accel, spp, self.options.seed)?;
            rows.push(Row {
                section,
                setting: count.to_string(),
                spp,
                build_s: None,
                render_s: stats.time.as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, reference)?),
                note: format!("{count} {section} samples per camera sample"),
            });
            self.say(&format!("{section} {count}"));
        }
        Ok(())
    }

    pub fn bvh_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.settings.row_spp;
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

    pub fn shading_rows(&self, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.settings.row_spp;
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
            return Err(Error::invalid("no shading method rendered"));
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
    /// finer tessellations): time, the tessellations' largest geometric error (spheres and the
    /// world's curved shapes: cylinders to Bézier and curve pieces) and the image error against
    /// the tracer's render with the same samples.
    pub fn raster_rows(&self, rows: &mut Vec<Row>) -> Result<()> {
        let spp = self.settings.row_spp;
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
            let levels = || {
                let curved = stats.curved.iter().map(|c| &c.level);
                stats.spheres.iter().map(|s| &s.level).chain(curved)
            };
            let worst_px = levels().filter_map(|l| l.error_px).fold(0.0f64, f64::max);
            let worst = levels().map(|l| l.error).fold(0.0f64, f64::max);
            let triangles: usize = levels().map(|l| l.triangles).sum();
            rows.push(Row {
                section: "raster",
                setting: format!("{tolerance} px"),
                spp,
                build_s: None,
                render_s: (stats.raster_time + stats.shade_time).as_secs_f64(),
                rays: stats.rays.total(),
                error: Some(compare(&film, &traced)?),
                note: format!(
                    "{} spheres and {} curved shapes in {triangles} triangles; geometric error at most {worst:.2e} units, {worst_px:.3} px; error against the traced render, same samples",
                    stats.spheres.len(),
                    stats.curved.len()
                ),
            });
            self.say(&format!("raster at {tolerance} px"));
        }
        Ok(())
    }

    pub fn f64_rows(&self, rows: &mut Vec<Row>) -> Result<PrecisionReport> {
        let start = Instant::now();
        let reference = Reference::new(&self.scene);
        let build_s = start.elapsed().as_secs_f64();
        self.say(&format!(
            "f64 reference: comparing up to {} camera rays",
            self.settings.f64_rays
        ));
        let pool = self.options.thread_pool()?;
        let report = pool.install(|| {
            measure(
                &self.scene,
                &self.accel,
                &reference,
                &self.camera,
                self.settings.f64_rays,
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
        exact.write(&self.settings.out_dir.join("f64.png"))?;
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

/// The thresholds of the adaptive rows: POV-Ray's default down to every pixel.
const ADAPTIVE_THRESHOLDS: [f32; 5] = [0.3, 0.1, 0.03, 0.01, 0.0];

/// The area-light sample counts of the light rows.
const LIGHT_SAMPLES: [u32; 4] = [1, 4, 16, 64];
/// Environment rays per shading point of the environment rows.
const ENVIRONMENT_SAMPLES: [u32; 4] = [1, 4, 16, 64];

fn milliseconds(s: Option<f64>) -> String {
    s.map_or_else(|| "-".to_string(), |s| format!("{:.3}", s * 1e3))
}

fn error_cells(e: &Option<ImageError>) -> (String, String) {
    match e {
        Some(e) => (format!("{:.3e}", e.rmse), format!("{:.3e}", e.mean_flip)),
        None => ("-".to_string(), "-".to_string()),
    }
}

/// The rows as an aligned text table.
pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<16} {:<14} {:>5} {:>9} {:>9} {:>11} {:>10} {:>10}  note\n",
        "section", "setting", "spp", "build_ms", "render_s", "rays", "rmse", "mean_flip"
    );
    for r in rows {
        let (rmse, flip) = error_cells(&r.error);
        let _ = writeln!(
            out,
            "{:<16} {:<14} {:>5} {:>9} {:>9.4} {:>11} {:>10} {:>10}  {}",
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

/// The rows as CSV.
pub fn csv(rows: &[Row]) -> String {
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

/// The precision report as (metric, value) pairs.
pub fn precision_lines(report: &PrecisionReport) -> Vec<(&'static str, String)> {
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
