//! The walk of a shadow ray through transparent surfaces: one pass over the tree that stops at
//! the first opaque hit it meets (in any order, as the any-hit walk does) and otherwise lists
//! every crossing of a transparent surface in (t_min, t_max), which the integrator sorts and
//! filters the light through. Which primitives are opaque is the caller's to say (materials are
//! not the tree's business). Every crossing means: each triangle met (a ray through an edge two
//! triangles share meets both, at the same t: the caller merges them), both roots of a sphere,
//! every root of a cone, disk or torus, every surface event of a CSG solid (its leaves,
//! isosurfaces and blobs included), and the primitives of instances, moved back to world t. A
//! Bézier patch piece or a curve piece reports only its nearest hit: a transparent one met
//! makes the walk answer [`Crossings::Unlisted`], and the caller falls back to closest hits.

use super::every::{Entered, Pending, block_hits};
use super::instance::InstanceRecord;
use super::leaf::{Analytic, AnalyticRecord};
use super::sphere::sphere_roots;
use super::traverse::{LeafRay, RayQuery, intersect_analytic, leaving_in_instance};
use super::wide::{Bvh, Child, EMPTY, decode};
use crate::geometry::ray::Ray;
use crate::scene::Hit;
use crate::simd::{Kernel, Kernels};

/// What the filtered walk of a ray found in (t_min, t_max).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossings {
    /// An opaque surface, or more crossings than the caller's limit: no light gets through.
    Blocked,
    /// Every crossing of a transparent surface is in the caller's list (in no order).
    Listed,
    /// A transparent primitive whose crossings the walk cannot list (a Bézier or curve piece):
    /// the list is incomplete, ask with closest hits instead.
    Unlisted,
}

/// A shadow ray to filter: the ray, which primitive ids are opaque, and the most crossings to
/// list before it counts as blocked.
pub struct Filter<F> {
    /// The shadow ray.
    pub ray: Ray,
    /// Whether the primitive of a (world) id is opaque.
    pub opaque: F,
    /// The most crossings listed.
    pub limit: usize,
}

/// The filtered walk of one ray in one tree, as work for `Kernels::run`.
pub struct FilteredWalk<'a, N, F> {
    /// The kernels of the node test.
    pub kernels: Kernels,
    /// The tree walked.
    pub bvh: &'a Bvh<N>,
    /// The ray.
    pub query: &'a RayQuery,
    /// The opaque test and the limit.
    pub filter: &'a Filter<F>,
    /// The world id of the tree's primitive 0 (an instance's first triangle; 0 at the top).
    pub first_id: u32,
    /// Where the crossings go, with world ids, in the order the walk finds them.
    pub out: &'a mut Vec<Hit>,
}

impl<N: Entered, F: Fn(u32) -> bool> Kernel for FilteredWalk<'_, N, F> {
    type Output = Crossings;

    #[inline(always)]
    fn run(self) -> Crossings {
        match self.query.kz {
            0 => filtered::<N, F, 0>(self),
            1 => filtered::<N, F, 1>(self),
            _ => filtered::<N, F, 2>(self),
        }
    }
}

/// Adds a crossing; false once there are more than `limit`.
#[inline(always)]
fn record(out: &mut Vec<Hit>, limit: usize, hit: Hit) -> bool {
    out.push(hit);
    out.len() <= limit
}

/// The walk of [`FilteredWalk`] on dominant axis `KZ`.
fn filtered<N: Entered, F: Fn(u32) -> bool, const KZ: usize>(
    w: FilteredWalk<'_, N, F>,
) -> Crossings {
    let FilteredWalk {
        kernels,
        bvh,
        query: q,
        filter,
        first_id,
        out,
    } = w;
    if bvh.root == EMPTY {
        return Crossings::Listed;
    }
    let mut pending = Pending::new(bvh.root);
    while let Some(current) = pending.pop() {
        let leaf = &q.leaf;
        match decode(current) {
            Child::Node(i) => bvh.nodes[i].push_entered(kernels, q, &mut pending),
            Child::Triangles { block, count } => {
                let listed = block_hits::<N, KZ>(bvh, leaf, (block, count), |hit| {
                    let prim = first_id + hit.prim;
                    !(filter.opaque)(prim) && record(out, filter.limit, Hit { prim, ..hit })
                });
                if !listed {
                    return Crossings::Blocked;
                }
            }
            Child::Analytic { first, count } => {
                for r in &bvh.analytic[first..first + count] {
                    let found = if let Analytic::Instance(i) = r.shape {
                        let instance = &bvh.instances[i as usize];
                        in_instance(kernels, bvh, instance, q, filter, out)
                    } else {
                        in_shape(bvh, leaf, r, (first_id, filter), out)
                    };
                    if found != Crossings::Listed {
                        return found;
                    }
                }
            }
        }
    }
    Crossings::Listed
}

