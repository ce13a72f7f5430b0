//! `raio.render`, `raio.raster` and `raio.compare`: a scene file rendered to numpy arrays. The
//! keyword options are the command line's long options with underscores (`max_depth` for
//! `--max-depth`), turned into the library's [`JobSpec`] and resolved by [`Job::prepare`], so
//! the checks and their messages are the CLI's; a name the CLI does not know is refused.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use raio::accel::BuildPreset;
use raio::camera::view::ProjectionKind;
use raio::film::Film;
use raio::integrator::IntegratorKind;
use raio::integrator::path::Strategy;
use raio::integrator::path::light_choice::LightSampler;
use raio::job::{Job, JobSpec};
use raio::raster::{Method, RasterOptions};
use raio::sampler::{PixelFilter, SamplePattern, SamplerKind};
use raio::texture::TextureFilter;

use crate::scene::SceneArg;

/// `compare`'s answer: the metrics as JSON text, the traced and rasterized images and the
/// FLIP heat map.
type Compared<'py> = (
    String,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
);

/// The keyword options still to be read; what is left at the end is unknown.
struct Options<'py> {
    left: Bound<'py, PyDict>,
}

impl<'py> Options<'py> {
    fn new(py: Python<'py>, given: Option<&Bound<'py, PyDict>>) -> PyResult<Options<'py>> {
        Ok(Options {
            left: given.map_or_else(|| Ok(PyDict::new(py)), |d| d.copy())?,
        })
    }

    /// Option `name` as a `T` (None when absent or None).
    fn take<T: for<'a> FromPyObject<'a, 'py>>(
        &self,
        name: &str,
        expected: &str,
    ) -> PyResult<Option<T>> {
        let Some(value) = self.left.get_item(name)? else {
            return Ok(None);
        };
        self.left.del_item(name)?;
        if value.is_none() {
            return Ok(None);
        }
        value.extract::<T>().map(Some).map_err(|_| {
            PyValueError::new_err(format!("{name}: expected {expected}, got {value:?}"))
        })
    }

    /// Option `name`, one of the words `parse` knows (listed in `names`).
    fn word<T>(
        &self,
        name: &str,
        names: &str,
        parse: fn(&str) -> Option<T>,
    ) -> PyResult<Option<T>> {
        let Some(word) = self.take::<String>(name, &format!("one of {names}"))? else {
            return Ok(None);
        };
        parse(&word)
            .map(Some)
            .ok_or_else(|| PyValueError::new_err(format!("{name}: '{word}' is not one of {names}")))
    }

    /// A switch (default off).
    fn flag(&self, name: &str) -> PyResult<bool> {
        Ok(self.take::<bool>(name, "True or False")?.unwrap_or(false))
    }

    /// Refuses whatever was not read.
    fn finish(self, function: &str) -> PyResult<()> {
        let unknown: Vec<String> = self.left.keys().iter().map(|k| k.to_string()).collect();
        if unknown.is_empty() {
            return Ok(());
        }
        Err(PyValueError::new_err(format!(
            "{function}(): unknown option(s) {} (the options are the command line's, with \
             underscores: max_depth for --max-depth)",
            unknown.join(", ")
        )))
    }
}

/// `environment` as the CLI takes it: a file name, one grey level or an (r, g, b) colour.
fn environment(options: &Options) -> PyResult<Option<String>> {
    let Some(value) = options.left.get_item("environment")? else {
        return Ok(None);
    };
    options.left.del_item("environment")?;
    if let Ok(text) = value.extract::<String>() {
        return Ok(Some(text));
    }
    if let Ok(grey) = value.extract::<f64>() {
        return Ok(Some(grey.to_string()));
    }
    if let Ok([r, g, b]) = value.extract::<[f64; 3]>() {
        return Ok(Some(format!("{r},{g},{b}")));
    }
    Err(PyValueError::new_err(format!(
        "environment: expected a map file name, a number or (r, g, b), got {value:?}"
    )))
}

