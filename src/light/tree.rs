//! A light tree: a binary hierarchy over the emitters that have a place (point, spot and area
//! lights, emissive triangles), each node bounding its emitters' box, power and emission cone
//! ([`EmissionBounds`]). A light is drawn for a shading point by walking down from the root,
//! taking each child with the share of the two children's importance at that point, so a
//! point is lit mostly by the emitters near it and facing it, where a power table draws the
//! same far or hidden emitter everywhere. The probability of any emitter at a point is the
//! product of the shares along its branch, recomputed from the same numbers for multiple
//! importance sampling. The build splits by the power × cone measure × box area of the halves
//! (Conty Estevez and Kulla 2018; pbrt-v4's `BVHLightSampler` splits the same way).

use glam::Vec3;

use crate::geometry::bounds::Bounds;
use crate::light::cone::EmissionBounds;

/// Buckets per axis the build tries its splits at.
const BUCKETS: usize = 12;

/// The largest u below 1 in f32.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A node: its bounds and either the emitter it holds or where its second child is (the first
/// follows it).
#[derive(Clone, Debug, PartialEq)]
struct Node {
    bounds: EmissionBounds,
    content: Content,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Content {
    /// The caller's emitter number.
    Leaf(usize),
    /// The index of the second child.
    Inner(u32),
}

/// Where an emitter's leaf is: one bit per level (1: the second child), from the root's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Branch {
    bits: u64,
    depth: u32,
}

/// The tree over a set of emitters.
#[derive(Clone, Debug, PartialEq)]
pub struct LightTree {
    nodes: Vec<Node>,
    /// Each emitter's branch, by the caller's number (`None`: not in the tree, power 0).
    branches: Vec<Option<Branch>>,
}

impl LightTree {
    /// The tree over `emitters` (the caller's number, its bounds); emitters of no power are
    /// left out (they are never drawn).
    pub fn new(emitters: &[(usize, EmissionBounds)]) -> LightTree {
        let mut items: Vec<(usize, EmissionBounds)> = emitters
            .iter()
            .copied()
            .filter(|(_, b)| b.power > 0.0 && b.power.is_finite())
            .collect();
        let count = emitters.iter().map(|e| e.0 + 1).max().unwrap_or(0);
        let mut tree = LightTree {
            nodes: Vec::with_capacity(2 * items.len()),
            branches: vec![None; count],
        };
        if !items.is_empty() {
            tree.build(&mut items, Branch { bits: 0, depth: 0 });
        }
        tree
    }

    /// Whether the tree holds no emitter.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Whether drawing from the tree takes a number (more than one emitter).
    pub fn chooses(&self) -> bool {
        self.nodes.len() > 1
    }

    /// The total power of the tree's emitters.
    pub fn power(&self) -> f32 {
        self.nodes.first().map_or(0.0, |n| n.bounds.power)
    }

    /// Builds the subtree of `items` at `branch`; returns its root's index.
    fn build(&mut self, items: &mut [(usize, EmissionBounds)], branch: Branch) -> u32 {
        let index = self.nodes.len() as u32;
        if let [(emitter, bounds)] = *items {
            self.nodes.push(Node {
                bounds,
                content: Content::Leaf(emitter),
            });
            self.branches[emitter] = Some(branch);
            return index;
        }
        let all = items[1..]
            .iter()
            .fold(items[0].1, |acc, (_, b)| acc.union(b));
        self.nodes.push(Node {
            bounds: all,
            content: Content::Inner(0),
        });
        let middle = split(items);
        let (first, second) = items.split_at_mut(middle);
        let down = |bit: u64| Branch {
            bits: branch.bits | bit << branch.depth,
            depth: branch.depth + 1,
        };
        self.build(first, down(0));
        let second_index = self.build(second, down(1));
        self.nodes[index as usize].content = Content::Inner(second_index);
        index
    }

