//! The collapse of the binary PLOC tree (obvhs's `Bvh2`) into the wide tree ([`Bvh`]): each
//! node takes the largest-area subtrees below it, a subtree of at most four primitives of one
//! kind becomes a leaf block, and subtrees below the top levels are collapsed in parallel into
//! parts appended in job order (the layout one thread makes). The collapse lays out a
//! skeleton first, whose triangle blocks are lists of primitive ids; the blocks' vertices are
//! filled in after, so that the binary tree can be freed before the largest array of the wide
//! one is made.

use std::sync::{Mutex, PoisonError};

use glam::Vec3;
use obvhs::bvh2::Bvh2;
use rayon::prelude::*;

use super::leaf::{Analytic, AnalyticRecord, Tri4};
use super::primitives::{Primitives, Shape};
use super::wide::{Bvh, Child, EMPTY, LEAF_SIZE, MAX_WIDTH, WideNode, decode, encode_leaf};

/// The primitives of a leaf block, and how many there are.
type LeafPrims = ([u32; LEAF_SIZE], usize);

/// The primitives under binary node `i` when they fit one leaf block: at most `LEAF_SIZE`, all
/// of one kind. The walk gives up as soon as the subtree is too big, so it costs a few nodes.
fn leaf_prims(bvh2: &Bvh2, prims_of: &Primitives, i: usize) -> Option<LeafPrims> {
    let mut prims = [0u32; LEAF_SIZE];
    let mut n = 0;
    // A binary tree of at most LEAF_SIZE leaves never needs a deeper stack than this.
    let mut stack = [0usize; LEAF_SIZE];
    stack[0] = i;
    let mut len = 1;
    while len > 0 {
        len -= 1;
        let node = &bvh2.nodes[stack[len]];
        let first = node.first_index as usize;
        if node.is_leaf() {
            for &p in &bvh2.primitive_indices[first..first + node.prim_count as usize] {
                if n == LEAF_SIZE {
                    return None;
                }
                prims[n] = p;
                n += 1;
            }
        } else {
            if len + 2 > LEAF_SIZE {
                return None;
            }
            stack[len] = first + 1;
            stack[len + 1] = first;
            len += 2;
        }
    }
    let analytic = |p: &u32| prims_of.is_analytic(*p);
    let uniform = prims[..n].iter().all(analytic) || !prims[..n].iter().any(analytic);
    uniform.then_some((prims, n))
}

/// The map of a part's child references to the same children appended after `nodes` nodes,
/// `triangles` triangle blocks and `analytic` analytic records.
fn relocation((nodes, triangles, analytic): (usize, usize, usize)) -> impl Fn(u32) -> u32 {
    move |child: u32| {
        if child == EMPTY {
            return EMPTY;
        }
        match decode(child) {
            Child::Node(i) => (i + nodes) as u32,
            Child::Triangles { block, count } => encode_leaf(block + triangles, count, false),
            Child::Analytic { first, count } => encode_leaf(first + analytic, count, true),
        }
    }
}

/// Appends every part to `out`, each element of part p passed through `map(p, _)`, in parallel;
/// `starts[p]` is where part p begins in `out` (the first at its present length).
fn append_parts<T: Copy + Send + Sync>(
    out: &mut Vec<T>,
    parts: &[&[T]],
    starts: &[usize],
    map: impl Fn(usize, &T) -> T + Sync,
) {
    let head = out.len();
    let total = parts.iter().map(|p| p.len()).sum::<usize>();
    out.par_extend(
        (head..head + total)
            .into_par_iter()
            .with_min_len(1024)
            .map(|i| {
                let p = starts.partition_point(|&s| s <= i) - 1;
                map(p, &parts[p][i - starts[p]])
            }),
    );
}

/// Binary subtrees at this wide depth are collapsed in parallel.
const PARALLEL_DEPTH: usize = 3;

/// A binary child of a node being built: its index, and its primitives if it is a leaf block.
#[derive(Clone, Copy)]
struct Kid {
    index: usize,
    leaf: Option<LeafPrims>,
}

