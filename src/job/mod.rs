//! Render setup in one place: a [`JobSpec`] — scene, camera, image size and sampling as a user
//! states them, every field optional — resolved against the scene into a [`Job`]: the loaded
//! scene, its BVH, the camera sized to the image and the render options. `raio render`, `raster`,
//! `compare` and `bench` all start here; the command line only parses and prints.
//!
//! The folder: the [`Job`] here; render options (`options`), limits and defaults (`limits`), the
//! tiled render loop (`render`) and the batch scheduler's plan (`farm`).

pub mod farm;
pub mod limits;
pub mod options;
pub mod render;

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::accel::{Accel, BuildPreset};
use crate::camera::projection::Projection;
use crate::camera::view::{ProjectionKind, framing_camera_along};
use crate::camera::{Camera, CameraSpec, ThinLens};
use crate::error::{Error, Result};
use crate::film::shard::Shard;
use crate::film::window::PixelWindow;
use crate::integrator::IntegratorKind;
use crate::integrator::path::light_choice::LightSampler;
use crate::integrator::path::{DEFAULT_PATH_DEPTH, Strategy};
use crate::job::limits::{DEFAULT_HEIGHT, DEFAULT_WIDTH, check_size};
use crate::job::options::{RenderOptions, check_adaptive};
use crate::light::LightKind;
use crate::light::area::{AreaSampling, MAX_AREA_SAMPLES};
use crate::light::environment::MAX_ENVIRONMENT_SAMPLES;
use crate::light::environment::{DEFAULT_ENVIRONMENT_SAMPLES, Environment, EnvironmentRadiance};
use crate::material::MetallicRoughness;
use crate::material::glossy::MAX_GLOSSY_SAMPLES;
use crate::sampler::{PixelFilter, SamplePattern, SamplerKind};
use crate::scene::environment_map::{EnvironmentRadianceSource, environment, parse_source};
use crate::scene::gltf::NO_LIGHTS_WARNING;
use crate::scene::{Scene, builtin};
use crate::texture::TextureFilter;

/// What to render and how, as asked; `None` takes the scene's value, else raio's default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobSpec {
    /// Scene file; the built-in default scene when `None`.
    pub scene: Option<PathBuf>,
    /// Sample the scene's animations at this time, seconds (`None`: the rest pose).
    pub time: Option<f32>,
    /// The one glTF animation that plays, by name or index (`None`: all of them together).
    pub animation: Option<String>,
    /// The glTF material variant shown (KHR_materials_variants), by name or index (`None`: the
    /// file's default materials).
    pub variant: Option<String>,
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Seed of the sample pattern.
    pub seed: u64,
    /// Image width in pixels.
    pub width: Option<u32>,
    /// Image height in pixels (else from the camera's aspect ratio).
    pub height: Option<u32>,
    /// A camera of the scene, by name or index.
    pub camera: Option<String>,
    /// View the scene in this projection, framed to fit, instead of through its camera.
    pub projection: Option<ProjectionKind>,
    /// Render only this window: x0, x1, y0, y1 as fractions of the image.
    pub crop: Option<[f32; 4]>,
    /// Maximum number of mirror bounces.
    pub max_depth: Option<u32>,
    /// No shadow and no reflection rays: only what the camera sees, shaded locally.
    pub no_secondary: bool,
    /// Sample pattern.
    pub pattern: Option<SamplePattern>,
    /// Reconstruction filter.
    pub filter: PixelFilter,
    /// BVH build preset.
    pub bvh: BuildPreset,
    /// Keep depth and normal layers.
    pub aov: bool,
    /// Show a progress bar while rendering.
    pub progress: bool,
    /// Render only this shard of the image.
    pub shard: Option<Shard>,
    /// Stratified shadow rays per area light and camera sample, for every area light sampled
    /// that way (lights on a regular grid keep theirs).
    pub light_samples: Option<u32>,
    /// Depth of field for the camera: the lens diameter, replacing the scene camera's lens.
    pub aperture: Option<f32>,
    /// Light from all around, replacing the scene's: `R,G,B` (or one number) or a map file.
    pub environment: Option<String>,
    /// Environment rays per shading point and camera sample.
    pub environment_samples: Option<u32>,
    /// Glossy reflection rays per camera-ray hit.
    pub glossy_samples: Option<u32>,
    /// Where that lens focuses (distance along the view direction); default: the scene camera's
    /// focus, else the distance to the centre of the scene's bounds.
    pub focus_distance: Option<f32>,
    /// Adaptive anti-aliasing threshold (default: the scene's, else every pixel gets `spp`).
    pub adaptive: Option<f32>,
    /// How textures are sampled (default: the scene's, else over the footprint).
    pub texture_filter: Option<TextureFilter>,
    /// Which integrator renders (default: the scene's, else Whitted).
    pub integrator: Option<IntegratorKind>,
    /// Path mode: how light and BSDF sampling share the light (default: MIS).
    pub strategy: Option<Strategy>,
    /// Path mode: Russian roulette on (default) or off.
    pub roulette: Option<bool>,
    /// Path mode: where the paths' numbers come from (default: the scene's, else Sobol').
    pub sampler: Option<SamplerKind>,
    /// Path mode: how a vertex chooses its light (default: the light tree).
    pub light_sampler: Option<LightSampler>,
}

