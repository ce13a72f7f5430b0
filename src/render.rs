//! The render loop: the image is cut into tiles that rayon renders in parallel, every pixel's
//! samples come from the seeded sampler, and tiles are assembled in a fixed order, so the output
//! does not depend on the thread count.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use glam::Vec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::film::Film;
use crate::sampler::{PixelFilter, SamplePattern, pixel_offsets};
use crate::scene::Scene;
use crate::trace::{RayCounts, Tracer};
use crate::visibility::Visibility;

/// The largest image side raio accepts.
pub const MAX_IMAGE_SIDE: u32 = 32_768;
/// The most pixels raio accepts in one image (16384², about 1 GiB of f32 RGB).
pub const MAX_PIXELS: u64 = 1 << 28;
/// The most samples per pixel raio accepts.
pub const MAX_SPP: u32 = 1 << 16;

/// A window of the image, in pixels: columns x0..x1, rows y0..y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelWindow {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// First row.
    pub y0: u32,
    /// One past the last row.
    pub y1: u32,
}

impl PixelWindow {
    /// The pixels of a crop window given as fractions of the image (pbrt's `cropwindow`).
    pub fn from_fractions(crop: [f32; 4], width: u32, height: u32) -> Result<PixelWindow> {
        let [fx0, fx1, fy0, fy1] = crop;
        let ok = |a: f32, b: f32| (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && a < b;
        if !ok(fx0, fx1) || !ok(fy0, fy1) {
            return Err(Error::invalid(format!(
                "--crop {fx0},{fx1},{fy0},{fy1}: expected x0,x1,y0,y1 with 0 ≤ x0 < x1 ≤ 1 and 0 ≤ y0 < y1 ≤ 1"
            )));
        }
        let px = |f: f32, n: u32| ((f * n as f32).ceil() as u32).min(n);
        let window = PixelWindow {
            x0: px(fx0, width),
            x1: px(fx1, width),
            y0: px(fy0, height),
            y1: px(fy1, height),
        };
        if window.x0 >= window.x1 || window.y0 >= window.y1 {
            return Err(Error::invalid("--crop selects no pixel"));
        }
        Ok(window)
    }

    fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    fn height(&self) -> u32 {
        self.y1 - self.y0
    }
}

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Samples per pixel (1 = exactly through the pixel centre).
    pub spp: u32,
    /// Seed of the sample pattern.
    pub seed: u64,
    /// Worker threads; 0 uses every core.
    pub threads: usize,
    /// The part of the image to render (the output is that part only); `None` is all of it.
    pub crop: Option<PixelWindow>,
    /// Maximum reflection depth.
    pub max_depth: u32,
    /// Also keep depth and normal layers.
    pub aov: bool,
    /// Where the samples of a pixel go.
    pub pattern: SamplePattern,
    /// Reconstruction filter (stratified pattern).
    pub filter: PixelFilter,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            spp: 1,
            seed: 0,
            threads: 0,
            crop: None,
            max_depth: 5,
            aov: false,
            pattern: SamplePattern::default(),
            filter: PixelFilter::default(),
            progress: false,
        }
    }
}

impl RenderOptions {
    /// The pixels to render: the crop window, else the whole image of `camera`.
    pub fn window(&self, camera: &Camera) -> PixelWindow {
        self.crop.unwrap_or(PixelWindow {
            x0: 0,
            x1: camera.width,
            y0: 0,
            y1: camera.height,
        })
    }

    /// A thread pool with the requested number of threads (0: one per core).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| Error::invalid(format!("cannot start {} threads: {e}", self.threads)))
    }
}

/// What a render cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Rays cast, by kind.
    pub rays: RayCounts,
    /// Wall time of the render loop (not the scene load or BVH build).
    pub time: Duration,
    /// Threads used.
    pub threads: usize,
}

impl RenderStats {
    /// Millions of rays per second over the render loop.
    pub fn mrays_per_s(&self) -> f64 {
        self.rays.total() as f64 / self.time.as_secs_f64().max(1e-9) / 1e6
    }
}

/// Checks an image size and sample count before anything is allocated.
pub fn check_size(width: u32, height: u32, spp: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(Error::invalid(format!(
            "image size {width}x{height} is out of range: each side must be 1..={MAX_IMAGE_SIDE}"
        )));
    }
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(Error::invalid(format!(
            "image size {width}x{height} has more than {MAX_PIXELS} pixels"
        )));
    }
    if spp == 0 || spp > MAX_SPP {
        return Err(Error::invalid(format!(
            "{spp} samples per pixel is out of range: use 1..={MAX_SPP}"
        )));
    }
    Ok(())
}

const TILE: u32 = 16;

struct TileResult {
    color: Vec<Vec3>,
    depth: Vec<f32>,
    normal: Vec<Vec3>,
    rays: RayCounts,
}

/// Renders the scene through `camera`.
pub fn render(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    options: &RenderOptions,
) -> Result<(Film, RenderStats)> {
    // Instantiated here, in the library, so that the integrator inlines into the BVH's loop.
    render_with(scene, accel, camera, options)
}

