//! raio's own PLOC (Meister and Bittner's parallel locally-ordered clustering, 2018): the binary
//! tree that the collapse makes four-wide, with every pass parallel on the current rayon pool at
//! any size, laid out as obvhs's `Bvh2` so that obvhs's reinsertion can refine it. The tree does
//! not depend on the thread count.

use glam::Vec3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::{Bvh2, DEFAULT_MAX_STACK_DEPTH};
use rayon::prelude::*;

use super::morton::{radix_sort, spread};

/// Clusters per parallel task. A pass over fewer than two tasks' worth runs on the calling
/// thread; the result is the same either way.
const CHUNK: usize = 8192;

/// How finely the primitives are ordered along the Morton curve before clustering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKeys {
    /// 64-bit keys: the primitive's index in the low bits, the Morton code of its centre above
    /// (21 bits per axis up to 2,097,152 primitives, fewer beyond).
    Bits64,
    /// 128-bit keys: a 63-bit Morton code above a 32-bit index.
    Bits128,
}

/// What a build is asked for.
#[derive(Clone, Copy, Debug)]
pub struct PlocParams {
    /// Clusters searched on each side of a cluster for its nearest neighbour (1 to 32).
    pub radius: usize,
    /// The first passes search only the adjacent clusters, whatever `radius` says.
    pub adjacent_passes: usize,
    /// The Morton keys.
    pub keys: SortKeys,
}

/// A cluster between passes: its box and the node it will become.
#[derive(Clone, Copy, Debug)]
struct Cluster {
    lo: Vec3,
    hi: Vec3,
    /// 1 for a primitive (whose id is `first_index`), 0 for an inner node (whose children are at
    /// `first_index` and `first_index + 1`).
    prim_count: u32,
    first_index: u32,
}

impl Cluster {
    fn node(&self) -> Bvh2Node {
        Bvh2Node::new(
            Aabb::new(self.lo.into(), self.hi.into()),
            self.prim_count,
            self.first_index,
        )
    }

    /// Half the surface area of the box around both clusters, with NaN (from a box already
    /// NaN) read as infinity so that every cost compares.
    #[inline(always)]
    fn merged_cost(&self, other: &Cluster) -> f32 {
        let d = self.hi.max(other.hi) - self.lo.min(other.lo);
        let cost = (d.x + d.y) * d.z + d.x * d.y;
        if cost.is_nan() { f32::INFINITY } else { cost }
    }
}

/// The order in which a cluster ranks its candidate partners: merged cost first, then, between
/// equal costs, the pair closer in the sequence, then the pair whose left member has an even
/// position, then the leftmost pair. It is a total order on pairs, so the pair that is least
/// in it is chosen by both its members: every pass merges at least one pair. The parity step
/// pairs a run of equal boxes as (0,1), (2,3), … in one pass, where "leftmost first" alone
/// would merge one pair per pass and take n passes (and a tree n deep) to finish.
#[inline(always)]
fn rank(cost: f32, distance: usize, left: usize) -> (f32, usize, usize, usize) {
    (cost, distance, left & 1, left)
}

/// Builds the binary tree over `aabbs` (primitive ids are their indices). Leaves hold one
/// primitive each, `primitive_indices` is the identity and every node's children come after
/// it, as obvhs's own PLOC leaves them. The boxes are freed once the sorted leaves hold them,
/// before the tree's nodes are made.
pub fn build(aabbs: Vec<Aabb>, params: PlocParams) -> Bvh2 {
    build_counting_passes(aabbs, params).0
}

