//! Constructive solid geometry: closed solids (sphere, box, closed cylinder and cone, torus,
//! closed triangle mesh) combined by union, merge, intersection and difference, nested to any
//! depth, traced exactly by Roth's ray casting of solids (S. D. Roth, "Ray casting for modeling
//! solids", *Computer Graphics and Image Processing* 18, 1982): each solid gives the stretches of
//! the whole line that lie inside it, and the tree combines them bottom-up (`combine.rs`), so the
//! state at the ray's own origin (inside a glass solid, say) follows from the line, with no
//! inside test at the origin and no tolerance.
//!
//! The semantics are POV-Ray 3.7's: a union keeps every surface of its operands (inner ones
//! too), a merge drops the inner ones, a difference keeps the first operand's surface outside
//! the others and the others' surfaces inside the first; every surface belongs to one solid (a
//! leaf), whose number the hit reports so that its normal and material are that solid's. A
//! surface of a subtracted solid faces the other way ([`Csg::inverted`]).
//!
//! This file holds the tree and its queries; `solid.rs` the solids' spans, inside tests and
//! surface points, `combine.rs` the boolean combination of events, `mesh.rs` the closed mesh.

mod combine;
mod mesh;
mod solid;

use glam::{DVec3, Vec3};

pub use combine::{Event, Op, combine};
pub use mesh::ClosedMesh;
pub use solid::{Solid, SolidKind};

pub use crate::geometry::bounds::slabs;

use crate::geometry::curved::CurvedPoint;

/// A node of a CSG tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// `Csg::solids[i]`.
    Leaf(u32),
    /// `op` of two subtrees (an n-ary operation is a chain of these, folded from the left).
    Op(Op, Box<Node>, Box<Node>),
}

/// A CSG tree over its solids, with the box of each node.
#[derive(Clone, Debug, PartialEq)]
pub struct Csg {
    /// The root.
    pub root: Node,
    /// The leaves' solids, by leaf number.
    pub solids: Vec<Solid>,
    /// Per leaf: whether it is subtracted an odd number of times (its surface then bounds the
    /// result from outside it, and the outward normal is its inward one).
    pub inverted: Vec<bool>,
    /// Per leaf, its box.
    boxes: Vec<(DVec3, DVec3)>,
}

impl Csg {
    /// The tree `root` over `solids` (which it must number in full: the caller checks).
    pub fn new(root: Node, solids: Vec<Solid>) -> Csg {
        let mut inverted = vec![false; solids.len()];
        mark_inverted(&root, false, &mut inverted);
        let boxes = solids.iter().map(Solid::bounds).collect();
        Csg {
            root,
            solids,
            inverted,
            boxes,
        }
    }

    /// What is wrong with the tree's solids, if anything.
    pub fn check(&self) -> Result<(), String> {
        for (i, s) in self.solids.iter().enumerate() {
            s.check()
                .map_err(|e| format!("operand {} ({}): {e}", i + 1, s.name()))?;
        }
        if self.solids.is_empty() {
            return Err("it has no operands".to_string());
        }
        Ok(())
    }

    /// The events of the whole line o + t·d on the tree's surface, sorted by t.
    pub fn events(&self, o: DVec3, d: DVec3) -> Vec<Event> {
        self.walk(&self.root, &mut |i| {
            let mut out = Vec::new();
            let (lo, hi) = self.boxes[i as usize];
            if slabs(lo, hi, o, d).is_some() {
                self.solids[i as usize].spans(o, d, &mut |t0, t1| {
                    out.push(event(t0, i, false, true));
                    out.push(event(t1, i, true, false));
                });
            }
            (out, false)
        })
        .0
    }

    /// The tree's events from each leaf's events and whether the line starts inside it, as
    /// `leaf` gives them: the whole line's (the tracer), or a sample's depth-sorted fragments
    /// from the eye on (the rasterizer's A-buffer). Returns the events and the start state.
    pub fn walk(
        &self,
        node: &Node,
        leaf: &mut impl FnMut(u32) -> (Vec<Event>, bool),
    ) -> (Vec<Event>, bool) {
        match node {
            Node::Leaf(i) => leaf(*i),
            Node::Op(op, a, b) => {
                let (left, in_a) = self.walk(a, leaf);
                if left.is_empty() && !in_a && matches!(op, Op::Intersection | Op::Difference) {
                    // Nothing of the first operand on the line: nothing of the result either.
                    return (left, false);
                }
                let (right, in_b) = self.walk(b, leaf);
                (
                    combine(*op, &left, &right, (in_a, in_b)),
                    op.apply(in_a, in_b),
                )
            }
        }
    }

