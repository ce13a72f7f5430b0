//! The per-sample hit buffer that every visibility method fills — the ray caster's camera rays,
//! the z-buffer — with, for each sample, its raster position, its camera ray and what it sees
//! (primitive, ray parameter, barycentrics). Everything after it is shared.

use glam::{DVec2, Vec2};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::geometry::ray::Ray;
use crate::sampler::{PixelRng, Samples, stratified_unit_square};
use crate::scene::Hit;

/// Buffers of at least this many samples are filled in parallel.
const PARALLEL_SAMPLES: usize = 1 << 16;
/// Pixels placed per parallel task.
const PIXEL_CHUNK: usize = 1024;

/// The stream of a pixel's generator its lens points are drawn from (the shading streams are
/// the sample indices).
const LENS_STREAM: u64 = u64::MAX;

/// No primitive: the sample sees the background.
pub const NO_PRIM: u32 = u32::MAX;

/// What each sample of a set of pixels sees. Pixel `k` of [`SampleBuffer::pixels`] owns samples
/// `k·spp .. (k + 1)·spp` of the other vectors.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleBuffer {
    /// Samples per pixel.
    pub spp: u32,
    /// The pixels (image coordinates), in buffer order.
    pub pixels: Vec<(u32, u32)>,
    /// Raster position of each sample ((0, 0) the image's top-left corner).
    pub positions: Vec<DVec2>,
    /// The camera ray through each sample.
    pub rays: Vec<Ray>,
    /// What each sample sees; `None` is the background. Filled by a visibility method.
    pub hits: Vec<Option<Hit>>,
}

impl SampleBuffer {
    /// The samples of `pixels` placed by `samples`, with their camera rays, seeing nothing yet.
    /// Through a thin lens each sample's ray leaves from its own lens point: per pixel, the
    /// lens is stratified over the pixel's samples and the strata shuffled among them, so lens
    /// and pixel positions are not correlated.
    pub fn new(camera: &Camera, pixels: Vec<(u32, u32)>, samples: &Samples) -> SampleBuffer {
        let positions = sample_positions(&pixels, samples);
        let spp = samples.spp.max(1);
        let mut buffer = SampleBuffer::with_positions(camera, pixels, spp, positions);
        if camera.lens.is_some() {
            let mut lens = Vec::with_capacity(spp as usize);
            for (k, &(x, y)) in buffer.pixels.iter().enumerate() {
                let mut rng = PixelRng::new(samples.seed, x, y).stream(LENS_STREAM);
                lens.clear();
                stratified_unit_square(&mut rng, spp, &mut lens);
                for i in (1..lens.len()).rev() {
                    lens.swap(i, rng.below(i as u32 + 1) as usize);
                }
                let first = k * spp as usize;
                for (i, u) in lens.iter().enumerate() {
                    let p = buffer.positions[first + i];
                    buffer.rays[first + i] = camera.lens_ray(p.x, p.y, *u);
                }
            }
        }
        buffer
    }

    /// The samples at `positions` (`spp` per pixel of `pixels`, in order), with their camera
    /// rays, seeing nothing yet.
    pub fn with_positions(
        camera: &Camera,
        pixels: Vec<(u32, u32)>,
        spp: u32,
        positions: Vec<DVec2>,
    ) -> SampleBuffer {
        let ray = |p: &DVec2| camera.ray(p.x, p.y);
        // A tile's or a row's buffer is made inside a parallel task; a whole image's in parallel.
        let rays = if positions.len() < PARALLEL_SAMPLES {
            positions.iter().map(ray).collect()
        } else {
            positions.par_iter().map(ray).collect()
        };
        SampleBuffer {
            spp,
            pixels,
            hits: vec![None; positions.len()],
            positions,
            rays,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when the buffer holds no sample.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The primitive sample `i` sees, [`NO_PRIM`] for the background.
    pub fn prim(&self, i: usize) -> u32 {
        self.hits[i].map_or(NO_PRIM, |h| h.prim)
    }

    /// The distance along the camera ray to what sample `i` sees, +∞ for the background.
    pub fn depth(&self, i: usize) -> f32 {
        self.hits[i].map_or(f32::INFINITY, |h| h.t * self.rays[i].dir.length())
    }

    /// The barycentric weights of the hit of sample `i` (zero for the background).
    pub fn bary(&self, i: usize) -> [f32; 3] {
        self.hits[i].map_or([0.0; 3], |h| h.bary)
    }
}

/// The raster positions of the samples of `pixels` placed by `samples`, pixel by pixel.
pub fn sample_positions(pixels: &[(u32, u32)], samples: &Samples) -> Vec<DVec2> {
    let spp = samples.spp.max(1) as usize;
    let place = |pixels: &[(u32, u32)]| {
        let mut positions = Vec::with_capacity(pixels.len() * spp);
        let mut offsets: Vec<Vec2> = Vec::with_capacity(spp);
        for &pixel in pixels {
            samples.place(pixel, &mut offsets, &mut positions);
        }
        positions
    };
    if pixels.len() * spp < PARALLEL_SAMPLES {
        place(pixels)
    } else {
        pixels
            .par_chunks(PIXEL_CHUNK)
            .flat_map_iter(place)
            .collect()
    }
}
