//! Packet traversal for coherent rays (camera rays through neighbouring pixels): sixteen rays
//! with one origin, one dominant axis and the same direction signs walk the BVH together.
//!
//! Inner nodes (of either width, four children at a time) are tested once for the whole packet
//! with interval arithmetic on the rays' reciprocal directions: a lower bound of every ray's
//! entry distance and an upper bound of every ray's exit distance, so a child that any ray
//! enters is entered by the packet. Since
//! rounding is monotonic, the bounds hold for the rounded per-ray distances too, and the same
//! [`T_FAR_SCALE`] as the single-ray test makes them conservative. A leaf child is then tested
//! against each ray (four at a time, with exactly the single-ray node test's arithmetic) and only
//! the rays that enter it test its primitives, with the single-ray primitive tests, so every
//! hit is the one a single ray finds.

use std::cmp::Ordering;

use glam::{Vec3, Vec4};

use super::node::{Node4, T_FAR_SCALE};
use super::node8::Node8;
use super::traverse::{LeafRay, NO_HIT, Walks, closest_in_leaf, consider};
use super::triangle4::{ShearedRay4, intersect_relative, relative};
use super::wide::{Bvh, Child, EMPTY, MAX_WIDTH, decode};
use crate::geometry::ray::NO_PRIM;
use crate::geometry::ray::Ray;
use crate::scene::Hit;
use crate::simd::{Kernel, Kernels};

/// Rays in a packet.
pub const PACKET: usize = 16;

/// A node whose children the packet tests four at a time (either width).
pub trait PacketNode: Walks {
    /// Groups of four children.
    const QUADS: usize;
    /// The boxes of children 4·`quad`..4·`quad` + 3, as `Node4::bounds` holds them.
    fn quad(&self, quad: usize) -> [[Vec4; 2]; 3];
}

impl PacketNode for Node4 {
    const QUADS: usize = 1;

    #[inline(always)]
    fn quad(&self, _: usize) -> [[Vec4; 2]; 3] {
        self.bounds
    }
}

impl PacketNode for Node8 {
    const QUADS: usize = 2;

    #[inline(always)]
    fn quad(&self, quad: usize) -> [[Vec4; 2]; 3] {
        let half = |row: &[f32; 8]| Vec4::from_slice(&row[4 * quad..]);
        std::array::from_fn(|axis| {
            [
                half(&self.planes[2 * axis]),
                half(&self.planes[2 * axis + 1]),
            ]
        })
    }
}
const GROUPS: usize = PACKET / 4;
const ALL: u32 = (1 << PACKET) - 1;

/// A packet's rays as the node, leaf-box and primitive tests need them, in SoA: group g holds
/// rays 4g..4g+3, one per lane.
struct Packet {
    /// The dominant axis shared by all rays.
    kz: usize,
    /// The shared origin, per axis.
    origin: [Vec4; 3],
    /// Per axis: all directions are negative.
    negative: [bool; 3],
    /// Per axis: the least and the greatest reciprocal direction of the packet.
    inv_lo: [Vec4; 3],
    inv_hi: [Vec4; 3],
    /// The least node-test t_min of the packet.
    t_min_lo: Vec4,
    /// Directions and their reciprocals, per group and axis.
    dir: [[Vec4; 3]; GROUPS],
    inv: [[Vec4; 3]; GROUPS],
    /// The shear of the watertight test (x by z, y by z, scale of z), per group.
    shear: [[Vec4; 3]; GROUPS],
    /// The rays' own t_min and t_max, and the node test's t_min = max(t_min, 0).
    t_min: [Vec4; GROUPS],
    t_max: [Vec4; GROUPS],
    node_t_min: [Vec4; GROUPS],
    /// The far bound of the node test, min(best hit, t_max).
    far: [Vec4; GROUPS],
}