    /// The first surface the f64 ray meets at t in (t_min, t_max), and its leaf.
    pub fn intersect_f64(&self, o: DVec3, d: DVec3, t_min: f64, t_max: f64) -> Option<(f64, u32)> {
        self.events(o, d)
            .into_iter()
            .find(|e| e.t > t_min && e.t < t_max)
            .map(|e| (e.t, e.leaf))
    }

    /// The smallest t whose f32 value lies in (t_min, t_max) where the ray meets the surface,
    /// and the leaf whose surface it is.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<(f32, u32)> {
        self.events(origin.as_dvec3(), dir.as_dvec3())
            .into_iter()
            .map(|e| (e.t as f32, e.leaf))
            .find(|&(t, _)| t > t_min && t < t_max)
    }

    /// True when the world point `p` lies inside the combined solid (exact inside tests of
    /// every solid, combined by the tree's operations).
    pub fn contains(&self, p: DVec3) -> bool {
        self.node_contains(&self.root, p)
    }

    fn node_contains(&self, node: &Node, p: DVec3) -> bool {
        match node {
            Node::Leaf(i) => self.solids[*i as usize].contains(p),
            Node::Op(op, a, b) => op.apply(self.node_contains(a, p), self.node_contains(b, p)),
        }
    }

    /// The surface point of leaf `leaf` nearest the world point `p`, its normal pointing out of
    /// the combined solid (turned for a subtracted leaf).
    pub fn surface_at(&self, leaf: u32, p: DVec3) -> CurvedPoint {
        let mut point = self.solids[leaf as usize].surface_at(p);
        if self.inverted[leaf as usize] {
            point.normal = -point.normal;
        }
        point
    }

    /// The box of the combined solid (an intersection's is the overlap of its operands', a
    /// difference's its first operand's), in f32, padded.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.node_bounds(&self.root);
        let pad = 1e-6 * (lo.abs().max(hi.abs()) + (hi - lo).abs()) + DVec3::splat(1e-30);
        ((lo - pad).as_vec3(), (hi + pad).as_vec3())
    }

    fn node_bounds(&self, node: &Node) -> (DVec3, DVec3) {
        match node {
            Node::Leaf(i) => self.boxes[*i as usize],
            Node::Op(op, a, b) => {
                let ((la, ha), (lb, hb)) = (self.node_bounds(a), self.node_bounds(b));
                match op {
                    Op::Union | Op::Merge => (la.min(lb), ha.max(hb)),
                    Op::Intersection => (la.max(lb), ha.min(hb).max(la.max(lb))),
                    Op::Difference => (la, ha),
                }
            }
        }
    }
}

fn event(t: f64, leaf: u32, before: bool, after: bool) -> Event {
    Event {
        t,
        leaf,
        before,
        after,
    }
}

/// Marks the leaves below `node` that are subtracted an odd number of times.
fn mark_inverted(node: &Node, flipped: bool, out: &mut [bool]) {
    match node {
        Node::Leaf(i) => out[*i as usize] = flipped,
        Node::Op(op, a, b) => {
            mark_inverted(a, flipped, out);
            mark_inverted(b, flipped ^ (*op == Op::Difference), out);
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DAffine3;

    use super::*;

    fn ball(x: f64) -> Solid {
        Solid::new(
            SolidKind::Sphere {
                center: DVec3::new(x, 0.0, 0.0),
                radius: 1.0,
            },
            DAffine3::IDENTITY,
        )
    }

    fn pair(op: Op) -> Csg {
        let root = Node::Op(op, Box::new(Node::Leaf(0)), Box::new(Node::Leaf(1)));
        Csg::new(root, vec![ball(0.0), ball(1.0)])
    }

    #[test]
    fn lens_and_crescent_along_the_axis() {
        let o = DVec3::new(-5.0, 0.0, 0.0);
        let lens = pair(Op::Intersection);
        assert_eq!(lens.intersect_f64(o, DVec3::X, 0.0, 1e9), Some((5.0, 1)));
        let crescent = pair(Op::Difference);
        assert_eq!(
            crescent.intersect_f64(o, DVec3::X, 0.0, 1e9),
            Some((4.0, 0))
        );
        // From inside the crescent, the next surface is the cut (the subtracted ball's).
        assert_eq!(
            crescent.intersect_f64(o, DVec3::X, 4.5, 1e9),
            Some((5.0, 1))
        );
        assert!(crescent.inverted[1] && !crescent.inverted[0]);
        let n = crescent.surface_at(1, DVec3::ZERO);
        assert!(n.normal.abs_diff_eq(DVec3::X, 1e-12), "{n:?}");
        assert!(crescent.contains(DVec3::new(-0.5, 0.0, 0.0)));
        assert!(!crescent.contains(DVec3::new(0.5, 0.0, 0.0)));
    }
}
