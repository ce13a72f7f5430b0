//! Starting the fetch of what a child reference points at (a node's or a leaf block's cache
//! lines) before the walk gets there: a prefetch with the AVX2 kernels, a read of a word of each
//! line with the portable ones.

use super::wide::{Bvh, Child, EMPTY, WideNode, decode};
use crate::simd::Kernels;

impl<N: WideNode> Bvh<N> {
    /// Reads a word from each cache line of what `child` points at, so that the fetch starts now
    /// (the portable kernels' prefetch); the result means nothing and is to be folded into a sink.
    #[inline(always)]
    fn touch(&self, child: u32) -> u32 {
        if child == EMPTY {
            return 0;
        }
        match decode(child) {
            Child::Node(i) => self.nodes[i].touch(),
            Child::Triangles { block, .. } => {
                let t = &self.triangles[block];
                t.v[0][0].x.to_bits() ^ t.v[1][1].x.to_bits() ^ t.v[2][2].x.to_bits() ^ t.ids[0]
            }
            Child::Analytic { .. } => 0,
        }
    }

    /// Prefetches every cache line of what `child` points at (nothing with the portable kernels).
    #[inline(always)]
    pub fn prefetch(&self, kernels: Kernels, child: u32) {
        if child == EMPTY || kernels == Kernels::Portable {
            return;
        }
        match decode(child) {
            Child::Node(i) => self.nodes[i].prefetch(kernels),
            Child::Triangles { block, .. } => {
                let t = &self.triangles[block];
                kernels.prefetch(&t.v[0][0]);
                kernels.prefetch(&t.v[1][1]);
                kernels.prefetch(&t.v[2][2]);
                kernels.prefetch(&t.ids);
            }
            Child::Analytic { .. } => {}
        }
    }

    /// Starts the fetch of what `child` points at, so that it is in cache when the walk gets
    /// there: a prefetch, or with the portable kernels a read of each cache line whose result
    /// (which means nothing) is to be folded into a sink.
    #[inline(always)]
    pub fn fetch(&self, kernels: Kernels, child: u32) -> u32 {
        if kernels == Kernels::Portable {
            return self.touch(child);
        }
        self.prefetch(kernels, child);
        0
    }
}
