//! Refitting a wide BVH (of any width) to moved geometry: the same tree and the same leaves, with the
//! leaves' vertices, spheres, curved shapes and instance transforms read again and every box recomputed bottom-up as the exact union
//! of what it holds. For a scene whose primitives keep their numbering and only move (the frames
//! of a node animation) this replaces a rebuild; the boxes are as tight as a build's for the same
//! tree, though the tree itself is the old pose's.

use obvhs::aabb::Aabb;

use super::leaf::Analytic;
use super::primitives::{Primitives, Shape};
use super::wide::{Bvh, Child, EMPTY, WideNode, decode};

impl<N: WideNode> Bvh<N> {
    /// Refits the tree to the current geometry of `prims` (same numbering as at the build).
    pub fn refit(&mut self, prims: &Primitives) {
        for block in &mut self.triangles {
            for lane in 0..4 {
                let id = block.ids[lane];
                block.set(lane, &prims.triangle_points(id), id);
            }
        }
        for record in &mut self.analytic {
            if let Shape::Sphere { center, radius } = prims.shape(record.id) {
                record.shape = Analytic::Sphere { center, radius };
            }
        }
        self.curved = prims.curved();
        self.csg = prims.csg();
        self.instances = prims.instances();
        if self.root == EMPTY || !matches!(decode(self.root), Child::Node(_)) {
            return;
        }
        // Nodes in pre-order from the root; reversed, every node comes after its descendants.
        let mut order = Vec::with_capacity(self.nodes.len());
        let mut stack = vec![self.root as usize];
        while let Some(n) = stack.pop() {
            order.push(n);
            for &child in self.nodes[n].children() {
                if child != EMPTY
                    && let Child::Node(c) = decode(child)
                {
                    stack.push(c);
                }
            }
        }
        let mut boxes = vec![Aabb::empty(); self.nodes.len()];
        for &n in order.iter().rev() {
            let mut node = self.nodes[n];
            let mut total = Aabb::empty();
            for lane in 0..N::WIDTH {
                let child = node.children()[lane];
                if child == EMPTY {
                    continue;
                }
                let aabb = match decode(child) {
                    Child::Node(c) => boxes[c],
                    Child::Triangles { block, count } => {
                        (0..count).fold(Aabb::empty(), |b, lane| {
                            b.union(&Shape::Triangle(self.triangles[block].get(lane).0).bounds())
                        })
                    }
                    Child::Analytic { first, count } => self.analytic[first..first + count]
                        .iter()
                        .fold(Aabb::empty(), |b, record| {
                            b.union(&match record.shape {
                                Analytic::Sphere { center, radius } => {
                                    Shape::Sphere { center, radius }.bounds()
                                }
                                Analytic::Curved(i) => Shape::Curved {
                                    index: i,
                                    shape: self.curved[i as usize],
                                }
                                .bounds(),
                                Analytic::Csg(i) => {
                                    let (lo, hi) = self.csg[i as usize].bounds();
                                    Aabb::new(lo.into(), hi.into())
                                }
                                Analytic::Instance(i) => self.instances[i as usize].bounds,
                            })
                        }),
                };
                node.set_child(lane, &aabb, child);
                total = total.union(&aabb);
            }
            self.nodes[n] = node;
            boxes[n] = total;
        }
    }
}
