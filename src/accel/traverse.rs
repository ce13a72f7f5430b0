//! Single-ray traversal of the four-wide BVH: closest hit (children visited nearest first,
//! subtrees culled once they start beyond the best hit) and any hit (shadow rays: no ordering,
//! stop at the first hit); and what every width's walks share: the prepared ray, the leaf tests
//! and the [`Walk`] interface. The ray's dominant axis is a const parameter all the way down.

use std::cmp::Ordering;
use std::marker::PhantomData;

use glam::{Vec3, Vec4};

use super::instance::InstanceRecord;
use super::leaf::{Analytic, AnalyticRecord};
use super::node::{Bvh4, Node4, NodeRay, T_FAR_SCALE, intersect_node4};
use super::sphere::intersect_sphere;
use super::triangle4::{ShearedRay4, intersect_tri4};
use super::wide::{Bvh, Child, EMPTY, WideNode, decode};
use crate::geometry::ray::{NO_PRIM, Ray};
use crate::scene::Hit;
use crate::simd::{Kernel, Kernels, SlabRay};

/// A ray as the primitive tests of a leaf need it.
#[derive(Clone, Copy, Debug)]
pub struct LeafRay {
    /// The ray's origin and direction, with the shear of the watertight triangle test.
    pub sheared: ShearedRay4,
    /// Lower end of the (open) parameter interval.
    pub t_min: f32,
    /// Upper end of the (open) parameter interval.
    pub t_max: f32,
}

/// A ray prepared for every test of a traversal.
#[derive(Clone, Copy, Debug)]
pub struct RayQuery {
    /// The ray for the four-wide node test.
    pub node: NodeRay,
    /// The ray for the eight-wide node test.
    pub slab: SlabRay,
    /// The ray for the leaf tests.
    pub leaf: LeafRay,
    /// The dominant axis of the direction (`ShearedRay::kz`).
    pub kz: usize,
}

