//! Ray casting on given rays, for `raio bench rays` and the criterion benches: the ray-file format
//! of `../shared/peers/dump_rays.py` and timed closest-hit / any-hit passes over a thread pool.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use glam::Vec3;

use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::geometry::ray::Ray;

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

/// Rays a worker takes at a time: consecutive rays, so coherent rays stay together, and an
/// image's rows come in runs of several bands of four (17 rows of 1920 pixels: four whole bands,
/// whatever row a chunk starts in).
pub const CHUNK: usize = 32768;

/// Casts every ray once on `pool` and counts the hits: closest hits through
/// [`Accel::intersect_stream`] (camera rays given row by row are traced in 4 × 4 packets), any
/// hits through [`Accel::occluded_batch`]. Each worker takes the next chunk of [`CHUNK`]
/// consecutive rays in file order (the peers' Embree benchmark schedules its threads the same
/// way), so at any moment the threads work on neighbouring rays and share the tree nodes they
/// touch in the last-level cache, where splitting the file into halves would give each thread a
/// working set of its own.
pub fn cast(accel: &Accel, rays: &[Ray], query: Query, pool: &rayon::ThreadPool) -> Pass {
    let start = Instant::now();
    let next = AtomicUsize::new(0);
    let hits: u64 = pool
        .broadcast(|_| {
            let mut hits = 0;
            let mut closest = Vec::with_capacity(CHUNK);
            let mut blocked = Vec::with_capacity(CHUNK);
            loop {
                let first = next.fetch_add(CHUNK, Ordering::Relaxed);
                if first >= rays.len() {
                    break hits;
                }
                let chunk = &rays[first..rays.len().min(first + CHUNK)];
                hits += match query {
                    Query::Closest => {
                        closest.clear();
                        closest.resize(chunk.len(), None);
                        accel.intersect_stream(chunk, &mut closest);
                        closest.iter().filter(|h| h.is_some()).count() as u64
                    }
                    Query::Any => {
                        blocked.clear();
                        blocked.resize(chunk.len(), false);
                        accel.occluded_batch(chunk, &mut blocked);
                        blocked.iter().filter(|&&b| b).count() as u64
                    }
                };
            }
        })
        .into_iter()
        .sum();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::BuildPreset;

    /// A grid of 100 columns of rays down −Z over [−2, 2] × [−1, 1], through the 2 × 2 quad at
    /// z = 0: two full chunks and a short one, every chunk with hits; the 50 columns inside the
    /// quad hit (no ray passes near an edge).
    #[test]
    fn every_chunk_is_cast_once_on_any_thread_count() {
        let scene = crate::scene::toml::parse(
            "[[mesh]]\nshape = \"quad\"\nscale = 2.0\n",
            Path::new("quad.toml"),
        )
        .unwrap();
        let accel = Accel::build(&scene, BuildPreset::default());
        let rows = 2 * CHUNK / 100 + 11;
        let (step_x, step_y) = (4.0 / 100.0, 2.0 / rows as f32);
        let rays: Vec<Ray> = (0..100 * rows)
            .map(|k| {
                let (i, j) = ((k % 100) as f32, (k / 100) as f32);
                let origin = Vec3::new(-2.0 + (i + 0.5) * step_x, -1.0 + (j + 0.5) * step_y, 5.0);
                Ray::new(origin, Vec3::NEG_Z)
            })
            .collect();
        assert!(rays.len() > 2 * CHUNK && !rays.len().is_multiple_of(CHUNK));
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for (query, name) in [(Query::Closest, "closest"), (Query::Any, "any")] {
                let pass = cast(&accel, &rays, query, &pool);
                assert_eq!(
                    pass.hits,
                    50 * rows as u64,
                    "{name} hits on {threads} threads"
                );
            }
        }
    }
}