/// The crossings of one analytic shape (not an instance) of a leaf, with the tree's first id.
#[inline(always)]
fn in_shape<N, F: Fn(u32) -> bool>(
    bvh: &Bvh<N>,
    q: &LeafRay,
    r: &AnalyticRecord,
    (first_id, filter): (u32, &Filter<F>),
    out: &mut Vec<Hit>,
) -> Crossings {
    let (opaque, limit) = (&filter.opaque, filter.limit);
    let (o, d) = (q.sheared.origin, q.sheared.dir);
    let prim = first_id + r.id;
    let mut listed = true;
    let mut add = |t: f32, prim: u32| {
        let bary = [0.0; 3];
        listed &= !opaque(prim) && record(out, limit, Hit { t, prim, bary });
    };
    match r.shape {
        Analytic::Csg(i) => {
            // The leaves may differ in material: each event is tested for its own.
            for e in bvh.csg[i as usize].events(o.as_dvec3(), d.as_dvec3()) {
                let t = e.t as f32;
                if t > q.t_min && t < q.t_max {
                    add(t, prim + e.leaf);
                }
            }
        }
        _ if opaque(prim) => {
            return if intersect_analytic(bvh, q, r).is_some() {
                Crossings::Blocked
            } else {
                Crossings::Listed
            };
        }
        Analytic::Sphere { center, radius } => {
            if let Some((t0, t1)) = sphere_roots(o, d, center, radius) {
                for t in [t0, t1] {
                    if t > q.t_min && t < q.t_max {
                        add(t, prim);
                    }
                }
            }
        }
        Analytic::Curved(i) => {
            let shape = &bvh.curved[i as usize];
            if !shape.lists_every_crossing() {
                return match shape.intersect(o, d, q.t_min, q.t_max) {
                    Some(_) => Crossings::Unlisted,
                    None => Crossings::Listed,
                };
            }
            shape.crossings(o, d, (q.t_min, q.t_max), |t| add(t, prim));
        }
        Analytic::Instance(_) => unreachable!("instances are walked by `in_instance`"),
    }
    if listed {
        Crossings::Listed
    } else {
        Crossings::Blocked
    }
}

/// The crossings in an instance: the ray moved into its object space walks the prototype's
/// tree, and each crossing comes back with the world parameter and the instance's ids.
fn in_instance<N: Entered, F: Fn(u32) -> bool>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    instance: &InstanceRecord,
    q: &RayQuery,
    filter: &Filter<F>,
    out: &mut Vec<Hit>,
) -> Crossings {
    let leaf = &q.leaf;
    let (origin, dir) = (leaf.sheared.origin, leaf.sheared.dir);
    let Some(ray) = instance.object_ray(origin, dir, leaf.t_min, leaf.t_max) else {
        return Crossings::Listed;
    };
    let query = RayQuery::new(ray.origin, ray.dir, ray.t_min, ray.t_max)
        .leaving(leaving_in_instance(leaf.sheared.leaving, instance.first_id));
    let first = out.len();
    let found = FilteredWalk {
        kernels,
        bvh: &bvh.prototypes[instance.prototype as usize],
        query: &query,
        filter,
        first_id: instance.first_id,
        out,
    }
    .run();
    // As the every-hit walk: a crossing whose world t rounds past t_max is not on the ray.
    let mut kept = first;
    for k in first..out.len() {
        let t = out[k].t + ray.shift;
        if t < leaf.t_max {
            out[kept] = Hit { t, ..out[k] };
            kept += 1;
        }
    }
    out.truncate(kept);
    found
}

/// The filtered walk of `filter`'s ray from the root of `bvh` (the top level), run with `kernels`.
pub fn walk<N: Entered, F: Fn(u32) -> bool>(
    kernels: Kernels,
    bvh: &Bvh<N>,
    filter: &Filter<F>,
    out: &mut Vec<Hit>,
) -> Crossings {
    let query = RayQuery::of(&filter.ray);
    kernels.run(FilteredWalk {
        kernels,
        bvh,
        query: &query,
        filter,
        first_id: 0,
        out,
    })
}
