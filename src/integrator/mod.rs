//! Integrators: what light a camera sample carries. The Whitted tracer ([`whitted::Tracer`]) finds
//! the closest hit through a [`visibility::Visibility`], builds its [`surface::SurfacePoint`],
//! shades it locally ([`shade`]) and follows mirror, glass and glossy rays; [`develop`] runs it
//! over every sample of a buffer.

pub mod develop;
pub mod shade;
pub mod surface;
pub mod visibility;
pub mod whitted;