impl Packet {
    /// The packet of `rays`, or `None` unless all are valid and share their origin, their
    /// dominant axis and their direction signs. Every per-ray value is computed with the same
    /// operations as `RayQuery::new`, lane by lane.
    fn new(rays: &[Ray; PACKET]) -> Option<Packet> {
        let o = rays[0].origin;
        let same_origin =
            |r: &Ray| r.origin.to_array().map(f32::to_bits) == o.to_array().map(f32::to_bits);
        if !rays.iter().all(|r| r.is_valid() && same_origin(r)) {
            return None;
        }
        let mut dir = [[Vec4::ZERO; 3]; GROUPS];
        let mut t_min = [Vec4::ZERO; GROUPS];
        let mut t_max = [Vec4::ZERO; GROUPS];
        for (r, ray) in rays.iter().enumerate() {
            let (g, l) = (r / 4, r % 4);
            for (axis, v) in dir[g].iter_mut().enumerate() {
                v[l] = ray.dir[axis];
            }
            t_min[g][l] = ray.t_min.max(0.0);
            t_max[g][l] = ray.t_max;
        }
        // The dominant axis (as `ShearedRay::new` picks it) and the direction signs.
        let mut kz_bits = [0u32; 3];
        let mut negative_bits = [0u32; 3];
        let recip: [[Vec4; 3]; GROUPS] = dir.map(|d| d.map(|d| Vec4::ONE / d));
        let inv: [[Vec4; 3]; GROUPS] = std::array::from_fn(|g| {
            let [x, y, z] = dir[g].map(Vec4::abs);
            let x_wins = x.cmpgt(y) & x.cmpgt(z);
            let z_over_x = x.cmpgt(y) & !x.cmpgt(z);
            let y_wins = !x.cmpgt(y) & y.cmpgt(z);
            kz_bits[0] |= x_wins.bitmask() << (4 * g);
            kz_bits[1] |= y_wins.bitmask() << (4 * g);
            kz_bits[2] |= (z_over_x | (!x.cmpgt(y) & !y.cmpgt(z))).bitmask() << (4 * g);
            std::array::from_fn(|a| {
                let d = dir[g][a];
                let small = d.abs().cmplt(Vec4::splat(1e-30));
                let inv = Vec4::select(small, Vec4::splat(1e30).copysign(d), recip[g][a]);
                negative_bits[a] |= inv.is_negative_bitmask() << (4 * g);
                inv
            })
        });
        let kz = kz_bits.iter().position(|&b| b == ALL)?;
        if !negative_bits.iter().all(|&b| b == 0 || b == ALL) {
            return None;
        }
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        let shear = std::array::from_fn(|g| {
            let d = &dir[g];
            [-d[kx] / d[kz], -d[ky] / d[kz], recip[g][kz]]
        });
        let node_t_min: [Vec4; GROUPS] = t_min.map(|t| t.max(Vec4::ZERO));
        let inv_lo = std::array::from_fn(|a| {
            Vec4::splat(
                (1..GROUPS)
                    .fold(inv[0][a], |m, g| m.min(inv[g][a]))
                    .min_element(),
            )
        });
        let inv_hi = std::array::from_fn(|a| {
            Vec4::splat(
                (1..GROUPS)
                    .fold(inv[0][a], |m, g| m.max(inv[g][a]))
                    .max_element(),
            )
        });
        let t_min_lo = Vec4::splat(
            node_t_min[1..]
                .iter()
                .fold(node_t_min[0], |m, &t| m.min(t))
                .min_element(),
        );
        Some(Packet {
            kz,
            origin: [0, 1, 2].map(|a| Vec4::splat(o[a])),
            negative: negative_bits.map(|b| b != 0),
            inv_lo,
            inv_hi,
            t_min_lo,
            dir,
            inv,
            shear,
            t_min,
            t_max,
            node_t_min,
            far: t_max,
        })
    }

    /// Ray `r` as the primitive tests need it.
    #[inline(always)]
    fn leaf_ray(&self, r: usize) -> LeafRay {
        let (g, l) = (r / 4, r % 4);
        let shear = self.shear[g].map(|v| v[l]);
        let origin = Vec3::new(self.origin[0].x, self.origin[1].x, self.origin[2].x);
        let dir = Vec3::new(self.dir[g][0][l], self.dir[g][1][l], self.dir[g][2][l]);
        LeafRay {
            sheared: ShearedRay4 {
                origin,
                dir,
                shear: Vec3::from_array(shear),
                leaving: NO_PRIM,
            },
            t_min: self.t_min[g][l],
            t_max: self.t_max[g][l],
        }
    }

