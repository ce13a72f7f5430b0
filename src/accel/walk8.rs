//! Single-ray traversal of the eight-wide BVH. A node step is one `Kernels::enter8` call (the
//! eight slab tests, the entered children's keys sorted far to near) and one store of the sorted
//! child references and one of their keys onto the stack, which grows by the number entered:
//! no branch per child. The single-ray walks take a node's one entered child at once, without
//! the sort and the stores (most nodes of a small tree enter one); the interleaved streams do
//! not, as on incoherent rays that branch on the count mispredicts more than it saves. The walk then pops the nearest entry that may
//! still hold a hit as near as the best one (closest hit) or any entry (any hit).

use std::cmp::Ordering;

use super::node::T_FAR_SCALE;
use super::node8::{Bvh8, Node8};
use super::traverse::{RayQuery, Walk, Walks, any_in_leaf, closest_in_leaf};
use super::wide::{Child, EMPTY, decode};
use crate::scene::Hit;
use crate::simd::{Kernels, SlabRay, key_distance};

/// Slots of the stack's arrays (a power of two, so that an index masked by `SLOTS - 1` needs no
/// bounds check). The arrays are initialised for every single-ray query (the interleaved
/// streams reuse theirs), so they are kept small: 256 bytes, eight vector stores; a walk with
/// more than `SLOTS - 8` pending entries spills to the heap.
const SLOTS: usize = 32;

/// The traversal stack: child references and their keys (`Kernels::enter8`'s: the entry
/// distance rounded down, with the lane in the low bits) in two arrays, into which a node's
/// eight go with one store each, straight from the kernel. A push at a length up to
/// `SLOTS - 8` writes all eight and counts those entered; past that, the entered ones spill to
/// the heap. The walk's answer does not depend on the order it visits pending subtrees in, so
/// the arrays are popped before the spill.
struct Stack8 {
    children: [u32; SLOTS],
    keys: [u32; SLOTS],
    len: usize,
    spill: Vec<(u32, u32)>,
}

impl Stack8 {
    fn new() -> Stack8 {
        Stack8 {
            children: [EMPTY; SLOTS],
            keys: [0; SLOTS],
            len: 0,
            spill: Vec::new(),
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        self.spill.clear();
    }

    /// Tests the children of `node` over [t_min, `far`] and pushes the entered ones far to near
    /// (so the nearest is on top). With `SHORTCUT`, when the ray enters one child, that child,
    /// which the walk takes at once, nothing pushed.
    #[inline(always)]
    fn enter<const SHORTCUT: bool>(
        &mut self,
        kernels: Kernels,
        node: &Node8,
        ray: &SlabRay,
        far: f32,
    ) -> Option<u32> {
        let at = self.len;
        let refs = (&node.planes, &node.children);
        let several = |mask: u32| !SHORTCUT || mask & mask.wrapping_sub(1) != 0;
        let mask = if at <= SLOTS - 8 {
            let keys = <&mut [u32; 8]>::try_from(&mut self.keys[at..at + 8]).expect("eight");
            let out = <&mut [u32; 8]>::try_from(&mut self.children[at..at + 8]).expect("eight");
            let mask = kernels.enter8::<SHORTCUT>(refs, ray, far, T_FAR_SCALE, (keys, out));
            if several(mask) {
                self.len = at + mask.count_ones() as usize;
            }
            mask
        } else {
            let (mut keys, mut out) = ([0; 8], [0; 8]);
            let mask =
                kernels.enter8::<SHORTCUT>(refs, ray, far, T_FAR_SCALE, (&mut keys, &mut out));
            if several(mask) {
                let n = mask.count_ones() as usize;
                self.spill.extend(out.into_iter().zip(keys).take(n));
            }
            mask
        };
        (SHORTCUT && mask.is_power_of_two())
            .then(|| node.children[mask.trailing_zeros() as usize & 7])
    }

    /// An entry (a child reference and its key): the top of the arrays, else of the spill.
    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len == 0 {
            return self.spill.pop();
        }
        self.len -= 1;
        let at = self.len & (SLOTS - 1);
        Some((self.children[at], self.keys[at]))
    }
}

