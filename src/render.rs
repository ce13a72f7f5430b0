//! The render loop: the image is cut into tiles that rayon renders in parallel, every pixel's
//! samples come from the seeded sampler, and tiles are assembled in a fixed order, so the output
//! does not depend on the thread count.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::develop::{Shaded, shade};
use crate::error::Result;
use crate::film::Film;
use crate::options::RenderOptions;
use crate::sample_buffer::SampleBuffer;
use crate::sampler::Samples;
use crate::scene::Scene;
use crate::trace::{RayCounts, Tracer};
use crate::visibility::Visibility;
use crate::window::PixelWindow;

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

/// Side of the pixel blocks whose camera rays are traced together as packets.
const BLOCK: u32 = 4;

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
/// f64 reference ([`crate::measure::reference::Reference`]).
pub fn render_with<V: Visibility>(
    scene: &Scene,
    accel: &V,
    camera: &Camera,
    options: &RenderOptions,
) -> Result<(Film, RenderStats)> {
    options.check(camera)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let threads = pool.current_num_threads();
    let tile_count = window.tile_count();
    // A shard renders only its own tiles; the rest of its film stays black.
    let mine: Vec<usize> = (0..tile_count)
        .filter(|&t| options.shard.is_none_or(|s| s.owns(t)))
        .collect();
    let bar = progress_bar(options.progress, mine.len() as u64);
    let tracer = Tracer::new(scene, accel, options.max_depth).with_seed(options.seed);
    let samples = options.samples();
    let start = Instant::now();
    let tiles: Vec<Shaded> = pool.install(|| {
        mine.par_iter()
            .map(|&tile| {
                let tile = window.tile(tile);
                let result = render_tile(&tracer, camera, &samples, &tile);
                bar.inc(1);
                result
            })
            .collect()
    });
    let time = start.elapsed();
    bar.finish_and_clear();

    let mut film = Film::new(window.width(), window.height(), options.aov);
    let mut rays = RayCounts::default();
    for tile in &tiles {
        tile.write_to(&mut film, &window);
        rays.add(&tile.rays);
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

/// Casts the camera rays of one tile into a sample buffer and shades it. Pixels go in 4x4 blocks,
/// so that consecutive rays are neighbours, which the batch query traces as packets.
fn render_tile<V: Visibility>(
    tracer: &Tracer<V>,
    camera: &Camera,
    samples: &Samples,
    tile: &PixelWindow,
) -> Shaded {
    let mut buffer = SampleBuffer::new(camera, tile.blocks(BLOCK), samples);
    tracer.accel.intersect_batch(&buffer.rays, &mut buffer.hits);
    let mut shaded = shade(tracer, &buffer, 0..buffer.pixels.len());
    shaded.rays.camera += buffer.len() as u64;
    shaded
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
