//! Measurement: the f64 brute-force reference, f32-against-f64 precision, ray-casting
//! benchmarks on ray files, image error (RMSE, FLIP, PSNR) and the speed-against-error sweeps of
//! `raio bench error` (the path integrator's in [`path_sweep`]) with their plot.

pub mod benchmark;
pub mod compare;
pub mod error_sweep;
pub mod image_metrics;
pub mod path_sweep;
pub mod plot;
pub mod precision;
pub mod reference;