/// The state of one ray's closest-hit traversal of the eight-wide BVH; with `SHORTCUT`, a node
/// entering one child skips the sort and the stores (see [`Kernels::enter8`]).
pub struct Closest8<const SHORTCUT: bool> {
    stack: Stack8,
    current: u32,
    best: Hit,
    /// The far end of the node test: the best hit's t or the ray's t_max, whichever is nearer.
    far: f32,
}

impl<const SHORTCUT: bool> Walk for Closest8<SHORTCUT> {
    type Node = Node8;
    type Answer = Hit;

    fn new() -> Self {
        Closest8 {
            stack: Stack8::new(),
            current: EMPTY,
            best: super::traverse::NO_HIT,
            far: f32::INFINITY,
        }
    }

    #[inline(always)]
    fn restart(&mut self, bvh: &Bvh8, q: &RayQuery) {
        self.stack.clear();
        self.current = bvh.root;
        self.best = super::traverse::NO_HIT;
        self.far = q.leaf.t_max;
    }

    #[inline(always)]
    fn current(&self) -> u32 {
        self.current
    }

    /// Visits the current node (pushing the children it enters) or tests the current leaf,
    /// then pops the nearest pending subtree that may still hold a hit as near as the best one.
    #[inline(always)]
    fn step<const KZ: usize>(&mut self, kernels: Kernels, bvh: &Bvh8, q: &RayQuery) {
        match decode(self.current) {
            Child::Node(i) => {
                let far = self.far;
                if let Some(child) =
                    self.stack
                        .enter::<SHORTCUT>(kernels, &bvh.nodes[i], &q.slab, far)
                {
                    self.current = child;
                    return;
                }
            }
            leaf => {
                closest_in_leaf::<Node8, KZ>(kernels, bvh, &q.leaf, leaf, &mut self.best);
                self.far = self.best.t.min(q.leaf.t_max);
            }
        }
        // The keys' distances are rounded (down), hence the same scale as in the node test.
        let bound = self.best.t * T_FAR_SCALE;
        loop {
            let Some((child, key)) = self.stack.pop() else {
                self.current = EMPTY;
                return;
            };
            if key_distance(key).partial_cmp(&bound) != Some(Ordering::Greater) {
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

/// The state of one ray's any-hit traversal of the eight-wide BVH; `SHORTCUT` as for
/// [`Closest8`].
pub struct Any8<const SHORTCUT: bool> {
    stack: Stack8,
    current: u32,
    hit: bool,
}

impl<const SHORTCUT: bool> Walk for Any8<SHORTCUT> {
    type Node = Node8;
    type Answer = bool;

    fn new() -> Self {
        Any8 {
            stack: Stack8::new(),
            current: EMPTY,
            hit: false,
        }
    }

    #[inline(always)]
    fn restart(&mut self, bvh: &Bvh8, _: &RayQuery) {
        self.stack.clear();
        self.current = bvh.root;
        self.hit = false;
    }

    #[inline(always)]
    fn current(&self) -> u32 {
        self.current
    }

    /// Visits the current node or tests the current leaf, then pops whatever is on top.
    #[inline(always)]
    fn step<const KZ: usize>(&mut self, kernels: Kernels, bvh: &Bvh8, q: &RayQuery) {
        match decode(self.current) {
            Child::Node(i) => {
                let far = q.leaf.t_max;
                if let Some(child) =
                    self.stack
                        .enter::<SHORTCUT>(kernels, &bvh.nodes[i], &q.slab, far)
                {
                    self.current = child;
                    return;
                }
            }
            leaf => {
                if any_in_leaf::<Node8, KZ>(kernels, bvh, &q.leaf, leaf) {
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

/// Instances' prototypes are walked one ray at a time, with the shortcut.
impl Walks for Node8 {
    type Closest = Closest8<true>;
    type Any = Any8<true>;
}
