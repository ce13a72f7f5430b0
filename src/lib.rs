//! raio — an offline ray tracer: a parametric-ray core R(t) = P0 + t·V on a BVH, the lecture's
//! illumination model (ambient + Lambert + Phong, 1/(r+K) attenuation), flat/Gouraud/Phong
//! shading, hard shadows, mirror reflections and textures, from glTF 2.0 and TOML scenes.
//!
//! One pipeline: [`job::Job::prepare`] (scene, BVH, camera, options) →
//! [`film::sample_buffer::SampleBuffer`] (sample positions and camera rays) → a visibility method fills
//! its hits ([`job::render`]: the BVH; [`raster`]: the z-buffer) → [`integrator::develop::shade`] (the tracer's
//! [`integrator::Tracer::shade_sample`] per sample, averaged per pixel) → [`film::Film`]. README's
//! "How it works" lists the layers, which `tests/layers.rs` checks.
//!
//! The folders name the renderer's parts: [`geometry`] (rays, bounds, robust offsets, curved
//! shapes), [`camera`] (projections, views, stereo), [`scene`] (glTF and TOML), [`accel`] (the
//! BVH), [`light`], [`material`], [`texture`], [`sampler`], [`integrator`] (the Whitted tracer
//! and its shading), [`film`] (images, sample buffers, windows, shards, merging), [`raster`]
//! (the rasterizer), [`job`] (render set-up, the render loop, the farm plan) and [`measure`].
#![deny(unsafe_code)]

pub mod accel;
pub mod camera;
pub mod error;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod job;
pub mod light;
pub mod material;
pub mod measure;
pub mod raster;
pub mod sampler;
pub mod scene;
pub mod simd;
pub mod texture;

pub use error::{Error, Result};
