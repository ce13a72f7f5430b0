//! The one shading pass: every sample of a [`SampleBuffer`] shaded by the tracer (whichever
//! visibility method filled it), each pixel's samples averaged (the filter is in where the samples
//! were placed, each weighs 1), and the pixels written to the film's colour, depth and normal
//! layers. In path mode, where the tree is larger than the caches, the samples' paths are traced
//! in flight together ([`crate::integrator::path::wavefront`]), to the same bytes.

use std::ops::Range;

use glam::Vec3;

use crate::film::sample_buffer::SampleBuffer;
use crate::film::window::PixelWindow;
use crate::film::{Film, FilmPixel};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Sample, Tracer};
use crate::sampler::SampleId;

/// Shaded pixels of a buffer, ready for the film.
#[derive(Clone, Debug, PartialEq)]
pub struct Shaded {
    /// The pixels (image coordinates).
    pub pixels: Vec<(u32, u32)>,
    /// Their values, in the same order.
    pub values: Vec<FilmPixel>,
    /// Shadow and reflection rays cast while shading.
    pub rays: RayCounts,
}

impl Shaded {
    /// Writes the pixels into `film`, which holds `window` of the image.
    pub fn write_to(&self, film: &mut Film, window: &PixelWindow) {
        for (&(x, y), value) in self.pixels.iter().zip(&self.values) {
            film.set(x - window.x0, y - window.y0, value);
        }
    }
}

/// Whether path mode traces its paths in flight together: where the tree is too large for the
/// caches, unless `RAIO_PATH_STREAMS` says `on` or `off` (for measuring; the bytes are the same).
fn streams<V: Visibility>(tracer: &Tracer<V>) -> bool {
    match std::env::var("RAIO_PATH_STREAMS").as_deref() {
        Ok("on") => true,
        Ok("off") => false,
        _ => tracer.accel.prefers_batches(),
    }
}

/// Shades pixels `range` of `buffer` (indices into [`SampleBuffer::pixels`]).
pub fn shade<V: Visibility>(
    tracer: &Tracer<V>,
    buffer: &SampleBuffer,
    range: Range<usize>,
) -> Shaded {
    let spp = buffer.spp as usize;
    let inv_spp = 1.0 / buffer.spp as f32;
    let mut rays = RayCounts::default();
    let mut values = Vec::with_capacity(range.len());
    let id = |s: usize| SampleId {
        pixel: buffer.pixels[s / spp],
        index: (s % spp) as u32,
        count: buffer.spp,
    };
    let samples = range.start * spp..range.end * spp;
    let in_flight: Option<Vec<Sample>> =
        tracer
            .path
            .as_ref()
            .filter(|_| streams(tracer))
            .map(|mode| {
                let inputs: Vec<_> = samples
                    .clone()
                    .map(|s| (buffer.rays[s], buffer.hits[s], id(s)))
                    .collect();
                tracer.path_samples(&inputs, mode, &mut rays)
            });
    for k in range.clone() {
        let mut color = Vec3::ZERO;
        let mut depth_sum = 0.0f32;
        let mut depth_hits = 0u32;
        let mut normal = Vec3::ZERO;
        for s in k * spp..(k + 1) * spp {
            let sample = match &in_flight {
                Some(done) => done[s - samples.start],
                None => {
                    let hit = buffer.hits[s].as_ref();
                    let differential = hit
                        .and_then(|_| tracer.sample_differential(buffer.positions[s], buffer.spp));
                    tracer.shade_sample(&buffer.rays[s], differential, hit, id(s), &mut rays)
                }
            };
            color += sample.color;
            if sample.depth.is_finite() {
                depth_sum += sample.depth;
                depth_hits += 1;
                normal += sample.normal;
            }
        }
        values.push(FilmPixel {
            color: color * inv_spp,
            depth: if depth_hits > 0 {
                depth_sum / depth_hits as f32
            } else {
                f32::INFINITY
            },
            normal: normal.normalize_or_zero(),
        });
    }
    Shaded {
        pixels: buffer.pixels[range].to_vec(),
        values,
        rays,
    }
}
