//! The one shading pass: every sample of a [`SampleBuffer`] shaded by the tracer (whichever
//! visibility method filled it), each pixel's samples averaged (the filter is in where the samples
//! were placed, each weighs 1), and the pixels written to the film's colour, depth and normal
//! layers.

use std::ops::Range;

use glam::Vec3;

use crate::film::sample_buffer::SampleBuffer;
use crate::film::window::PixelWindow;
use crate::film::{Film, FilmPixel};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Tracer};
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
    for k in range.clone() {
        let mut color = Vec3::ZERO;
        let mut depth_sum = 0.0f32;
        let mut depth_hits = 0u32;
        let mut normal = Vec3::ZERO;
        for (index, s) in (k * spp..(k + 1) * spp).enumerate() {
            let id = SampleId {
                pixel: buffer.pixels[k],
                index: index as u32,
                count: buffer.spp,
            };
            let hit = buffer.hits[s].as_ref();
            let differential =
                hit.and_then(|_| tracer.sample_differential(buffer.positions[s], buffer.spp));
            let ray = &buffer.rays[s];
            let sample = tracer.shade_sample(ray, differential, hit, id, &mut rays);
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
