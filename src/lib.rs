//! raio — an offline ray tracer: a parametric-ray core R(t) = P0 + t·V on a BVH, the lecture's
//! illumination model (ambient + Lambert + Phong, 1/(r+K) attenuation), flat/Gouraud/Phong
//! shading, hard shadows, mirror reflections and textures, from glTF 2.0 and TOML scenes.
//!
//! How a ray flows: [`scene::Scene::load`] → [`accel::Accel::build`] → [`camera::Camera::ray`] →
//! [`accel::Accel::intersect`] → [`surface::SurfacePoint`] → [`shade`] → [`trace`] → [`film`].
#![forbid(unsafe_code)]

pub mod accel;
pub mod benchmark;
pub mod camera;
pub mod compare;
pub mod error;
pub mod film;
pub mod image_metrics;
pub mod light;
pub mod material;
pub mod precision;
pub mod projection;
pub mod raster;
pub mod ray;
pub mod reference;
pub mod render;
pub mod robust;
pub mod sampler;
pub mod scene;
pub mod shade;
pub mod surface;
pub mod tessellate;
pub mod texture;
pub mod trace;
pub mod view;
pub mod visibility;
pub mod wireframe;

pub use error::{Error, Result};
