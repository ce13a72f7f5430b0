//! The render loop: the image is cut into tiles that rayon renders in parallel, every pixel's
//! samples come from the seeded sampler, and tiles are assembled in a fixed order, so the output
//! does not depend on the thread count. With adaptive anti-aliasing every pixel centre is traced
//! first and only the pixels that differ from a neighbour get their full sample set.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use glam::Vec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::error::Result;
use crate::film::Film;
use crate::film::sample_buffer::SampleBuffer;
use crate::film::window::PixelWindow;
use crate::integrator::develop::{Shaded, shade};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Tracer};
use crate::job::options::RenderOptions;
use crate::sampler::Samples;
use crate::scene::Scene;

/// What a render cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Rays cast, by kind.
    pub rays: RayCounts,
    /// Wall time of the render loop (not the scene load or BVH build).
    pub time: Duration,
    /// Threads used.
    pub threads: usize,
    /// With adaptive anti-aliasing, how many pixels got their full sample set.
    pub refined: Option<u64>,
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
    let tracer = options.tracer(scene, accel, camera);
    let samples = options.samples();
    let start = Instant::now();
    let (tiles, rays, refined) = match options.adaptive {
        None => {
            let bar = progress_bar(options.progress, mine.len() as u64);
            let tiles: Vec<Shaded> = pool.install(|| {
                mine.par_iter()
                    .map(|&tile| {
                        let pixels = window.tile(tile).blocks(BLOCK);
                        let result = render_pixels(&tracer, camera, &samples, pixels);
                        bar.inc(1);
                        result
                    })
                    .collect()
            });
            bar.finish_and_clear();
            let mut rays = RayCounts::default();
            for tile in &tiles {
                rays.add(&tile.rays);
            }
            (tiles, rays, None)
        }
        Some(threshold) => {
            let bar = progress_bar(options.progress, 2 * mine.len() as u64);
            let adaptive = Adaptive {
                tracer: &tracer,
                camera,
                samples,
                window,
                threshold,
            };
            let (tiles, rays, refined) = pool.install(|| adaptive.render(&mine, &bar));
            bar.finish_and_clear();
            (tiles, rays, Some(refined))
        }
    };
    let time = start.elapsed();

    let mut film = Film::new(window.width(), window.height(), options.aov);
    for tile in &tiles {
        tile.write_to(&mut film, &window);
    }
    Ok((
        film,
        RenderStats {
            rays,
            time,
            threads,
            refined,
        },
    ))
}

/// Casts the camera rays of `pixels` (a tile's, in [`BLOCK`]-sided blocks, so that consecutive
/// rays are neighbours, which the batch query traces as packets) into a sample buffer and shades
/// it.
fn render_pixels<V: Visibility>(
    tracer: &Tracer<V>,
    camera: &Camera,
    samples: &Samples,
    pixels: Vec<(u32, u32)>,
) -> Shaded {
    let mut buffer = SampleBuffer::new(camera, pixels, samples);
    tracer.accel.intersect_batch(&buffer.rays, &mut buffer.hits);
    let mut shaded = shade(tracer, &buffer, 0..buffer.pixels.len());
    shaded.rays.camera += buffer.len() as u64;
    shaded
}

/// Adaptive anti-aliasing, POV-Ray's `+AM1`: pass 1 traces one sample at the centre of every
/// pixel the render owns, and of the pixels just outside its tiles that they are compared with;
/// pass 2 gives the full sample set to each owned pixel whose pass-1 colour differs from one of
/// its four neighbours' (in the whole image, crop window or not) by more than the threshold.
/// Every pass-1 value depends only on its pixel, so which pixels are refined does not depend on
/// the tiles, the shard or the thread count.
struct Adaptive<'a, V: Visibility> {
    tracer: &'a Tracer<'a, V>,
    camera: &'a Camera,
    samples: Samples,
    window: PixelWindow,
    threshold: f32,
}

