//! Morton codes and the radix sort that orders them, for PLOC's first step (the leaves in
//! Morton order, `ploc.rs`): each axis of a box centre's cell spread out by `spread` to be
//! interleaved, and the keys sorted by `radix_sort` (one parallel split on the top digit, then
//! least significant digit first within each bucket).

use rayon::prelude::*;

/// Bits per radix-sort digit.
const DIGIT: u32 = 11;

/// Sorts `keys` (distinct, in increasing order of their bits below `low`, with no bits from
/// `high` up) by bits `low..high`, keeping that order among equal ones: the same order as
/// sorting by the whole key. One pass on the top digit splits the keys into buckets, then each
/// bucket is sorted by the rest, least significant digit first, the buckets in parallel.
pub(super) fn radix_sort(keys: &mut [u64], low: u32, high: u32) {
    let top = high.saturating_sub(DIGIT).max(low);
    let digit = |k: u64, shift: u32| (k >> shift) as usize & ((1 << DIGIT) - 1);
    let mut starts = vec![0usize; (1 << DIGIT) + 1];
    for &k in keys.iter() {
        starts[digit(k, top) + 1] += 1;
    }
    for d in 1..starts.len() {
        starts[d] += starts[d - 1];
    }
    let mut scratch = vec![0u64; keys.len()];
    let mut next = starts.clone();
    for &k in keys.iter() {
        let d = digit(k, top);
        scratch[next[d]] = k;
        next[d] += 1;
    }
    // Each bucket's keys are now in `scratch`, and its range of `keys` is free to work in.
    let mut buckets = Vec::with_capacity(1 << DIGIT);
    let (mut rest_keys, mut rest_scratch) = (&mut keys[..], &mut scratch[..]);
    for w in starts.windows(2) {
        let len = w[1] - w[0];
        let (a, b) = std::mem::take(&mut rest_keys).split_at_mut(len);
        let (c, d) = std::mem::take(&mut rest_scratch).split_at_mut(len);
        (rest_keys, rest_scratch) = (b, d);
        if len > 0 {
            buckets.push((a, c));
        }
    }
    buckets
        .into_par_iter()
        .for_each(|(out, sorted_by_top)| lsd_sort(sorted_by_top, out, low, top));
}

/// Below this many keys a bucket is sorted by comparisons: clearing the digit counts would
/// cost more.
const SMALL_BUCKET: usize = 1024;

/// Sorts `input` stably by bits `low..high` into `out`, least significant digit first, using
/// `input` as the other buffer.
fn lsd_sort(input: &mut [u64], out: &mut [u64], low: u32, high: u32) {
    if input.len() < SMALL_BUCKET {
        // The keys are distinct, so sorting by the whole key gives the same order.
        out.copy_from_slice(input);
        out.sort_unstable();
        return;
    }
    let passes = (high - low).div_ceil(DIGIT) as usize;
    let (mut from, mut to) = (input, out);
    // An even number of passes would leave the result in `input`: copy it over first.
    if passes.is_multiple_of(2) {
        to.copy_from_slice(from);
        std::mem::swap(&mut from, &mut to);
    }
    let mut count = [0usize; 1 << DIGIT];
    for pass in 0..passes {
        let shift = low + pass as u32 * DIGIT;
        let bits = DIGIT.min(high - shift);
        let digit = |k: u64| (k >> shift) as usize & ((1 << bits) - 1);
        count[..1 << bits].fill(0);
        for &k in from.iter() {
            count[digit(k)] += 1;
        }
        let mut sum = 0;
        for c in &mut count[..1 << bits] {
            (*c, sum) = (sum, sum + *c);
        }
        for &k in from.iter() {
            let d = digit(k);
            to[count[d]] = k;
            count[d] += 1;
        }
        std::mem::swap(&mut from, &mut to);
    }
}

/// The low 21 bits of `v`, two zero bits after each: one axis of a 63-bit Morton code.
pub(super) fn spread(v: u32) -> u64 {
    let mut x = v as u64 & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::mix64;

    #[test]
    fn the_radix_sort_orders_as_a_comparison_sort_does() {
        let mut counter = 0u64;
        let mut random = || {
            counter += 1;
            mix64(counter)
        };
        // (keys, index bits, key bits): one bucket only, a few digits, the full width.
        for (n, low, high) in [
            (5usize, 3u32, 10u32),
            (5000, 13, 20),
            (100_000, 17, 62),
            (300, 9, 64),
        ] {
            let top = if high == 64 {
                u64::MAX
            } else {
                (1u64 << high) - 1
            };
            let mut keys: Vec<u64> = (0..n as u64)
                .map(|i| (random() & top) >> low << low | i)
                .collect();
            let mut want = keys.clone();
            want.sort_unstable();
            radix_sort(&mut keys, low, high);
            assert_eq!(keys, want, "{n} keys of bits {low}..{high}");
        }
    }
}