    /// Draws an emitter for the point `p` of unit normal `n` (zero: no surface) by `u` ∈ [0, 1):
    /// (the caller's number, its probability); `None` where no emitter of the tree can light
    /// `p`.
    pub fn sample(&self, p: Vec3, n: Vec3, mut u: f32) -> Option<(usize, f32)> {
        let mut node = self.nodes.first()?;
        let mut index = 0usize;
        let mut probability = 1.0f32;
        loop {
            let second = match node.content {
                Content::Leaf(emitter) => return Some((emitter, probability)),
                Content::Inner(second) => second as usize,
            };
            let share = self.first_share(index, second, p, n)?;
            if u < share {
                u = (u / share).min(ONE_MINUS_EPSILON);
                probability *= share;
                index += 1;
            } else {
                u = ((u - share) / (1.0 - share)).min(ONE_MINUS_EPSILON);
                probability *= 1.0 - share;
                index = second;
            }
            node = &self.nodes[index];
        }
    }

    /// The probability with which [`LightTree::sample`] draws `emitter` for `p` and `n`.
    pub fn probability(&self, emitter: usize, p: Vec3, n: Vec3) -> f32 {
        let Some(Some(branch)) = self.branches.get(emitter) else {
            return 0.0;
        };
        let mut index = 0usize;
        let mut probability = 1.0f32;
        for level in 0..branch.depth {
            let Content::Inner(second) = self.nodes[index].content else {
                return 0.0;
            };
            let Some(share) = self.first_share(index, second as usize, p, n) else {
                return 0.0;
            };
            if branch.bits >> level & 1 == 0 {
                probability *= share;
                index += 1;
            } else {
                probability *= 1.0 - share;
                index = second as usize;
            }
        }
        probability
    }

    /// The first child's share of node `index`'s importance at `p` (`None`: both are 0).
    fn first_share(&self, index: usize, second: usize, p: Vec3, n: Vec3) -> Option<f32> {
        let a = self.nodes[index + 1].bounds.importance(p, n);
        let b = self.nodes[second].bounds.importance(p, n);
        let total = a + b;
        (total > 0.0 && total.is_finite()).then(|| a / total)
    }
}

/// Reorders `items` (two or more) so that the best split falls at the returned index (neither
/// half empty): the bucket boundary of least power × cone measure × box area summed over the
/// halves, on any axis of the centroids' box; where the centroids coincide, the middle.
fn split(items: &mut [(usize, EmissionBounds)]) -> usize {
    let mut centroids = Bounds::EMPTY;
    for (_, b) in items.iter() {
        centroids.grow(b.bounds.center());
    }
    let extent = centroids.max - centroids.min;
    let mut best: Option<(f32, usize, f32)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let bucket = |b: &EmissionBounds| {
            let t = (b.bounds.center()[axis] - centroids.min[axis]) / extent[axis];
            ((t * BUCKETS as f32) as usize).min(BUCKETS - 1)
        };
        let mut buckets: [Option<EmissionBounds>; BUCKETS] = [None; BUCKETS];
        for (_, b) in items.iter() {
            let slot = &mut buckets[bucket(b)];
            *slot = Some(slot.map_or(*b, |s| s.union(b)));
        }
        for cut in 1..BUCKETS {
            let cost = group_cost(&buckets[..cut]) + group_cost(&buckets[cut..]);
            if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                let boundary = centroids.min[axis] + extent[axis] * cut as f32 / BUCKETS as f32;
                best = Some((cost, axis, boundary));
            }
        }
    }
    let middle = best.map_or(0, |(_, axis, boundary)| {
        partition(items, |b| b.bounds.center()[axis] < boundary)
    });
    if middle == 0 || middle == items.len() {
        items.len() / 2
    } else {
        middle
    }
}

/// The cost of a group of buckets: its power × cone measure × box area (infinite when empty,
/// so a split always has two halves).
fn group_cost(buckets: &[Option<EmissionBounds>]) -> f32 {
    let Some(group) = buckets.iter().flatten().copied().reduce(|a, b| a.union(&b)) else {
        return f32::INFINITY;
    };
    let d = group.bounds.max - group.bounds.min;
    // A box of points has no area: its diagonal's square keeps the cost ordered.
    let area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x) + 1e-6 * d.length_squared();
    group.power * group.cone_measure() * area
}

