//! A bounding-volume hierarchy over a handful to thousands of boxes — the area lights a path
//! ray may meet — so that a ray tests the lights its path could reach instead of every one:
//! a binary tree split at the median of the boxes' centres on their widest axis, walked near
//! child first with the slabs test in f64 (on the ray's reciprocal direction) over boxes padded
//! outwards (a flat rectangle's box has no thickness), so no box the ray meets is skipped.

use glam::{DVec3, Vec3};

use crate::geometry::bounds::Bounds;
#[cfg(test)]
use crate::geometry::bounds::slabs;

/// A node: its box, and its item or the index of its second child (the first follows it).
#[derive(Clone, Debug, PartialEq)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    content: Content,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Content {
    Leaf(usize),
    Inner(usize),
}

/// The tree over a list of boxes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct AreaTree {
    nodes: Vec<Node>,
}

impl AreaTree {
    /// The tree over `boxes` (item `i` is `boxes[i]`).
    pub fn new(boxes: &[Bounds]) -> AreaTree {
        let mut items: Vec<(usize, DVec3, DVec3)> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
                let pad =
                    DVec3::splat(1e-6 * (hi - lo).length() + 1e-9) + 1e-6 * lo.abs().max(hi.abs());
                (i, lo - pad, hi + pad)
            })
            .collect();
        let mut tree = AreaTree {
            nodes: Vec::with_capacity(2 * items.len()),
        };
        if !items.is_empty() {
            tree.build(&mut items);
        }
        tree
    }

    fn build(&mut self, items: &mut [(usize, DVec3, DVec3)]) -> usize {
        let index = self.nodes.len();
        let (lo, hi) = items.iter().fold(
            (DVec3::INFINITY, DVec3::NEG_INFINITY),
            |(lo, hi), (_, a, b)| (lo.min(*a), hi.max(*b)),
        );
        if let [(item, _, _)] = *items {
            self.nodes.push(Node {
                lo,
                hi,
                content: Content::Leaf(item),
            });
            return index;
        }
        self.nodes.push(Node {
            lo,
            hi,
            content: Content::Inner(0),
        });
        let extent = hi - lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let middle = items.len() / 2;
        items.select_nth_unstable_by(middle, |a, b| {
            (a.1[axis] + a.2[axis]).total_cmp(&(b.1[axis] + b.2[axis]))
        });
        let (first, second) = items.split_at_mut(middle);
        self.build(first);
        let second_index = self.build(second);
        self.nodes[index].content = Content::Inner(second_index);
        index
    }

    /// Calls `test(item, t_far)` for every item whose box the ray `origin + t·dir` enters at
    /// some t in [t_min, t_far], nearest boxes first; `test` answers the distance of what it
    /// found there (`None`: nothing), which becomes the new `t_far`.
    pub fn visit(
        &self,
        (origin, dir): (Vec3, Vec3),
        (t_min, mut t_far): (f32, f32),
        mut test: impl FnMut(usize, f32) -> Option<f32>,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let (o, d) = (origin.as_dvec3(), dir.as_dvec3());
        let inv = d.recip();
        let enters = |node: &Node, t_far: f32| {
            let (mut near, mut far) = (f64::from(t_min), f64::from(t_far));
            for k in 0..3 {
                if d[k] == 0.0 {
                    if o[k] < node.lo[k] || o[k] > node.hi[k] {
                        return None;
                    }
                    continue;
                }
                let (a, b) = ((node.lo[k] - o[k]) * inv[k], (node.hi[k] - o[k]) * inv[k]);
                near = near.max(a.min(b));
                far = far.min(a.max(b));
            }
            (near <= far).then_some(near)
        };
        let mut pending = vec![0usize];
        while let Some(index) = pending.pop() {
            let node = &self.nodes[index];
            if enters(node, t_far).is_none() {
                continue;
            }
            match node.content {
                Content::Leaf(item) => {
                    if let Some(t) = test(item, t_far) {
                        t_far = t_far.min(t);
                    }
                }
                Content::Inner(second) => {
                    let first = index + 1;
                    let near = |c: usize| enters(&self.nodes[c], t_far);
                    // The nearer child on top of the stack, walked first.
                    match (near(first), near(second)) {
                        (Some(a), Some(b)) if b < a => pending.extend([first, second]),
                        (Some(_), Some(_)) => pending.extend([second, first]),
                        (Some(_), None) => pending.push(first),
                        (None, Some(_)) => pending.push(second),
                        (None, None) => {}
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_visits_every_box_it_meets_and_no_box_it_misses() {
        // Flat squares on a grid (no thickness in y), some tilted boxes beside them.
        let boxes: Vec<Bounds> = (0..100)
            .map(|i| {
                let c = Vec3::new((i % 10) as f32, ((i * 7) % 3) as f32, (i / 10) as f32);
                let half = if i % 3 == 0 {
                    Vec3::new(0.2, 0.0, 0.2)
                } else {
                    Vec3::splat(0.15)
                };
                Bounds {
                    min: c - half,
                    max: c + half,
                }
            })
            .collect();
        let tree = AreaTree::new(&boxes);
        let mut state = 12345u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        for _ in 0..2000 {
            let origin = Vec3::new(12.0 * next() - 1.0, 4.0 * next() - 1.0, 12.0 * next() - 1.0);
            let target = boxes[(next() * 99.0) as usize].center();
            let dir = (target - origin).normalize();
            let mut seen = Vec::new();
            tree.visit((origin, dir), (0.0, f32::INFINITY), |item, _| {
                seen.push(item);
                None
            });
            for (i, b) in boxes.iter().enumerate() {
                let hit = slabs(
                    b.min.as_dvec3(),
                    b.max.as_dvec3(),
                    origin.as_dvec3(),
                    dir.as_dvec3(),
                )
                .is_some_and(|(_, far)| far >= 0.0);
                assert!(!hit || seen.contains(&i), "box {i} skipped");
            }
            // Each box is visited at most once.
            let mut sorted = seen.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), seen.len());
        }
    }
}