/// A wide tree whose triangle leaf blocks are still lists of primitives (24 bytes a block
/// instead of a [`Tri4`]'s 160): what the collapse builds while the binary tree is alive.
struct Skeleton<N> {
    root: u32,
    nodes: Vec<N>,
    blocks: Vec<LeafPrims>,
    analytic: Vec<AnalyticRecord>,
}

/// The collapse's result before its parts are joined: the skeleton the calling thread built
/// (the top levels and the front jobs) and, for each back job in job order, the part another
/// thread built and the slot (node, lane) that will point at it.
struct Pieces<N> {
    front: Skeleton<N>,
    parts: Vec<(Skeleton<N>, (usize, usize))>,
}

impl<N: WideNode> Pieces<N> {
    /// The parts appended to the front skeleton, relocated, and their slots pointed at them.
    fn join(self) -> Skeleton<N> {
        let Pieces { mut front, parts } = self;
        let (parts, slots): (Vec<Skeleton<N>>, Vec<(usize, usize)>) = parts.into_iter().unzip();
        let roots = front.append_all(&parts);
        for (root, (node, lane)) in roots.into_iter().zip(slots) {
            front.nodes[node].children_mut()[lane] = root;
        }
        front
    }
}

impl<N: WideNode> Bvh<N> {
    /// Collapses a binary BVH over `prims` (whose leaves hold one primitive each, as PLOC
    /// builds them) into a `N::WIDTH`-wide one. Each node takes the `N::WIDTH` largest-area
    /// subtrees below it; a subtree of at most four primitives of one kind becomes a leaf
    /// block. Below the top levels the subtrees are collapsed in parallel on the current rayon
    /// pool; the result does not depend on the thread count. The binary tree is dropped as
    /// soon as the wide one's nodes are laid out, before its triangle blocks are filled in, so
    /// that the two trees' largest arrays are never alive together.
    pub fn collapse(bvh2: Bvh2, shapes: &Primitives) -> Bvh<N> {
        let pieces = Skeleton::collapse(&bvh2, shapes);
        drop(bvh2);
        pieces.join().finish(shapes)
    }
}

impl<N: WideNode> Skeleton<N> {
    /// An empty skeleton with room for about `prims` primitives.
    fn with_capacity(prims: usize) -> Skeleton<N> {
        Skeleton {
            root: EMPTY,
            nodes: Vec::with_capacity(prims / N::WIDTH + 16),
            blocks: Vec::with_capacity(prims / 2 + 16),
            analytic: Vec::new(),
        }
    }

    /// The tree with its triangle blocks filled in from `shapes` (in parallel; each block is
    /// the one [`Skeleton::leaf`] would have made at once).
    fn finish(self, shapes: &Primitives) -> Bvh<N> {
        let triangles = self
            .blocks
            .par_iter()
            .with_min_len(1024)
            .map(|(prims, n)| {
                let mut lanes = [([Vec3::ZERO; 3], 0); LEAF_SIZE];
                for (lane, &p) in lanes.iter_mut().zip(&prims[..*n]) {
                    *lane = (shapes.triangle_points(p), p);
                }
                Tri4::new(&lanes[..*n])
            })
            .collect();
        Bvh {
            root: self.root,
            nodes: self.nodes,
            triangles,
            analytic: self.analytic,
            curved: shapes.curved(),
            csg: shapes.csg(),
            cutout: None,
            instances: shapes.instances(),
            prototypes: Vec::new(),
        }
    }

