//! The acceleration structure and the only code that talks to obvhs: raio's PLOC builds a binary
//! BVH in obvhs's layout over the scene's triangles, spheres and curved shapes, obvhs's
//! reinsertion refines it (in the slower presets), raio collapses it into its own four-wide or
//! eight-wide BVH (`tree`; infinite planes are tested beside it); instanced meshes get one such BVH per prototype, in
//! object space, and the top level holds the instances as leaves and answers closest-hit,
//! any-hit and filtered shadow-ray queries (`filtered`) with its own robust primitive and node
//! tests.

mod bundle;
mod collapse;
mod every;
mod fetch;
mod filtered;
mod instance;
mod leaf;
mod morton;
mod node;
mod node8;
mod packet;
mod ploc;
mod preset;
mod primitives;
mod refit;
pub mod sphere;
mod stream;
mod traverse;
mod tree;
pub mod triangle;
mod triangle4;
mod walk8;
mod wide;

use std::time::{Duration, Instant};

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::scene::{Hit, PrimNumbering, PrimRef, Scene};
use crate::simd::Kernels;
use primitives::Primitives;
use traverse::{OneRay, RayQuery};
use tree::Tree;
use walk8::{Any8, Closest8};

pub use filtered::{Crossings, Filter};
pub use preset::BuildPreset;
pub use tree::TreeWidth;

#[derive(Clone, Copy, Debug)]
struct InfinitePlane {
    point: Vec3,
    normal: Vec3,
    id: u32,
}

impl InfinitePlane {
    fn intersect(&self, ray: &Ray) -> Option<f32> {
        let denom = ray.dir.dot(self.normal);
        let t = (self.point - ray.origin).dot(self.normal) / denom;
        (t > ray.t_min.max(0.0) && t < ray.t_max).then_some(t)
    }
}

/// The BVH and the primitives it indexes, in BVH order.
pub struct Accel {
    tree: Tree,
    planes: Vec<InfinitePlane>,
    numbering: PrimNumbering,
    preset: BuildPreset,
    build_time: Duration,
    kernels: Kernels,
}

impl Accel {
    /// Builds the BVH over the scene's geometry with the given preset: one BVH per prototype
    /// (in parallel with nothing else: each build is itself parallel), then the top level over
    /// the world-space primitives and the instances' boxes; of the width `RAIO_BVH_WIDTH` picks.
    pub fn build(scene: &Scene, preset: BuildPreset) -> Accel {
        Accel::build_width(scene, preset, TreeWidth::selected())
    }

    /// [`Accel::build`] with a tree of `width` (the only one kept: every query walks it).
    pub fn build_width(scene: &Scene, preset: BuildPreset, width: TreeWidth) -> Accel {
        let start = Instant::now();
        let numbering = PrimNumbering::new(scene);
        let tree = Tree::build(scene, &numbering, preset, width);
        let first_plane = numbering.first_plane();
        let planes = scene
            .planes
            .iter()
            .enumerate()
            .map(|(i, p)| InfinitePlane {
                point: p.point,
                normal: p.normal,
                id: first_plane + i as u32,
            })
            .collect();
        Accel {
            tree,
            planes,
            numbering,
            preset,
            build_time: start.elapsed(),
            kernels: Kernels::selected(),
        }
    }

    /// Moves the BVH to `scene`, whose primitives must be numbered as the built scene's (the
    /// same meshes, triangle counts, spheres, curved shapes, instances of the same prototypes
    /// and planes; only positions and instance transforms may differ), by refitting instead of
    /// rebuilding: every prototype's BVH, then the top level over the instances' new boxes.
    /// Returns false, changing nothing, when they are not.
    pub fn refit(&mut self, scene: &Scene) -> bool {
        let numbering = PrimNumbering::new(scene);
        let same_prototypes = self.tree.instances().len() == scene.instances.len()
            && self
                .tree
                .instances()
                .iter()
                .zip(&scene.instances)
                .all(|(r, i)| r.prototype as usize == i.prototype);
        if numbering != self.numbering
            || !same_prototypes
            || scene.planes.len() != self.planes.len()
        {
            return false;
        }
        let start = Instant::now();
        let records = tree::instance_records(scene, &numbering);
        let prims = Primitives::new(&scene.meshes, &scene.spheres, &scene.curved, &records)
            .with_csg(&scene.csg);
        self.tree.refit(scene, &prims);
        for (plane, p) in self.planes.iter_mut().zip(&scene.planes) {
            (plane.point, plane.normal) = (p.point, p.normal);
        }
        self.build_time = start.elapsed();
        true
    }