/// What the scene, size, sampling and keyword options ask for, as the library's job spec.
fn job_spec((width, height, spp): Size, aov: bool, options: &Options) -> PyResult<JobSpec> {
    let integrator = options.word("integrator", "whitted, path", IntegratorKind::from_name)?;
    let camera = match options.left.get_item("camera")? {
        Some(value) if !value.is_none() => Some(value.str()?.to_string()),
        _ => None,
    };
    options.left.del_item("camera").ok();
    let animation = crate::scene::name_or_index(options.left.get_item("animation")?.as_ref())?;
    options.left.del_item("animation").ok();
    let variant = crate::scene::name_or_index(options.left.get_item("variant")?.as_ref())?;
    options.left.del_item("variant").ok();
    let presets = "fastest, very-fast, fast, medium, slow, very-slow";
    let number = "a number";
    let count = "a whole number ≥ 0";
    Ok(JobSpec {
        scene: None,
        animation,
        variant,
        spp,
        width,
        height,
        integrator,
        aov,
        camera,
        threads: options.take("threads", count)?.unwrap_or(0),
        seed: options.take("seed", count)?.unwrap_or(0),
        time: finite_time(options.take("time", "a finite number of seconds")?)?,
        projection: options.word("projection", "the projections of --projection", |p| {
            ProjectionKind::parse(p).ok()
        })?,
        crop: options.take("crop", "four fractions (x0, x1, y0, y1)")?,
        max_depth: options.take("max_depth", count)?,
        no_secondary: options.flag("no_secondary")?,
        pattern: options.word(
            "pattern",
            "stratified, center-grid, sobol",
            SamplePattern::from_name,
        )?,
        filter: options
            .word("filter", "tent, box", |f| match f {
                "tent" => Some(PixelFilter::Tent),
                "box" => Some(PixelFilter::Box),
                _ => None,
            })?
            .unwrap_or_default(),
        bvh: options
            .word("bvh", presets, BuildPreset::from_name)?
            .unwrap_or_default(),
        progress: false,
        shard: None,
        light_samples: options.take("light_samples", count)?,
        aperture: options.take("aperture", number)?,
        focus_distance: options.take("focus_distance", number)?,
        environment: environment(options)?,
        environment_samples: options.take("environment_samples", count)?,
        glossy_samples: options.take("glossy_samples", count)?,
        adaptive: options.take("adaptive", number)?,
        texture_filter: options.word(
            "texture_filter",
            "footprint, bilinear",
            TextureFilter::from_name,
        )?,
        strategy: options.word("strategy", "mis, light, bsdf", Strategy::from_name)?,
        roulette: options.flag("no_roulette")?.then_some(false),
        sampler: options.word("sampler", "sobol, independent", SamplerKind::from_name)?,
        light_sampler: options.word("light_sampler", "tree, power", LightSampler::from_name)?,
    })
}

/// `time`, refused where the CLI's `--time` refuses it: NaN or infinite.
pub fn finite_time(time: Option<f32>) -> PyResult<Option<f32>> {
    match time {
        Some(t) if !t.is_finite() => Err(PyValueError::new_err(format!(
            "time: {t}: expected a finite number of seconds"
        ))),
        _ => Ok(time),
    }
}

/// The rasterizer's switches from the keyword options.
fn raster_options(options: &Options) -> PyResult<RasterOptions> {
    let method = options.word("method", "zbuffer, scanline, warnock", Method::from_name)?;
    let sphere_error: f64 = options
        .take("sphere_error", "a number of pixels > 0")?
        .unwrap_or(0.1);
    if !(sphere_error.is_finite() && sphere_error > 0.0) {
        return Err(PyValueError::new_err(format!(
            "sphere_error: expected a number of pixels > 0, got {sphere_error}"
        )));
    }
    Ok(RasterOptions {
        method: method.unwrap_or_default(),
        cull_back_faces: options.flag("cull_back_faces")?,
        sphere_tolerance_px: sphere_error,
    })
}