/// Moves the items that satisfy `first` to the front (keeping the rest's order irrelevant);
/// returns how many there are.
fn partition(
    items: &mut [(usize, EmissionBounds)],
    first: impl Fn(&EmissionBounds) -> bool,
) -> usize {
    let mut next = 0;
    for i in 0..items.len() {
        if first(&items[i].1) {
            items.swap(i, next);
            next += 1;
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random number in [0, 1).
    fn hash(i: u32) -> f32 {
        let mut x = i.wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
        x ^= x >> 15;
        x = x.wrapping_mul(0x2c1b_3c6d);
        x ^= x >> 12;
        (x >> 8) as f32 / (1u32 << 24) as f32
    }

    /// Small quads facing down over a floor, of powers 1…n, on a grid of 0.5 spacing.
    fn lamps(n: usize) -> Vec<(usize, EmissionBounds)> {
        (0..n)
            .map(|i| {
                let c = Vec3::new((i % 8) as f32 * 0.5, 2.0, (i / 8) as f32 * 0.5);
                let b = Bounds {
                    min: c - Vec3::new(0.1, 0.0, 0.1),
                    max: c + Vec3::new(0.1, 0.0, 0.1),
                };
                (
                    i,
                    EmissionBounds::surface(b, -Vec3::Y, false, (i + 1) as f32),
                )
            })
            .collect()
    }

    #[test]
    fn the_probabilities_of_every_point_sum_to_one_and_match_the_draws() {
        let tree = LightTree::new(&lamps(40));
        for k in 0..50 {
            let p = Vec3::new(
                4.0 * hash(3 * k),
                2.0 * hash(3 * k + 1),
                3.0 * hash(3 * k + 2),
            );
            let n = if k % 2 == 0 { Vec3::Y } else { Vec3::ZERO };
            let sum: f32 = (0..40).map(|e| tree.probability(e, p, n)).sum();
            assert!((sum - 1.0).abs() < 1e-5, "{p}: {sum}");
            for j in 0..200 {
                let (e, prob) = tree.sample(p, n, hash(1000 + j)).expect("a light");
                assert_eq!(prob, tree.probability(e, p, n));
            }
        }
    }

    #[test]
    fn the_tree_draws_lights_nearly_by_what_they_bring() {
        // 64 lamps 1 apart, 1 above the floor: from a point under one corner the far lamps
        // bring little, whatever their power.
        let lights: Vec<(usize, EmissionBounds)> = lamps(64)
            .into_iter()
            .map(|(i, mut b)| {
                let scale = Vec3::new(2.0, 0.5, 2.0);
                b.bounds.min *= scale;
                b.bounds.max *= scale;
                (i, b)
            })
            .collect();
        let tree = LightTree::new(&lights);
        let total: f32 = lights.iter().map(|(_, b)| b.power).sum();
        let p = Vec3::new(0.3, 0.0, 0.2);
        // What each lamp brings to p (small lamps: power × cosines / d²), and the variance of
        // the one-light estimate of their sum when lamp i is drawn with probability q(i):
        // Σ c²/q − (Σ c)².
        let brings = |b: &EmissionBounds| {
            let to = b.bounds.center() - p;
            let cos = to.normalize().y;
            b.power * cos * cos / to.length_squared()
        };
        let variance = |q: &dyn Fn(usize) -> f32| {
            let (mut sum, mut square) = (0.0f64, 0.0f64);
            for (i, b) in &lights {
                let c = f64::from(brings(b));
                sum += c;
                square += c * c / f64::from(q(*i));
            }
            square / (sum * sum) - 1.0
        };
        let by_tree = variance(&|i| tree.probability(i, p, Vec3::Y));
        let by_power = variance(&|i| lights[i].1.power / total);
        println!(
            "relative variance of one light's estimate: {by_tree:.3} by the tree, {by_power:.3} by power"
        );
        assert!(5.0 * by_tree < by_power, "{by_tree} {by_power}");
        // A point above every lamp sees only their backs: nothing to draw.
        assert!(
            tree.sample(Vec3::new(1.0, 5.0, 1.0), Vec3::ZERO, 0.5)
                .is_none()
        );
    }

    #[test]
    fn emitters_of_no_power_are_left_out_and_one_emitter_needs_no_number() {
        let mut lights = lamps(3);
        lights[1].1.power = 0.0;
        let tree = LightTree::new(&lights);
        assert_eq!(tree.probability(1, Vec3::ZERO, Vec3::Y), 0.0);
        assert!(tree.chooses());
        let single = LightTree::new(&lights[..1]);
        assert!(!single.chooses());
        assert_eq!(single.sample(Vec3::ZERO, Vec3::Y, 0.7), Some((0, 1.0)));
        assert!(LightTree::new(&[]).is_empty());
    }
}