/// Everything a render needs, resolved from a [`JobSpec`] and the scene.
pub struct Job {
    /// The scene (with `no_secondary` already applied to its settings).
    pub scene: Scene,
    /// Its BVH.
    pub accel: Accel,
    /// The camera, sized to the image.
    pub camera: Camera,
    /// The camera as resolved from the scene or the projection asked for (before sizing).
    pub camera_spec: CameraSpec,
    /// Render options.
    pub options: RenderOptions,
    /// Where the scene came from, for messages.
    pub source: PathBuf,
}

impl Job {
    /// Loads the scene, hands each of its warnings to `warn`, and resolves image size, camera
    /// and options. Errors name the file or the option at fault.
    pub fn prepare(spec: &JobSpec, warn: &mut dyn FnMut(&str)) -> Result<Job> {
        let (scene, source) = match &spec.scene {
            Some(path) => (
                Scene::load_chosen(
                    path,
                    spec.time,
                    spec.animation.as_deref(),
                    spec.variant.as_deref(),
                )?,
                path.clone(),
            ),
            None => (
                builtin::default_scene(),
                PathBuf::from("built-in default scene"),
            ),
        };
        Job::prepare_scene(spec, scene, source, warn)
    }

    /// [`Job::prepare`] for a scene already loaded (posed at `spec.time`) from `source`.
    pub fn prepare_scene(
        spec: &JobSpec,
        mut scene: Scene,
        source: PathBuf,
        warn: &mut dyn FnMut(&str),
    ) -> Result<Job> {
        let integrator = spec
            .integrator
            .or(scene.settings.integrator)
            .unwrap_or_default();
        if integrator == IntegratorKind::Path {
            light_for_path_mode(&mut scene, spec.environment.is_some());
        }
        for warning in &scene.warnings {
            warn(warning);
        }
        let chosen = match &spec.camera {
            Some(wanted) => Some(choose_camera(&scene, wanted, &source)?),
            None => scene.cameras.first(),
        };
        let settings = &scene.settings;
        let camera_aspect = chosen
            .and_then(|c| c.aspect)
            .filter(|a| a.is_finite() && *a > 0.0);
        let stated_width = spec.width.or(settings.width);
        let width = stated_width.unwrap_or(DEFAULT_WIDTH);
        let height = match spec.height.or(settings.height) {
            Some(h) => h,
            None => match (stated_width, camera_aspect) {
                (_, Some(aspect)) => ((width as f32 / aspect).round() as u32).max(1),
                (Some(w), None) => ((w as f32 * 9.0 / 16.0).round() as u32).max(1),
                (None, None) => DEFAULT_HEIGHT,
            },
        };
        let spp = spec.spp.or(settings.spp).unwrap_or(1);
        check_size(width, height, spp)?;
        let sampler = spec.sampler.or(settings.sampler).unwrap_or_default();
        // The path integrator's Sobol' sampler places the pixel positions too, unless a pattern
        // is asked for.
        let pattern = spec.pattern.or(settings.pattern).unwrap_or(
            if integrator == IntegratorKind::Path && sampler == SamplerKind::Sobol {
                SamplePattern::Sobol
            } else {
                SamplePattern::Stratified
            },
        );
        pattern.check(spp).map_err(Error::invalid)?;
        let adaptive = spec.adaptive.or(settings.adaptive);
        if let Some(threshold) = adaptive {
            check_adaptive(threshold, spp)?;
        }
        let crop = match &spec.crop {
            Some(c) => Some(PixelWindow::from_fractions(*c, width, height)?),
            None => None,
        };
        let aspect = width as f32 / height as f32;
        let mut camera_spec = match (&spec.projection, chosen) {
            (Some(kind), base) => kind.framing_camera(&scene.bounds(), aspect, base),
            (None, Some(chosen)) => chosen.clone(),
            (None, None) => {
                framing_camera_along(&scene.bounds(), aspect, scene.settings.framing_direction)
            }
        };
        camera_spec.lens = lens(spec, &camera_spec, &scene)?;
        let camera = Camera::new(&camera_spec, width, height);
        let mut max_depth = match integrator {
            IntegratorKind::Whitted => spec.max_depth.unwrap_or(settings.max_depth),
            IntegratorKind::Path => spec.max_depth.unwrap_or(DEFAULT_PATH_DEPTH),
        };

        if spec.no_secondary {
            scene.settings.shadows = false;
            max_depth = 0;
        }
        set_environment(spec, &mut scene)?;

        if let Some(count) = spec.glossy_samples {
            check_samples("--glossy-samples", count, MAX_GLOSSY_SAMPLES)?;
            scene.settings.glossy_samples = count;
        }
        if let Some(count) = spec.light_samples {
            set_light_samples(&mut scene, count)?;
        }
        let accel = Accel::build(&scene, spec.bvh);
        let options = RenderOptions {
            spp,
            seed: spec.seed,
            threads: spec.threads,
            crop,
            max_depth,
            aov: spec.aov,
            pattern,
            filter: spec.filter,
            progress: spec.progress,
            shard: spec.shard,
            adaptive,
            texture_filter: spec
                .texture_filter
                .or(scene.settings.texture_filter)
                .unwrap_or_default(),
            integrator,
            strategy: spec.strategy.unwrap_or_default(),
            roulette: spec.roulette.unwrap_or(true),
            sampler,
            light_sampler: spec.light_sampler.unwrap_or_default(),
        };
        Ok(Job {
            scene,
            accel,
            camera,
            camera_spec,
            options,
            source,
        })
    }
}

