//! Many independent rays traced interleaved: a few single-ray traversals advance in turn, one
//! node or leaf each, so the cache misses of one overlap the work of the others. Incoherent rays
//! spend most of their time waiting for memory; this keeps several fetches in flight.

use super::Hit;
use super::traverse::{Any, Closest, NO_HIT, RayQuery};
use super::wide::{Bvh4, EMPTY};

/// Traversals in flight at once.
const IN_FLIGHT: usize = 8;

/// The closest hit of each query; `out[i]` is written for `queries[i]` (prim `u32::MAX` when
/// nothing is hit). All queries must have dominant axis `KZ`.
pub fn closest_stream<const KZ: usize>(bvh: &Bvh4, queries: &[RayQuery], out: &mut [Hit]) {
    if bvh.root == EMPTY {
        out.fill(NO_HIT);
        return;
    }
    let mut lanes: [(Closest, usize); IN_FLIGHT] = std::array::from_fn(|_| (Closest::new(), 0));
    let mut next = 0;
    let mut sink = 0;
    let mut active = 0;
    for (state, ray) in &mut lanes {
        if next < queries.len() {
            state.restart(bvh);
            *ray = next;
            next += 1;
            active += 1;
        }
    }
    while active > 0 {
        for (state, ray) in &mut lanes {
            if state.is_done() {
                continue;
            }
            state.step::<KZ>(bvh, &queries[*ray]);
            sink ^= bvh.touch(state.current());
            if state.is_done() {
                out[*ray] = state.best;
                if next < queries.len() {
                    state.restart(bvh);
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

/// Whether each query hits anything; `out[i]` is written for `queries[i]`. All queries must
/// have dominant axis `KZ`.
pub fn any_stream<const KZ: usize>(bvh: &Bvh4, queries: &[RayQuery], out: &mut [bool]) {
    if bvh.root == EMPTY {
        out.fill(false);
        return;
    }
    let mut lanes: [(Any, usize); IN_FLIGHT] = std::array::from_fn(|_| (Any::new(), 0));
    let mut next = 0;
    let mut sink = 0;
    let mut active = 0;
    for (state, ray) in &mut lanes {
        if next < queries.len() {
            state.restart(bvh);
            *ray = next;
            next += 1;
            active += 1;
        }
    }
    while active > 0 {
        for (state, ray) in &mut lanes {
            if state.is_done() {
                continue;
            }
            state.step::<KZ>(bvh, &queries[*ray]);
            sink ^= bvh.touch(state.current());
            if state.is_done() {
                out[*ray] = state.hit;
                if next < queries.len() {
                    state.restart(bvh);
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