    /// The kernels the queries run (`RAIO_SIMD`'s choice unless set here); every choice finds
    /// the same hits.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    /// Runs the queries with `kernels` from now on.
    pub fn set_kernels(&mut self, kernels: Kernels) {
        self.kernels = kernels;
    }

    /// The preset the BVH was built with.
    pub fn preset(&self) -> BuildPreset {
        self.preset
    }

    /// Wall time of the build (or of the last refit), including the primitive bounds.
    pub fn build_time(&self) -> Duration {
        self.build_time
    }

    /// Number of BVH nodes (of the tree's width), top level and prototypes'.
    pub fn node_count(&self) -> usize {
        self.tree.node_count()
    }

    /// Bytes the traversal reads: the nodes, the four-triangle leaves (with their vertices and
    /// ids), the analytic records and shapes, the instance records, every prototype's BVH once,
    /// and the infinite planes.
    pub fn bvh_bytes(&self) -> usize {
        self.tree.bytes(true) + std::mem::size_of_val(self.planes.as_slice())
    }

    /// [`Accel::bvh_bytes`] without the prototypes' BVHs: what grows with the instance count.
    pub fn top_level_bytes(&self) -> usize {
        self.tree.bytes(false) + std::mem::size_of_val(self.planes.as_slice())
    }

    /// What a primitive id refers to.
    pub fn prim_ref(&self, prim: u32) -> PrimRef {
        self.numbering.prim_ref(prim)
    }