/// Prepares the job for `scene` with the GIL released (a file is loaded by the job), then hands
/// each scene warning to Python's `warnings` module.
fn prepare(py: Python<'_>, spec: &mut JobSpec, scene: SceneArg) -> PyResult<Job> {
    let (job, warnings) = py.detach(|| {
        let mut warnings = Vec::new();
        let mut warn = |w: &str| warnings.push(w.to_string());
        let job = match scene {
            SceneArg::Builtin => Job::prepare(spec, &mut warn),
            SceneArg::File(path) => {
                spec.scene = Some(path);
                Job::prepare(spec, &mut warn)
            }
            SceneArg::Loaded(scene, source) => Job::prepare_scene(spec, *scene, source, &mut warn),
        };
        (job, warnings)
    });
    warn(py, &warnings)?;
    job.map_err(library_error)
}

/// Hands each of `warnings` to Python's `warnings` module as a `UserWarning`.
pub fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for warning in warnings {
        PyErr::warn(
            py,
            &category,
            &std::ffi::CString::new(format!("raio: {warning}"))?,
            1,
        )?;
    }
    Ok(())
}

fn library_error(error: raio::Error) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// A film's colour as an (h, w, 3) float32 array of linear RGB.
fn image<'py>(py: Python<'py>, film: &Film) -> PyResult<Bound<'py, PyAny>> {
    let (w, h) = (film.width as usize, film.height as usize);
    let rgb: Vec<f32> = film.color.iter().flat_map(|c| c.to_array()).collect();
    Ok(PyArray1::from_vec(py, rgb).reshape([h, w, 3])?.into_any())
}

/// The depth (h, w) and normal (h, w, 3) layers of a film rendered with them.
fn aovs<'py>(py: Python<'py>, film: &Film) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = (film.width as usize, film.height as usize);
    let layers = PyDict::new(py);
    if let Some(depth) = &film.depth {
        layers.set_item(
            "depth",
            PyArray1::from_vec(py, depth.clone()).reshape([h, w])?,
        )?;
    }
    if let Some(normal) = &film.normal {
        let n: Vec<f32> = normal.iter().flat_map(|v| v.to_array()).collect();
        layers.set_item("normal", PyArray1::from_vec(py, n).reshape([h, w, 3])?)?;
    }
    Ok(layers)
}

/// The image, or (image, {"depth": ..., "normal": ...}) with `aov`.
fn result<'py>(py: Python<'py>, film: &Film, aov: bool) -> PyResult<Bound<'py, PyAny>> {
    let picture = image(py, film)?;
    if !aov {
        return Ok(picture);
    }
    Ok((picture, aovs(py, film)?).into_pyobject(py)?.into_any())
}

/// Warns that the rasterizer draws through a pinhole and gives every pixel its samples, where
/// the job asked otherwise (as `raio raster` does).
fn for_the_rasterizer(py: Python<'_>, job: &mut Job) -> PyResult<()> {
    let mut said = Vec::new();
    if job.pinhole() {
        said.push(
            "depth of field is a ray-tracing effect; the rasterizer draws through the pinhole"
                .to_string(),
        );
    }
    if job.every_pixel() {
        said.push("adaptive anti-aliasing is the ray tracer's; the rasterizer gives every pixel its samples".to_string());
    }
    warn(py, &said)
}

/// Image size and samples per pixel as asked: width, height, spp.
type Size = (Option<u32>, Option<u32>, Option<u32>);

/// Image size and samples per pixel as Python gave them: any integers.
type AskedSize = (Option<i64>, Option<i64>, Option<i64>);

/// Width, height and spp as the job takes them: a number that no u32 holds (negative, or
/// beyond 4,294,967,295) is refused naming the argument; the job checks the rest as the CLI does.
fn size((width, height, spp): AskedSize) -> PyResult<Size> {
    let one = |name: &str, value: Option<i64>| {
        value
            .map(|v| {
                u32::try_from(v).map_err(|_| {
                    PyValueError::new_err(format!(
                        "{name}: {v} is out of range: expected a whole number ≥ 1"
                    ))
                })
            })
            .transpose()
    };
    Ok((
        one("width", width)?,
        one("height", height)?,
        one("spp", spp)?,
    ))
}