    /// The pieces of the wide tree collapsed from `bvh2` (see [`Bvh::collapse`]), which no
    /// longer need `bvh2` to be joined.
    fn collapse(bvh2: &Bvh2, shapes: &Primitives) -> Pieces<N> {
        let mut out = Skeleton::with_capacity(shapes.len());
        let alone = |front| Pieces {
            front,
            parts: Vec::new(),
        };
        if bvh2.nodes.is_empty() {
            return alone(out);
        }
        if let Some(prims) = leaf_prims(bvh2, shapes, 0) {
            out.root = out.leaf(shapes, prims);
            return alone(out);
        }
        // The top levels, with the subtrees below them left as jobs: (binary node, slot).
        let mut jobs = Vec::new();
        out.root = out.subtree(bvh2, shapes, 0, PARALLEL_DEPTH, &mut jobs);
        // The calling thread takes jobs from the front and collapses them straight into `out`
        // (no part, no copy); the other threads take jobs from the back, each into a part of its
        // own, until the two ends meet. The front jobs then come first and the parts follow in
        // job order, which is the layout one thread makes alone, wherever the ends met.
        let ends = Mutex::new((0, jobs.len()));
        // The next job from the back or from the front, until none is left between the ends.
        let take = |from_back: bool| {
            let mut e = ends.lock().unwrap_or_else(PoisonError::into_inner);
            (e.0 < e.1).then(|| {
                if from_back {
                    e.1 -= 1;
                    e.1
                } else {
                    e.0 += 1;
                    e.0 - 1
                }
            })
        };
        let parts: Vec<Mutex<Option<Skeleton<N>>>> =
            jobs.iter().map(|_| Mutex::new(None)).collect();
        let helpers = rayon::current_num_threads() - 1;
        rayon::scope(|scope| {
            for _ in 0..helpers {
                scope.spawn(|_| {
                    while let Some(j) = take(true) {
                        // Room for a subtree four times its fair share, in untouched (so
                        // unpaged) memory: growing a vector copies it and faults its pages in
                        // twice.
                        let mut part = Skeleton::<N>::with_capacity(4 * shapes.len() / jobs.len());
                        part.root =
                            part.subtree(bvh2, shapes, jobs[j].0, usize::MAX, &mut Vec::new());
                        *parts[j].lock().unwrap_or_else(PoisonError::into_inner) = Some(part);
                    }
                });
            }
            while let Some(j) = take(false) {
                let (index, (node, lane)) = jobs[j];
                out.nodes[node].children_mut()[lane] =
                    out.subtree(bvh2, shapes, index, usize::MAX, &mut Vec::new());
            }
        });
        let met = ends.into_inner().unwrap_or_else(PoisonError::into_inner).0;
        let parts = parts[met..]
            .iter()
            .zip(&jobs[met..])
            .map(|(p, &(_, slot))| {
                let part = p.lock().unwrap_or_else(PoisonError::into_inner).take();
                (
                    part.expect("every back job is collapsed once the ends meet"),
                    slot,
                )
            })
            .collect();
        Pieces { front: out, parts }
    }

    /// Collapses the binary subtree at `root` (not a leaf block) into nodes of `self`, and
    /// returns its reference. Nodes `depth` levels down are not built but left in `jobs`, with
    /// the slot (node, lane) that will point at them.
    fn subtree(
        &mut self,
        bvh2: &Bvh2,
        shapes: &Primitives,
        root: usize,
        depth: usize,
        jobs: &mut Vec<(usize, (usize, usize))>,
    ) -> u32 {
        let top = self.nodes.len();
        self.nodes.push(N::EMPTY);
        let mut work = vec![(root, top, 0usize)];
        while let Some((b2, slot, level)) = work.pop() {
            let kid = |index: usize| Kid {
                index,
                leaf: leaf_prims(bvh2, shapes, index),
            };
            let first = bvh2.nodes[b2].first_index as usize;
            let unused = Kid {
                index: 0,
                leaf: None,
            };
            let mut kids = [unused; MAX_WIDTH];
            (kids[0], kids[1]) = (kid(first), kid(first + 1));
            let mut len = 2;
            while len < N::WIDTH {
                // Open the largest child that is not a leaf block.
                let widest = (0..len)
                    .filter(|&k| kids[k].leaf.is_none())
                    .max_by(|&a, &b| {
                        let area = |k: usize| bvh2.nodes[kids[k].index].aabb().half_area();
                        area(a).total_cmp(&area(b))
                    });
                let Some(k) = widest else { break };
                let first = bvh2.nodes[kids[k].index].first_index as usize;
                kids[k] = kid(first);
                kids[len] = kid(first + 1);
                len += 1;
            }
            let mut node = N::EMPTY;
            for (lane, kid) in kids[..len].iter().enumerate() {
                let child = match kid.leaf {
                    Some(prims) => self.leaf(shapes, prims),
                    None if level + 1 == depth => {
                        jobs.push((kid.index, (slot, lane)));
                        EMPTY
                    }
                    None => {
                        assert!(
                            !bvh2.nodes[kid.index].is_leaf(),
                            "binary leaves hold one primitive each"
                        );
                        self.nodes.push(N::EMPTY);
                        work.push((kid.index, self.nodes.len() - 1, level + 1));
                        (self.nodes.len() - 1) as u32
                    }
                };
                node.set_child(lane, bvh2.nodes[kid.index].aabb(), child);
            }
            self.nodes[slot] = node;
        }
        top as u32
    }

