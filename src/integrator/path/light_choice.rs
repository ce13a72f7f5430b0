//! How the path integrator chooses the one light a vertex samples: by a power table over all
//! emitters (the same choice at every point), or by a light tree over the emitters that have a
//! place, beside a power table over those at infinity (directional lights, the environment)
//! and the tree as a whole, so that a point is lit mostly by the emitters near it and facing
//! it. Both give the probability of any emitter at any point, for multiple importance sampling.

use glam::Vec3;

use crate::light::cone::EmissionBounds;
use crate::light::power::PowerTable;
use crate::light::tree::LightTree;

/// Which way the path integrator chooses its lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LightSampler {
    /// In proportion to each emitter's power, everywhere alike.
    Power,
    /// By a light tree's importance at each point (emitters at infinity by power).
    #[default]
    Tree,
}

impl LightSampler {
    /// The sampler a user named (`power`, `tree`).
    pub fn from_name(name: &str) -> Option<LightSampler> {
        match name {
            "power" => Some(LightSampler::Power),
            "tree" => Some(LightSampler::Tree),
            _ => None,
        }
    }
}

/// The choice of one emitter among a scene's (numbered 0..n by the caller).
#[derive(Clone, Debug)]
pub enum LightChoice {
    /// A power table over every emitter.
    Power(PowerTable),
    /// A tree over the emitters with a place; a table over those at infinity, then the tree.
    Tree {
        /// The table: one entry per emitter at infinity, then (if it holds any) the tree's.
        top: PowerTable,
        /// The emitters at infinity, in the table's order.
        infinite: Vec<usize>,
        /// Each emitter's entry in `top` if it is at infinity.
        slot: Vec<Option<usize>>,
        /// The tree over the rest.
        tree: LightTree,
        /// The one emitter there is to choose, if so (no number drawn, no walk).
        sole: Option<usize>,
    },
}

impl LightChoice {
    /// The choice of `kind` over emitters of `powers`, whose bounds are `bounds` (`None`: at
    /// infinity).
    pub fn new(
        kind: LightSampler,
        powers: &[f32],
        bounds: &[Option<EmissionBounds>],
    ) -> LightChoice {
        if kind == LightSampler::Power {
            return LightChoice::Power(PowerTable::new(powers));
        }
        let placed: Vec<(usize, EmissionBounds)> = bounds
            .iter()
            .enumerate()
            .filter_map(|(i, b)| {
                b.map(|mut b| {
                    b.power = powers[i];
                    (i, b)
                })
            })
            .collect();
        let infinite: Vec<usize> = (0..bounds.len()).filter(|&i| bounds[i].is_none()).collect();
        let tree = LightTree::new(&placed);
        let mut top_powers: Vec<f32> = infinite.iter().map(|&i| powers[i]).collect();
        if !tree.is_empty() {
            top_powers.push(tree.power());
        }
        let mut slot = vec![None; bounds.len()];
        for (k, &i) in infinite.iter().enumerate() {
            slot[i] = Some(k);
        }
        let sole = match (infinite.as_slice(), tree.chooses()) {
            ([], false) => placed.iter().find(|(_, b)| b.power > 0.0).map(|(i, _)| *i),
            ([i], false) if tree.is_empty() => Some(*i),
            _ => None,
        };
        LightChoice::Tree {
            top: PowerTable::new(&top_powers),
            infinite,
            slot,
            tree,
            sole,
        }
    }

    /// The emitter drawn for the point `x` of unit normal `n` (zero: none) by the number `u`
    /// gives, with its probability; `u` is drawn only where there is a choice to make.
    #[inline]
    pub fn choose(&self, x: Vec3, n: Vec3, u: impl FnOnce() -> f32) -> Option<(usize, f32)> {
        match self {
            LightChoice::Power(table) => {
                let u = if table.len() > 1 { u() } else { 0.0 };
                table.sample(u)
            }
            LightChoice::Tree {
                sole: Some(emitter),
                ..
            } => Some((*emitter, 1.0)),
            LightChoice::Tree {
                top,
                infinite,
                tree,
                ..
            } => {
                let u = if top.len() > 1 || tree.chooses() {
                    u()
                } else {
                    0.0
                };
                let (entry, p) = top.sample(u)?;
                if let Some(&emitter) = infinite.get(entry) {
                    return Some((emitter, p));
                }
                let (emitter, q) = tree.sample(x, n, top.rescaled(entry, u))?;
                Some((emitter, p * q))
            }
        }
    }

    /// The probability with which [`LightChoice::choose`] draws `emitter` for `x` and `n`.
    pub fn probability(&self, emitter: usize, x: Vec3, n: Vec3) -> f32 {
        match self {
            LightChoice::Power(table) => table.probability(emitter),
            LightChoice::Tree {
                top,
                infinite,
                slot,
                tree,
                ..
            } => match slot[emitter] {
                Some(entry) => top.probability(entry),
                None => top.probability(infinite.len()) * tree.probability(emitter, x, n),
            },
        }
    }
}
