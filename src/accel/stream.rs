//! Many independent rays traced interleaved: a few single-ray traversals advance in turn, one
//! node or leaf each, so the cache misses of one overlap the work of the others. Incoherent rays
//! spend most of their time waiting for memory; this keeps several fetches in flight.

use super::traverse::{RayQuery, Walk, walk};
use super::wide::{Bvh, EMPTY};
use crate::simd::{Kernel, Kernels};

/// Traversals in flight at once.
const IN_FLIGHT: usize = 16;

/// The answer of each query, `out[i]` for `queries[i]`, traversed as `W` (closest hit or any
/// hit, in a tree of any width), with `kernels`. All queries must have dominant axis `KZ`.
pub fn stream<W: Walk, const KZ: usize>(
    kernels: Kernels,
    bvh: &Bvh<W::Node>,
    queries: &[RayQuery],
    out: &mut [W::Answer],
) {
    kernels.run(Interleave::<W, KZ> {
        kernels,
        bvh,
        queries,
        out,
    });
}

/// [`stream`] for queries of dominant axis `kz`.
pub fn by_axis<W: Walk>(
    kernels: Kernels,
    bvh: &Bvh<W::Node>,
    kz: usize,
    queries: &[RayQuery],
    out: &mut [W::Answer],
) {
    match kz {
        0 => stream::<W, 0>(kernels, bvh, queries, out),
        1 => stream::<W, 1>(kernels, bvh, queries, out),
        _ => stream::<W, 2>(kernels, bvh, queries, out),
    }
}

/// The loop of `stream` (a few traversals advanced in turn), as work compiled for the kernels'
/// instruction set.
struct Interleave<'a, W: Walk, const KZ: usize> {
    kernels: Kernels,
    bvh: &'a Bvh<W::Node>,
    queries: &'a [RayQuery],
    out: &'a mut [W::Answer],
}

impl<W: Walk, const KZ: usize> Kernel for Interleave<'_, W, KZ> {
    type Output = ();

    #[inline(always)]
    fn run(self) {
        let Interleave {
            kernels,
            bvh,
            queries,
            out,
        } = self;
        if bvh.root == EMPTY {
            out.fill(W::new().answer());
            return;
        }
        if queries.len() < IN_FLIGHT {
            // Too few rays to interleave: setting up every lane would cost more than the walks
            // it overlaps, so one state walks them one after another.
            let mut state = W::new();
            for (query, answer) in queries.iter().zip(out.iter_mut()) {
                *answer = walk::<W, KZ>(&mut state, kernels, bvh, query);
            }
            return;
        }
        // Each lane: its walk, its ray's index and the ray itself.
        let mut lanes: [(W, usize, &RayQuery); IN_FLIGHT] =
            std::array::from_fn(|_| (W::new(), 0, &queries[0]));
        let mut next = 0;
        let mut sink = 0;
        let mut active = 0;
        for (state, ray, query) in &mut lanes {
            if next < queries.len() {
                *query = &queries[next];
                state.restart(bvh, query);
                *ray = next;
                next += 1;
                active += 1;
            }
        }
        while active > 0 {
            for (state, ray, query) in &mut lanes {
                if state.is_done() {
                    continue;
                }
                state.step::<KZ>(kernels, bvh, query);
                sink ^= bvh.fetch(kernels, state.current());
                if state.is_done() {
                    out[*ray] = state.answer();
                    if next < queries.len() {
                        *query = &queries[next];
                        state.restart(bvh, query);
                        *ray = next;
                        next += 1;
                    } else {
                        active -= 1;
                    }
                }
            }
        }
        std::hint::black_box(sink);
    }
}