    /// Tests the leaf for the rays in `rays`; true when a ray's best hit got nearer.
    #[inline(always)]
    fn leaf<N: Walks, const KZ: usize>(
        &mut self,
        kernels: Kernels,
        bvh: &Bvh<N>,
        leaf: Child,
        rays: u32,
        best: &mut [Hit; PACKET],
    ) -> bool {
        let mut improved = false;
        let mut bits = rays;
        if let Child::Triangles { block, count } = leaf {
            let tri = &bvh.triangles[block];
            let rel = relative(tri, &self.origin);
            while bits != 0 {
                let r = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let (g, l) = (r / 4, r % 4);
                let shear = self.shear[g].map(|v| Vec4::splat(v[l]));
                let bounds = [self.t_min[g][l], self.t_max[g][l], best[r].t];
                let scalar = (
                    Vec3::new(self.origin[0].x, self.origin[1].x, self.origin[2].x),
                    Vec3::new(self.dir[g][0][l], self.dir[g][1][l], self.dir[g][2][l]),
                );
                if let Some(h) =
                    intersect_relative::<KZ>(&rel, tri, scalar, shear, (1 << count) - 1, bounds)
                {
                    let before = best[r].t;
                    let t = h.t.to_array();
                    let mut lanes = h.mask;
                    while lanes != 0 {
                        let lane = lanes.trailing_zeros() as usize;
                        lanes &= lanes - 1;
                        if !bvh.passes_through(tri.ids[lane], || h.bary(lane)) {
                            consider(&mut best[r], t[lane], tri.ids[lane], || h.bary(lane));
                        }
                    }
                    if best[r].t < before {
                        improved = true;
                        self.far[g][l] = best[r].t.min(self.t_max[g][l]);
                    }
                }
            }
        } else {
            while bits != 0 {
                let r = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let before = best[r].t;
                let ray = self.leaf_ray(r);
                closest_in_leaf::<_, KZ>(kernels, bvh, &ray, leaf, &mut best[r]);
                if best[r].t < before {
                    improved = true;
                    self.far[r / 4][r % 4] = best[r].t.min(ray.t_max);
                }
            }
        }
        improved
    }

    /// The greatest far bound of the packet.
    fn far_max(&self) -> f32 {
        self.far
            .iter()
            .fold(Vec4::NEG_INFINITY, |m, &f| m.max(f))
            .max_element()
    }

    /// The children of four `bounds` (a node's, or half of one) that some ray may enter, and a
    /// lower bound of each one's entry distance; also each child's near and far planes relative
    /// to the origin.
    #[inline(always)]
    fn intersect_node(
        &self,
        bounds: &[[Vec4; 2]; 3],
        t_max: f32,
    ) -> (u32, Vec4, [Vec4; 3], [Vec4; 3]) {
        let mut t_near = self.t_min_lo;
        let mut t_far = Vec4::splat(t_max);
        let mut rel_near = [Vec4::ZERO; 3];
        let mut rel_far = [Vec4::ZERO; 3];
        for axis in 0..3 {
            let near = usize::from(self.negative[axis]);
            let far = usize::from(!self.negative[axis]);
            let planes = &bounds[axis];
            let (lo, hi) = (self.inv_lo[axis], self.inv_hi[axis]);
            rel_near[axis] = planes[near] - self.origin[axis];
            rel_far[axis] = planes[far] - self.origin[axis];
            t_near = t_near.max((rel_near[axis] * lo).min(rel_near[axis] * hi));
            t_far = t_far.min((rel_far[axis] * lo).max(rel_far[axis] * hi));
        }
        let entered = !t_near.cmpgt(t_far * Vec4::splat(T_FAR_SCALE));
        (entered.bitmask(), t_near, rel_near, rel_far)
    }

    /// The rays (bit per ray) that may enter the box of child `lane`, whose planes relative to
    /// the origin are given: the single-ray node test, ray by ray.
    #[inline(always)]
    fn rays_entering(&self, rel_near: &[Vec4; 3], rel_far: &[Vec4; 3], lane: usize) -> u32 {
        let near = rel_near.map(|v| Vec4::splat(v[lane]));
        let far = rel_far.map(|v| Vec4::splat(v[lane]));
        let mut mask = 0;
        for g in 0..GROUPS {
            let mut t_near = self.node_t_min[g];
            let mut t_far = self.far[g];
            for axis in 0..3 {
                t_near = t_near.max(near[axis] * self.inv[g][axis]);
                t_far = t_far.min(far[axis] * self.inv[g][axis]);
            }
            let entered = !t_near.cmpgt(t_far * Vec4::splat(T_FAR_SCALE));
            mask |= entered.bitmask() << (4 * g);
        }
        mask
    }
}