/// [`build`], and the number of clustering passes it took.
fn build_counting_passes(aabbs: Vec<Aabb>, params: PlocParams) -> (Bvh2, usize) {
    let n = aabbs.len();
    if n == 0 {
        return (Bvh2::default(), 0);
    }
    let radius = params.radius.clamp(1, 32);
    let mut cur = sorted_leaves(&aabbs, params.keys);
    drop(aabbs);
    // The memory grows and shrinks with the work: the clusters' lists shrink with each pass,
    // and the nodes, which each pass writes from the top slot down, are kept in reverse
    // (`reversed[i]` is slot 2n − 2 − i), so that a pass appends its slots and the array grows
    // as the lists shrink; it is turned round at the end. Together they stay near 64 bytes a
    // primitive, where lists and nodes made whole at the start took 128.
    let mut next: Vec<Cluster> = Vec::with_capacity(n);
    let mut best = vec![0i8; n];
    let mut reversed: Vec<Bvh2Node> = Vec::with_capacity(2 * n - 1);
    let mut passes = 0;
    while cur.len() > 1 {
        let r = if passes < params.adjacent_passes {
            1
        } else {
            radius
        };
        let count = cur.len();
        for_chunks(&mut best[..count], |c, out| {
            nearest(&cur, c * CHUNK, r, out)
        });
        let best = &best[..count];
        let tallies: Vec<(usize, usize)> = map_chunks(count, |c| tally(best, c));
        let kept: usize = tallies.iter().map(|t| t.0).sum();
        // Slots from `free` up are written; each merge takes the two just below.
        let written = reversed.len();
        let free = 2 * n - 1 - written;
        // The merges before each chunk's: its slots end 2 per merge below `free`.
        let mut merged = 0;
        let merged_before: Vec<usize> = tallies
            .iter()
            .map(|&(_, m)| {
                merged += m;
                merged - m
            })
            .collect();
        next.clear();
        next.resize(kept, cur[0]);
        reversed.resize(written + 2 * merged, Bvh2Node::default());
        let jobs = split_outputs(&mut next, &mut reversed[written..], &tallies);
        let write = |(c, (out, slots)): (usize, (&mut [Cluster], &mut [Bvh2Node]))| {
            emit(&cur, best, c, out, slots, free - 2 * merged_before[c]);
        };
        if jobs.len() > 1 {
            jobs.into_par_iter().enumerate().for_each(write);
        } else {
            jobs.into_iter().enumerate().for_each(write);
        }
        // `next` is now the longer list, room for the pass after; both give back the rest.
        std::mem::swap(&mut cur, &mut next);
        next.truncate(cur.len());
        next.shrink_to_fit();
        cur.shrink_to_fit();
        passes += 1;
    }
    debug_assert_eq!(reversed.len(), 2 * n - 2);
    reversed.push(cur[0].node());
    reversed.reverse();
    let bvh = Bvh2 {
        nodes: reversed,
        primitive_indices: (0..n as u32).collect(),
        children_are_ordered_after_parents: true,
        max_depth: DEFAULT_MAX_STACK_DEPTH.max(passes + 1),
        ..Bvh2::default()
    };
    (bvh, passes)
}

/// The leaves in Morton order of their boxes' centres.
fn sorted_leaves(aabbs: &[Aabb], keys: SortKeys) -> Vec<Cluster> {
    let (lo, hi) = aabbs
        .par_iter()
        .map(|b| {
            let c = Vec3::from((b.min + b.max) * 0.5);
            (c, c)
        })
        .reduce(
            || (Vec3::INFINITY, Vec3::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    let extent = hi - lo;
    let n = aabbs.len();
    let index_bits = (usize::BITS - (n - 1).leading_zeros()).max(1);
    let axis_bits = match keys {
        SortKeys::Bits64 => ((64 - index_bits) / 3).min(21),
        SortKeys::Bits128 => 21,
    };
    let cells = (1u32 << axis_bits) as f32;
    let scale = Vec3::select(extent.cmpgt(Vec3::ZERO), cells / extent, Vec3::ZERO);
    let morton = |b: &Aabb| {
        let c = (Vec3::from((b.min + b.max) * 0.5) - lo) * scale;
        // `as` saturates (and sends NaN to 0); the top cell takes the box's far face.
        let q = c.to_array().map(|v| (v as u32).min((1 << axis_bits) - 1));
        spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2
    };
    let leaf = |i: u32| {
        let b = &aabbs[i as usize];
        Cluster {
            lo: b.min.into(),
            hi: b.max.into(),
            prim_count: 1,
            first_index: i,
        }
    };
    match keys {
        SortKeys::Bits64 => {
            let mut k: Vec<u64> = aabbs
                .par_iter()
                .enumerate()
                .map(|(i, b)| morton(b) << index_bits | i as u64)
                .collect();
            radix_sort(&mut k, index_bits, index_bits + 3 * axis_bits);
            let mask = (1u64 << index_bits) - 1;
            k.into_par_iter().map(|k| leaf((k & mask) as u32)).collect()
        }
        SortKeys::Bits128 => {
            let mut k: Vec<u128> = aabbs
                .par_iter()
                .enumerate()
                .map(|(i, b)| (morton(b) as u128) << 32 | i as u128)
                .collect();
            k.par_sort_unstable();
            k.into_par_iter().map(|k| leaf(k as u32)).collect()
        }
    }
}

/// Runs `f(chunk index, chunk)` over `CHUNK`-long pieces of `data`, in parallel when there are
/// several.
fn for_chunks<T: Send>(data: &mut [T], f: impl Fn(usize, &mut [T]) + Sync) {
    if data.len() > CHUNK {
        data.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, s)| f(c, s));
    } else {
        f(0, data);
    }
}