    /// Appends the nodes and leaves of every part, relocated, and returns the parts' roots as
    /// references here. The copies are made in parallel, straight into the arrays' spare room.
    fn append_all(&mut self, parts: &[Skeleton<N>]) -> Vec<u32> {
        let mut starts = Vec::with_capacity(parts.len());
        let mut end = (self.nodes.len(), self.blocks.len(), self.analytic.len());
        for part in parts {
            starts.push(end);
            end.0 += part.nodes.len();
            end.1 += part.blocks.len();
            end.2 += part.analytic.len();
        }
        let node_starts: Vec<usize> = starts.iter().map(|s| s.0).collect();
        let node_parts: Vec<&[N]> = parts.iter().map(|p| p.nodes.as_slice()).collect();
        append_parts(&mut self.nodes, &node_parts, &node_starts, |p, node| {
            let mut node = *node;
            for child in node.children_mut() {
                *child = relocation(starts[p])(*child);
            }
            node
        });
        let tri_starts: Vec<usize> = starts.iter().map(|s| s.1).collect();
        let block_parts: Vec<&[LeafPrims]> = parts.iter().map(|p| p.blocks.as_slice()).collect();
        append_parts(&mut self.blocks, &block_parts, &tri_starts, |_, b| *b);
        for part in parts {
            self.analytic.extend_from_slice(&part.analytic);
        }
        parts
            .iter()
            .zip(&starts)
            .map(|(part, &start)| relocation(start)(part.root))
            .collect()
    }