impl Job {
    /// Takes the lens off the camera, for the methods that draw through a pinhole (the
    /// rasterizer, and so `compare`); true when there was one.
    pub fn pinhole(&mut self) -> bool {
        self.camera_spec.lens = None;
        self.camera.lens.take().is_some()
    }

    /// Turns adaptive anti-aliasing off, for the rasterizer (and so `compare`), which gives every
    /// pixel its samples; true when it was on.
    pub fn every_pixel(&mut self) -> bool {
        self.options.adaptive.take().is_some()
    }
}

/// The camera's lens: the scene's, with `--aperture` and `--focus-distance` applied.
fn lens(spec: &JobSpec, camera: &CameraSpec, scene: &Scene) -> Result<Option<ThinLens>> {
    if spec.aperture.is_none() && spec.focus_distance.is_none() {
        return Ok(camera.lens);
    }
    if !matches!(camera.projection, Projection::Perspective { .. }) {
        return Err(Error::invalid(format!(
            "--aperture / --focus-distance: depth of field needs a perspective camera, and '{}' \
             is not one",
            camera.name
        )));
    }
    let Some(aperture) = spec.aperture.or(camera.lens.map(|l| l.aperture)) else {
        return Err(Error::invalid(
            "--focus-distance needs a lens: give --aperture too (the scene's camera has none)",
        ));
    };
    let eye = camera.world_from_camera.w_axis.truncate();
    let forward = -camera
        .world_from_camera
        .z_axis
        .truncate()
        .normalize_or_zero();
    let to_centre = (scene.bounds().center() - eye).dot(forward);
    let focus_distance = spec
        .focus_distance
        .or(camera.lens.map(|l| l.focus_distance))
        .unwrap_or(to_centre);
    for (name, value) in [
        ("--aperture", aperture),
        ("--focus-distance", focus_distance),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(Error::invalid(format!(
                "{name} {value}: expected a distance > 0 (a focus in front of the camera)"
            )));
        }
    }
    Ok(Some(ThinLens {
        aperture,
        focus_distance,
    }))
}