impl RayQuery {
    /// Prepares a ray with a finite, non-zero direction and t_min < t_max: the values of
    /// `ShearedRay::new` and of the node test's reciprocal (±1e30 for |d| < 1e-30), computed
    /// with the same correctly rounded operations, three lanes at a time.
    #[inline(always)]
    pub fn new(origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> RayQuery {
        let abs = dir.abs();
        let kz = if abs.x > abs.y {
            if abs.x > abs.z { 0 } else { 2 }
        } else if abs.y > abs.z {
            1
        } else {
            2
        };
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        let d = dir.extend(1.0);
        let small = d.abs().cmplt(Vec4::splat(1e-30));
        let inv = Vec4::select(small, Vec4::splat(1e30).copysign(d), Vec4::ONE / d).truncate();
        let shear = Vec4::new(-dir[kx], -dir[ky], 1.0, 1.0) / Vec4::splat(dir[kz]);
        RayQuery {
            node: NodeRay {
                origin,
                inv_dir: inv,
                negative: [inv.x, inv.y, inv.z].map(f32::is_sign_negative),
                t_min: t_min.max(0.0),
            },
            slab: SlabRay::new(origin.to_array(), inv.to_array(), t_min.max(0.0)),
            leaf: LeafRay {
                sheared: ShearedRay4 {
                    origin,
                    dir,
                    shear: shear.truncate(),
                    leaving: NO_PRIM,
                },
                t_min,
                t_max,
            },
            kz,
        }
    }

    /// The query of `ray` (its t_min clamped at 0), which does not meet the triangle it leaves.
    #[inline(always)]
    pub fn of(ray: &Ray) -> RayQuery {
        RayQuery::new(ray.origin, ray.dir, ray.t_min.max(0.0), ray.t_max).leaving(ray.leaving)
    }

    /// The same query for a ray that leaves triangle `prim` ([`NO_PRIM`]: none).
    #[inline(always)]
    pub fn leaving(mut self, prim: u32) -> RayQuery {
        self.leaf.sheared.leaving = prim;
        self
    }
}

/// The id in an instance's prototype (whose first triangle is `first_id` in the world) of the
/// world triangle `prim` a ray leaves: a triangle of another instance or of the world maps to
/// an id the prototype does not hold.
#[inline(always)]
pub(super) fn leaving_in_instance(prim: u32, first_id: u32) -> u32 {
    if prim == NO_PRIM {
        NO_PRIM
    } else {
        prim.wrapping_sub(first_id)
    }
}

const INLINE_STACK: usize = 64;

/// The traversal stack: child references with their entry distances. It lives on the call
/// stack and only spills to the heap for trees deeper than any sane build makes.
struct Stack {
    entries: [(u32, f32); INLINE_STACK],
    len: usize,
    spill: Vec<(u32, f32)>,
}

impl Stack {
    fn new() -> Stack {
        Stack {
            entries: [(EMPTY, 0.0); INLINE_STACK],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    fn push(&mut self, child: u32, t: f32) {
        if self.len < INLINE_STACK {
            self.entries[self.len] = (child, t);
            self.len += 1;
        } else {
            self.spill.push((child, t));
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        self.spill.clear();
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, f32)> {
        if !self.spill.is_empty() {
            return self.spill.pop();
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.entries[self.len])
    }
}

/// Keeps `candidate` when it is nearer than `best`, or as near with a lower primitive id.
#[inline(always)]
pub fn consider(best: &mut Hit, t: f32, prim: u32, bary: impl FnOnce() -> [f32; 3]) {
    if t < best.t || (t == best.t && prim < best.prim) {
        *best = Hit {
            t,
            prim,
            bary: bary(),
        };
    }
}

/// A node type with its single-ray walks, which instance leaves run on their prototypes' trees.
pub trait Walks: WideNode {
    /// The closest-hit walk.
    type Closest: Walk<Node = Self, Answer = Hit>;
    /// The any-hit walk.
    type Any: Walk<Node = Self, Answer = bool>;
}

impl Walks for Node4 {
    type Closest = Closest;
    type Any = Any;
}

/// The nearest t in (t_min, t_max) where the ray meets an analytic shape of a leaf.
#[inline(always)]
pub fn intersect_analytic<N>(bvh: &Bvh<N>, q: &LeafRay, record: &AnalyticRecord) -> Option<f32> {
    match record.shape {
        Analytic::Sphere { center, radius } => intersect_sphere(
            q.sheared.origin,
            q.sheared.dir,
            center,
            radius,
            q.t_min,
            q.t_max,
        ),
        Analytic::Curved(i) => {
            bvh.curved[i as usize].intersect(q.sheared.origin, q.sheared.dir, q.t_min, q.t_max)
        }
        Analytic::Csg(i) => bvh.csg[i as usize]
            .intersect(q.sheared.origin, q.sheared.dir, q.t_min, q.t_max)
            .map(|(t, _)| t),
        // Instances are walked by `closest_in_instance` and `any_in_instance`.
        Analytic::Instance(_) => None,
    }
}

/// The closest hit in an instance: the ray moved into its object space walks its prototype's
/// BVH (with the walk of every BVH), and the hit comes back with the world parameter and the
/// instance's primitive id.
#[inline(never)]
fn closest_in_instance<N: Walks>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    instance: &InstanceRecord,
    q: &LeafRay,
    best: &mut Hit,
) {
    let Some(ray) = instance.object_ray(
        q.sheared.origin,
        q.sheared.dir,
        q.t_min,
        q.t_max.min(best.t),
    ) else {
        return;
    };
    let query = RayQuery::new(ray.origin, ray.dir, ray.t_min, ray.t_max)
        .leaving(leaving_in_instance(q.sheared.leaving, instance.first_id));
    let prototype = &bvh.prototypes[instance.prototype as usize];
    let hit = kernels.run(OneRay::<N::Closest>::new(kernels, prototype, &query));
    let t = hit.t + ray.shift;
    if hit.prim != u32::MAX && t < q.t_max {
        consider(best, t, instance.first_id + hit.prim, || hit.bary);
    }
}

/// True when anything of an instance lies on the ray in (t_min, t_max).
#[inline(never)]
fn any_in_instance<N: Walks>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    instance: &InstanceRecord,
    q: &LeafRay,
) -> bool {
    let Some(ray) = instance.object_ray(q.sheared.origin, q.sheared.dir, q.t_min, q.t_max) else {
        return false;
    };
    let query = RayQuery::new(ray.origin, ray.dir, ray.t_min, ray.t_max)
        .leaving(leaving_in_instance(q.sheared.leaving, instance.first_id));
    let prototype = &bvh.prototypes[instance.prototype as usize];
    kernels.run(OneRay::<N::Any>::new(kernels, prototype, &query))
}

/// Tests one leaf for the closest hit.
#[inline(always)]
pub fn closest_in_leaf<N: Walks, const KZ: usize>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    q: &LeafRay,
    leaf: Child,
    best: &mut Hit,
) {
    match leaf {
        Child::Triangles { block, count } => {
            let tri = &bvh.triangles[block];
            if let Some(h) = intersect_tri4::<KZ>(&q.sheared, tri, count, q.t_min, q.t_max, best.t)
            {
                let t = h.t.to_array();
                let mut bits = h.mask;
                while bits != 0 {
                    let lane = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    if !bvh.passes_through(tri.ids[lane], || h.bary(lane)) {
                        consider(best, t[lane], tri.ids[lane], || h.bary(lane));
                    }
                }
            }
        }
        Child::Analytic { first, count } => {
            for record in &bvh.analytic[first..first + count] {
                if let Analytic::Instance(i) = record.shape {
                    closest_in_instance(kernels, bvh, &bvh.instances[i as usize], q, best);
                } else if let Analytic::Csg(i) = record.shape {
                    let (o, d) = (q.sheared.origin, q.sheared.dir);
                    if let Some((t, leaf)) = bvh.csg[i as usize].intersect(o, d, q.t_min, best.t) {
                        consider(best, t, record.id + leaf, || [0.0; 3]);
                    }
                } else if let Some(t) = intersect_analytic(bvh, q, record) {
                    consider(best, t, record.id, || [0.0; 3]);
                }
            }
        }
        Child::Node(_) => unreachable!("not a leaf"),
    }
}

/// True when the leaf holds anything in (t_min, t_max).
#[inline(always)]
pub fn any_in_leaf<N: Walks, const KZ: usize>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    q: &LeafRay,
    leaf: Child,
) -> bool {
    match leaf {
        Child::Triangles { block, count } => {
            let tri = &bvh.triangles[block];
            intersect_tri4::<KZ>(&q.sheared, tri, count, q.t_min, q.t_max, f32::INFINITY)
                .is_some_and(|h| {
                    bvh.cutout.is_none()
                        || (0..4).any(|lane| {
                            h.mask >> lane & 1 != 0
                                && !bvh.passes_through(tri.ids[lane], || h.bary(lane))
                        })
                })
        }
        Child::Analytic { first, count } => {
            bvh.analytic[first..first + count]
                .iter()
                .any(|record| match record.shape {
                    Analytic::Instance(i) => {
                        any_in_instance(kernels, bvh, &bvh.instances[i as usize], q)
                    }
                    _ => intersect_analytic(bvh, q, record).is_some(),
                })
        }
        Child::Node(_) => unreachable!("not a leaf"),
    }
}