    /// Makes a leaf block of `prims` (sorted by id); a triangle block is filled in by
    /// [`Skeleton::finish`].
    fn leaf(&mut self, shapes: &Primitives, (mut prims, n): LeafPrims) -> u32 {
        let prims = &mut prims[..n];
        prims.sort_unstable();
        if shapes.is_analytic(prims[0]) {
            let first = self.analytic.len();
            self.analytic.extend(prims.iter().map(|&p| {
                let (shape, id) = match shapes.shape(p) {
                    Shape::Sphere { center, radius } => (Analytic::Sphere { center, radius }, p),
                    Shape::Curved { index, .. } => (Analytic::Curved(index), p),
                    Shape::Csg {
                        index, first_id, ..
                    } => (Analytic::Csg(index), first_id),
                    Shape::Instance { index, .. } => (Analytic::Instance(index), p),
                    Shape::Triangle(_) => unreachable!("a leaf holds one kind"),
                };
                AnalyticRecord { shape, id }
            }));
            encode_leaf(first, n, true)
        } else {
            let block = self.blocks.len();
            let mut sorted = [0; LEAF_SIZE];
            sorted[..n].copy_from_slice(prims);
            self.blocks.push((sorted, n));
            encode_leaf(block, n, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::node::{Bvh4, Node4};
    use crate::accel::node8::{Bvh8, Node8};
    use crate::accel::ploc::{self, PlocParams, SortKeys};
    use crate::sampler::PixelRng;
    use crate::scene::{Mesh, Sphere};
    use glam::Vec3;

    /// The tree as numbers, to compare layouts exactly; `planes` gives a node's boxes' bits.
    fn words<N: WideNode>(bvh: &Bvh<N>, planes: impl Fn(&N) -> Vec<u32>) -> Vec<u32> {
        let mut w = vec![bvh.root];
        for n in &bvh.nodes {
            w.extend(planes(n));
            w.extend(n.children());
        }
        for t in &bvh.triangles {
            w.extend(
                t.v.iter()
                    .flatten()
                    .flat_map(|v| v.to_array().map(f32::to_bits)),
            );
            w.extend(t.ids);
        }
        w.extend(bvh.analytic.iter().map(|a| a.id));
        w
    }

    fn words4(bvh: &Bvh4) -> Vec<u32> {
        words(bvh, |n: &Node4| {
            let planes = n.bounds.iter().flatten();
            planes
                .flat_map(|v| v.to_array().map(f32::to_bits))
                .collect()
        })
    }

    fn words8(bvh: &Bvh8) -> Vec<u32> {
        words(bvh, |n: &Node8| {
            n.planes.iter().flatten().map(|p| p.to_bits()).collect()
        })
    }

    /// The primitive ids of every leaf, each leaf's sorted, the leaves sorted.
    fn leaves<N: WideNode>(bvh: &Bvh<N>) -> Vec<Vec<u32>> {
        let mut out = Vec::new();
        for child in bvh.nodes.iter().flat_map(|n| n.children().iter()) {
            match (*child != EMPTY).then(|| decode(*child)) {
                Some(Child::Triangles { block, count }) => {
                    out.push(bvh.triangles[block].ids[..count].to_vec());
                }
                Some(Child::Analytic { first, count }) => {
                    out.push(
                        bvh.analytic[first..first + count]
                            .iter()
                            .map(|a| a.id)
                            .collect(),
                    );
                }
                _ => {}
            }
        }
        out.sort();
        out
    }

    #[test]
    fn the_collapse_lays_the_tree_out_the_same_on_one_thread_as_on_several() {
        let mut rng = PixelRng::new(5, 0, 0);
        let mut next = || rng.next_f32();
        let positions: Vec<Vec3> = (0..60_000)
            .map(|_| Vec3::new(next(), next(), next()))
            .collect();
        let mesh = Mesh {
            triangles: (0..20_000).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
            positions,
            ..Mesh::default()
        };
        let spheres: Vec<Sphere> = (0..500)
            .map(|_| Sphere {
                center: Vec3::new(next(), next(), next()),
                radius: 0.01,
                material: 0,
            })
            .collect();
        let meshes = [mesh];
        let prims = Primitives::new(&meshes, &spheres, &[], &[]);
        let params = PlocParams {
            radius: 1,
            adjacent_passes: 0,
            keys: SortKeys::Bits64,
        };
        let bvh2 = ploc::build(prims.bounds(), params);
        let on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let (four, eight) = (
                    Bvh4::collapse(bvh2.clone(), &prims),
                    Bvh8::collapse(bvh2.clone(), &prims),
                );
                let nodes = (four.nodes.len(), eight.nodes.len());
                (
                    words4(&four),
                    words8(&eight),
                    leaves(&four),
                    leaves(&eight),
                    nodes,
                )
            })
        };
        let one = on(1);
        assert!(one.0.len() > 100_000 && one.1.len() > 100_000);
        // Both widths open the binary tree down to the same leaf blocks: the 20,500 primitives,
        // each in one leaf.
        assert_eq!(one.2, one.3, "the same leaves at both widths");
        assert_eq!(one.2.iter().map(Vec::len).sum::<usize>(), 20_500);
        // Eight-wide nodes: under 70 % as many as four-wide ones (not half: a node stops
        // opening children once all are leaf blocks).
        let (four, eight) = one.4;
        assert!(
            10 * eight < 7 * four,
            "{eight} eight-wide nodes against {four} four-wide"
        );
        // Where the front and the back jobs meet depends on timing: a few runs each.
        for threads in [2, 3, 2, 3, 2, 4] {
            assert_eq!(one, on(threads), "{threads} threads");
        }
    }
}
