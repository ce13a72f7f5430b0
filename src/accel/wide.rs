//! The wide BVHs that raio traverses, collapsed from the binary PLOC tree (in obvhs's `Bvh2`
//! layout, by `collapse`) by one rule whatever the width: every node holds its children's boxes
//! as exact f32 planes in SoA (one SIMD lane per child; the node types are [`WideNode`]s,
//! four-wide in `node`, eight-wide in `node8`), and a leaf is one block of up to four primitives
//! of one kind.

use std::sync::Arc;

use obvhs::aabb::Aabb;

use super::instance::InstanceRecord;
use super::leaf::{AnalyticRecord, Tri4};
use crate::geometry::csg::Csg;
use crate::geometry::curved::CurvedShape;
use crate::scene::alpha::Cutout;
use crate::simd::Kernels;

/// A child slot with nothing in it (its box is empty, so no ray ever enters it).
pub const EMPTY: u32 = u32::MAX;
const LEAF: u32 = 1 << 31;
const ANALYTIC: u32 = 1 << 30;
const COUNT_SHIFT: u32 = 28;
const INDEX_MASK: u32 = (1 << COUNT_SHIFT) - 1;
/// The most primitives in one leaf: one SIMD block.
pub const LEAF_SIZE: usize = 4;

/// What a child reference points at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Child {
    /// An inner node: `Bvh::nodes[i]`.
    Node(usize),
    /// A leaf: `Bvh::triangles[i]`, whose first `count` lanes are used.
    Triangles {
        /// Block index.
        block: usize,
        /// Triangles in the block.
        count: usize,
    },
    /// A leaf: `Bvh::analytic[first..first + count]`.
    Analytic {
        /// First record.
        first: usize,
        /// Shapes in the leaf.
        count: usize,
    },
}

/// Decodes a child reference (not `EMPTY`).
#[inline(always)]
pub fn decode(child: u32) -> Child {
    if child & LEAF == 0 {
        return Child::Node(child as usize);
    }
    let index = (child & INDEX_MASK) as usize;
    let count = ((child >> COUNT_SHIFT) & 3) as usize + 1;
    if child & ANALYTIC == 0 {
        Child::Triangles {
            block: index,
            count,
        }
    } else {
        Child::Analytic {
            first: index,
            count,
        }
    }
}

pub fn encode_leaf(index: usize, count: usize, analytic: bool) -> u32 {
    assert!(index <= INDEX_MASK as usize, "too many leaves for the BVH");
    let kind = if analytic { ANALYTIC } else { 0 };
    LEAF | kind | ((count as u32 - 1) << COUNT_SHIFT) | index as u32
}

/// An inner node of a wide BVH: the boxes and references of up to `WIDTH` children.
pub trait WideNode: Copy + Send + Sync {
    /// Children per node (at most [`MAX_WIDTH`]).
    const WIDTH: usize;
    /// A node whose slots are all empty.
    const EMPTY: Self;
    /// Puts `child` with box `aabb` in slot `lane`.
    fn set_child(&mut self, lane: usize, aabb: &Aabb, child: u32);
    /// The child references (`EMPTY` for unused slots).
    fn children(&self) -> &[u32];
    /// The child references, to change.
    fn children_mut(&mut self) -> &mut [u32];
    /// Reads a word from each cache line of the node (the portable kernels' prefetch); the
    /// result means nothing.
    fn touch(&self) -> u32;
    /// Prefetches every cache line of the node.
    fn prefetch(&self, kernels: Kernels);
}

/// The widest node the collapse builds.
pub const MAX_WIDTH: usize = 8;

/// The collapsed tree and the primitives it indexes.
#[derive(Debug)]
pub struct Bvh<N> {
    /// The root: `EMPTY` for a scene with no primitive, else a node or a leaf.
    pub root: u32,
    /// Inner nodes.
    pub nodes: Vec<N>,
    /// Triangle leaves.
    pub triangles: Vec<Tri4>,
    /// Analytic leaves (contiguous runs).
    pub analytic: Vec<AnalyticRecord>,
    /// The curved shapes the analytic records point at, by `Scene::curved` index.
    pub curved: Vec<CurvedShape>,
    /// The CSG trees the analytic records point at, by `Scene::csg` index.
    pub csg: Vec<Arc<Csg>>,
    /// The triangles of MASK materials, which the any-hit filter tests (`None`: there are none).
    pub cutout: Option<Cutout>,
    /// The instances the analytic records point at, by `Scene::instances` index.
    pub instances: Vec<InstanceRecord>,
    /// The BVHs of the prototypes the instances draw, in object space, by `Scene::prototypes`
    /// index (empty below the top level: instances do not nest).
    pub prototypes: Vec<Bvh<N>>,
}

impl<N> Default for Bvh<N> {
    /// The tree of a scene with no primitive.
    fn default() -> Bvh<N> {
        Bvh {
            root: EMPTY,
            nodes: Vec::new(),
            triangles: Vec::new(),
            analytic: Vec::new(),
            curved: Vec::new(),
            csg: Vec::new(),
            cutout: None,
            instances: Vec::new(),
            prototypes: Vec::new(),
        }
    }
}

impl<N: WideNode> Bvh<N> {
    /// The any-hit filter: true when a candidate hit of `prim` (barycentrics from `bary`) falls
    /// on a cut-out texel of a MASK material, so the ray goes on. Only flagged triangles pay
    /// for more than a test of `None`.
    #[inline(always)]
    pub fn passes_through(&self, prim: u32, bary: impl FnOnce() -> [f32; 3]) -> bool {
        self.cutout
            .as_ref()
            .is_some_and(|c| c.is_flagged(prim) && c.cuts_out(prim, bary()))
    }
}
