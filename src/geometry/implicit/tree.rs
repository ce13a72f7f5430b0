//! A small bounding volume hierarchy over spheres (a blob's components): boxes split at the
//! median along their longest axis down to leaves of two, walked for every sphere whose box a
//! whole line meets.

use glam::DVec3;

use crate::geometry::bounds::slabs;

/// Most spheres in a leaf.
const LEAF: usize = 2;

#[derive(Clone, Debug, PartialEq)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// The node's range of `order`.
    first: usize,
    count: usize,
    /// An inner node's children.
    children: Option<(usize, usize)>,
}

/// The hierarchy: its nodes (the root first) and the spheres' indices in leaf order.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereTree {
    nodes: Vec<Node>,
    order: Vec<usize>,
}

impl SphereTree {
    /// The hierarchy over the spheres (centre, radius).
    pub fn new(spheres: &[(DVec3, f64)]) -> SphereTree {
        let mut tree = SphereTree {
            nodes: Vec::new(),
            order: (0..spheres.len()).collect(),
        };
        if !spheres.is_empty() {
            tree.build(spheres, 0, spheres.len());
        }
        tree
    }

    /// Builds the node over `order[first..first + count]`; returns its index.
    fn build(&mut self, spheres: &[(DVec3, f64)], first: usize, count: usize) -> usize {
        let range = first..first + count;
        let (lo, hi) = self.order[range.clone()].iter().fold(
            (DVec3::INFINITY, DVec3::NEG_INFINITY),
            |(lo, hi), &i| {
                let (c, r) = spheres[i];
                (lo.min(c - r), hi.max(c + r))
            },
        );
        let index = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            first,
            count,
            children: None,
        });
        if count > LEAF {
            let axis = (hi - lo).max_position();
            self.order[range]
                .sort_unstable_by(|&a, &b| spheres[a].0[axis].total_cmp(&spheres[b].0[axis]));
            let half = count / 2;
            let left = self.build(spheres, first, half);
            let right = self.build(spheres, first + half, count - half);
            self.nodes[index].children = Some((left, right));
        }
        index
    }

    /// Calls `visit(i)` for each sphere whose leaf box the line o + t·d meets.
    pub fn visit(&self, o: DVec3, d: DVec3, visit: &mut impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if slabs(node.lo, node.hi, o, d).is_none() {
                continue;
            }
            match node.children {
                Some((left, right)) => stack.extend([right, left]),
                None => self.order[node.first..node.first + node.count]
                    .iter()
                    .for_each(|&i| visit(i)),
            }
        }
    }
}