    /// The closest hit in (t_min, t_max); equal-t hits that meet go to the lower primitive id,
    /// and the answer is a fixed function of the ray and the BVH (never of the thread count).
    /// On a shared edge either triangle may be reported at the same t. Invalid rays (NaN, zero
    /// direction) miss.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let query = RayQuery::of(ray);
        let k = self.kernels;
        let best = match &self.tree {
            Tree::Four(bvh) => k.run(OneRay::<traverse::Closest>::new(k, bvh, &query)),
            Tree::Eight(bvh) => k.run(OneRay::<Closest8<true>>::new(k, bvh, &query)),
        };
        self.with_planes(ray, best)
    }

    /// `intersect` for every ray of `rays` into `hits` (same length), with the same answers.
    /// Faster for many rays: runs of sixteen consecutive rays with one origin (camera rays
    /// through neighbouring pixels) are traced as packets; other rays are traced interleaved,
    /// so the memory latency of one overlaps the work of the others.
    pub fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit slot per ray");
        let mut batch = Batch::new(rays.len());
        let mut found = [traverse::NO_HIT; packet::PACKET];
        for (rays, hits) in rays.chunks(BATCH).zip(hits.chunks_mut(BATCH)) {
            batch.clear();
            for (p, run) in rays.chunks(packet::PACKET).enumerate() {
                let first = p * packet::PACKET;
                let packed = <&[Ray; packet::PACKET]>::try_from(run).is_ok_and(|run| {
                    self.packet_into(run, &mut found, |k, hit| hits[first + k] = hit)
                });
                if packed {
                    continue;
                }
                if run.iter().all(|r| r.origin == run[0].origin) {
                    // Coherent rays at a sign or axis boundary: one by one.
                    for (k, ray) in run.iter().enumerate() {
                        hits[first + k] = self.intersect(ray);
                    }
                } else {
                    for (k, ray) in run.iter().enumerate() {
                        if ray.is_valid() {
                            batch.push(first + k, ray);
                        } else {
                            hits[first + k] = None;
                        }
                    }
                }
            }
            for kz in 0..3 {
                let queries = &batch.queries[kz];
                let out = &mut batch.closest[..queries.len()];
                match &self.tree {
                    Tree::Four(bvh) => {
                        stream::by_axis::<traverse::Closest>(self.kernels, bvh, kz, queries, out);
                    }
                    Tree::Eight(bvh) => {
                        stream::by_axis::<Closest8<false>>(self.kernels, bvh, kz, queries, out);
                    }
                }
                for (&i, &best) in batch.index[kz].iter().zip(out.iter()) {
                    hits[i] = self.with_planes(&rays[i], best);
                }
            }
        }
    }

    /// `intersect_batch` for a stream of rays in any order: camera rays given row by row (which
    /// the stream itself shows, see the `bundle` module) are traced four rows at a time as
    /// packets of 4 × 4 pixels; other streams, and the rows before the first band of four and
    /// after the last, are traced as they are. The answers are [`Accel::intersect`]'s, ray by ray.
    pub fn intersect_stream(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit slot per ray");
        let Some(rows) = bundle::Rows::of(rays) else {
            self.intersect_batch(rays, hits);
            return;
        };
        let bands = rows.bands(rays.len());
        let (head, tail) = (rows.band(0).start, rows.band(bands - 1).end);
        self.intersect_batch(&rays[..head], &mut hits[..head]);
        let mut found = [traverse::NO_HIT; packet::PACKET];
        for band in 0..bands {
            for b in 0..rows.bundles_per_band() {
                let index = rows.bundle(band, b);
                let run = index.map(|i| rays[i]);
                if !self.packet_into(&run, &mut found, |k, hit| hits[index[k]] = hit) {
                    for (&i, ray) in index.iter().zip(&run) {
                        hits[i] = self.intersect(ray);
                    }
                }
            }
            for left in rows.left_out(band) {
                for i in left {
                    hits[i] = self.intersect(&rays[i]);
                }
            }
        }
        self.intersect_batch(&rays[tail..], &mut hits[tail..]);
    }

    /// Traces sixteen rays as one packet, handing `write` each ray's index in `run` and its
    /// closest hit (planes included), when they are coherent enough for a packet; false (and
    /// nothing written) otherwise. `found` is the packet's scratch space.
    fn packet_into(
        &self,
        run: &[Ray; packet::PACKET],
        found: &mut [Hit; packet::PACKET],
        mut write: impl FnMut(usize, Option<Hit>),
    ) -> bool {
        let packed = match &self.tree {
            Tree::Four(bvh) => packet::closest_packet(self.kernels, bvh, run, found),
            Tree::Eight(bvh) => packet::closest_packet(self.kernels, bvh, run, found),
        };
        if !packed {
            return false;
        }
        for (k, (ray, &best)) in run.iter().zip(found.iter()).enumerate() {
            write(k, self.with_planes(ray, best));
        }
        true
    }

    /// `occluded` for every ray of `rays` into `blocked` (same length), with the same answers;
    /// faster for many incoherent rays, which are traced interleaved.
    pub fn occluded_batch(&self, rays: &[Ray], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "one answer slot per ray");
        let mut batch = Batch::new(rays.len());
        for (rays, blocked) in rays.chunks(BATCH).zip(blocked.chunks_mut(BATCH)) {
            batch.clear();
            for (i, ray) in rays.iter().enumerate() {
                if !ray.is_valid() {
                    blocked[i] = false;
                } else if self.planes.iter().any(|p| p.intersect(ray).is_some()) {
                    blocked[i] = true;
                } else {
                    batch.push(i, ray);
                }
            }
            for kz in 0..3 {
                let queries = &batch.queries[kz];
                let out = &mut batch.any[..queries.len()];
                match &self.tree {
                    Tree::Four(bvh) => {
                        stream::by_axis::<traverse::Any>(self.kernels, bvh, kz, queries, out);
                    }
                    Tree::Eight(bvh) => {
                        stream::by_axis::<Any8<false>>(self.kernels, bvh, kz, queries, out);
                    }
                }
                for (&i, &hit) in batch.index[kz].iter().zip(out.iter()) {
                    blocked[i] = hit;
                }
            }
        }
    }

    /// The BVH's answer `best` (prim `u32::MAX` for none) against the infinite planes.
    fn with_planes(&self, ray: &Ray, mut best: Hit) -> Option<Hit> {
        for plane in &self.planes {
            if let Some(t) = plane.intersect(ray)
                && (t < best.t || (t == best.t && plane.id < best.prim))
            {
                best = Hit {
                    t,
                    prim: plane.id,
                    bary: [0.0; 3],
                };
            }
        }
        (best.prim != u32::MAX).then_some(best)
    }

    /// Every hit on the ray in (t_min, t_max) into `hits` (emptied first), nearest first and
    /// equal t by primitive id: each triangle the ray meets once (a ray through an edge that two
    /// triangles share meets both, at the same t), an analytic shape at its nearest point in the
    /// interval, every infinite plane it crosses. Invalid rays (NaN, zero direction) meet nothing.
    pub fn intersect_all(&self, ray: &Ray, hits: &mut Vec<Hit>) {
        hits.clear();
        if !ray.is_valid() {
            return;
        }
        let query = RayQuery::of(ray);
        let kernels = self.kernels;
        match &self.tree {
            Tree::Four(bvh) => kernels.run(every::EveryWalk {
                kernels,
                bvh,
                query: &query,
                out: hits,
            }),
            Tree::Eight(bvh) => kernels.run(every::EveryWalk {
                kernels,
                bvh,
                query: &query,
                out: hits,
            }),
        }
        for plane in &self.planes {
            if let Some(t) = plane.intersect(ray) {
                hits.push(Hit {
                    t,
                    prim: plane.id,
                    bary: [0.0; 3],
                });
            }
        }
        hits.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.prim.cmp(&b.prim)));
    }

    /// The crossings of transparent surfaces on the ray of `f` in (t_min, t_max), into `out`
    /// (emptied first, in no order), in one walk of the tree that stops at the first primitive
    /// whose id `f` calls opaque (then, or past `f.limit` crossings, [`Crossings::Blocked`]).
    /// Each triangle met counts (two at a shared edge), each root of an analytic shape, each
    /// plane; see the `filtered` module for what it cannot list. Invalid rays meet nothing.
    pub fn filtered_hits(&self, f: &Filter<impl Fn(u32) -> bool>, out: &mut Vec<Hit>) -> Crossings {
        out.clear();
        if !f.ray.is_valid() {
            return Crossings::Listed;
        }
        for plane in &self.planes {
            if let Some(t) = plane.intersect(&f.ray) {
                let (prim, bary) = (plane.id, [0.0; 3]);
                if (f.opaque)(prim) {
                    return Crossings::Blocked;
                }
                out.push(Hit { t, prim, bary });
            }
        }
        match &self.tree {
            Tree::Four(bvh) => filtered::walk(self.kernels, bvh, f, out),
            Tree::Eight(bvh) => filtered::walk(self.kernels, bvh, f, out),
        }
    }

    /// True when anything lies on the ray in (t_min, t_max) (shadow rays).
    pub fn occluded(&self, ray: &Ray) -> bool {
        if !ray.is_valid() {
            return false;
        }
        if self.planes.iter().any(|p| p.intersect(ray).is_some()) {
            return true;
        }
        let query = RayQuery::of(ray);
        let k = self.kernels;
        match &self.tree {
            Tree::Four(bvh) => k.run(OneRay::<traverse::Any>::new(k, bvh, &query)),
            Tree::Eight(bvh) => k.run(OneRay::<Any8<true>>::new(k, bvh, &query)),
        }
    }
}