/// What `function` is asked: the job prepared (and set up for the rasterizer when
/// `rasterizer`), the spec it came from and the rasterizer's options. `compare` has no `aov`.
fn asked(
    py: Python<'_>,
    function: &str,
    scene: Option<&Bound<'_, PyAny>>,
    size_asked: AskedSize,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(Job, JobSpec, RasterOptions)> {
    let rasterizer = function != "render";
    let options = Options::new(py, options)?;
    let aov = function != "compare" && options.flag("aov")?;
    let mut spec = job_spec(size(size_asked)?, aov, &options)?;
    let raster_options = if rasterizer {
        raster_options(&options)?
    } else {
        RasterOptions::default()
    };
    options.finish(function)?;
    let scene = SceneArg::read(
        py,
        scene,
        crate::scene::Pose {
            time: spec.time,
            animation: spec.animation.clone(),
            variant: spec.variant.clone(),
        },
    )?;
    let mut job = prepare(py, &mut spec, scene)?;
    if rasterizer {
        for_the_rasterizer(py, &mut job)?;
    }
    Ok((job, spec, raster_options))
}

/// render(scene=None, width=None, height=None, spp=None, **options)
///
/// Ray traces a scene — a file (.gltf, .glb, .toml), a `raio.Scene` loaded before, a
/// `raio.Mesh` (lit as a glTF file without lights is), or None for the built-in one — and
/// returns its
/// (height, width, 3) float32 linear RGB image; with aov=True, (image, {"depth", "normal"}).
/// Options are `raio render`'s (integrator, max_depth, camera, seed, threads, bvh,
/// environment, ...).
#[pyfunction]
#[pyo3(signature = (scene = None, width = None, height = None, spp = None, **options))]
pub fn render<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    width: Option<i64>,
    height: Option<i64>,
    spp: Option<i64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (job, spec, _) = asked(py, "render", scene, (width, height, spp), options)?;
    let film =
        py.detach(|| raio::job::render::render(&job.scene, &job.accel, &job.camera, &job.options));
    result(py, &film.map_err(library_error)?.0, spec.aov)
}

/// raster(scene=None, width=None, height=None, spp=None, **options)
///
/// `render`, with visibility decided by the rasterizer (method zbuffer, scanline or warnock;
/// also cull_back_faces and sphere_error, as `raio raster`).
#[pyfunction]
#[pyo3(signature = (scene = None, width = None, height = None, spp = None, **options))]
pub fn raster<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    width: Option<i64>,
    height: Option<i64>,
    spp: Option<i64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (job, spec, raster) = asked(py, "raster", scene, (width, height, spp), options)?;
    let film = py.detach(|| {
        raio::raster::raster(&job.scene, &job.accel, &job.camera, &job.options, &raster)
    });
    result(py, &film.map_err(library_error)?.0, spec.aov)
}

/// compare(scene=None, width=None, height=None, spp=None, **options) -> (metrics JSON,
/// trace, raster, heat map)
///
/// Both renders at the same settings, and `raio compare --json`'s metrics as JSON text; the
/// heat map is FLIP's error map as (h, w, 3) uint8. The `raio` package turns this into a dict.
#[pyfunction]
#[pyo3(signature = (scene = None, width = None, height = None, spp = None, **options))]
pub fn compare<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    width: Option<i64>,
    height: Option<i64>,
    spp: Option<i64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Compared<'py>> {
    let (job, spec, raster) = asked(py, "compare", scene, (width, height, spp), options)?;
    let comparison = py
        .detach(|| {
            raio::measure::compare::compare(
                &job.scene,
                &job.accel,
                &job.camera,
                &job.options,
                &raster,
            )
        })
        .map_err(library_error)?;
    let metrics = comparison.metrics(
        &job.source,
        job.options.spp,
        !spec.no_secondary,
        raster.cull_back_faces,
    );
    let (w, h) = (
        comparison.trace.width as usize,
        comparison.trace.height as usize,
    );
    let heat = PyArray1::from_vec(py, comparison.difference.heat_map.clone()).reshape([h, w, 3])?;
    Ok((
        metrics.to_string(),
        image(py, &comparison.trace)?,
        image(py, &comparison.raster)?,
        heat.into_any(),
    ))
}
