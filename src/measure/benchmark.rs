//! Ray casting on given rays, for `raio bench rays` and the criterion benches: the ray-file format
//! of `../shared/peers/dump_rays.py` and timed closest-hit / any-hit passes over a thread pool.

use std::path::Path;
use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;

use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::ray::Ray;

/// Reads a ray file: little-endian `u32 n`, then `f32 origins[n·3]`, then `f32 directions[n·3]`.
pub fn read_ray_file(path: &Path) -> Result<Vec<Ray>> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
    parse_rays(&bytes).map_err(|m| Error::file(path, m))
}

/// Parses the bytes of a ray file.
pub fn parse_rays(bytes: &[u8]) -> std::result::Result<Vec<Ray>, String> {
    let header: [u8; 4] = bytes
        .get(..4)
        .and_then(|h| h.try_into().ok())
        .ok_or("shorter than its 4-byte ray count")?;
    let n = u32::from_le_bytes(header) as usize;
    let expected = 4 + n * 24;
    if bytes.len() != expected {
        return Err(format!(
            "holds {} bytes, but {n} rays need {expected} (u32 count, then 3 f32 origins and 3 f32 directions per ray)",
            bytes.len()
        ));
    }
    let floats: Vec<f32> = bytes[4..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let (origins, dirs) = floats.split_at(n * 3);
    let rays: Vec<Ray> = origins
        .chunks_exact(3)
        .zip(dirs.chunks_exact(3))
        .map(|(o, d)| Ray::new(Vec3::from_slice(o), Vec3::from_slice(d)))
        .collect();
    if let Some(i) = rays.iter().position(|r| !r.is_valid()) {
        return Err(format!(
            "ray {i} has a non-finite or zero origin or direction"
        ));
    }
    Ok(rays)
}

/// What a query answers per ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Query {
    /// The closest hit (`Accel::intersect`).
    Closest,
    /// Whether anything is hit (`Accel::occluded`, as shadow rays ask).
    Any,
}

/// One timed pass over all the rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pass {
    /// Rays that hit something.
    pub hits: u64,
    /// Wall time of the pass.
    pub time: Duration,
}

/// Casts every ray once on `pool`, in chunks of 4096 consecutive rays (so coherent rays stay
/// together on one thread) through the batch queries, and counts the hits.
pub fn cast(accel: &Accel, rays: &[Ray], query: Query, pool: &rayon::ThreadPool) -> Pass {
    let start = Instant::now();
    let hits = pool.install(|| {
        rays.par_chunks(4096)
            .map(|chunk| match query {
                Query::Closest => {
                    let mut hits = vec![None; chunk.len()];
                    accel.intersect_batch(chunk, &mut hits);
                    hits.iter().filter(|h| h.is_some()).count() as u64
                }
                Query::Any => {
                    let mut blocked = vec![false; chunk.len()];
                    accel.occluded_batch(chunk, &mut blocked);
                    blocked.iter().filter(|&&b| b).count() as u64
                }
            })
            .sum()
    });
    Pass {
        hits,
        time: start.elapsed(),
    }
}

/// The median of some durations (the lower middle one for an even count).
pub fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times
        .get(times.len().saturating_sub(1) / 2)
        .copied()
        .unwrap_or_default()
}

/// The process's peak resident memory so far, in MiB (Linux's `VmHWM`); `None` where the
/// system does not report it.
pub fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