/// `f(chunk index)` for every `CHUNK`-long piece of `0..count`, in order, in parallel when
/// there are several.
fn map_chunks<T: Send>(count: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    let chunks = count.div_ceil(CHUNK);
    if chunks > 1 {
        (0..chunks).into_par_iter().map(f).collect()
    } else {
        (0..chunks).map(f).collect()
    }
}

/// Writes, for clusters `first..first + out.len()`, the offset of each one's nearest neighbour
/// within `r` positions (by [`rank`]).
fn nearest(cur: &[Cluster], first: usize, r: usize, out: &mut [i8]) {
    let count = cur.len();
    if r == 1 {
        // Both candidates are one step away, so ties go to the pair with the even left member.
        let pair = |i: usize| {
            if i + 1 < count {
                cur[i].merged_cost(&cur[i + 1])
            } else {
                f32::INFINITY
            }
        };
        let mut left = if first > 0 {
            pair(first - 1)
        } else {
            f32::INFINITY
        };
        for (k, o) in out.iter_mut().enumerate() {
            let i = first + k;
            let right = pair(i);
            let go_left =
                i > 0 && (i + 1 == count || left < right || (left == right && i & 1 == 1));
            *o = if go_left { -1 } else { 1 };
            left = right;
        }
        return;
    }
    for (k, o) in out.iter_mut().enumerate() {
        let i = first + k;
        let mut best = (f32::INFINITY, usize::MAX, usize::MAX, usize::MAX);
        let mut offset = 0i8;
        for d in 1..=r {
            if d <= i {
                let key = rank(cur[i].merged_cost(&cur[i - d]), d, i - d);
                if key < best {
                    (best, offset) = (key, -(d as i8));
                }
            }
            if i + d < count {
                let key = rank(cur[i].merged_cost(&cur[i + d]), d, i);
                if key < best {
                    (best, offset) = (key, d as i8);
                }
            }
        }
        *o = offset;
    }
}

/// The partner of cluster `i` when the two chose each other.
#[inline(always)]
fn partner(best: &[i8], i: usize) -> Option<usize> {
    let j = i.wrapping_add_signed(best[i] as isize);
    (best[j] == -best[i]).then_some(j)
}

/// For chunk `c`: how many clusters it passes to the next pass (those not merged, and one
/// parent per pair at the pair's left member) and how many pairs it merges.
fn tally(best: &[i8], c: usize) -> (usize, usize) {
    let range = c * CHUNK..((c + 1) * CHUNK).min(best.len());
    let (mut kept, mut merged) = (0, 0);
    for i in range {
        match partner(best, i) {
            Some(j) if j < i => {}
            Some(_) => {
                kept += 1;
                merged += 1;
            }
            None => kept += 1,
        }
    }
    (kept, merged)
}

/// Cuts `next` and the pass's node slots (stored reversed, so chunk 0's highest slots first)
/// into each chunk's share, in chunk order.
fn split_outputs<'a>(
    mut next: &'a mut [Cluster],
    mut slots: &'a mut [Bvh2Node],
    tallies: &[(usize, usize)],
) -> Vec<(&'a mut [Cluster], &'a mut [Bvh2Node])> {
    let mut jobs = Vec::with_capacity(tallies.len());
    for &(kept, merged) in tallies {
        let (out, rest) = std::mem::take(&mut next).split_at_mut(kept);
        next = rest;
        let (mine, rest) = std::mem::take(&mut slots).split_at_mut(2 * merged);
        slots = rest;
        jobs.push((out, mine));
    }
    jobs
}

