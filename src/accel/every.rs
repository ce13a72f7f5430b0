//! Every hit along a ray, not only the closest: the walk of the any-hit query that never stops,
//! collecting each triangle the ray meets in (t_min, t_max) through the same watertight test the
//! closest-hit query uses. For listing every surface a ray passes, or counting crossings.

use super::instance::InstanceRecord;
use super::leaf::Analytic;
use super::node::{Node4, T_FAR_SCALE, intersect_node4};
use super::node8::Node8;
use super::traverse::{LeafRay, RayQuery, intersect_analytic, leaving_in_instance};
use super::triangle4::intersect_tri4;
use super::wide::{Bvh, Child, EMPTY, WideNode, decode};
use crate::scene::Hit;
use crate::simd::{Kernel, Kernels};

/// The subtrees a walk that visits every entered child has still to visit: on the call stack,
/// spilling to the heap only for trees deeper than any sane build makes.
pub struct Pending {
    entries: [u32; PENDING_INLINE],
    len: usize,
    spill: Vec<u32>,
}

const PENDING_INLINE: usize = 64;

impl Pending {
    /// Only `root` to visit.
    #[inline(always)]
    pub fn new(root: u32) -> Pending {
        let mut entries = [EMPTY; PENDING_INLINE];
        entries[0] = root;
        Pending {
            entries,
            len: 1,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, child: u32) {
        if self.len < PENDING_INLINE {
            self.entries[self.len] = child;
            self.len += 1;
        } else {
            self.spill.push(child);
        }
    }

    /// The subtree pushed last, if any is left.
    #[inline(always)]
    pub fn pop(&mut self) -> Option<u32> {
        if let Some(child) = self.spill.pop() {
            return Some(child);
        }
        self.len = self.len.checked_sub(1)?;
        Some(self.entries[self.len])
    }
}

/// A node whose children the every-hit walk tests.
pub trait Entered: WideNode {
    /// Pushes onto `pending` every child the ray of `q` enters over [t_min, t_max].
    fn push_entered(&self, kernels: Kernels, q: &RayQuery, pending: &mut Pending);
}

impl Entered for Node4 {
    #[inline(always)]
    fn push_entered(&self, _: Kernels, q: &RayQuery, pending: &mut Pending) {
        let (mut mask, _) = intersect_node4(self, &q.node, q.leaf.t_max);
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            pending.push(self.children[lane]);
        }
    }
}

impl Entered for Node8 {
    #[inline(always)]
    fn push_entered(&self, kernels: Kernels, q: &RayQuery, pending: &mut Pending) {
        let (mut keys, mut refs) = ([0; 8], [0; 8]);
        let node = (&self.planes, &self.children);
        let out = (&mut keys, &mut refs);
        let mask = kernels.enter8::<false>(node, &q.slab, q.leaf.t_max, T_FAR_SCALE, out);
        for &child in &refs[..mask.count_ones() as usize] {
            pending.push(child);
        }
    }
}

/// Appends to `out` every hit of the query in `bvh`: each triangle met in the interval once
/// (a ray through an edge two triangles share meets both), an analytic shape at its nearest
/// point in the interval, and instances' hits with the world parameter and their ids.
pub struct EveryWalk<'a, N> {
    /// The kernels of the node test.
    pub kernels: Kernels,
    /// The tree walked.
    pub bvh: &'a Bvh<N>,
    /// The ray.
    pub query: &'a RayQuery,
    /// Where the hits go, in the order the walk finds them.
    pub out: &'a mut Vec<Hit>,
}

impl<N: Entered> Kernel for EveryWalk<'_, N> {
    type Output = ();

    #[inline(always)]
    fn run(self) {
        let EveryWalk {
            kernels,
            bvh,
            query,
            out,
        } = self;
        match query.kz {
            0 => every::<N, 0>(kernels, bvh, query, out),
            1 => every::<N, 1>(kernels, bvh, query, out),
            _ => every::<N, 2>(kernels, bvh, query, out),
        }
    }
}