/// Rays per batch: their queries are sorted by dominant axis, then streamed.
const BATCH: usize = 1024;

/// Scratch space of a batch query, reused from chunk to chunk: the rays to stream, prepared
/// and grouped by dominant axis, with their indices in the chunk.
struct Batch {
    queries: [Vec<RayQuery>; 3],
    index: [Vec<usize>; 3],
    closest: Vec<Hit>,
    any: Vec<bool>,
}

impl Batch {
    /// Scratch space for `rays` rays (coherent rays never need the stream's).
    fn new(rays: usize) -> Batch {
        let n = rays.min(BATCH);
        Batch {
            queries: std::array::from_fn(|_| Vec::with_capacity(n)),
            index: std::array::from_fn(|_| Vec::with_capacity(n)),
            closest: vec![traverse::NO_HIT; n],
            any: vec![false; n],
        }
    }

    /// Empties the stream lists for the next chunk.
    fn clear(&mut self) {
        for kz in 0..3 {
            self.queries[kz].clear();
            self.index[kz].clear();
        }
    }

    /// Adds a valid ray, index `i` in the chunk.
    fn push(&mut self, i: usize, ray: &Ray) {
        let q = RayQuery::of(ray);
        self.queries[q.kz].push(q);
        self.index[q.kz].push(i);
    }
}