/// A pending subtree: the child, a lower bound of its entry distance, and the rays that test it.
#[derive(Clone, Copy, Debug)]
struct Entry {
    child: u32,
    t: f32,
    rays: u32,
}

const STACK: usize = 64;

/// The closest hits of sixteen rays into `best` (prim `u32::MAX` where none); false (and `best`
/// untouched) when the rays are not coherent enough for a packet; run with `kernels`.
pub fn closest_packet<N: PacketNode>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    rays: &[Ray; PACKET],
    best: &mut [Hit; PACKET],
) -> bool {
    let Some(mut packet) = Packet::new(rays) else {
        return false;
    };
    *best = [NO_HIT; PACKET];
    kernels.run(PacketWalk {
        kernels,
        bvh,
        packet: &mut packet,
        best,
    });
    true
}

/// The walk of `closest_packet`, as work compiled for the kernels' instruction set.
struct PacketWalk<'a, N> {
    kernels: Kernels,
    bvh: &'a Bvh<N>,
    packet: &'a mut Packet,
    best: &'a mut [Hit; PACKET],
}

impl<N: PacketNode> Kernel for PacketWalk<'_, N> {
    type Output = ();

    #[inline(always)]
    fn run(self) {
        let PacketWalk {
            kernels,
            bvh,
            packet,
            best,
        } = self;
        match packet.kz {
            0 => closest::<N, 0>(kernels, bvh, packet, best),
            1 => closest::<N, 1>(kernels, bvh, packet, best),
            _ => closest::<N, 2>(kernels, bvh, packet, best),
        }
    }
}

#[inline(always)]
fn closest<N: PacketNode, const KZ: usize>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    packet: &mut Packet,
    best: &mut [Hit; PACKET],
) {
    if bvh.root == EMPTY {
        return;
    }
    let mut stack = [Entry {
        child: EMPTY,
        t: 0.0,
        rays: 0,
    }; STACK];
    let mut spill: Vec<Entry> = Vec::new();
    let mut len = 0;
    let mut current = Entry {
        child: bvh.root,
        t: 0.0,
        rays: ALL,
    };
    let mut t_max = packet.far_max();
    'descend: loop {
        match decode(current.child) {
            Child::Node(i) => {
                let node = &bvh.nodes[i];
                let mut order = [current; MAX_WIDTH];
                let mut n = 0;
                for quad in 0..N::QUADS {
                    let bounds = node.quad(quad);
                    let (mask, t_near, rel_near, rel_far) = packet.intersect_node(&bounds, t_max);
                    let t = t_near.to_array();
                    let mut bits = mask;
                    while bits != 0 {
                        let lane = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let child = node.children()[4 * quad + lane];
                        let rays = match decode(child) {
                            Child::Node(_) => current.rays,
                            _ => packet.rays_entering(&rel_near, &rel_far, lane) & current.rays,
                        };
                        if rays == 0 {
                            continue;
                        }
                        // Insertion sort, far to near.
                        let entry = Entry {
                            child,
                            t: t[lane],
                            rays,
                        };
                        let mut k = n;
                        while k > 0 && order[k - 1].t < entry.t {
                            order[k] = order[k - 1];
                            k -= 1;
                        }
                        order[k] = entry;
                        n += 1;
                    }
                }
                if n > 0 {
                    for &entry in &order[..n - 1] {
                        bvh.prefetch(kernels, entry.child);
                        if len < STACK {
                            stack[len] = entry;
                            len += 1;
                        } else {
                            spill.push(entry);
                        }
                    }
                    current = order[n - 1];
                    continue 'descend;
                }
            }
            leaf => {
                if packet.leaf::<N, KZ>(kernels, bvh, leaf, current.rays, best) {
                    t_max = packet.far_max();
                }
            }
        }
        let bound = t_max * T_FAR_SCALE;
        loop {
            let entry = if let Some(e) = spill.pop() {
                e
            } else if len > 0 {
                len -= 1;
                stack[len]
            } else {
                return;
            };
            if entry.t.partial_cmp(&bound) != Some(Ordering::Greater) {
                current = entry;
                continue 'descend;
            }
        }
    }
}