/// Calls `each` with every hit of the ray of `leaf` in its interval on the triangles of leaf
/// block `block` (of `count` lanes), those on a cut-out texel left out, ids the tree's own;
/// stops, answering false, as soon as `each` answers false.
#[inline(always)]
pub fn block_hits<N: WideNode, const KZ: usize>(
    bvh: &Bvh<N>,
    leaf: &LeafRay,
    (block, count): (usize, usize),
    mut each: impl FnMut(Hit) -> bool,
) -> bool {
    let tri = &bvh.triangles[block];
    let (lo, hi) = (leaf.t_min, leaf.t_max);
    let Some(h) = intersect_tri4::<KZ>(&leaf.sheared, tri, count, lo, hi, f32::INFINITY) else {
        return true;
    };
    let t = h.t.to_array();
    let mut bits = h.mask;
    while bits != 0 {
        let lane = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let prim = tri.ids[lane];
        if !bvh.passes_through(prim, || h.bary(lane)) {
            let bary = h.bary(lane);
            if !each(Hit {
                t: t[lane],
                prim,
                bary,
            }) {
                return false;
            }
        }
    }
    true
}

/// The walk of [`EveryWalk`] on dominant axis `KZ`.
fn every<N: Entered, const KZ: usize>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    q: &RayQuery,
    out: &mut Vec<Hit>,
) {
    if bvh.root == EMPTY {
        return;
    }
    let mut pending = Pending::new(bvh.root);
    while let Some(current) = pending.pop() {
        match decode(current) {
            Child::Node(i) => bvh.nodes[i].push_entered(kernels, q, &mut pending),
            Child::Triangles { block, count } => {
                block_hits::<N, KZ>(bvh, &q.leaf, (block, count), |hit| {
                    out.push(hit);
                    true
                });
            }
            Child::Analytic { first, count } => {
                for record in &bvh.analytic[first..first + count] {
                    if let Analytic::Instance(i) = record.shape {
                        let instance = &bvh.instances[i as usize];
                        every_in_instance(kernels, bvh, instance, q, out);
                    } else if let Analytic::Csg(i) = record.shape {
                        let (leaf, csg) = (&q.leaf, &bvh.csg[i as usize]);
                        let (o, d) = (leaf.sheared.origin, leaf.sheared.dir);
                        if let Some((t, k)) = csg.intersect(o, d, leaf.t_min, leaf.t_max) {
                            out.push(Hit {
                                t,
                                prim: record.id + k,
                                bary: [0.0; 3],
                            });
                        }
                    } else if let Some(t) = intersect_analytic(bvh, &q.leaf, record) {
                        out.push(Hit {
                            t,
                            prim: record.id,
                            bary: [0.0; 3],
                        });
                    }
                }
            }
        }
    }
}

/// Every hit in an instance: the ray moved into its object space walks the prototype's tree,
/// and each hit comes back with the world parameter and the instance's primitive id.
fn every_in_instance<N: Entered>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    instance: &InstanceRecord,
    q: &RayQuery,
    out: &mut Vec<Hit>,
) {
    let leaf = &q.leaf;
    let (origin, dir) = (leaf.sheared.origin, leaf.sheared.dir);
    let Some(ray) = instance.object_ray(origin, dir, leaf.t_min, leaf.t_max) else {
        return;
    };
    let query = RayQuery::new(ray.origin, ray.dir, ray.t_min, ray.t_max)
        .leaving(leaving_in_instance(leaf.sheared.leaving, instance.first_id));
    let prototype = &bvh.prototypes[instance.prototype as usize];
    let first = out.len();
    EveryWalk {
        kernels,
        bvh: prototype,
        query: &query,
        out,
    }
    .run();
    let mut kept = first;
    for k in first..out.len() {
        let hit = out[k];
        let t = hit.t + ray.shift;
        if t < leaf.t_max {
            out[kept] = Hit {
                t,
                prim: instance.first_id + hit.prim,
                bary: hit.bary,
            };
            kept += 1;
        }
    }
    out.truncate(kept);
}
