//! The one tree an `Accel` walks, of the width [`TreeWidth`] picks: four-wide or eight-wide
//! nodes over the same leaf blocks, built from the same binary tree, never both (so memory is
//! one tree's). Every query of either width finds the same hits.

use obvhs::bvh2::reinsertion::ReinsertionOptimizer;

use super::instance::InstanceRecord;
use super::node::Bvh4;
use super::node8::Bvh8;
use super::primitives::Primitives;
use super::wide::{Bvh, WideNode};
use super::{BuildPreset, ploc, preset};
use crate::scene::alpha::Cutout;
use crate::scene::{PrimNumbering, Scene};

/// The width of the tree's nodes: eight (the default) or four (`RAIO_BVH_WIDTH=4`, the switch
/// back).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TreeWidth {
    /// Four-wide nodes.
    Four,
    /// Eight-wide nodes: one 256-bit slab test per node and ray (packets test them four at a
    /// time).
    #[default]
    Eight,
}

impl TreeWidth {
    /// The environment variable that picks the width (`4` or `8`; anything else is the default).
    pub const ENV: &str = "RAIO_BVH_WIDTH";

    /// The width `RAIO_BVH_WIDTH` selects.
    pub fn selected() -> TreeWidth {
        match std::env::var(TreeWidth::ENV).as_deref() {
            Ok("4") => TreeWidth::Four,
            Ok("8") => TreeWidth::Eight,
            _ => TreeWidth::default(),
        }
    }
}

/// The tree of one width, top level and prototypes.
pub enum Tree {
    /// Four-wide nodes.
    Four(Bvh4),
    /// Eight-wide nodes.
    Eight(Bvh8),
}

impl Tree {
    /// Builds the tree of `width` over the scene: one BVH per prototype (in parallel with
    /// nothing else: each build is itself parallel), then the top level over the world-space
    /// primitives and the instances' boxes.
    pub fn build(
        scene: &Scene,
        numbering: &PrimNumbering,
        preset: BuildPreset,
        w: TreeWidth,
    ) -> Tree {
        match w {
            TreeWidth::Four => Tree::Four(build_levels(scene, numbering, preset)),
            TreeWidth::Eight => Tree::Eight(build_levels(scene, numbering, preset)),
        }
    }

    /// The top level's instance records.
    pub fn instances(&self) -> &[InstanceRecord] {
        match self {
            Tree::Four(bvh) => &bvh.instances,
            Tree::Eight(bvh) => &bvh.instances,
        }
    }

    /// Refits the tree and its prototypes' trees to `scene`, whose top-level primitives are
    /// `prims`.
    pub fn refit(&mut self, scene: &Scene, prims: &Primitives) {
        match self {
            Tree::Four(bvh) => refit_levels(bvh, scene, prims),
            Tree::Eight(bvh) => refit_levels(bvh, scene, prims),
        }
    }

    /// Number of nodes, top level and prototypes'.
    pub fn node_count(&self) -> usize {
        fn count<N>(bvh: &Bvh<N>) -> usize {
            bvh.nodes.len() + bvh.prototypes.iter().map(|p| p.nodes.len()).sum::<usize>()
        }
        match self {
            Tree::Four(bvh) => count(bvh),
            Tree::Eight(bvh) => count(bvh),
        }
    }

    /// Bytes of the top level's nodes, leaves, analytic records, shapes and instance records
    /// (with the prototypes' trees when `prototypes`).
    pub fn bytes(&self, prototypes: bool) -> usize {
        fn of<N>(bvh: &Bvh<N>, prototypes: bool) -> usize {
            let below = bvh.prototypes.iter().map(tree_bytes).sum::<usize>();
            tree_bytes(bvh) + if prototypes { below } else { 0 }
        }
        match self {
            Tree::Four(bvh) => of(bvh, prototypes),
            Tree::Eight(bvh) => of(bvh, prototypes),
        }
    }
}

/// The prototypes' trees and the top level of width `N`.
fn build_levels<N: WideNode>(
    scene: &Scene,
    numbering: &PrimNumbering,
    preset: BuildPreset,
) -> Bvh<N> {
    let prototypes = scene
        .prototypes
        .iter()
        .map(|p| {
            let cutout = Cutout::of_prototype(scene, &p.meshes);
            build_tree(&Primitives::of_prototype(p), preset, cutout)
        })
        .collect();
    let records = instance_records(scene, numbering);
    let prims = Primitives::new(&scene.meshes, &scene.spheres, &scene.curved, &records)
        .with_csg(&scene.csg);
    let mut bvh = build_tree(&prims, preset, Cutout::new(scene, numbering));
    bvh.prototypes = prototypes;
    bvh
}

/// raio's PLOC over the primitive boxes, obvhs's reinsertion, then the collapse to nodes of
/// width `N`, with `cutout`.
fn build_tree<N: WideNode>(
    prims: &Primitives,
    preset: BuildPreset,
    cutout: Option<Cutout>,
) -> Bvh<N> {
    let mut tree = if prims.is_empty() {
        Bvh::default()
    } else {
        let params = preset.params();
        let mut bvh2 = ploc::build(prims.bounds(), preset::ploc_params(&params));
        ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
        Bvh::collapse(bvh2, prims)
    };
    tree.cutout = cutout;
    tree
}

/// Refits `bvh` and its prototypes' trees to `scene`, whose top-level primitives are `prims`.
fn refit_levels<N: WideNode>(bvh: &mut Bvh<N>, scene: &Scene, prims: &Primitives) {
    for (tree, prototype) in bvh.prototypes.iter_mut().zip(&scene.prototypes) {
        tree.refit(&Primitives::of_prototype(prototype));
    }
    bvh.refit(prims);
}

/// Bytes of one tree's nodes, leaves, analytic records, shapes and instance records.
fn tree_bytes<N>(bvh: &Bvh<N>) -> usize {
    use std::mem::size_of_val;
    size_of_val(bvh.nodes.as_slice())
        + size_of_val(bvh.triangles.as_slice())
        + size_of_val(bvh.analytic.as_slice())
        + size_of_val(bvh.curved.as_slice())
        + size_of_val(bvh.instances.as_slice())
}

/// The scene's instances as the top level holds them.
pub fn instance_records(scene: &Scene, numbering: &PrimNumbering) -> Vec<InstanceRecord> {
    let bounds: Vec<_> = scene.prototypes.iter().map(|p| p.bounds()).collect();
    scene
        .instances
        .iter()
        .enumerate()
        .map(|(i, instance)| {
            InstanceRecord::new(
                instance,
                bounds[instance.prototype],
                numbering.instance_first_id(i),
            )
        })
        .collect()
}