/// Applies `--environment` and `--environment-samples`.
fn set_environment(spec: &JobSpec, scene: &mut Scene) -> Result<()> {
    if let Some(text) = &spec.environment {
        let source = match parse_source(text) {
            Some(color) => EnvironmentRadianceSource::Color(color),
            None => EnvironmentRadianceSource::File(Path::new(text)),
        };
        let samples =
            spec.environment_samples
                .or(scene.settings.environment.as_ref().map(|e| e.samples));
        let environment = environment(source, 1.0, 0.0, samples)
            .map_err(|e| Error::invalid(format!("--environment {text}: {e}")))?;
        scene.settings.environment = Some(environment);
    } else if let Some(samples) = spec.environment_samples {
        check_samples("--environment-samples", samples, MAX_ENVIRONMENT_SAMPLES)?;
        match &mut scene.settings.environment {
            Some(e) => e.samples = samples,
            None => {
                return Err(Error::invalid(
                    "--environment-samples: the scene has no environment (give --environment)",
                ));
            }
        }
    }
    Ok(())
}

/// Gives every stratified area light of `scene` `count` samples.
pub fn set_light_samples(scene: &mut Scene, count: u32) -> Result<()> {
    check_samples("--light-samples", count, MAX_AREA_SAMPLES)?;
    for light in &mut scene.lights {
        if let LightKind::Area(area) = &mut light.kind
            && let AreaSampling::Stratified { .. } = area.sampling
        {
            area.sampling = AreaSampling::Stratified { count };
        }
    }
    Ok(())
}

/// Checks a sample count given as `option` on the command line: 1 to `max`.
fn check_samples(option: &str, count: u32, max: u32) -> Result<()> {
    if count == 0 || count > max {
        return Err(Error::invalid(format!(
            "{option} {count}: expected 1 to {max}"
        )));
    }
    Ok(())
}

/// Picks the camera a user asked for by name or index.
fn choose_camera<'a>(scene: &'a Scene, wanted: &str, source: &Path) -> Result<&'a CameraSpec> {
    let by_name = scene.cameras.iter().find(|c| c.name == wanted);
    let by_index = wanted
        .parse::<usize>()
        .ok()
        .and_then(|i| scene.cameras.get(i));
    by_name.or(by_index).ok_or_else(|| {
        let names: Vec<String> = scene
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{i}: '{}'", c.name))
            .collect();
        let listed = if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        };
        Error::file(source, format!("no camera '{wanted}' (cameras: {listed})"))
    })
}

/// What path mode says when it lights a file that has no lights and emits nothing.
pub const NEUTRAL_ENVIRONMENT_WARNING: &str = "path mode: no lights in file and nothing emits: lit \
                                               by a uniform white environment of radiance 1, as \
                                               glTF viewers light such files";

/// Path mode lights a file by what it says: the default light a glTF file without lights was
/// given goes, and such a file is lit by its emissive materials, or where nothing emits by a
/// neutral uniform environment (with a warning), unless the user gave an environment.
fn light_for_path_mode(scene: &mut Scene, environment_given: bool) {
    if !scene.settings.default_light {
        return;
    }
    scene.lights.clear();
    scene.settings.default_light = false;
    scene.warnings.retain(|w| !w.ends_with(NO_LIGHTS_WARNING));
    let emits = scene
        .materials
        .iter()
        .any(|m| m.gltf().is_some_and(MetallicRoughness::emits));
    if !emits && !environment_given && scene.settings.environment.is_none() {
        scene.settings.environment = Some(Environment {
            radiance: EnvironmentRadiance::Uniform(Vec3::ONE),
            samples: DEFAULT_ENVIRONMENT_SAMPLES,
        });
        scene.warnings.push(NEUTRAL_ENVIRONMENT_WARNING.to_string());
    }
}