/// Writes chunk `c`'s clusters for the next pass into `out`, and the children of its merges
/// into `slots` (reversed: `slots[0]` is node slot `top` − 1).
fn emit(
    cur: &[Cluster],
    best: &[i8],
    c: usize,
    out: &mut [Cluster],
    slots: &mut [Bvh2Node],
    top: usize,
) {
    let range = c * CHUNK..((c + 1) * CHUNK).min(cur.len());
    let mut o = 0;
    let mut s = slots.len();
    for i in range {
        let cluster = match partner(best, i) {
            Some(j) if j < i => continue,
            Some(j) => {
                let (a, b) = (&cur[i], &cur[j]);
                s -= 2;
                // Slots s and s + 1 of the chunk's, stored reversed.
                slots[slots.len() - 1 - s] = a.node();
                slots[slots.len() - 2 - s] = b.node();
                Cluster {
                    lo: a.lo.min(b.lo),
                    hi: a.hi.max(b.hi),
                    prim_count: 0,
                    first_index: (top - slots.len() + s) as u32,
                }
            }
            None => cur[i],
        };
        out[o] = cluster;
        o += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::PixelRng;
    use glam::Vec3A;
    use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};

    /// Boxes of a seeded pseudo-random triangle soup in the unit cube.
    fn soup(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = PixelRng::new(seed, 0, 0);
        let mut next = || rng.next_f32();
        (0..n)
            .map(|_| {
                let c = Vec3A::new(next(), next(), next());
                let e = Vec3A::new(next(), next(), next()) * 0.01;
                Aabb::new(c - e, c + e)
            })
            .collect()
    }

    const FASTEST: PlocParams = PlocParams {
        radius: 1,
        adjacent_passes: 0,
        keys: SortKeys::Bits64,
    };

    /// Checks the tree's structure and returns its SAH cost (inner nodes' areas over the
    /// root's, plus the leaves'), and its depth.
    fn check(bvh: &Bvh2, aabbs: &[Aabb]) -> (f32, usize) {
        let mut seen = vec![false; aabbs.len()];
        let mut stack = vec![(0usize, 1usize)];
        let (mut cost, mut depth) = (0.0f64, 0);
        let root = bvh.nodes[0].aabb().half_area() as f64;
        while let Some((i, d)) = stack.pop() {
            depth = depth.max(d);
            let node = &bvh.nodes[i];
            cost += node.aabb().half_area() as f64 / root;
            if node.is_leaf() {
                assert_eq!(node.prim_count, 1);
                let p = bvh.primitive_indices[node.first_index as usize] as usize;
                assert!(!seen[p], "primitive {p} in two leaves");
                seen[p] = true;
                assert_eq!(node.aabb().min, aabbs[p].min);
                assert_eq!(node.aabb().max, aabbs[p].max);
                continue;
            }
            let (a, b) = (node.first_index as usize, node.first_index as usize + 1);
            assert!(a > i, "children come after their parent");
            let both = bvh.nodes[a].aabb().union(bvh.nodes[b].aabb());
            assert_eq!((both.min, both.max), (node.aabb().min, node.aabb().max));
            stack.extend([(a, d + 1), (b, d + 1)]);
        }
        assert!(seen.iter().all(|&s| s), "every primitive in a leaf");
        (cost as f32, depth)
    }

    #[test]
    fn the_tree_holds_every_primitive_once_and_costs_what_obvhs_ploc_costs() {
        for (n, params, theirs) in [
            (100_000, FASTEST, PlocSearchDistance::Minimum),
            (
                20_000,
                PlocParams {
                    radius: 14,
                    adjacent_passes: 2,
                    keys: SortKeys::Bits128,
                },
                PlocSearchDistance::Medium,
            ),
        ] {
            let aabbs = soup(n, n as u64);
            let ours = check(&build(aabbs.clone(), params), &aabbs).0;
            let precision = match params.keys {
                SortKeys::Bits64 => SortPrecision::U64,
                SortKeys::Bits128 => SortPrecision::U128,
            };
            let reference = PlocBuilder::with_capacity(n).build(
                theirs,
                &aabbs,
                (0..n as u32).collect(),
                precision,
                params.adjacent_passes,
            );
            let obvhs = check(&reference, &aabbs).0;
            // The same algorithm, differing only in ties and key bits: within 2 %.
            assert!(
                (ours / obvhs - 1.0).abs() < 0.02,
                "{n} boxes: SAH cost {ours} against obvhs's {obvhs}"
            );
        }
    }

    #[test]
    fn the_tree_does_not_depend_on_the_thread_count() {
        let aabbs = soup(50_000, 7);
        let on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| build(aabbs.clone(), FASTEST))
        };
        let (one, three) = (on(1), on(3));
        let bytes = |b: &Bvh2| node_words(&b.nodes);
        assert_eq!(bytes(&one), bytes(&three));
    }

    /// The nodes as numbers, to compare trees exactly.
    fn node_words(nodes: &[Bvh2Node]) -> Vec<u32> {
        nodes
            .iter()
            .flat_map(|n| {
                let b = n.aabb();
                [b.min.to_array(), b.max.to_array()]
                    .into_iter()
                    .flatten()
                    .map(f32::to_bits)
                    .chain([n.prim_count, n.first_index])
            })
            .collect()
    }

    #[test]
    fn equal_boxes_cluster_in_log_n_passes_where_obvhs_ploc_takes_one_pass_per_pair() {
        let n = 4096;
        let aabbs = vec![Aabb::new(Vec3A::ZERO, Vec3A::ONE); n];
        let (bvh, passes) = build_counting_passes(aabbs.clone(), FASTEST);
        let (_, depth) = check(&bvh, &aabbs);
        assert_eq!(passes, 12, "log2(4096) passes");
        assert_eq!(depth, 13);
        // obvhs's PLOC breaks ties to one side, so only one pair is mutual in each pass: its
        // tree is a chain (its max_depth records the passes).
        let chain = PlocBuilder::with_capacity(n).build(
            PlocSearchDistance::Minimum,
            &aabbs,
            (0..n as u32).collect(),
            SortPrecision::U64,
            0,
        );
        assert!(check(&chain, &aabbs).1 >= n / 2, "obvhs's tree is n deep");
        // Zero-area boxes (points) tie just the same.
        let points = vec![Aabb::new(Vec3A::ONE, Vec3A::ONE); n];
        let (bvh, passes) = build_counting_passes(points.clone(), FASTEST);
        check(&bvh, &points);
        assert_eq!(passes, 12);
    }

    #[test]
    fn boxes_with_nan_or_infinite_corners_still_give_a_tree_of_every_primitive() {
        let mut aabbs = soup(10_000, 11);
        for i in (0..aabbs.len()).step_by(7) {
            aabbs[i].min.x = f32::NAN;
        }
        for i in (3..aabbs.len()).step_by(11) {
            aabbs[i].max = Vec3A::INFINITY;
        }
        for params in [
            FASTEST,
            PlocParams {
                radius: 6,
                adjacent_passes: 0,
                keys: SortKeys::Bits128,
            },
        ] {
            let bvh = build(aabbs.clone(), params);
            let mut seen = vec![false; aabbs.len()];
            let mut stack = vec![0usize];
            while let Some(i) = stack.pop() {
                let node = &bvh.nodes[i];
                if node.is_leaf() {
                    seen[bvh.primitive_indices[node.first_index as usize] as usize] = true;
                } else {
                    stack.extend([node.first_index as usize, node.first_index as usize + 1]);
                }
            }
            assert!(seen.iter().all(|&s| s), "every primitive in a leaf");
        }
    }

    #[test]
    fn one_box_and_none() {
        let one = vec![Aabb::new(Vec3A::ZERO, Vec3A::ONE)];
        let bvh = build(one.clone(), FASTEST);
        assert_eq!(bvh.nodes.len(), 1);
        check(&bvh, &one);
        assert!(build(Vec::new(), FASTEST).nodes.is_empty());
    }
}