/// A single-ray traversal advanced one node or leaf at a time, so that several can be
/// interleaved (see `stream`).
pub trait Walk {
    /// The nodes of the tree walked.
    type Node: Walks;
    /// What the finished traversal answers.
    type Answer: Copy;
    /// A traversal that has not started; its answer is the no-hit one.
    fn new() -> Self;
    /// Starts over at the root for a new ray, `q`.
    fn restart(&mut self, bvh: &Bvh<Self::Node>, q: &RayQuery);
    /// What is visited next.
    fn current(&self) -> u32;
    /// True once there is nothing left to do.
    #[inline(always)]
    fn is_done(&self) -> bool {
        self.current() == EMPTY
    }
    /// Visits the current node or leaf, with `kernels`.
    fn step<const KZ: usize>(&mut self, kernels: Kernels, bvh: &Bvh<Self::Node>, q: &RayQuery);
    /// The answer so far.
    fn answer(&self) -> Self::Answer;
}

/// The state of one ray's closest-hit traversal, advanced a node or a leaf at a time.
pub struct Closest {
    stack: Stack,
    current: u32,
    /// The best hit so far (prim `u32::MAX` while there is none).
    pub best: Hit,
    /// The far end of the node test: the best hit's t or the ray's t_max, whichever is nearer.
    far: f32,
}

