//! The BVH build presets: obvhs's parameter sets, named for the command line, and the PLOC
//! settings raio's own builder takes from them.

use obvhs::BvhBuildParams;

use super::ploc;

/// obvhs's build presets (search radius, sort keys, reinsertion) of the binary BVH that raio's
/// PLOC builds and raio collapses, from fastest build to (in obvhs's own traversal) fastest
/// trace. After the collapse to raio's four-wide BVH they all trace the 1M knot within a few
/// percent of each other, so the fastest build is the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BuildPreset {
    /// PLOC with the smallest search radius, no reinsertion.
    #[default]
    Fastest,
    /// PLOC, minimal search, a little reinsertion.
    VeryFast,
    /// PLOC, low search radius, some reinsertion.
    Fast,
    /// obvhs's "about Embree's build time, faster traversal" preset.
    Medium,
    /// PLOC with a wide search, finer sort keys, more reinsertion.
    Slow,
    /// PLOC, finer sort keys, full reinsertion.
    VerySlow,
}

impl BuildPreset {
    /// All presets, fastest build first.
    pub const ALL: [BuildPreset; 6] = [
        BuildPreset::Fastest,
        BuildPreset::VeryFast,
        BuildPreset::Fast,
        BuildPreset::Medium,
        BuildPreset::Slow,
        BuildPreset::VerySlow,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BuildPreset::Fastest => "fastest",
            BuildPreset::VeryFast => "very-fast",
            BuildPreset::Fast => "fast",
            BuildPreset::Medium => "medium",
            BuildPreset::Slow => "slow",
            BuildPreset::VerySlow => "very-slow",
        }
    }

    /// The preset of a command-line name.
    pub fn from_name(name: &str) -> Option<BuildPreset> {
        BuildPreset::ALL.into_iter().find(|p| p.name() == name)
    }

    pub(super) fn params(self) -> BvhBuildParams {
        match self {
            BuildPreset::Fastest => BvhBuildParams::fastest_build(),
            BuildPreset::VeryFast => BvhBuildParams::very_fast_build(),
            BuildPreset::Fast => BvhBuildParams::fast_build(),
            BuildPreset::Medium => BvhBuildParams::medium_build(),
            BuildPreset::Slow => BvhBuildParams::slow_build(),
            BuildPreset::VerySlow => BvhBuildParams::very_slow_build(),
        }
    }
}

/// The PLOC settings of an obvhs preset.
pub(super) fn ploc_params(params: &BvhBuildParams) -> ploc::PlocParams {
    use obvhs::ploc::{PlocSearchDistance as D, SortPrecision};
    ploc::PlocParams {
        radius: match params.ploc_search_distance {
            D::Minimum => 1,
            D::VeryLow => 2,
            D::Low => 6,
            D::Medium => 14,
            D::High => 24,
            D::VeryHigh => 32,
        },
        adjacent_passes: params.search_depth_threshold,
        keys: match params.sort_precision {
            SortPrecision::U64 => ploc::SortKeys::Bits64,
            SortPrecision::U128 => ploc::SortKeys::Bits128,
        },
    }
}
