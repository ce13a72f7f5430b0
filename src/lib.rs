//! raio — an offline ray tracer: a parametric-ray core R(t) = P0 + t·V on a BVH, the lecture's
//! illumination model (ambient + Lambert + Phong, 1/(r+K) attenuation), flat/Gouraud/Phong
//! shading, hard shadows, mirror reflections and textures, from glTF 2.0 and TOML scenes.
//!
//! One pipeline: [`job::Job::prepare`] (scene, BVH, camera, options) →
//! [`sample_buffer::SampleBuffer`] (sample positions and camera rays) → a visibility method fills
//! its hits ([`render`]: the BVH; [`raster`]: the z-buffer) → [`develop::shade`] (the tracer's
//! [`trace::Tracer::shade_sample`] per sample, averaged per pixel) → [`film::Film`]. README's
//! "How it works" lists the layers, which `tests/layers.rs` checks.
#![deny(unsafe_code)]

pub mod accel;
pub mod area_light;
pub mod atomic_write;
pub mod bounds;
pub mod brdf;
pub mod camera;
pub mod compare;
pub mod curved;
pub mod develop;
pub mod dielectric;
pub mod differential;
pub mod environment;
pub mod error;
pub mod farm;
pub mod film;
pub mod footprint;
pub mod glossy;
pub mod job;
pub mod light;
pub mod limits;
pub mod material;
pub mod material_textures;
pub mod measure;
pub mod merge;
pub mod mipmap;
pub mod options;
pub mod projection;
pub mod quartic;
pub mod raster;
pub mod ray;
pub mod render;
pub mod robust;
pub mod sample_buffer;
pub mod sampler;
pub mod scene;
pub mod shade;
pub mod shard;
pub mod simd;
pub mod stereo;
pub mod surface;
pub mod tessellate;
pub mod texture;
pub mod trace;
pub mod view;
pub mod visibility;
pub mod window;
pub mod wireframe;

pub use error::{Error, Result};