impl Walk for Closest {
    type Node = Node4;
    type Answer = Hit;

    /// A traversal that has not started.
    fn new() -> Self {
        Closest {
            stack: Stack::new(),
            current: EMPTY,
            best: NO_HIT,
            far: f32::INFINITY,
        }
    }

    /// Starts over at the root for a new ray.
    #[inline(always)]
    fn restart(&mut self, bvh: &Bvh4, q: &RayQuery) {
        self.stack.clear();
        self.current = bvh.root;
        self.best = NO_HIT;
        self.far = q.leaf.t_max;
    }

    /// What is visited next.
    #[inline(always)]
    fn current(&self) -> u32 {
        self.current
    }

    /// Visits the current node (choosing the next one) or tests the current leaf (then takes
    /// the nearest pending subtree that may still hold a hit as near as the best one).
    #[inline(always)]
    fn step<const KZ: usize>(&mut self, kernels: Kernels, bvh: &Bvh4, q: &RayQuery) {
        match decode(self.current) {
            Child::Node(i) => {
                let node = &bvh.nodes[i];
                let (mask, t_near) = intersect_node4(node, &q.node, self.far);
                if mask & (mask.wrapping_sub(1)) == 0 && mask != 0 {
                    self.current = node.children[mask.trailing_zeros() as usize];
                    return;
                }
                if mask != 0 {
                    // Sort the entered children near to far without branches; descend into the
                    // nearest and push the others far to near.
                    let order = sort_by_entry(mask, t_near);
                    let n = mask.count_ones() as usize;
                    for &key in order[1..n].iter().rev() {
                        let lane = (key & 3) as usize;
                        self.stack
                            .push(node.children[lane], f32::from_bits((key >> 32) as u32));
                    }
                    self.current = node.children[(order[0] & 3) as usize];
                    return;
                }
            }
            leaf => {
                closest_in_leaf::<Node4, KZ>(kernels, bvh, &q.leaf, leaf, &mut self.best);
                self.far = self.best.t.min(q.leaf.t_max);
            }
        }
        // The entry distances are rounded, hence the same scale as in the node test.
        let bound = self.best.t * T_FAR_SCALE;
        loop {
            let Some((child, t)) = self.stack.pop() else {
                self.current = EMPTY;
                return;
            };
            if t.partial_cmp(&bound) != Some(Ordering::Greater) {
                self.current = child;
                return;
            }
        }
    }

    #[inline(always)]
    fn answer(&self) -> Hit {
        self.best
    }
}

/// The entered lanes of `mask` as keys (entry distance's bits above, lane below), nearest first;
/// the lanes not entered sort last. Entry distances are non-negative (or NaN), so their bits
/// order as the distances do.
#[inline(always)]
fn sort_by_entry(mask: u32, t_near: Vec4) -> [u64; 4] {
    let t = t_near.to_array();
    let mut k: [u64; 4] = std::array::from_fn(|lane| {
        if mask >> lane & 1 != 0 {
            u64::from(t[lane].to_bits()) << 32 | lane as u64
        } else {
            u64::MAX
        }
    });
    for (a, b) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        let (lo, hi) = (k[a].min(k[b]), k[a].max(k[b]));
        k[a] = lo;
        k[b] = hi;
    }
    k
}