impl<V: Visibility> Adaptive<'_, V> {
    /// The owned tiles `mine`, rendered: their shaded pixels, every ray cast, and how many
    /// pixels were refined.
    fn render(&self, mine: &[usize], bar: &ProgressBar) -> (Vec<Shaded>, RayCounts, u64) {
        let window = self.window;
        let mut owned = vec![false; window.tile_count()];
        for &tile in mine {
            owned[tile] = true;
        }
        let owner = |(x, y): (u32, u32)| {
            (window.contains(x, y) && owned[window.tile_of(x, y)]).then(|| window.tile_of(x, y))
        };
        let centres = Samples {
            spp: 1,
            ..self.samples
        };
        // Pass 1: each owned tile's pixels, then the pixels around it that no owned tile holds
        // and whose first owned neighbour (by tile index) it is, so that each is traced once.
        let first: Vec<(usize, Shaded)> = mine
            .par_iter()
            .map(|&tile| {
                let area = window.tile(tile);
                let mut pixels = area.blocks(BLOCK);
                let own = pixels.len();
                pixels.extend(self.ring(&area).filter(|&p| {
                    owner(p).is_none() && self.neighbours(p).filter_map(owner).min() == Some(tile)
                }));
                let shaded = render_pixels(self.tracer, self.camera, &centres, pixels);
                bar.inc(1);
                (own, shaded)
            })
            .collect();
        // The pass-1 colours, over the window grown by one pixel (inside the image).
        let grid = self.grown();
        let mut colours = vec![Vec3::ZERO; grid.pixel_count()];
        let at = |(x, y): (u32, u32)| {
            (y - grid.y0) as usize * grid.width() as usize + (x - grid.x0) as usize
        };
        for (_, shaded) in &first {
            for (&p, value) in shaded.pixels.iter().zip(&shaded.values) {
                colours[at(p)] = value.color;
            }
        }
        let refine = |p: (u32, u32)| {
            self.threshold <= 0.0
                || self
                    .neighbours(p)
                    .any(|q| differs(colours[at(p)], colours[at(q)], self.threshold))
        };
        // Pass 2: the refined pixels of each tile with every sample.
        let tiles: Vec<(Shaded, u64)> = first
            .into_par_iter()
            .map(|(own, mut shaded)| {
                shaded.pixels.truncate(own);
                shaded.values.truncate(own);
                let chosen: Vec<usize> = (0..own).filter(|&k| refine(shaded.pixels[k])).collect();
                let pixels = chosen.iter().map(|&k| shaded.pixels[k]).collect();
                let fine = render_pixels(self.tracer, self.camera, &self.samples, pixels);
                for (&k, value) in chosen.iter().zip(fine.values) {
                    shaded.values[k] = value;
                }
                shaded.rays.add(&fine.rays);
                bar.inc(1);
                (shaded, chosen.len() as u64)
            })
            .collect();
        let mut rays = RayCounts::default();
        let mut refined = 0;
        for (shaded, count) in &tiles {
            rays.add(&shaded.rays);
            refined += count;
        }
        (tiles.into_iter().map(|(s, _)| s).collect(), rays, refined)
    }

    /// The window grown by one pixel on each side, inside the image.
    fn grown(&self) -> PixelWindow {
        let w = self.window;
        PixelWindow {
            x0: w.x0.saturating_sub(1),
            x1: (w.x1 + 1).min(self.camera.width),
            y0: w.y0.saturating_sub(1),
            y1: (w.y1 + 1).min(self.camera.height),
        }
    }

    /// The 4-neighbours of pixel `p` inside the image.
    fn neighbours(&self, (x, y): (u32, u32)) -> impl Iterator<Item = (u32, u32)> {
        let (w, h) = (self.camera.width, self.camera.height);
        [
            (x > 0).then(|| (x - 1, y)),
            (x + 1 < w).then_some((x + 1, y)),
            (y > 0).then(|| (x, y - 1)),
            (y + 1 < h).then_some((x, y + 1)),
        ]
        .into_iter()
        .flatten()
    }

    /// The pixels outside `tile` that are 4-neighbours of its pixels, inside the image.
    fn ring(&self, tile: &PixelWindow) -> impl Iterator<Item = (u32, u32)> {
        let (w, h) = (self.camera.width, self.camera.height);
        let t = *tile;
        let above = (tile.y0 > 0).then(|| tile.y0 - 1);
        let below = (tile.y1 < h).then_some(tile.y1);
        let left = (tile.x0 > 0).then(|| tile.x0 - 1);
        let right = (tile.x1 < w).then_some(tile.x1);
        let rows = [above, below]
            .into_iter()
            .flatten()
            .flat_map(move |y| (t.x0..t.x1).map(move |x| (x, y)));
        let columns = [left, right]
            .into_iter()
            .flatten()
            .flat_map(move |x| (t.y0..t.y1).map(move |y| (x, y)));
        rows.chain(columns)
    }
}

/// POV-Ray's anti-aliasing test: |Δr| + |Δg| + |Δb| of the two colours clamped to [0, 1]
/// exceeds the threshold.
fn differs(a: Vec3, b: Vec3, threshold: f32) -> bool {
    let d = (a.clamp(Vec3::ZERO, Vec3::ONE) - b.clamp(Vec3::ZERO, Vec3::ONE)).abs();
    d.x + d.y + d.z > threshold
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
