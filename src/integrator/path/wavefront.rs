//! Rays in flight: the paths of many camera samples advanced together, a vertex each in turn,
//! so that each round's shadow rays and closest-hit rays are traced as batches (interleaved by
//! the BVH: the memory waits and branch stalls of one ray overlap the work of the others)
//! instead of one path at a time. Every path draws the same numbers and meets the same surfaces
//! in the same order as alone, so the bytes of a render do not depend on the choice.

use crate::geometry::ray::Ray;
use crate::integrator::path::{PathMode, PathState};
use crate::integrator::visibility::Visibility;
use crate::integrator::{RayCounts, Sample, Tracer};
use crate::sampler::{PathSampler, SampleId};
use crate::scene::Hit;

/// Paths in flight at once: on the 1M-triangle knot 1,024 gave 0.83× the time of one path at a
/// time, 256 gave 0.88×.
const IN_FLIGHT: usize = 1024;

/// One path in flight: its state, its numbers, its first vertex and where its sample goes.
struct Flight {
    state: PathState,
    sampler: PathSampler,
    first: Option<(f32, glam::Vec3)>,
    slot: usize,
    more: bool,
}

impl<V: Visibility> Tracer<'_, V> {
    /// The camera samples `(ray, first hit, id)` traced as paths in flight together, in path
    /// mode `mode`: the same samples [`Tracer::shade_sample`] gives one by one.
    pub(crate) fn path_samples(
        &self,
        samples: &[(Ray, Option<Hit>, SampleId)],
        mode: &PathMode,
        counts: &mut RayCounts,
    ) -> Vec<Sample> {
        samples
            .chunks(IN_FLIGHT)
            .flat_map(|c| self.paths_in_flight(c, mode, counts))
            .collect()
    }

    /// [`Tracer::path_samples`] for one batch, all in flight at once.
    fn paths_in_flight(
        &self,
        samples: &[(Ray, Option<Hit>, SampleId)],
        mode: &PathMode,
        counts: &mut RayCounts,
    ) -> Vec<Sample> {
        let mut out = vec![
            Sample {
                color: glam::Vec3::ZERO,
                depth: f32::INFINITY,
                normal: glam::Vec3::ZERO,
            };
            samples.len()
        ];
        let mut flights = Vec::with_capacity(samples.len());
        for (slot, (ray, hit, id)) in samples.iter().enumerate() {
            match hit {
                None => out[slot].color = self.escaped(ray),
                Some(hit) => flights.push(Flight {
                    state: PathState::new(ray, hit),
                    sampler: PathSampler::new(mode.sampler, self.seed, *id),
                    first: None,
                    slot,
                    more: true,
                }),
            }
        }
        let mut rays = Vec::new();
        while !flights.is_empty() {
            for f in &mut flights {
                f.more = self.path_step(&mut f.state, mode, &mut f.sampler, counts, &mut f.first);
            }
            self.trace_shadows(&mut flights, &mut rays);
            flights.retain(|f| {
                if !f.more {
                    out[f.slot] = f.state.sample(f.first);
                }
                f.more
            });
            self.trace_next(&mut flights, &mut rays);
        }
        out
    }

    /// Traces the shadow rays the paths wait on, as one batch, and adds what arrives.
    fn trace_shadows(&self, flights: &mut [Flight], rays: &mut Vec<Ray>) {
        rays.clear();
        rays.extend(flights.iter().filter_map(|f| f.state.shadow.map(|q| q.ray)));
        let mut blocked = vec![false; rays.len()];
        self.accel.occluded_batch(rays, &mut blocked);
        let mut answers = blocked.into_iter();
        for f in flights.iter_mut() {
            if let Some(query) = f.state.shadow.take() {
                let blocked = answers.next().unwrap_or(true);
                f.state.color += query.light(blocked);
            }
        }
    }

    /// Traces the rays of the paths that go on, as one batch.
    fn trace_next(&self, flights: &mut [Flight], rays: &mut Vec<Ray>) {
        rays.clear();
        rays.extend(
            flights
                .iter()
                .filter(|f| f.state.needs_hit)
                .map(|f| f.state.ray),
        );
        let mut hits = vec![None; rays.len()];
        self.accel.intersect_batch(rays, &mut hits);
        let mut answers = hits.into_iter();
        for f in flights.iter_mut().filter(|f| f.state.needs_hit) {
            f.state.hit = answers.next().flatten();
            f.state.needs_hit = false;
        }
    }
}