/// No hit yet.
pub const NO_HIT: Hit = Hit {
    t: f32::INFINITY,
    prim: u32::MAX,
    bary: [0.0; 3],
};

/// One ray's walk from the root to its answer with `state` (which a caller may reuse from ray to
/// ray, as its set-up is the costly part of a short walk).
#[inline(always)]
pub fn walk<W: Walk, const KZ: usize>(
    state: &mut W,
    kernels: Kernels,
    bvh: &Bvh<W::Node>,
    q: &RayQuery,
) -> W::Answer {
    state.restart(bvh, q);
    while !state.is_done() {
        state.step::<KZ>(kernels, bvh, q);
    }
    state.answer()
}

/// The state of one ray's any-hit traversal.
pub struct Any {
    stack: Stack,
    current: u32,
    /// Set once something is hit.
    pub hit: bool,
}

impl Walk for Any {
    type Node = Node4;
    type Answer = bool;

    /// A traversal that has not started.
    fn new() -> Self {
        Any {
            stack: Stack::new(),
            current: EMPTY,
            hit: false,
        }
    }

    /// Starts over at the root for a new ray.
    #[inline(always)]
    fn restart(&mut self, bvh: &Bvh4, _: &RayQuery) {
        self.stack.clear();
        self.current = bvh.root;
        self.hit = false;
    }

    /// What is visited next.
    #[inline(always)]
    fn current(&self) -> u32 {
        self.current
    }

    /// Visits the current node or tests the current leaf.
    #[inline(always)]
    fn step<const KZ: usize>(&mut self, kernels: Kernels, bvh: &Bvh4, q: &RayQuery) {
        match decode(self.current) {
            Child::Node(i) => {
                let node = &bvh.nodes[i];
                let (mask, _) = intersect_node4(node, &q.node, q.leaf.t_max);
                if mask != 0 {
                    let mut bits = mask & (mask - 1);
                    while bits != 0 {
                        let lane = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        self.stack.push(node.children[lane], 0.0);
                    }
                    self.current = node.children[mask.trailing_zeros() as usize];
                    return;
                }
            }
            leaf => {
                if any_in_leaf::<Node4, KZ>(kernels, bvh, &q.leaf, leaf) {
                    self.hit = true;
                    self.current = EMPTY;
                    return;
                }
            }
        }
        self.current = self.stack.pop().map_or(EMPTY, |(child, _)| child);
    }

    #[inline(always)]
    fn answer(&self) -> bool {
        self.hit
    }
}

/// One ray's walk `W` (closest or any hit, of either width) on its dominant axis, as work for
/// `Kernels::run`, run with `kernels` (the kernels it is run with).
pub struct OneRay<'a, W: Walk> {
    kernels: Kernels,
    bvh: &'a Bvh<W::Node>,
    query: &'a RayQuery,
    walk: PhantomData<W>,
}

impl<'a, W: Walk> OneRay<'a, W> {
    /// The walk of `query` in `bvh`, run with `kernels`.
    pub fn new(kernels: Kernels, bvh: &'a Bvh<W::Node>, query: &'a RayQuery) -> Self {
        OneRay {
            kernels,
            bvh,
            query,
            walk: PhantomData,
        }
    }
}

impl<W: Walk> Kernel for OneRay<'_, W> {
    type Output = W::Answer;

    #[inline(always)]
    fn run(self) -> W::Answer {
        let OneRay {
            kernels,
            bvh,
            query,
            ..
        } = self;
        let state = &mut W::new();
        match query.kz {
            0 => walk::<W, 0>(state, kernels, bvh, query),
            1 => walk::<W, 1>(state, kernels, bvh, query),
            _ => walk::<W, 2>(state, kernels, bvh, query),
        }
    }
}