/// Renders the scene through `camera` with its visibility answered by `accel`: the BVH, or the
/// f64 reference ([`crate::reference::Reference`]).
pub fn render_with<V: Visibility>(
    scene: &Scene,
    accel: &V,
    camera: &Camera,
    options: &RenderOptions,
) -> Result<(Film, RenderStats)> {
    check_size(camera.width, camera.height, options.spp)?;
    options.pattern.check(options.spp).map_err(Error::invalid)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let threads = pool.current_num_threads();
    let tiles_x = window.width().div_ceil(TILE);
    let tiles_y = window.height().div_ceil(TILE);
    let tile_count = u64::from(tiles_x) * u64::from(tiles_y);
    let bar = progress_bar(options.progress, tile_count);
    let tracer = Tracer {
        scene,
        accel,
        max_depth: options.max_depth,
    };
    let start = Instant::now();
    let tiles: Vec<TileResult> = pool.install(|| {
        (0..tile_count)
            .into_par_iter()
            .map(|tile| {
                let tx = (tile % u64::from(tiles_x)) as u32;
                let ty = (tile / u64::from(tiles_x)) as u32;
                let result = render_tile(&tracer, camera, options, &window, tx, ty);
                bar.inc(1);
                result
            })
            .collect()
    });
    let time = start.elapsed();
    bar.finish_and_clear();

    let mut film = Film::new(window.width(), window.height(), options.aov);
    let mut rays = RayCounts::default();
    for (tile, result) in tiles.iter().enumerate() {
        let tx = tile as u32 % tiles_x;
        let ty = tile as u32 / tiles_x;
        let x0 = tx * TILE;
        let y0 = ty * TILE;
        let w = TILE.min(window.width() - x0);
        let h = TILE.min(window.height() - y0);
        for j in 0..h {
            for i in 0..w {
                let src = (j * w + i) as usize;
                let dst = ((y0 + j) * film.width + x0 + i) as usize;
                film.color[dst] = result.color[src];
                if let Some(depth) = &mut film.depth {
                    depth[dst] = result.depth[src];
                }
                if let Some(normal) = &mut film.normal {
                    normal[dst] = result.normal[src];
                }
            }
        }
        rays.add(&result.rays);
    }
    Ok((
        film,
        RenderStats {
            rays,
            time,
            threads,
        },
    ))
}

/// Side of the pixel blocks whose camera rays are traced together as packets.
const BLOCK: u32 = 4;

fn render_tile<V: Visibility>(
    tracer: &Tracer<V>,
    camera: &Camera,
    options: &RenderOptions,
    window: &PixelWindow,
    tx: u32,
    ty: u32,
) -> TileResult {
    let x0 = window.x0 + tx * TILE;
    let y0 = window.y0 + ty * TILE;
    let x1 = (x0 + TILE).min(window.x1);
    let y1 = (y0 + TILE).min(window.y1);
    let w = (x1 - x0) as usize;
    let n = w * (y1 - y0) as usize;
    // Every camera ray of the tile, pixel by pixel in 4x4 blocks (so that consecutive rays are
    // neighbours, which the batch query traces as packets), each pixel's samples in order.
    let mut pixels = Vec::with_capacity(n);
    let mut rays = Vec::with_capacity(n * options.spp as usize);
    let mut offsets = Vec::with_capacity(options.spp as usize);
    for by in (y0..y1).step_by(BLOCK as usize) {
        for bx in (x0..x1).step_by(BLOCK as usize) {
            for y in by..(by + BLOCK).min(y1) {
                for x in bx..(bx + BLOCK).min(x1) {
                    pixel_offsets(
                        options.seed,
                        (x, y),
                        options.spp,
                        (options.pattern, options.filter),
                        &mut offsets,
                    );
                    let first = rays.len();
                    rays.extend(offsets.iter().map(|offset| {
                        camera.ray(
                            f64::from(x) + 0.5 + f64::from(offset.x),
                            f64::from(y) + 0.5 + f64::from(offset.y),
                        )
                    }));
                    pixels.push((x, y, first..rays.len()));
                }
            }
        }
    }
    let mut hits = vec![None; rays.len()];
    tracer.accel.intersect_batch(&rays, &mut hits);

    let mut result = TileResult {
        color: vec![Vec3::ZERO; n],
        depth: vec![f32::INFINITY; if options.aov { n } else { 0 }],
        normal: vec![Vec3::ZERO; if options.aov { n } else { 0 }],
        rays: RayCounts::default(),
    };
    let inv_spp = 1.0 / options.spp as f32;
    for (x, y, samples) in pixels {
        let mut color = Vec3::ZERO;
        let mut depth_sum = 0.0f32;
        let mut depth_hits = 0u32;
        let mut normal = Vec3::ZERO;
        for k in samples {
            let sample = tracer.trace_from(&rays[k], hits[k], &mut result.rays);
            color += sample.color;
            if sample.depth.is_finite() {
                depth_sum += sample.depth;
                depth_hits += 1;
                normal += sample.normal;
            }
        }
        let i = (y - y0) as usize * w + (x - x0) as usize;
        result.color[i] = color * inv_spp;
        if options.aov {
            if depth_hits > 0 {
                result.depth[i] = depth_sum / depth_hits as f32;
            }
            result.normal[i] = normal.normalize_or_zero();
        }
    }
    result
}

fn progress_bar(wanted: bool, tiles: u64) -> ProgressBar {
    if !wanted || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(tiles), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {percent}% eta {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}
